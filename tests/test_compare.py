"""``viz-sim compare``: one traffic sample flown under several fleet mixes."""

import csv
import subprocess
from collections import Counter
from pathlib import Path

import numpy as np
import pytest

from viz_sim.errors import VizSimError
from viz_sim.jobs.compare import COLUMNS, compare, flight_times
from viz_sim.scenario.loader import load_scenario_with_bada
from viz_sim.scenario.mixes import parse_mix, scenario_with_mix

SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"
STREAM = SCENARIOS / "mix_stream.yaml"
UNIFORM = "a320=A320:1"
MIXED = "mixed=A320:0.5,B737:0.25,B77W:0.25"  # B737 ~407 kt, A320 ~441 kt, B77W ~484 kt at FL350

# a written climber (cleared 10,000 -> 14,000 ft) and a fleet of three arrivals cleared for the
# approach from 12 NM out: times to cruise and to land
CLIMB_AND_LAND = """\
name: Climb out and land
start: 2026-06-01T08:00:00Z
duration_s: 900
origin: {lat_deg: 51.4700, lon_deg: -0.4543}
separation: {horizontal_nm: 3, vertical_ft: 1000, lookahead_s: 60}
runways:
  27L:
    threshold: {lat_deg: 51.4648, lon_deg: -0.4341}
    elevation_ft: 78
    course_mag_deg: 268.65
fixes:
  CL12: {lat_deg: 51.46541, lon_deg: -0.11329}
flights:
  - callsign: DEP1
    type: A320
    phase: climb
    position: {lat_deg: 51.30, lon_deg: -1.20, alt_ft: 10000}
    heading_mag_deg: 270
    ias_kt: 250
    cleared_alt_ft: 14000
fleet:
  count: 3
  mix: {A320: 1.0}
  spawn_window_s: [0, 300]
  entry_fixes: [CL12]
  alt_ft: [3800, 3800]
  phase: descent
  ias_kt: [180, 180]
  heading: {approach: 27L}
  seed: 3
"""


@pytest.fixture(scope="module", autouse=True)
def one_numba_thread():
    """These small fleets fly on one thread: on a busy machine (two cores shared with other jobs)
    the parallel kernels' thread hand-offs cost ~10 ms a step, 40 times the work itself. The
    results do not depend on the thread count (tests/test_kernel.py covers the parallel path)."""
    numba = pytest.importorskip("numba")
    before = numba.get_num_threads()
    numba.set_num_threads(1)
    yield
    numba.set_num_threads(before)


@pytest.fixture(scope="module")
def stream():
    return load_scenario_with_bada(STREAM)


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    """One compare of the stream under a single type and under a mix of speeds, with every output."""
    out = tmp_path_factory.mktemp("study")
    lines = []
    rows = compare(STREAM, [UNIFORM, MIXED], save=out / "cmp.rrd", out_dir=out, progress=False, echo=lines.append)
    return rows, out, lines


# ------------------------------------------------------------------------------------ parse_mix


@pytest.mark.parametrize("text, expected", [
    ("jets=A320:0.6,B738:0.4", ("jets", (("A320", 0.6), ("B738", 0.4)))),
    (" one = a320:1 ", ("one", (("A320", 1.0),))),
    ("thirds=A320:0.333, B738:0.333, B744:0.334", ("thirds", (("A320", 0.333), ("B738", 0.333), ("B744", 0.334)))),
    ("near=A320:0.3333,B738:0.3333,B744:0.3333", ("near", (("A320", 0.3333), ("B738", 0.3333), ("B744", 0.3333)))),
])
def test_parse_mix_good(text, expected):
    assert parse_mix(text) == expected


@pytest.mark.parametrize("text, needle", [
    ("", "no NAME="),
    ("A320:1", "no NAME="),
    ("=A320:1", "name"),
    ("two words=A320:1", "name"),
    ("x=", "lists no TYPE:FRACTION"),
    ("x=A320", "not TYPE:FRACTION"),
    ("x=:1", "not TYPE:FRACTION"),
    ("x=A320:abc", "not a number"),
    ("x=A320:0", "not in (0, 1]"),
    ("x=A320:-0.5,B738:1.5", "not in (0, 1]"),
    ("x=A320:nan", "not in (0, 1]"),
    ("x=A320:0.5,a320:0.5", "listed twice"),
    ("x=A320:0.5,B738:0.4", "sum to 0.9, not to 1 (within 0.001)"),
    ("x=A320:0.5,B738:0.502", "sum to 1.002"),
])
def test_parse_mix_bad(text, needle):
    with pytest.raises(VizSimError) as exc:
        parse_mix(text)
    msg = str(exc.value)
    assert exc.value.field == "--mix" and msg.startswith("--mix: expected NAME=TYPE:FRACTION,")
    assert needle in msg and "\n" not in msg


def test_mix_names_unique_and_at_least_one():
    with pytest.raises(VizSimError, match="given twice") as exc:
        compare(STREAM, ["a=A320:1", "a=B738:1"], progress=False, echo=lambda *_: None)
    assert exc.value.field == "--mix"
    with pytest.raises(VizSimError, match="at least one"):
        compare(STREAM, [], progress=False, echo=lambda *_: None)


# ------------------------------------------------------------------------------------ same traffic


def test_same_traffic_sample_under_every_mix(stream):
    scn, bada = stream
    base = scenario_with_mix(scn, bada, (("A320", 1.0),))
    # 12 x (0.45, 0.35, 0.2) = 5.4, 4.2, 2.4 -> 5, 4, 2 and the one left over to the first of the
    # two largest remainders (0.4, tie: file order)
    other = scenario_with_mix(scn, bada, (("B77W", 0.45), ("B737", 0.35), ("B744", 0.2)))
    third = scenario_with_mix(scn, bada, (("A320", 0.5), ("B738", 0.3), ("B744", 0.2)))  # 6, 3.6, 2.4 -> 6, 4, 2
    for s in (base, other, third):
        assert len(s.flights) == scn.fleet.count == 12
    for key in ("callsign", "spawn_s", "lat_deg", "lon_deg", "alt_m", "heading_true_rad", "heading_mag_rad",
                "position_fix", "route", "commands", "phase"):
        ref = [getattr(f, key) for f in base.flights]
        assert [getattr(f, key) for f in other.flights] == ref, key
        assert [getattr(f, key) for f in third.flights] == ref, key
    assert len(set(f.spawn_s for f in base.flights)) == 12  # a real sample, not one repeated flight
    assert Counter(f.type for f in base.flights) == {"A320": 12}
    assert Counter(f.type for f in other.flights) == {"B77W": 6, "B737": 4, "B744": 2}
    assert Counter(f.type for f in third.flights) == {"A320": 6, "B738": 4, "B744": 2}
    assert [f.type for f in other.flights] != [f.type for f in third.flights]
    assert other.fleet.mix == (("B77W", 0.45), ("B737", 0.35), ("B744", 0.2))
    assert other.fleet.seed == scn.fleet.seed and other.fleet.count == scn.fleet.count
    # ... and the scheduled speeds follow the types
    ias = {f.type: f.ias_ms for f in other.flights}
    assert ias["B737"] < ias["B77W"]


def test_written_flights_are_kept(tmp_path):
    path = tmp_path / "cl.yaml"
    path.write_text(CLIMB_AND_LAND)
    scn, bada = load_scenario_with_bada(path)
    s = scenario_with_mix(scn, bada, (("B744", 1.0),))
    assert s.flights[0] == scn.flights[0] and not s.flights[0].generated
    assert [f.type for f in s.flights[1:]] == ["B744"] * 3 and all(f.generated for f in s.flights[1:])


def test_unknown_type_and_written_flights(stream):
    scn, bada = stream
    with pytest.raises(VizSimError, match="closest known") as exc:
        scenario_with_mix(scn, bada, (("A32O", 1.0),))
    assert exc.value.field == "--mix"
    # written flights only: retyped (crossing.yaml's speeds are 'schedule': the new type's)
    crossing, bada = load_scenario_with_bada(SCENARIOS / "crossing.yaml")
    s = scenario_with_mix(crossing, bada, (("B744", 1.0),))
    assert {f.type for f in s.flights} == {"B744"} and len(s.flights) == len(crossing.flights)
    assert all(f.ias_schedule for f in crossing.flights)
    from viz_sim.scenario.fleet import schedule_ias

    b744 = bada.resolve("B744")
    for a, b in zip(crossing.flights, s.flights, strict=True):
        assert b.ias_ms == pytest.approx(float(schedule_ias(bada, [b744], [a.phase], [a.alt_m], [b.mass_kg])[0]))
        assert b.ias_ms != a.ias_ms or a.type == "B744"


# ------------------------------------------------------------------------------------ the study


def test_a_mix_of_speeds_loses_separation_where_one_type_does_not(study):
    rows, _, _ = study
    uniform, mixed = rows
    assert [r["mix"] for r in rows] == ["a320", "mixed"]
    assert uniform["types"] == "A320:1" and mixed["types"] == "A320:0.5 B737:0.25 B77W:0.25"
    assert uniform["flights"] == mixed["flights"] == 12
    # one type, one Mach: every gap keeps its spawn value (>= 59 s, some 7 NM): no loss, no conflict
    assert uniform["losses_of_separation"] == 0 and uniform["predicted_conflicts"] == 0
    assert uniform["min_separation_nm"] > 5.0
    # faster flights run through slower ones on the same level
    assert mixed["losses_of_separation"] >= 2
    assert mixed["losses_of_separation"] > uniform["losses_of_separation"]
    assert mixed["predicted_conflicts"] > 0
    assert mixed["min_separation_nm"] < 5.0
    # a level stream: nobody climbs from the start or lands
    for r in rows:
        assert r["mean_time_to_cruise_s"] is None and r["mean_time_to_land_s"] is None
        assert r["flights_completed"] == 0


def test_table_on_stdout(study):
    rows, _, lines = study
    table = [line for line in lines if line.startswith(("mix ", "a320 ", "mixed "))]
    assert len(table) == 1 + len(rows)
    assert table[0].split()[:3] == ["mix", "types", "flights"]
    assert table[1].split()[0] == "a320" and table[2].split()[0] == "mixed"
    assert str(rows[1]["losses_of_separation"]) in table[2].split()


def test_compare_csv_has_one_row_per_mix(study):
    rows, out, _ = study
    with open(out / "compare.csv", newline="") as fh:
        table = list(csv.DictReader(fh))
    assert tuple(table[0]) == COLUMNS
    assert [r["mix"] for r in table] == ["a320", "mixed"]
    for got, want in zip(table, rows, strict=True):
        assert int(got["losses_of_separation"]) == want["losses_of_separation"]
        assert int(got["predicted_conflicts"]) == want["predicted_conflicts"]
        assert float(got["min_separation_nm"]) == pytest.approx(want["min_separation_nm"], rel=1e-5)
        assert got["mean_time_to_cruise_s"] == "" and got["mean_time_to_land_s"] == ""


def test_compare_png_is_a_picture(study):
    import matplotlib.image as mpimg

    _, out, _ = study
    png = out / "compare.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    img = mpimg.imread(png)
    assert img.shape[0] > 300 and img.shape[1] > 600
    assert img[..., :3].std() > 0.02  # not blank
    assert len(np.unique(img[..., :3].reshape(-1, 3), axis=0)) > 50


def _recording_names(path) -> list[str]:
    from rerun.chunk import RrdReader

    reader = RrdReader(path)
    names = []
    for entry in reader.recordings():
        for chunk in reader.store(store=entry).stream().to_chunks():
            if chunk.entity_path == "/__properties":
                batch = chunk.to_record_batch()
                if "RecordingInfo:name" in batch.schema.names:
                    names += [n for v in batch.column("RecordingInfo:name").to_pylist() for n in v]
    return names


def test_one_rrd_with_one_recording_per_mix(study):
    from rerun.chunk import RrdReader

    from viz_sim.io.rerun_out import rerun_executable

    _, out, lines = study
    rrd = out / "cmp.rrd"
    reader = RrdReader(rrd)
    assert len(reader.recordings()) == 2
    assert len({e.recording_id for e in reader.recordings()}) == 2
    assert len(reader.blueprints()) == 2  # each recording keeps its layout
    name = "En-route stream at FL350 (fleet-mix comparison)"
    assert sorted(_recording_names(rrd)) == [f"{name} — a320", f"{name} — mixed"]
    res = subprocess.run([rerun_executable(), "rrd", "verify", str(rrd)], capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    # the per-mix files and the merge's temporary file are gone
    assert sorted(p.name for p in out.iterdir()) == ["cmp.rrd", "compare.csv", "compare.png", "compare_flights.csv"]
    assert any(str(rrd) in line for line in lines)


# ------------------------------------------------------------------------------------ times


def test_flight_times():
    spawn = np.array([0.0, 10.0, 20.0, 30.0, 40.0])
    climb = np.array([True, True, False, True, False])
    t_cruise = np.array([100.0, np.nan, 20.0, 230.0, np.nan])  # #2 cruises from the start: not counted
    t_landed = np.array([np.nan, np.nan, 320.0, 430.0, np.nan])
    to_cruise, to_land, completed = flight_times(spawn, climb, t_cruise, t_landed)
    assert to_cruise == pytest.approx((100.0 + 200.0) / 2)
    assert to_land == pytest.approx((300.0 + 400.0) / 2)
    assert completed == 3  # 0 reached cruise, 2 landed, 3 both (once)
    assert flight_times(spawn, ~climb, np.full(5, np.nan), np.full(5, np.nan)) == (None, None, 0)


def test_times_to_cruise_and_to_land(tmp_path):
    path = tmp_path / "cl.yaml"
    path.write_text(CLIMB_AND_LAND)
    rows = compare(path, ["a320=A320:1", "b744=B744:1"], out_dir=tmp_path / "out", progress=False,
                   echo=lambda *_: None)
    a, b = rows
    for r in rows:
        assert r["flights"] == 4 and r["flights_completed"] == 4  # the climber and three landings
        assert 60.0 < r["mean_time_to_cruise_s"] < 400.0  # 4,000 ft at BADA climb rates
        assert 120.0 < r["mean_time_to_land_s"] < 600.0  # 12 NM at approach speeds
    assert a["mean_time_to_cruise_s"] == b["mean_time_to_cruise_s"]  # the written flight is the same
    assert a["mean_time_to_land_s"] != b["mean_time_to_land_s"]  # the arrivals are not
    with open(tmp_path / "out" / "compare.csv", newline="") as fh:
        table = list(csv.DictReader(fh))
    assert float(table[1]["mean_time_to_land_s"]) == pytest.approx(b["mean_time_to_land_s"], rel=1e-5)


# ------------------------------------------------------------------------------------ failures


def test_interrupt_keeps_the_finished_mixes(tmp_path, monkeypatch):
    path = tmp_path / "cl.yaml"
    path.write_text(CLIMB_AND_LAND)
    import viz_sim.sim.loop as run_mod

    real_run, calls = run_mod.run, []

    def run_then_interrupt(sim, observers=(), **kw):
        calls.append(1)
        if len(calls) == 2:  # Ctrl-C during the second mix, at t = 100 s
            def ctrl_c(state, monitor):
                if state.t >= 100.0:
                    raise KeyboardInterrupt
            observers = [*observers, ctrl_c]
        return real_run(sim, observers=observers, **kw)

    monkeypatch.setattr(run_mod, "run", run_then_interrupt)  # (compare imports it when it flies)
    lines = []
    with pytest.raises(KeyboardInterrupt):
        compare(path, ["a=A320:1", "b=B744:1"], save=tmp_path / "c.rrd", out_dir=tmp_path, progress=False,
                echo=lines.append)
    with open(tmp_path / "compare.csv", newline="") as fh:
        assert [r["mix"] for r in csv.DictReader(fh)] == ["a"]
    assert len(_recording_names(tmp_path / "c.rrd")) == 1
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c.rrd", "cl.yaml", "compare.csv", "compare.png",
                                                         "compare_flights.csv"]
    assert any(line.startswith("interrupted: 1 of 2 mixes") for line in lines)


def test_failed_merge_leaves_no_recording(tmp_path, monkeypatch):
    import viz_sim.io.rerun_out as rerun_out

    path = tmp_path / "cl.yaml"
    path.write_text(CLIMB_AND_LAND)
    monkeypatch.setattr(rerun_out, "rerun_executable", lambda: "false")
    with pytest.raises(VizSimError, match="rerun rrd merge' failed") as exc:
        compare(path, ["a=A320:1"], save=tmp_path / "c.rrd", progress=False, echo=lambda *_: None)
    assert exc.value.field == "--save"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["cl.yaml"]


# ------------------------------------------------------------------------------------ CLI


@pytest.fixture()
def main():
    from viz_sim.cli import main

    return main


def test_cli_compare(tmp_path, capsys, main):
    path = tmp_path / "cl.yaml"
    path.write_text(CLIMB_AND_LAND)
    code = main(["compare", str(path), "--mix", "a320=A320:1", "--mix", "e190=E190:1", "--no-progress",
                 "--out", str(tmp_path / "out")])
    out = capsys.readouterr()
    assert code == 0, out.err
    lines = out.out.splitlines()
    assert lines[0].split()[:2] == ["mix", "types"]
    assert lines[1].split()[:3] == ["a320", "A320:1", "4"] and lines[2].split()[:3] == ["e190", "E190:1", "4"]
    assert (tmp_path / "out" / "compare.csv").exists() and (tmp_path / "out" / "compare.png").exists()


@pytest.mark.parametrize("args, needle", [
    ([str(STREAM), "--mix", "jets=A320"], "--mix: expected NAME=TYPE:FRACTION"),
    ([str(STREAM), "--mix", "jets=A320:0.6,B738:0.3"], "sum to 0.9"),
    ([str(STREAM), "--mix", "a=A320:1", "--mix", "a=B738:1"], "given twice"),
    ([str(STREAM), "--mix", "jets=A32O:1"], "unknown aircraft type 'A32O'"),
    ([str(STREAM), "--mix", "jets=A320:1", "--save", "x.mp4"], "--save: expected a path ending in .rrd"),
    (["/nonexistent/s.yaml", "--mix", "jets=A320:1"], "no such scenario file"),
])
def test_cli_errors_are_one_line_and_exit_2(tmp_path, capsys, monkeypatch, main, args, needle):
    monkeypatch.chdir(tmp_path)
    code = main(["compare", *args, "--no-progress", "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert code == 2
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith("viz-sim: error: ") and needle in lines[0], err
    assert "Traceback" not in err
    assert not (tmp_path / "out" / "compare.csv").exists()


def test_cli_mix_is_required(capsys, main):
    assert main(["compare", str(STREAM)]) == 2
    assert "--mix" in capsys.readouterr().err
