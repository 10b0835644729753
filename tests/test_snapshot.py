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
    monkeypatch.setattr(snap.time, "sleep", lambda s: None)
    monkeypatch.setattr("viz_sim.io.rerun_out.rerun_executable", lambda: "rerun")
    return path, rr, monkeypatch


def test_a_view_rebuilt_after_loading_is_shot_by_its_new_id(rrd, tmp_path):
    path, rr, monkeypatch = rrd
    viewer = _Viewer(fail_times=1)
    monkeypatch.setattr(rr.Viewer, "spawn", staticmethod(lambda **kw: viewer))
    png = snap.snapshot(path, 60.0, tmp_path / "plan.png", view="Plan (top-down)")
    assert png.read_bytes() == b"png"
    assert len(viewer.shots) == 2 and viewer.shots[0] != viewer.shots[1]


def test_a_view_never_found_is_a_clear_error_and_no_file(rrd, tmp_path):
    path, rr, monkeypatch = rrd
    viewer = _Viewer(fail_times=snap.SCREENSHOT_TRIES)
    monkeypatch.setattr(rr.Viewer, "spawn", staticmethod(lambda **kw: viewer))
    with pytest.raises(VizSimError, match="took no screenshot"):
        snap.snapshot(path, 60.0, tmp_path / "plan.png", view="Plan (top-down)")
    assert len(viewer.shots) == snap.SCREENSHOT_TRIES
    assert not (tmp_path / "plan.png").exists()
