"""The Rerun recording: read back with rerun's own RrdReader, verified with ``rerun rrd verify``,
rendered by the headless viewer, and left valid by an interrupted run."""

from __future__ import annotations

import csv
import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

rc = pytest.importorskip("rerun.chunk")

from viz_sim.cli import main  # noqa: E402
from viz_sim.io.rerun_out import rerun_executable  # noqa: E402
from viz_sim.physics.geodesy import enu  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
ARRIVALS = ROOT / "scenarios" / "arrivals.yaml"
FT = 0.3048


def entity_rows(path, entity):
    """(sim_time seconds, record batches) of the temporal rows of one entity, in time order."""
    t, batches = [], []
    for ch in rc.RrdReader(path).stream():
        if ch.entity_path == entity and not ch.is_static:
            rb = ch.to_record_batch()
            batches.append(rb)
            t += [x.total_seconds() for x in rb.column("sim_time").to_pylist()]
    return np.array(t), batches


def recorded_callsigns(path, entity="/world/aircraft"):
    """Class id -> callsign, from the aircraft's annotation context (its labels: "callsign type")."""
    for ch in rc.RrdReader(path).stream():
        if ch.entity_path == entity and ch.is_static:
            rb = ch.to_record_batch()
            if "AnnotationContext:context" in rb.schema.names:
                ctx = rb.column("AnnotationContext:context").to_pylist()[-1][0]  # (the last row's one batch)
                return {c["class_id"]: c["class_description"]["info"]["label"].split()[0] for c in ctx}
    raise AssertionError("no annotation context")


def verify(path):
    out = subprocess.run([rerun_executable(), "rrd", "verify", str(path)], capture_output=True, text=True,
                         check=False)
    return out.returncode, out.stdout + out.stderr


@pytest.fixture(scope="module")
def arrivals(tmp_path_factory):
    d = tmp_path_factory.mktemp("arrivals")
    code = main(["run", str(ARRIVALS), "--out", str(d), "--save", str(d / "a.rrd"), "--no-progress", "--no-png"])
    assert code == 0
    return d


def test_rows_per_entity_equal_the_steps_recorded(arrivals):
    summary = json.loads((arrivals / "summary.json").read_text())
    n_states = summary["steps"] + 1  # the initial state and one per step
    assert summary["recording"].endswith("a.rrd")
    for entity in ("/world/aircraft", "/map/aircraft", "/world/alerts/los", "/plots/altitude/A320",
                   "/plots/vv/B738", "/plots/av/A320", "/plots/fuel_flow/A320", "/plots/mass/B738"):
        t, _ = entity_rows(arrivals / "a.rrd", entity)
        assert t.size == n_states, entity
        assert np.all(np.diff(t) == 1.0) and t[0] == 0.0
    t, _ = entity_rows(arrivals / "a.rrd", "/world/trails")
    assert t.size == (n_states + 9) // 10  # every 10 s


def test_mass_plot_and_fuel_summary_are_the_run_s(arrivals):
    """plots/mass/<TYPE> holds each aircraft's mass of trajectories.parquet, and the summary
    document, written again at the end, the fuel totals of summary.json."""
    import pyarrow.parquet as pq

    traj = pq.read_table(arrivals / "trajectories.parquet").to_pandas()
    t, batches = entity_rows(arrivals / "a.rrd", "/plots/mass/A320")
    vals = np.concatenate([np.asarray(rb.column("Scalars:scalars").to_pylist(), dtype=float).reshape(-1, 2)
                           for rb in batches])  # (steps, the two A320s, in callsign order)
    a320 = sorted(traj[traj.type == "A320"].callsign.astype(str).unique())
    for k, cs in enumerate(a320):
        f = traj[(traj.callsign == cs) & (traj.phase != "landed")]
        rows = np.searchsorted(t, f.t_s.to_numpy())
        assert np.allclose(vals[rows, k], f.mass_kg.to_numpy(), rtol=1e-6, atol=0)  # (float32 in the recording)
    docs = [rb.column("TextDocument:text").to_pylist()[-1][0] for ch in rc.RrdReader(arrivals / "a.rrd").stream()
            if ch.entity_path == "/summary" and ch.is_static for rb in [ch.to_record_batch()]]
    total = json.loads((arrivals / "summary.json").read_text())["fuel"]["total_fuel_kg"]
    assert "## Fuel" in docs[-1] and f"| all | 20 | {total:,.0f} |" in docs[-1], docs[-1]


def test_aircraft_positions_are_the_simulated_ones(arrivals):
    import pyarrow.parquet as pq

    from viz_sim.scenario.loader import load_scenario_with_bada

    origin = load_scenario_with_bada(ARRIVALS, None)[0].origin
    traj = pq.read_table(arrivals / "trajectories.parquet").to_pandas()
    traj = traj[traj.phase != "landed"]
    callsigns = recorded_callsigns(arrivals / "a.rrd")
    t, batches = entity_rows(arrivals / "a.rrd", "/world/aircraft")
    rows = {}
    for rb in batches:
        for ts, pos, ids in zip(rb.column("sim_time").to_pylist(), rb.column("Points3D:positions").to_pylist(),
                                rb.column("Points3D:class_ids").to_pylist(), strict=True):
            rows[ts.total_seconds()] = (np.array(pos), [callsigns[k] for k in ids])
    at = traj[traj.t_s == 900.0]
    pos, calls = rows[900.0]
    assert sorted(calls) == sorted(at.callsign)  # the flying aircraft, no more, no fewer
    got = dict(zip(calls, pos, strict=True))
    e, n, _ = enu(np.radians(at.lat_deg.to_numpy()), np.radians(at.lon_deg.to_numpy()), 0.0,
                  np.radians(origin.lat_deg), np.radians(origin.lon_deg), 0.0)
    for k, cs in enumerate(at.callsign):
        np.testing.assert_allclose(got[cs][:2], (e[k], n[k]), atol=1.0)  # float32 metres
        assert got[cs][2] == pytest.approx(at.alt_ft.iloc[k] * FT, abs=0.5)


WHAT = {"los": "loss of separation", "predicted": "predicted conflict", "wake": "wake infringement"}


def test_alert_texts_and_times_equal_alerts_csv(arrivals):
    with open(arrivals / "alerts.csv", newline="") as fh:
        alerts = list(csv.DictReader(fh))
    assert any(a["kind"] == "los" for a in alerts)
    t, batches = entity_rows(arrivals / "a.rrd", "/alerts")
    logged = []
    for rb in batches:
        for ts, text, level in zip(rb.column("sim_time").to_pylist(), rb.column("TextLog:text").to_pylist(),
                                   rb.column("TextLog:level").to_pylist(), strict=True):
            logged.append((ts.total_seconds(), text[0], level[0]))
    expected = []
    for a in alerts:
        what = WHAT[a["kind"]]
        pair = f"{what} {a['callsign_a']} / {a['callsign_b']}"
        need = (f"; {a['callsign_b']} behind {a['callsign_a']}, wake minimum {float(a['required_nm']):g} NM"
                if a["kind"] == "wake" else "")
        expected.append((float(a["start_s"]), pair + " starts" + need, "WARN"))
        expected.append((float(a["end_s"]), pair + " ends", "INFO"))
    assert len(logged) == len(expected) == 2 * len(alerts)
    got = sorted((ts, text if level == "WARN" else text.split(" after ")[0], level) for ts, text, level in logged)
    assert got == sorted(expected)
    for ts, text, level in logged:  # the end entries carry the minima of alerts.csv
        if level == "INFO":
            # (the alert of this kind: a pair can have a loss, a wake infringement and a predicted
            # conflict ending at one step, each with its own minima)
            a = next(a for a in alerts if float(a["end_s"]) == ts and text.startswith(
                f"{WHAT[a['kind']]} {a['callsign_a']} / {a['callsign_b']} ends"))
            m = re.search(r"min ([0-9.]+) NM / ([0-9.]+) ft at t = ([0-9.]+) s", text)
            assert m, text
            assert float(m[1]) == pytest.approx(float(a["min_h_nm"]), abs=0.006)
            assert float(m[2]) == pytest.approx(float(a["min_v_ft"]), abs=0.6)
            assert float(m[3]) == float(a["t_min_s"])


def test_blueprint_and_summary_are_in_the_file_and_rerun_verifies_it(arrivals):
    reader = rc.RrdReader(arrivals / "a.rrd")
    assert len(reader.recordings()) == 1 and len(reader.blueprints()) == 1
    static = {ch.entity_path for ch in reader.stream() if ch.is_static}
    assert {"/summary", "/world/runways", "/world/fixes", "/map/runways"} <= static
    code, out = verify(arrivals / "a.rrd")
    assert code == 0, out


def test_los_line_exists_exactly_while_a_loss_lasts(arrivals):
    with open(arrivals / "alerts.csv", newline="") as fh:
        los = [a for a in csv.DictReader(fh) if a["kind"] == "los"]
    t, batches = entity_rows(arrivals / "a.rrd", "/world/alerts/los")
    n_lines = []
    for rb in batches:
        n_lines += [len(x or []) for x in rb.column("LineStrips3D:strips").to_pylist()]
    n_lines = np.array(n_lines)
    open_now = np.array([sum(float(a["start_s"]) <= ts <= float(a["end_s"]) for a in los) for ts in t])
    np.testing.assert_array_equal(n_lines, open_now)


def test_cli_recording_errors_exit_2(tmp_path, capsys):
    assert main(["run", str(ARRIVALS), "--save", str(tmp_path / "x.txt"), "--no-progress"]) == 2
    assert main(["run", str(ARRIVALS), "--no-record", "--no-progress"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 2 and all(e.startswith("viz-sim: error: ") for e in err)
    assert not list(tmp_path.iterdir())


def test_default_recording_name_beside_the_tables(tmp_path, capsys):
    assert main(["run", str(ROOT / "scenarios" / "departures.yaml"), "--out", str(tmp_path), "--no-progress",
                 "--no-png"]) == 0
    assert (tmp_path / "departures.rrd").is_file()
    assert f"rerun {tmp_path / 'departures.rrd'}" in capsys.readouterr().out
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]  # no temporary left


def test_sigint_leaves_a_valid_recording_of_what_was_simulated(tmp_path):
    scn = tmp_path / "long.yaml"
    text = ARRIVALS.read_text().replace("duration_s: 2400", "duration_s: 200000")
    assert "duration_s: 200000" in text
    scn.write_text(text)
    rrd = tmp_path / "long.rrd"
    proc = subprocess.Popen([sys.executable, "-m", "viz_sim.cli", "run", str(scn), "--save", str(rrd)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 120
    buf = ""
    while time.monotonic() < deadline and proc.poll() is None:  # until the progress bar shows steps
        buf += os.read(proc.stderr.fileno(), 4096).decode(errors="replace")
        if re.search(r"\| *[1-9][0-9]*/", buf):  # steps made (not the bar drawn before the loop)
            break
    time.sleep(2.0)
    proc.send_signal(signal.SIGINT)
    out, _err = proc.communicate(timeout=120)
    assert proc.returncode == 130, (out, _err[-2000:])
    assert rrd.is_file() and "interrupted" in out
    code, msg = verify(rrd)
    assert code == 0, msg
    t, _ = entity_rows(rrd, "/world/aircraft")
    assert 10 < t.size < 200000 and np.all(np.diff(t) == 1.0)


# ----------------------------------------------------------------------------- the real viewer

LAVAPIPE = list(Path("/usr/share/vulkan/icd.d").glob("lvp_icd*.json"))
# skipped only where no Vulkan driver is installed and the run does not require the viewer
# (.ci/run installs lavapipe and sets VIZ_SIM_REQUIRE_VIEWER, so in CI these tests always run)
needs_viewer = pytest.mark.skipif(not LAVAPIPE and not os.environ.get("VIZ_SIM_REQUIRE_VIEWER"),
                                  reason="no software Vulkan (apt-get install mesa-vulkan-drivers)")

SQUARE = """name: square
start: 2026-06-01T12:00:00Z
duration_s: 120
dt_s: 1
origin: {lat_deg: 50.0, lon_deg: 8.0}
flights:
"""
# four aircraft of four types at one level, far apart, flying north: their dots in the top-down
# view must sit where their east/north positions say, up to one scale and offset
CORNERS = [("SQA", "A320", 49.80, 7.70), ("SQB", "B738", 49.80, 8.30), ("SQC", "A332", 50.20, 8.30),
           ("SQD", "E190", 50.05, 7.85)]


def _square_scenario(path):
    text = SQUARE
    for cs, typ, lat, lon in CORNERS:
        text += (f"  - {{callsign: {cs}, type: {typ}, phase: cruise, position: {{lat_deg: {lat}, lon_deg: {lon}, "
                 f"alt_ft: 30000}}, heading_mag_deg: 0, ias_kt: 250}}\n")
    path.write_text(text)


@needs_viewer
def test_snapshot_shows_the_aircraft_where_the_geometry_says(tmp_path, capsys):
    from PIL import Image
    from scipy import ndimage

    from viz_sim.io.rerun_sink import type_colours

    scn = tmp_path / "square.yaml"
    _square_scenario(scn)
    assert main(["run", str(scn), "--out", str(tmp_path), "--save", str(tmp_path / "sq.rrd"), "--no-progress",
                 "--no-png"]) == 0
    png = tmp_path / "plan.png"
    assert main(["snapshot", str(tmp_path / "sq.rrd"), "--time", "60", "--png", str(png), "--view",
                 "Plan (top-down)"]) == 0
    img = np.asarray(Image.open(png).convert("RGB")).astype(int)
    assert img.std() > 5  # not blank
    import pyarrow.parquet as pq

    traj = pq.read_table(tmp_path / "trajectories.parquet").to_pandas()
    at = traj[traj.t_s == 60.0].set_index("callsign")
    colours = type_colours([c[1] for c in CORNERS])
    px, en = [], []
    for cs, typ, _lat, _lon in CORNERS:
        mask = (np.abs(img - np.array(colours[typ])).sum(axis=2) < 90)  # (the dots are shaded)
        mask = ndimage.binary_opening(mask)  # the dot, not the thin label strokes
        lab, n = ndimage.label(mask)
        assert n >= 1, cs
        sizes = ndimage.sum(mask, lab, range(1, n + 1))
        cy, cx = ndimage.center_of_mass(mask, lab, int(np.argmax(sizes)) + 1)
        px.append((cx, cy))
        e, n_, _ = enu(np.radians(at.loc[cs, "lat_deg"]), np.radians(at.loc[cs, "lon_deg"]), 0.0,
                       np.radians(50.0), np.radians(8.0), 0.0)
        en.append((float(e), float(n_)))
    px, en = np.array(px), np.array(en)
    # image x = s e + x0, image y = -s n + y0 (north up): fit s, x0, y0 by least squares
    a = np.zeros((8, 3))
    a[0::2, 0], a[0::2, 1] = en[:, 0], 1.0
    a[1::2, 0], a[1::2, 2] = -en[:, 1], 1.0
    sol, *_ = np.linalg.lstsq(a, px.reshape(-1), rcond=None)
    resid = (a @ sol - px.reshape(-1)).reshape(-1, 2)
    assert sol[0] > 0  # north up, east right
    span = np.ptp(px, axis=0).max()
    assert span > 100  # the four dots are spread over the picture
    assert np.hypot(*resid.T).max() < 0.03 * span, (px, resid)


def _headless_viewer():
    import rerun as rr

    from viz_sim.jobs.snapshot import _free_port, software_vulkan_env

    software_vulkan_env()
    port = _free_port()
    return rr.Viewer.spawn(headless=True, port=port, executable_path=rerun_executable()), port


def _wait_recording(viewer, end_s, timeout=60.0):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        st = viewer.get_state()
        for rec in st.recordings:
            t = {tl.name: tl for tl in rec.timelines}
            if "sim_time" in t and t["sim_time"].end == int(end_s * 1e9):
                return rec
        time.sleep(0.3)
    raise AssertionError(f"no recording reaching {end_s} s arrived: {viewer.get_state().recordings}")


@needs_viewer
def test_connect_streams_to_a_running_viewer():
    viewer, port = _headless_viewer()
    try:
        code = main(["run", str(ROOT / "scenarios" / "departures.yaml"), "--connect",
                     f"rerun+http://127.0.0.1:{port}/proxy", "--no-progress"])
        assert code == 0
        rec = _wait_recording(viewer, 2400.0)
        assert "utc" in {tl.name for tl in rec.timelines}
    finally:
        viewer.quit()


@needs_viewer
def test_serve_prints_a_url_that_serves_the_recording(tmp_path):
    import urllib.parse
    import urllib.request

    proc = subprocess.Popen([sys.executable, "-m", "viz_sim.cli", "run", str(ROOT / "scenarios" / "departures.yaml"),
                             "--serve", "--no-progress"], stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    try:
        url = None
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and url is None:
            line = proc.stdout.readline()
            if line.startswith("web viewer: "):
                url = line.split(": ", 1)[1].strip()
        assert url and url.startswith("http://127.0.0.1:")
        while time.monotonic() < deadline:  # the run finishes, then it keeps serving
            if "serving the recording" in proc.stdout.readline():
                break
        with urllib.request.urlopen(url, timeout=10) as resp:  # the web viewer itself
            assert resp.status == 200 and b"<html" in resp.read(4096).lower()
        grpc = urllib.parse.unquote(url.split("?url=", 1)[1])
        viewer, _port = _headless_viewer()
        try:
            viewer.open(grpc)
            _wait_recording(viewer, 2400.0)
        finally:
            viewer.quit()
    finally:
        proc.send_signal(signal.SIGINT)
        proc.wait(timeout=60)
    assert proc.returncode == 0
