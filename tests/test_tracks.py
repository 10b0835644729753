"""Recorded tracks in (issue 12): the track table reader, tracks-to-scenario and replay.

References: tracks GENERATED independently of viz-sim (OpenAP's FlightGenerator profiles laid on
pyproj geodesics: scenarios/tracks/generate.py), geographiclib's geodesics for the error columns,
and viz-sim's own trajectories flown again (the round trip)."""

from __future__ import annotations

import csv
import datetime as dt
import importlib.util
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from viz_sim.cli import main

ROOT = Path(__file__).resolve().parents[1]
GENERATED = ROOT / "scenarios" / "tracks" / "generated.csv.gz"
FT, KT = 0.3048, 1852.0 / 3600.0
START = dt.datetime(2026, 6, 1, 12, 0, 0, tzinfo=dt.UTC)

TURNS = """name: round trip
start: 2026-06-01T12:00:00Z
duration_s: 1500
dt_s: 1
origin: {lat_deg: 50, lon_deg: 5}
flights:
  - callsign: LVL1
    type: A320
    phase: cruise
    position: {lat_deg: 50.0, lon_deg: 4.5, alt_ft: 35000}
    heading_mag_deg: 90
    ias_kt: schedule
    commands:
      - {t_s: 300, heading_mag_deg: 180}
      - {t_s: 700, heading_mag_deg: 120}
  - callsign: CLB1
    type: B738
    phase: climb
    position: {lat_deg: 49.5, lon_deg: 5.0, alt_ft: 6000}
    heading_mag_deg: 10
    ias_kt: schedule
    cleared_alt_ft: 24000
    commands:
      - {t_s: 400, heading_mag_deg: 60}
      - {t_s: 600, alt_ft: 32000}
  - callsign: STR1
    type: E190
    phase: cruise
    position: {lat_deg: 50.3, lon_deg: 5.5, alt_ft: 31000}
    heading_mag_deg: 250
    ias_kt: schedule
"""


def _generator():
    spec = importlib.util.spec_from_file_location("generate_tracks", ROOT / "scenarios" / "tracks" / "generate.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def positions(path):
    t = pq.read_table(path).to_pandas()
    t = t[t.phase.astype(str) != "landed"]
    return {cs: g.set_index("t_s") for cs, g in t.groupby(t.callsign.astype(str))}


# ------------------------------------------------------------------------------- round trip


def test_round_trip_flies_its_own_traffic_again(tmp_path):
    """A run's trajectories as tracks -> tracks-to-scenario -> run: every position within 100 m
    and every altitude within 50 ft of the first run's at the same time (level, turning and
    climbing flights), by pyproj's geodesics."""
    from pyproj import Geod

    from viz_sim.io.tracks import trajectories_to_tracks

    (tmp_path / "turns.yaml").write_text(TURNS)
    assert main(["run", str(tmp_path / "turns.yaml"), "--out", str(tmp_path / "a"), "--no-progress", "--no-png"]) == 0
    trajectories_to_tracks(tmp_path / "a" / "trajectories.parquet", START, tmp_path / "tracks.parquet")
    assert main(["tracks-to-scenario", str(tmp_path / "tracks.parquet"), "--out", str(tmp_path / "made.yaml")]) == 0
    assert main(["validate", str(tmp_path / "made.yaml")]) == 0
    assert main(["run", str(tmp_path / "made.yaml"), "--out", str(tmp_path / "b"), "--no-progress", "--no-png"]) == 0
    a, b = positions(tmp_path / "a" / "trajectories.parquet"), positions(tmp_path / "b" / "trajectories.parquet")
    geod = Geod(ellps="WGS84")
    assert set(a) == set(b) == {"LVL1", "CLB1", "STR1"}
    for cs in a:
        t = a[cs].index.intersection(b[cs].index)
        assert t.size >= 1400
        x, y = a[cs].loc[t], b[cs].loc[t]
        _, _, d = geod.inv(x.lon_deg.to_numpy(), x.lat_deg.to_numpy(), y.lon_deg.to_numpy(), y.lat_deg.to_numpy())
        assert np.max(d) <= 100.0, (cs, np.max(d))
        assert np.max(np.abs(x.alt_ft.to_numpy() - y.alt_ft.to_numpy())) <= 50.0, cs
    text = (tmp_path / "made.yaml").read_text()
    assert "# a0000" in text and "bank_nom_deg: 30.0" in text  # (the source of each entry; the bank it turned at)


# ------------------------------------------------------------------------------- generated tracks


@pytest.fixture(scope="module")
def replayed(tmp_path_factory):
    pytest.importorskip("openap")
    d = tmp_path_factory.mktemp("replay")
    tracks = _generator().write(d / "generated.csv.gz")
    code = main(["replay", str(tracks), "--fly", "--out", str(d / "out"), "--no-progress"])
    assert code == 0
    return d


def test_generated_flights_are_flown_within_the_stated_errors(replayed):
    """OpenAP-generated climbs, cruise and descent with one turn each: the twins' cross-track RMSE
    within 1,000 m and altitude RMSE over the first 10 min of each climb and descent within
    1,500 ft (measured: 4-921 m and 837-1,365 ft; the README's table)."""
    rows = {r["callsign"]: r for r in csv.DictReader((replayed / "out" / "errors.csv").open())}
    assert set(rows) == {"GEN101", "GEN202", "GEN303", "GEN404"}
    for cs, r in rows.items():
        assert float(r["cross_track_rmse_m"]) <= 1000.0, (cs, r)
        if r["alt_rmse_10min_ft"]:
            assert float(r["alt_rmse_10min_ft"]) <= 1500.0, (cs, r)
    assert rows["GEN202"]["alt_rmse_5min_ft"] == ""  # (level all along: no climb or descent)
    for cs in ("GEN101", "GEN404"):  # climbs through 5,000 ft to a level
        assert abs(float(rows[cs]["time_to_climb_err_s"])) < 120.0


def test_error_columns_equal_geographiclib(replayed):
    """along/cross-track errors of a twin = geographiclib's WGS-84 inverse geodesic from the real
    position (interpolated as replay does) to the twin's, split along the real track (1e-6 m)."""
    from geographiclib.geodesic import Geodesic

    from viz_sim.io.tracks import read_tracks
    from viz_sim.jobs.replay import RealTraffic, TwinLog, flight_errors
    from viz_sim.scenario.loader import load_scenario_text_with_bada
    from viz_sim.sim.build import build
    from viz_sim.sim.loop import run

    ts = read_tracks(replayed / "generated.csv.gz")
    assert main(["tracks-to-scenario", str(replayed / "generated.csv.gz"), "--out", str(replayed / "g.yaml")]) == 0
    scn, bada = load_scenario_text_with_bada((replayed / "g.yaml").read_text(), "g.yaml")
    sim = build(scn, bada)
    log = TwinLog()
    run(sim, observers=[log], separation=False)
    t_sim, cols = log.arrays()
    real = RealTraffic(ts.tracks, scn.start.timestamp())
    r = [k.flight_id for k in ts.tracks].index("GEN404")
    k = sim.callsigns.index("GEN404")
    e = flight_errors(real, r, t_sim, cols, k)
    idx = np.searchsorted(t_sim, e["t_s"])
    lat, lon, _h, _gs, trk, _vr = real.sample(r, e["t_s"])
    for q in range(0, e["t_s"].size, 97):
        g = Geodesic.WGS84.Inverse(np.degrees(lat[q]), np.degrees(lon[q]), np.degrees(cols[0, idx[q], k]),
                                   np.degrees(cols[1, idx[q], k]))
        rel = np.radians(g["azi1"]) - trk[q]
        assert abs(e["along_track_m"][q] - g["s12"] * np.cos(rel)) <= 1e-6
        assert abs(e["cross_track_m"][q] - g["s12"] * np.sin(rel)) <= 1e-6
    table = pq.read_table(replayed / "out" / "errors.parquet").to_pandas()
    mine = table[table.callsign == "GEN404"]
    assert np.allclose(mine.cross_track_m.to_numpy(), e["cross_track_m"], atol=1e-6)
    assert list(table.columns) == ["callsign", "t_s", "along_track_m", "cross_track_m", "alt_err_ft", "gs_err_kt",
                                   "vv_err_fpm"]


def test_the_recording_holds_real_and_sim(replayed):
    rc = pytest.importorskip("rerun.chunk")
    counts = {}
    for ch in rc.RrdReader(replayed / "out" / "generated-replay.rrd").stream():
        if not ch.is_static:
            counts[ch.entity_path] = counts.get(ch.entity_path, 0) + ch.num_rows
    real_rows, sim_rows = counts["/real/world/aircraft"], counts["/sim/world/aircraft"]
    assert main(["tracks-to-scenario", str(replayed / "generated.csv.gz"), "--out", str(replayed / "d.yaml")]) == 0
    duration = next(float(x.split(":")[1]) for x in (replayed / "d.yaml").read_text().splitlines()
                    if x.startswith("duration_s:"))
    assert real_rows == sim_rows == duration + 1  # (one row per step of 1 s, both from t = 0)
    assert "/real/plots/altitude/A320" in counts and "/sim/plots/altitude/A320" in counts
    assert "/errors/cross_track_m/GEN101" in counts


# ------------------------------------------------------------------------------- the reader


def _table(**changes):
    t0 = START.timestamp()
    n = 40
    cols = {"timestamp": [t0 + 5.0 * k for k in range(n)], "icao24": ["abc123"] * n, "callsign": ["TST1"] * n,
            "latitude": list(50.0 + 0.01 * np.arange(n)), "longitude": [5.0] * n, "altitude": [30000.0] * n,
            "groundspeed": [450.0] * n, "track": [0.5] * n, "vertical_rate": [0.0] * n, "typecode": ["A320"] * n}
    for k, v in changes.items():
        if v is None:
            cols.pop(k)
        else:
            cols[k] = v(cols[k])
    return cols


def _write(path, cols):
    import pyarrow.csv as pcsv

    pcsv.write_csv(pa.table(cols), path)
    return path


def _set(i, value):
    def f(col):
        col = list(col)
        col[i] = value
        return col
    return f


@pytest.mark.parametrize("change, needle", [
    (dict(latitude=None), "missing column 'latitude'"),
    (dict(timestamp=lambda c: ["2026-06-01T12:00:0" + str(k % 10) + "Z" if k != 7 else "noon"
                               for k in range(len(c))]), "row 8"),
    (dict(latitude=_set(12, 95.0)), "latitude within +-90"),
    (dict(timestamp=_set(20, START.timestamp())), "time does not increase"),
    (dict(latitude=lambda c: [np.nan if k in (9, 10) else v for k, v in enumerate(c)]), "no position on two reports"),
])
def test_bad_track_files_are_one_line_and_exit_2(tmp_path, capsys, change, needle):
    path = _write(tmp_path / "bad.csv", _table(**change))
    code = main(["tracks-to-scenario", str(path), "--out", str(tmp_path / "s.yaml")])
    err = capsys.readouterr().err
    lines = [x for x in err.splitlines() if x.strip()]
    assert code == 2 and len(lines) == 1 and needle in lines[0] and "bad.csv" in lines[0], err
    assert not (tmp_path / "s.yaml").exists()


def test_isolated_gaps_and_spikes_are_dropped_and_counted(tmp_path, capsys):
    from viz_sim.io.tracks import read_tracks

    cols = _table(latitude=_set(5, np.nan), altitude=_set(15, 45000.0))
    cols["longitude"] = _set(25, 6.5)(cols["longitude"])  # 100 km off for one report
    ts = read_tracks(_write(tmp_path / "spiky.csv", cols))
    assert (ts.dropped_gaps, ts.dropped_spikes) == (1, 2) and len(ts.tracks) == 1
    assert ts.tracks[0].t.size == 37
    code = main(["tracks-to-scenario", str(tmp_path / "spiky.csv"), "--out", str(tmp_path / "s.yaml")])
    out = capsys.readouterr().out
    assert code == 0 and "1 reports without a position and 2 spikes dropped" in out


def test_flights_split_at_gaps_and_unknown_types_are_skipped(tmp_path, capsys):
    cols = _table(typecode=None)
    cols["timestamp"] = [t + (900.0 if k >= 20 else 0.0) for k, t in enumerate(cols["timestamp"])]
    cols["callsign"] = ["TST1"] * 40
    path = _write(tmp_path / "gap.csv", cols)
    code = main(["tracks-to-scenario", str(path), "--out", str(tmp_path / "s.yaml")])
    captured = capsys.readouterr()
    assert code == 2 and "no flight with a known aircraft type (2 skipped)" in captured.err
    assert "warning: TST1 (abc123)" in captured.out and "warning: TST1_2 (abc123)" in captured.out
    code = main(["tracks-to-scenario", str(path), "--out", str(tmp_path / "s.yaml"), "--type", "TST1=B738"])
    assert code == 0
    text = (tmp_path / "s.yaml").read_text()
    assert "callsign: TST1\n" in text and "callsign: TST1_2\n" in text and text.count("type: B738") == 2


def test_arrival_gets_the_approach(tmp_path):
    """A descent that ends low near a given runway is cleared for the approach."""
    mod = _generator()
    cols = mod.generated()
    keep = [i for i, c in enumerate(cols["callsign"]) if c == "GEN303"]
    one = {k: [v[i] for i in keep] for k, v in cols.items()}
    path = _write(tmp_path / "arr.csv", one)
    lat, lon = one["latitude"][-1], one["longitude"][-1]
    code = main(["tracks-to-scenario", str(path), "--out", str(tmp_path / "a.yaml"), "--runway",
                 f"09X={lat},{lon},0,{one['track'][-1]:.1f}"])
    assert code == 0
    text = (tmp_path / "a.yaml").read_text()
    assert "approach: 09X" in text
    assert main(["validate", str(tmp_path / "a.yaml")]) == 0
