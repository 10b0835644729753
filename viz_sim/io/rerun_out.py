"""Where a recording goes: an ``.rrd`` file (written whole: a temporary name, renamed at the end),
a spawned native viewer, a served web viewer, or a running viewer to stream to; any together."""

from __future__ import annotations

import contextlib
import shutil
import subprocess
import sys
import uuid
from dataclasses import dataclass
from pathlib import Path
from urllib.parse import quote

from viz_sim.errors import VizSimError
from viz_sim.io.atomic import atomic_path

DEFAULT_CONNECT = "rerun+http://127.0.0.1:9876/proxy"
SPAWN_PORT, SERVE_PORT, WEB_PORT = 9876, 9877, 9090
APPLICATION_ID = "viz-sim"
#: the recording's looks (RecordTo's labels, colour_by, plots)
LABEL_MODES, COLOUR_MODES = ("full", "callsign", "none"), ("type", "altitude")
PLOT_MODES = ("auto", "aircraft", "types")


@dataclass(frozen=True)
class RecordTo:
    """The destinations of one run's recording (any combination)."""

    save: Path | None = None
    spawn: bool = False
    serve: bool = False
    connect: str | None = None
    every: int = 1
    vz_scale: float = 1.0
    labels: str = "full"  # the data blocks: full, callsign or none
    colour_by: str = "type"  # or altitude
    plots: str = "auto"  # per aircraft up to PLOT_AIRCRAFT_MAX, else per type; aircraft; types
    follow: str | None = None  # a callsign the follow view tracks
    transition_ft: float = 6000.0  # the data blocks' transition altitude

    @property
    def live(self) -> bool:
        """A viewer watches as it goes (its camera is the user's once the run has started)."""
        return self.spawn or self.serve or self.connect is not None

    def recorder_options(self) -> dict:
        """The :class:`~viz_sim.io.rerun_sink.RerunRecorder` keywords these destinations ask for."""
        return {"every": self.every, "vz_scale": self.vz_scale, "labels": self.labels, "colour_by": self.colour_by,
                "plot_mode": self.plots, "follow": self.follow, "transition_ft": self.transition_ft}


def rerun_executable() -> str:
    """The viewer binary that rerun-sdk installs beside this Python (or on PATH)."""
    here = Path(sys.executable).parent / "rerun"
    if here.exists():
        return str(here)
    found = shutil.which("rerun")
    if found is None:
        raise VizSimError("the Rerun viewer ('rerun', installed with rerun-sdk) is not on PATH",
                          field="--spawn")
    return found


class Recording:
    """A :class:`rerun.RecordingStream` with the destinations of ``to``; :meth:`close` finishes it.

    The file is written under a temporary name beside the target and renamed on :meth:`close`
    (also after an interrupted run, which leaves a valid recording of what was simulated); on
    :meth:`abort` (an error) it is removed.
    """

    def __init__(self, sim, to: RecordTo, echo=print, recording_name: str | None = None, layout=None):
        """``layout``: frame -> blueprint (default: :func:`~viz_sim.io.rerun_layout.blueprint` over
        the scenario's duration), sent now for the scenario's box and again by :meth:`reframe`."""
        import rerun as rr

        from viz_sim.io.rerun_layout import blueprint
        from viz_sim.io.rerun_sink import traffic_frame

        self.to, self.echo = to, echo
        self.rec = rr.RecordingStream(APPLICATION_ID, recording_id=str(uuid.uuid4()))
        self.rec.send_recording_name(recording_name or sim.scenario.name)
        self.layout = layout if layout is not None else \
            (lambda frame: blueprint(frame, sim.scenario.duration_s, follow=to.follow,
                                     arrivals=getattr(sim.scenario, "arrivals", None) is not None))
        self.blueprint = self.layout(traffic_frame(sim))
        sinks = []
        self._ctx = None
        if to.save is not None:  # written under a temporary name beside the target (atomic_path)
            self._ctx = atomic_path(to.save, suffix=".rrd")
            sinks.append(rr.FileSink(str(self._ctx.__enter__())))
        if to.spawn:  # the native viewer, detached so it outlives the run
            subprocess.Popen([rerun_executable(), "--port", str(SPAWN_PORT)], start_new_session=True,
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            sinks.append(rr.GrpcSink(f"rerun+http://127.0.0.1:{SPAWN_PORT}/proxy"))
        if to.connect is not None:
            sinks.append(rr.GrpcSink(to.connect))
        self.url = None
        if to.serve:
            server = rr.GrpcServerSink(bind_ip="127.0.0.1", port=SERVE_PORT)
            sinks.append(server)
            self.url = server.uri
        #: a file alone gets its layout once, at the end, framed on what was flown (:meth:`reframe`);
        #: a live viewer gets it now
        self._laid_out = to.live
        if sinks:
            self.rec.set_sinks(*sinks, **({"default_blueprint": self.blueprint} if to.live else {}))
        if self.url is not None:
            rr.serve_web_viewer(web_port=WEB_PORT, open_browser=False, connect_to=self.url)
            echo(f"web viewer: http://127.0.0.1:{WEB_PORT}/?url={quote(self.url, safe='')}")

    def reframe(self, frame) -> None:
        """Open the views on ``frame`` (the box the traffic flew in), for a recording written to a
        file only: a live viewer keeps the camera its user has."""
        if not self._laid_out:
            self.blueprint = self.layout(frame)
            self._lay_out()

    def _lay_out(self) -> None:
        self.rec.send_blueprint(self.blueprint, make_active=True, make_default=True)
        self._laid_out = True

    def close(self) -> Path | None:
        """Flush every destination; rename the file into place. Returns the file's path."""
        if not self._laid_out:
            self._lay_out()
        self.rec.flush()
        self.rec.disconnect()
        if self._ctx is None:
            return None
        self._ctx.__exit__(None, None, None)
        self._ctx = None
        return Path(self.to.save)

    def abort(self) -> None:
        with contextlib.suppress(Exception):
            self.rec.disconnect()
        if self._ctx is not None:
            self._ctx.__exit__(RuntimeError, RuntimeError("aborted"), None)
            self._ctx = None
