"""``snapshot`` against a viewer that rebuilds its views after the recording loaded (the id it gave
first is then "not found", as the headless viewer answered once in CI): the screenshot is asked
again with the view's id read anew. A stand-in viewer, no GPU: the real one is rendered by
``tests/test_recording.py``."""

from types import SimpleNamespace

import pytest

from viz_sim.errors import VizSimError
from viz_sim.jobs import snapshot as snap


class _Viewer:
    """Its views get new ids each time the state is read; a screenshot of an old id is not found."""

    def __init__(self, fail_times: int):
        self.generation = 0
        self.fail_times = fail_times
        self.shots = []

    def open(self, path):
        pass

    def get_state(self):
        self.generation += 1
        views = [SimpleNamespace(name="Plan (top-down)", view_id=f"plan-{self.generation}")]
        return SimpleNamespace(loading=False, recordings=["rec"], views=views)

    def get_blueprint(self):
        return SimpleNamespace(blueprint={})

    def set_time(self, *args, **kwargs):
        pass

    def save_screenshot(self, path, view_id=None):
        self.shots.append(view_id)
        if len(self.shots) <= self.fail_times:
            raise ConnectionError(f"View ViewId({view_id}) not found (NotFound)")
        with open(path, "wb") as f:
            f.write(b"png")

    def quit(self):
        pass


@pytest.fixture
def rrd(tmp_path, monkeypatch):
    import rerun as rr

    path = tmp_path / "a.rrd"
    path.write_bytes(b"rrd")
    clock = [0.0]  # (a clock the sleeps advance: the waits are counted, not waited)
    monkeypatch.setattr(snap.time, "sleep", lambda s: clock.__setitem__(0, clock[0] + s))
    monkeypatch.setattr(snap.time, "monotonic", lambda: clock[0])
    monkeypatch.setattr("viz_sim.io.rerun_out.rerun_executable", lambda: "rerun")
    return path, rr, monkeypatch


def test_a_view_rebuilt_after_loading_is_shot_by_its_new_id(rrd, tmp_path):
    path, rr, monkeypatch = rrd
    viewer = _Viewer(fail_times=1)
    monkeypatch.setattr(rr.Viewer, "spawn", staticmethod(lambda **kw: viewer))
    png = snap.snapshot(path, 60.0, tmp_path / "plan.png", view="Plan (top-down)")
    assert png.read_bytes() == b"png"
    assert len(viewer.shots) == 2 and viewer.shots[0] != viewer.shots[1]


def test_a_view_found_only_after_seconds_is_still_shot(rrd, tmp_path):
    # (a busy machine rendering without a GPU: the views rebuilt for 15 s, not the 1.5 s of three tries)
    path, rr, monkeypatch = rrd
    viewer = _Viewer(fail_times=30)
    monkeypatch.setattr(rr.Viewer, "spawn", staticmethod(lambda **kw: viewer))
    png = snap.snapshot(path, 60.0, tmp_path / "plan.png", view="Plan (top-down)")
    assert png.read_bytes() == b"png" and len(viewer.shots) == 31


def test_a_view_never_found_is_a_clear_error_and_no_file(rrd, tmp_path):
    path, rr, monkeypatch = rrd
    viewer = _Viewer(fail_times=10**9)
    monkeypatch.setattr(rr.Viewer, "spawn", staticmethod(lambda **kw: viewer))
    with pytest.raises(VizSimError, match="took no screenshot"):
        snap.snapshot(path, 60.0, tmp_path / "plan.png", view="Plan (top-down)")
    # (asked every half second for SCREENSHOT_WAIT_S, then given up)
    assert len(viewer.shots) == pytest.approx(snap.SCREENSHOT_WAIT_S / 0.5, abs=2)
    assert not (tmp_path / "plan.png").exists()
