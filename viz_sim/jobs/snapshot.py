"""``viz-sim snapshot``: a picture of a recording at a moment, rendered by Rerun's own viewer run
headless (``rerun.Viewer.spawn(headless=True)``), so what the picture shows is what the viewer
shows. With no GPU the viewer needs a software Vulkan driver: Mesa's lavapipe (Debian package
``mesa-vulkan-drivers``), picked through ``VK_ICD_FILENAMES`` when it is installed."""

from __future__ import annotations

import contextlib
import glob
import os
import socket
import tempfile
import time
from pathlib import Path

from viz_sim.errors import VizSimError
from viz_sim.io.atomic import atomic_path

LAVAPIPE_ICDS = "/usr/share/vulkan/icd.d/lvp_icd*.json"


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def software_vulkan_env() -> None:
    """Point Vulkan at lavapipe if nothing else is chosen and it is installed; quiet the viewer's
    log and give it the runtime folder it wants."""
    os.environ.setdefault("RUST_LOG", "error")
    if not os.environ.get("XDG_RUNTIME_DIR"):
        os.environ["XDG_RUNTIME_DIR"] = tempfile.mkdtemp(prefix="viz-sim-xdg-")
    if "VK_ICD_FILENAMES" not in os.environ:
        icds = sorted(glob.glob(LAVAPIPE_ICDS))
        if icds:
            os.environ["VK_ICD_FILENAMES"] = icds[0]


def _bring_to_front(viewer, view: str) -> None:
    """Make ``view`` the active tab of its tab container (a hidden tab is not painted)."""
    bp = viewer.get_blueprint().blueprint
    path = next((p for p, v in bp.items() if v.get("ViewBlueprint", {}).get("display_name") == view), None)
    for cpath, c in bp.items():
        cont = c.get("ContainerBlueprint", {})
        if path is not None and cont.get("container_kind") == "Tabs" and path in cont.get("contents", []):
            viewer.set_blueprint({cpath: {"ContainerBlueprint": {"active_tab": path}}}, of="recording",
                                 mode="partial")


#: how long (s) a screenshot is asked again while the viewer answers that the view is not found: it
#: rebuilds its views after loading, and on a busy machine rendering without a GPU that outlasted
#: three tries half a second apart (CI, with a second job on both cores)
SCREENSHOT_WAIT_S = 30.0


def _view_id(state, view: str, rrd: Path):
    """The id of the view named ``view`` in the viewer's ``state``."""
    ids = {v.name: v.view_id for v in state.views}
    if view not in ids:
        raise VizSimError(f"no view named {view!r}; expected one of {sorted(ids)}", file=str(rrd), field="--view")
    return ids[view]


def snapshot(rrd, time_s: float, png, view: str | None = None, size: str = "1600x1000",
             timeout_s: float = 90.0) -> Path:
    """Render ``rrd`` at ``time_s`` (on ``sim_time``) to ``png``: the whole viewer, or one view
    by name. Returns the PNG's path; it appears whole or not at all."""
    import rerun as rr

    from viz_sim.io.rerun_out import rerun_executable
    from viz_sim.io.rerun_sink import TIMELINE

    rrd = Path(rrd).resolve()
    if not rrd.is_file():
        raise VizSimError("no such recording", file=str(rrd), field="OUT.rrd")
    software_vulkan_env()
    try:
        viewer = rr.Viewer.spawn(headless=True, port=_free_port(), hide_welcome_screen=True,
                                 executable_path=rerun_executable(), extra_args=["--window-size", size])
    except RuntimeError as exc:
        raise VizSimError(f"the headless Rerun viewer did not start ({str(exc).splitlines()[0]}); "
                          "without a GPU it needs Mesa's lavapipe (apt-get install mesa-vulkan-drivers)",
                          field="snapshot") from exc
    try:
        viewer.open(str(rrd))
        deadline = time.monotonic() + timeout_s
        while True:
            state = viewer.get_state()
            if not state.loading and state.recordings:
                break
            if time.monotonic() > deadline:
                raise VizSimError("the viewer did not finish loading the recording", file=str(rrd),
                                  field="snapshot")
            time.sleep(0.2)
        if view is not None:
            _view_id(state, view, rrd)  # (a name the recording does not have: said before any waiting)
            _bring_to_front(viewer, view)
        viewer.set_time(TIMELINE, duration=float(time_s), play_state="paused")
        time.sleep(0.5)  # let the viewer paint the new time before the screenshot
        png = Path(png).resolve()
        with atomic_path(png, suffix=".png") as tmp:
            give_up = time.monotonic() + SCREENSHOT_WAIT_S
            while True:
                # (the view's id read now: the viewer may have rebuilt its views since the recording
                # loaded, e.g. once the recording's own blueprint replaced its default one)
                view_id = None if view is None else _view_id(viewer.get_state(), view, rrd)
                try:
                    viewer.save_screenshot(str(tmp), view_id=view_id)
                    break
                except ConnectionError as exc:
                    if "not found" not in str(exc).lower() or time.monotonic() >= give_up:
                        raise VizSimError(f"the viewer took no screenshot ({str(exc).splitlines()[0]})",
                                          file=str(png), field="--png") from exc
                    time.sleep(0.5)
            if not tmp.exists() or tmp.stat().st_size == 0:
                raise VizSimError("the viewer wrote no screenshot", file=str(png), field="--png")
        return png
    finally:
        with contextlib.suppress(Exception):
            viewer.quit()
