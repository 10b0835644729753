"""What the jobs share: the progress bar, the output folder, and flying a simulation with its
observers and (optionally) its Rerun recording. A job imports this module and the layers below,
never another job."""

from __future__ import annotations

import os
import sys
from pathlib import Path

from viz_sim.errors import VizSimError
from viz_sim.io.rerun_out import Recording, RecordTo
from viz_sim.sim import loop


def progress_bar(total: int, enabled: bool, desc: str, unit: str = "step"):
    """A tqdm bar on stderr (rate and ETA), or None."""
    if not enabled:
        return None
    from tqdm import tqdm

    return tqdm(total=total, desc=desc, unit=unit, file=sys.stderr, dynamic_ncols=True,
                mininterval=0.5, smoothing=0.1)


def output_dir(out_dir) -> Path:
    """The ``--out`` folder, created if need be; a VizSimError if it cannot be written."""
    out = Path(out_dir)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise VizSimError(f"cannot create the output folder: {exc.strerror}", file=str(out),
                          field="--out") from exc
    if not os.access(out, os.W_OK):
        raise VizSimError("the output folder is not writable", file=str(out), field="--out")
    return out


def run_recorded(sim, record: RecordTo | None, observers=(), progress=None, echo=print,
                 recording_name: str | None = None):
    """Fly ``sim`` with ``observers`` and, when ``record`` is given, its Rerun recording (a
    :class:`~viz_sim.io.rerun_sink.RerunRecorder`, one more observer, to a
    :class:`~viz_sim.io.rerun_out.Recording`): ``(result, recording)``. Every step and alert is
    sent; the caller closes the recording (or aborts it). On an exception the recording is aborted."""
    recording = recorder = None
    try:
        if record is not None:
            from viz_sim.io.rerun_sink import RerunRecorder  # (imports rerun: only when recording)

            recording = Recording(sim, record, echo=echo, recording_name=recording_name)
            recorder = RerunRecorder(sim, recording.rec, **record.recorder_options())
        result = loop.run(sim, observers=[*observers, *([recorder] if recorder else [])], progress=progress)
        if recorder is not None:
            recorder.finish(result.events)
            recording.reframe(recorder.frame)
    except BaseException:
        if recording is not None:
            recording.abort()
        raise
    return result, recording


__all__ = ["output_dir", "progress_bar", "run_recorded"]
