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
    1,500 ft (measured: 4-124 m and 837-1,364 ft; the README's table)."""
    rows = {r["callsign"]: r for r in csv.DictReader((replayed / "out" / "errors.csv").open())}
    assert set(rows) == {"GEN101", "GEN202", "GEN303", "GEN404"}
    for cs, r in rows.items():
        assert float(r["cross_track_rmse_m"]) <= 1000.0, (cs, r)
        if r["alt_rmse_10min_ft"]:
            assert float(r["alt_rmse_10min_ft"]) <= 1500.0, (cs, r)
    assert rows["GEN202"]["alt_rmse_5min_ft"] == ""  # (level all along: no climb or descent)
    for cs in ("GEN101", "GEN404"):  # climbs through 5,000 ft to a level
        assert abs(float(rows[cs]["time_to_climb_err_s"])) < 120.0


def test_error_columns_are_against_the_real_path(replayed):
    """errors.parquet holds :func:`flight_errors`' columns: the cross-track error is the twin's
    distance from the real path (the checks against geographiclib are in
    test_cross_track_is_the_distance_from_the_path)."""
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
    real = RealTraffic(ts.tracks, scn.start.timestamp())
    r = [k.flight_id for k in ts.tracks].index("GEN404")
    k = sim.callsigns.index("GEN404")
    e = flight_errors(real, r, *log.twin(k))
    table = pq.read_table(replayed / "out" / "errors.parquet").to_pandas()
    mine = table[table.callsign == "GEN404"]
    assert np.allclose(mine.cross_track_m.to_numpy(), e["cross_track_m"], atol=1e-6)
    assert np.allclose(mine.along_track_m.to_numpy(), e["along_track_m"], atol=1e-6)
    assert list(table.columns) == ["callsign", "t_s", "along_track_m", "cross_track_m", "alt_err_ft", "gs_err_kt",
                                   "vv_err_fpm"]


def test_cross_track_is_the_distance_from_the_path():
    """Against geographiclib: a real flight along a geodesic (200 m/s for 10 min) and a twin 1,500 m
    ahead and 300 m to its right (Direct at the path's azimuth + 90 deg) is 300 m off the path and
    1,500 m ahead; one flown 20 s late around a 90 deg turn of 3 km radius (a closed-form arc) is on
    the path all the way (the time-synchronous split called it kilometres off)."""
    from geographiclib.geodesic import Geodesic

    from viz_sim.scenario.observed import plane
    from viz_sim.scenario.track_error import path_errors

    g = Geodesic.WGS84
    t = np.arange(0.0, 601.0)
    line = g.DirectLine(48.5, 2.3, 62.0, 200.0 * t[-1])
    pts = [line.Position(200.0 * s) for s in t]
    lat, lon = np.array([p["lat2"] for p in pts]), np.array([p["lon2"] for p in pts])
    tw = [g.Direct(*(lambda q: (q["lat2"], q["lon2"], q["azi2"] + 90.0))(line.Position(200.0 * s + 1500.0)), 300.0)
          for s in t[10:400]]
    proj = plane(lat[0], lon[0])
    rx, ry = proj(lon, lat)
    sx, sy = proj(np.array([p["lon2"] for p in tw]), np.array([p["lat2"] for p in tw]))
    cross, along = path_errors(t, rx, ry, t[10:400], sx, sy)
    assert np.allclose(cross, 300.0, atol=0.5) and np.allclose(along, 1500.0, atol=1.0)
    # a 90 deg turn to the right: straight north, the arc, straight east; the twin 20 s late
    v, radius = 120.0, 3000.0
    t_arc = 0.5 * np.pi * radius / v

    def at(tq):
        tq = np.asarray(tq, float)
        ang = np.clip((tq - 300.0) / t_arc, 0.0, 1.0) * 0.5 * np.pi
        x = radius - radius * np.cos(ang) + v * np.maximum(tq - 300.0 - t_arc, 0.0)
        y = v * np.minimum(tq, 300.0) + radius * np.sin(ang)
        return x, y

    tt = np.arange(0.0, 900.0)
    rx, ry = at(tt)
    sx, sy = at(tt[30:] - 20.0)
    cross, along = path_errors(tt, rx, ry, tt[30:], sx, sy)
    assert np.abs(cross).max() < 1.0 and np.allclose(along, -20.0 * v, atol=2.0)
    sx, sy = at(tt[30:])
    sx, sy = sx + 50.0 * np.where(tt[30:] < 300.0, 1.0, 0.0), sy  # (50 m right of the northbound leg)
    cross, _ = path_errors(tt, rx, ry, tt[30:], sx, sy)
    assert np.allclose(cross[tt[30:] < 250.0], 50.0, atol=1e-6)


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
        if k not in cols:
            cols[k] = v([None] * n)
        elif v is None:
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


def _text(i, value):
    """As _set, the column as text (a CSV column that does not read as numbers)."""
    def f(col):
        col = [str(v) for v in col]
        col[i] = value
        return col
    return f


@pytest.mark.parametrize("change, needle", [
    (dict(latitude=None), "missing column 'latitude'"),
    (dict(timestamp=lambda c: ["2026-06-01T12:00:0" + str(k % 10) + "Z" if k != 7 else "noon"
                               for k in range(len(c))]), "row 8"),
    (dict(latitude=_set(12, 95.0)), "latitude within +-90"),
    (dict(timestamp=_set(20, START.timestamp())), "time does not increase"),
    (dict(latitude=_text(12, "abc")), "latitude: expected a number, got 'abc' (row 13)"),
    (dict(altitude=_text(3, "FL350")), "altitude: expected a number, got 'FL350' (row 4)"),
    (dict(onground=lambda c: ["False"] * 6 + ["maybe"] * 34), "onground: expected true or false, got 'maybe' (row 7)"),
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
    # (the report without a position, 5 s from each neighbour, is interpolated since issue 20)
    assert (ts.dropped_gaps, ts.dropped_spikes, ts.interpolated) == (0, 2, 1) and len(ts.tracks) == 1
    assert ts.tracks[0].t.size == 38
    code = main(["tracks-to-scenario", str(tmp_path / "spiky.csv"), "--out", str(tmp_path / "s.yaml")])
    out = capsys.readouterr().out
    assert code == 0 and "1 reports interpolated in 1 gaps" in out
    assert "0 reports without a position and 2 spikes dropped" in out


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


# ------------------------------------------------------------------------------- real-data conventions (issue 20)


def _summary(capsys):
    out = capsys.readouterr().out
    return next(x for x in out.splitlines() if "flights from" in x)


def _take_off(n_ground=20, n_air=60, onground=True):
    """A flight that sits on the ground (no altitude, ground speed 0) for ``n_ground`` reports, 5 s
    apart, then takes off and climbs north."""
    t0 = START.timestamp()
    n = n_ground + n_air
    k = np.arange(n)
    air = k >= n_ground
    ka = np.maximum(k - n_ground, 0)
    cols = {"timestamp": list(t0 + 5.0 * k), "icao24": ["4b1805"] * n, "callsign": ["SWR12"] * n,
            "latitude": list(np.where(air, 47.45 + 0.0004 * ka * (1 + ka / 60), 47.45)),
            "longitude": [8.56] * n, "altitude": list(np.where(air, 1500.0 + 170.0 * ka, np.nan)),
            "groundspeed": list(np.where(air, 150.0 + 1.5 * ka, 0.0)), "track": [0.0] * n,
            "vertical_rate": list(np.where(air, 2000.0, np.nan)), "typecode": ["A320"] * n}
    if onground:
        cols["onground"] = list(~air)
    return cols


@pytest.mark.parametrize("onground", [True, False])
def test_a_flight_starts_where_it_first_flies(tmp_path, capsys, onground):
    """The first 20 reports on the ground (onground true, or just no altitude at ground speed 0):
    skipped and counted, not an error; the flight starts at its first airborne report."""
    from viz_sim.io.tracks import read_tracks

    path = _write(tmp_path / "takeoff.csv", _take_off(onground=onground))
    ts = read_tracks(path)
    assert ts.ground == 20 and len(ts.tracks) == 1 and ts.tracks[0].t.size == 60
    assert ts.tracks[0].rows[0] == 21 and np.all(np.isfinite(ts.tracks[0].alt_m))
    code = main(["tracks-to-scenario", str(path), "--out", str(tmp_path / "s.yaml")])
    line = _summary(capsys)
    assert code == 0 and "1 flights from 80 reports" in line and "20 ground reports skipped" in line, line
    assert "0 flights split" in line
    assert "alt_ft: 1500}" in (tmp_path / "s.yaml").read_text()


def test_ground_between_two_flights_splits_them(tmp_path, capsys):
    cols = _take_off()
    twice = {k: v + v for k, v in cols.items()}
    twice["timestamp"] = cols["timestamp"] + [t + 400.0 for t in cols["timestamp"]]
    path = _write(tmp_path / "twice.csv", twice)
    code = main(["tracks-to-scenario", str(path), "--out", str(tmp_path / "s.yaml")])
    line = _summary(capsys)
    assert code == 0 and "2 flights from 160 reports" in line and "40 ground reports skipped" in line, line
    assert "1 flights split" in line
    text = (tmp_path / "s.yaml").read_text()
    assert "callsign: SWR12\n" in text and "callsign: SWR12_2\n" in text


def _gappy():
    """A cruise, a report every 5 s: no position for 30 s (reports 60-64: interpolated) and no
    position or altitude for 20 min (reports 120-359: split)."""
    n = 420
    cols = _table()
    t0 = START.timestamp()
    k = np.arange(n)
    lat = 50.0 + 0.01 * k
    cols = {"timestamp": list(t0 + 5.0 * k), "icao24": ["abc123"] * n, "callsign": ["TST1"] * n,
            "latitude": list(np.where((k >= 60) & (k < 65) | (k >= 120) & (k < 360), np.nan, lat)),
            "longitude": list(np.where((k >= 60) & (k < 65), np.nan, 5.0)),
            "altitude": list(np.where((k >= 120) & (k < 360), np.nan, 30000.0 + 10.0 * k)),
            "groundspeed": [450.0] * n, "track": [0.5] * n, "vertical_rate": [0.0] * n, "typecode": ["A320"] * n}
    return cols, lat


def test_gaps_are_interpolated_up_to_60_s_and_split_beyond(tmp_path, capsys):
    from viz_sim.io.tracks import read_tracks

    cols, lat = _gappy()
    path = _write(tmp_path / "gappy.csv", cols)
    ts = read_tracks(path)
    assert (ts.interpolated, ts.gaps_filled, ts.splits, ts.dropped_gaps) == (5, 1, 1, 240)
    first, second = ts.tracks
    assert first.t.size == 120 and second.t.size == 60 and second.flight_id == "TST1_2"
    i = np.arange(60, 65)
    assert np.allclose(first.lat_deg[i], lat[i], atol=1e-9) and np.allclose(first.lon_deg[i], 5.0)
    assert np.allclose(first.alt_m[i], (30000.0 + 10.0 * i) * FT)
    code = main(["tracks-to-scenario", str(path), "--out", str(tmp_path / "s.yaml")])
    line = _summary(capsys)
    assert code == 0 and "2 flights from 420 reports" in line, line
    assert "5 reports interpolated in 1 gaps" in line and "1 flights split" in line
    assert "240 reports without a position" in line
    assert "callsign: TST1_2\n" in (tmp_path / "s.yaml").read_text()


def _climbing_turn():
    """Traffic columns: a climb with a turn, a report every 5 s."""
    n = 120
    k = np.arange(n)
    t0 = START.timestamp()
    trk = np.where(k < 50, 20.0, np.minimum(20.0 + 3.0 * (k - 50), 110.0))
    gs = 280.0 + 0.5 * k
    d = gs * KT * 5.0 / 6371e3
    lat = 49.0 + np.degrees(np.concatenate([[0.0], np.cumsum(d[:-1] * np.cos(np.radians(trk[:-1])))]))
    lon = 6.0 + np.degrees(np.concatenate([[0.0], np.cumsum(d[:-1] * np.sin(np.radians(trk[:-1])))
                                           / np.cos(np.radians(49.0))]))
    alt = np.minimum(9000.0 + 30.0 * k, 11000.0)
    vr = np.where(alt < 11000.0, 360.0, 0.0)
    return {"timestamp": list(t0 + 5.0 * k), "icao24": ["3c6444"] * n, "callsign": ["DLH4AB"] * n,
            "latitude": list(lat), "longitude": list(lon), "altitude": list(alt), "groundspeed": list(gs),
            "track": list(trk), "vertical_rate": list(vr), "typecode": ["A320"] * n, "onground": [False] * n}


def _opensky(cols, geo_offset_m=30.0):
    """The same reports as OpenSky state vectors (SI), with the extra columns OpenSky has."""
    n = len(cols["timestamp"])
    baro = np.asarray(cols["altitude"]) * FT
    return {"time": [int(round(t)) for t in cols["timestamp"]], "icao24": cols["icao24"], "lat": cols["latitude"],
            "lon": cols["longitude"], "velocity": list(np.asarray(cols["groundspeed"]) * KT),
            "heading": cols["track"], "vertrate": list(np.asarray(cols["vertical_rate"]) * FT / 60.0),
            "callsign": [c + "  " for c in cols["callsign"]], "onground": cols["onground"], "alert": [False] * n,
            "spi": [False] * n, "squawk": ["1000"] * n, "baroaltitude": list(baro),
            "geoaltitude": list(baro + geo_offset_m), "lastposupdate": cols["timestamp"],
            "lastcontact": cols["timestamp"], "typecode": cols["typecode"]}


def _flights(path):
    import yaml

    return yaml.safe_load(Path(path).read_text())["flights"]


@pytest.mark.parametrize("fmt", ["csv", "parquet"])
def test_opensky_state_vectors_make_the_same_scenario(tmp_path, capsys, fmt):
    """OpenSky columns in SI (barometric altitude preferred to the geometric, 30 m higher) give
    the scenario the same reports in traffic columns give: positions, altitudes in ft, IAS in kt,
    headings, routes and commands within rounding."""
    traffic = _climbing_turn()
    a = _write(tmp_path / "traffic.csv", traffic)
    if fmt == "csv":
        import gzip

        b = tmp_path / "states.csv.gz"
        b.write_bytes(gzip.compress(_write(tmp_path / "states.csv", _opensky(traffic)).read_bytes()))
    else:
        b = tmp_path / "states.parquet"
        pq.write_table(pa.table(_opensky(traffic)), b)
    assert main(["tracks-to-scenario", str(a), "--out", str(tmp_path / "a.yaml")]) == 0
    capsys.readouterr()
    assert main(["tracks-to-scenario", str(b), "--out", str(tmp_path / "b.yaml")]) == 0
    line = _summary(capsys)
    assert "1 flights from 120 reports" in line and "0 altitudes from geoaltitude" in line, line
    fa, fb = _flights(tmp_path / "a.yaml"), _flights(tmp_path / "b.yaml")
    assert len(fa) == len(fb) == 1
    x, y = fa[0], fb[0]
    assert x["callsign"] == y["callsign"] == "DLH4AB" and x["type"] == y["type"] == "A320"
    for k in ("lat_deg", "lon_deg"):
        assert abs(x["position"][k] - y["position"][k]) <= 1e-6
    assert abs(x["position"]["alt_ft"] - y["position"]["alt_ft"]) <= 1
    assert abs(x["ias_kt"] - y["ias_kt"]) <= 0.15 and abs(x["heading_mag_deg"] - y["heading_mag_deg"]) <= 0.015
    assert x["phase"] == y["phase"] and x.get("cleared_alt_ft") == y.get("cleared_alt_ft")
    assert len(x.get("route", [])) == len(y.get("route", []))
    for p, q in zip(x.get("route", []), y.get("route", []), strict=True):
        assert abs(p["lat_deg"] - q["lat_deg"]) <= 1e-5 and abs(p["lon_deg"] - q["lon_deg"]) <= 1e-5
    assert x.get("commands") == y.get("commands")


def test_opensky_falls_back_to_geoaltitude_and_counts_it(tmp_path, capsys):
    from viz_sim.io.tracks import read_tracks

    states = _opensky(_climbing_turn())
    for i in (10, 11, 40):
        states["baroaltitude"][i] = None
    path = _write(tmp_path / "states.csv", states)
    ts = read_tracks(path)
    assert ts.convention == "opensky" and ts.geo_altitude == 3
    alt = ts.tracks[0].alt_m
    geo, baro = np.asarray(states["geoaltitude"]), np.asarray(states["baroaltitude"], dtype=float)
    assert np.allclose(alt[[10, 11, 40]], geo[[10, 11, 40]])
    assert np.allclose(alt[:10], baro[:10])
    assert ts.tracks[0].callsign == "DLH4AB"
    assert main(["tracks-to-scenario", str(path), "--out", str(tmp_path / "s.yaml")]) == 0
    assert "3 altitudes from geoaltitude" in _summary(capsys)


def _bad(capsys, path, tmp_path):
    code = main(["tracks-to-scenario", str(path), "--out", str(tmp_path / "s.yaml")])
    err = capsys.readouterr().err
    lines = [x for x in err.splitlines() if x.strip()]
    assert code == 2 and len(lines) == 1 and path.name in lines[0] and "Traceback" not in err, err
    assert not (tmp_path / "s.yaml").exists()
    return lines[0]


def test_malformed_files_are_one_line_naming_file_row_and_column(tmp_path, capsys):
    empty = tmp_path / "empty.csv"
    empty.write_text("")
    assert "cannot read the track table" in _bad(capsys, empty, tmp_path)
    header = tmp_path / "header.csv"
    header.write_text(",".join(_table()) + "\n")
    assert "no rows" in _bad(capsys, header, tmp_path)
    states = _opensky(_climbing_turn())
    states.pop("velocity")
    line = _bad(capsys, _write(tmp_path / "novel.csv", states), tmp_path)
    assert "missing column 'velocity'" in line and "heading" in line
    states = _opensky(_climbing_turn())
    states["lat"] = _text(7, "47N")(states["lat"])  # ("n/a", "NaN", "" read as missing)
    assert "lat: expected a number, got '47N' (row 8)" in _bad(capsys, _write(tmp_path / "nan.csv", states), tmp_path)
    junk = tmp_path / "junk.parquet"
    junk.write_bytes(b"PAR1 not really")
    assert "cannot read the track table" in _bad(capsys, junk, tmp_path)
    gz = tmp_path / "broken.csv.gz"
    gz.write_bytes(b"\x1f\x8b\x08\x00garbage")
    assert "cannot read the track table" in _bad(capsys, gz, tmp_path)
    neither = tmp_path / "neither.csv"
    neither.write_text("a,b\n1,2\n")
    assert "missing column 'timestamp'" in _bad(capsys, neither, tmp_path)


def test_two_reports_without_a_position_in_a_row_now_read(tmp_path):
    """(Refused before issue 20 as 'no position on two reports in a row'.)"""
    from viz_sim.io.tracks import read_tracks

    cols = _table(latitude=lambda c: [np.nan if k in (9, 10) else v for k, v in enumerate(c)])
    ts = read_tracks(_write(tmp_path / "two.csv", cols))
    assert (ts.interpolated, ts.gaps_filled, len(ts.tracks), ts.tracks[0].t.size) == (2, 1, 1, 40)
    assert np.allclose(ts.tracks[0].lat_deg[[9, 10]], [50.09, 50.10])


# ------------------------------------------------------------------------------- a day of real traffic (issue 20)


def _fleet(flights):
    """One cruise (as :func:`_table`) per ``(icao24, callsign, typecode)``, each 0.2 deg east of the
    last; ``typecode`` None: that flight's typecode is empty (an OpenSky history row)."""
    cols = {}
    for k, (icao, cs, tc) in enumerate(flights):
        one = _table()
        n = len(one["timestamp"])
        one.update(icao24=[icao] * n, callsign=[cs] * n, typecode=[tc] * n, longitude=[5.0 + 0.2 * k] * n)
        for name, v in one.items():
            cols.setdefault(name, []).extend(v)
    return cols


def _types_of(path):
    return {f["callsign"]: f["type"] for f in _flights(path)}


def test_the_default_rule_types_flights_without_a_typecode(tmp_path, capsys):
    """OpenSky's history has no typecode: without --type every flight is skipped; ``*=TYPE`` types
    them all, counted as chosen by default in the summary line and the scenario's header."""
    path = _write(tmp_path / "day.csv", _fleet([("4b1801", "SWR1", None), ("4b1802", "EZY2", None),
                                                ("4b1803", "", None)]))
    assert main(["tracks-to-scenario", str(path), "--out", str(tmp_path / "s.yaml")]) == 2
    assert ("no flight with a known aircraft type (3 skipped); no flight has a typecode: give a default, "
            "--type '*=A320'") in capsys.readouterr().err
    assert main(["tracks-to-scenario", str(path), "--out", str(tmp_path / "s.yaml"), "--type", "*=B738"]) == 0
    line = _summary(capsys)
    assert ("3 flights from 120 reports; types: 0 by --type key, 0 from typecode, 0 by prefix rule, 3 by default, "
            "0 skipped") in line, line
    assert set(_types_of(tmp_path / "s.yaml").values()) == {"B738"}
    text = (tmp_path / "s.yaml").read_text()
    assert "# Types: 0 by --type key, 0 from typecode, 0 by prefix rule, 3 by default, 0 skipped (--type *=B738)." \
        in text
    assert "  # 4b1803 (no callsign), B738 by default: seen" in text


def test_type_rules_precedence_key_typecode_longest_prefix_default(tmp_path, capsys):
    """Exact key (icao24 or callsign) beats the typecode, the typecode (when the BADA directory knows
    it) beats a prefix rule, the longest prefix wins, the default takes the rest; counted."""
    from viz_sim.jobs.tracks import tracks_to_scenario

    path = _write(tmp_path / "day.csv", _fleet([
        ("4b1801", "EZY12", None),    # EZY* (longer than EZ*)
        ("4b1802", "EZS34", None),    # EZ*
        ("4b1803", "EZY56", "A321"),  # typecode beats the prefix
        ("4b1804", "EZY78", "C172"),  # a typecode the open fleet does not know: the prefix
        ("4b1805", "SWR9", "A321"),   # exact callsign beats the typecode and SWR*
        ("abc123", "SWR10", None),    # exact icao24 (any case) beats SWR*
        ("4b1807", "SWR11", None),    # SWR*
        ("4b1808", "DLH1", None),     # the default
    ]))
    rules = ["EZ*=A319", "ezy*=A320", "SWR*=E190", "SWR9=B738", "ABC123=A332", "*=B77W"]
    lines = []
    report = tracks_to_scenario(path, tmp_path / "s.yaml", types=rules, progress=False, echo=lines.append)
    assert _types_of(tmp_path / "s.yaml") == {"EZY12": "A320", "EZS34": "A319", "EZY56": "A321", "EZY78": "A320",
                                              "SWR9": "B738", "SWR10": "A332", "SWR11": "E190", "DLH1": "B77W"}
    assert report["types"] == {"key": 2, "typecode": 1, "prefix": 4, "default": 1}
    assert report["skipped_no_type"] == 0 and report["flights"] == 8
    assert "types: 2 by --type key, 1 from typecode, 4 by prefix rule, 1 by default, 0 skipped" in lines[-1]
    text = (tmp_path / "s.yaml").read_text()
    for needle in ("EZY12, A320 by prefix rule EZY*:", "EZS34, A319 by prefix rule EZ*:",
                   "EZY56, A321 from typecode:", "SWR9, B738 by --type SWR9:", "abc123 SWR10, A332 by --type ABC123:",
                   "DLH1, B77W by default:"):
        assert needle in text, needle
    # without the default, the flight no rule types is skipped with a warning saying why; counted
    code = main(["tracks-to-scenario", str(path), "--out", str(tmp_path / "t.yaml"), *sum((["--type", r]
                                                                                           for r in rules[:-1]), [])])
    out = capsys.readouterr().out
    assert code == 0 and "warning: DLH1 (4b1808): no known aircraft type (no typecode;" in out
    assert "types: 2 by --type key, 1 from typecode, 4 by prefix rule, 0 by default, 1 skipped" in out
    assert "DLH1" not in _types_of(tmp_path / "t.yaml")


@pytest.mark.parametrize("rule, needle", [
    ("EZY*=A32O", "--type: 'EZY*=A32O': unknown aircraft type 'A32O'; closest known"),
    ("*=ZZZZ", "--type: '*=ZZZZ': unknown aircraft type 'ZZZZ'"),
    ("4b1801=C172", "--type: '4b1801=C172': unknown aircraft type 'C172'"),
    ("E*Y=A320", "--type: expected KEY=TYPE (KEY an icao24 or a callsign), PREFIX*=TYPE or *=TYPE, got 'E*Y=A320'"),
    ("EZY*", "got 'EZY*'"),
])
def test_a_bad_type_rule_is_one_line_and_exit_2(tmp_path, capsys, rule, needle):
    path = _write(tmp_path / "day.csv", _fleet([("4b1801", "EZY12", None)]))
    for argv in (["tracks-to-scenario", str(path), "--out", str(tmp_path / "s.yaml")],
                 ["replay", str(path), "--fly", "--save", str(tmp_path / "r.rrd"), "--no-progress"]):
        code = main([*argv, "--type", rule])
        err = capsys.readouterr().err
        lines = [x for x in err.splitlines() if x.strip()]
        assert code == 2 and len(lines) == 1 and needle in lines[0] and "Traceback" not in err, err
    assert not (tmp_path / "s.yaml").exists() and not (tmp_path / "r.rrd").exists()


def test_replay_counts_the_real_flights_types(tmp_path, capsys):
    """replay without twins: the flights no rule types are shown as their typecode or 'unknown',
    counted as such; with --fly the made scenario's counts."""
    from viz_sim.jobs.replay import replay

    path = _write(tmp_path / "day.csv", _fleet([("4b1801", "EZY12", None), ("4b1802", "DLH1", "A321"),
                                                ("4b1803", "AFR1", None)]))
    lines = []
    rep = replay(path, save=tmp_path / "r.rrd", types=["EZY*=A320"], progress=False, echo=lines.append)
    assert rep["types"] == {"key": 0, "typecode": 1, "prefix": 1, "default": 0} and rep["untyped"] == 1
    assert "the real flights' types: 0 by --type key, 1 from typecode, 1 by prefix rule, 0 by default, 1 unknown" \
        in lines
    lines = []
    rep = replay(path, fly=True, save=tmp_path / "f.rrd", types=["EZY*=A320", "*=E190"], progress=False,
                 echo=lines.append)
    assert rep["types"] == {"key": 0, "typecode": 1, "prefix": 1, "default": 1} and rep["skipped_no_type"] == 0
    assert any("the scenario made on the fly: 3 flights; types: 0 by --type key, 1 from typecode, 1 by prefix rule, "
               "1 by default, 0 skipped" in x for x in lines), lines


# ------------------------------------------------------------------------------- a turn and a hold


def _turn_and_hold(v_ms, bank_deg=25.0, dt_s=1.0):
    """A level flight generated with pyproj's geodesics (not viz-sim's): 3 min north, a 90 deg
    right turn, 2 min east, then a right-hand holding pattern (180 deg turn, 1 min outbound, 180
    deg turn, 1 min inbound) and 2 min on; every turn at the radius of ``bank_deg`` at v_ms.
    ``(t, lat, lon, track)``."""
    from pyproj import Geod

    geod = Geod(ellps="WGS84")
    rate = np.degrees(9.80665 * np.tan(np.radians(bank_deg)) / v_ms)  # deg/s
    plan = [(180.0, 0.0), (90.0 / rate, rate), (120.0, 0.0), (180.0 / rate, rate), (60.0, 0.0),
            (180.0 / rate, rate), (60.0, 0.0), (120.0, 0.0)]
    la, lo, c = 51.0, -1.5, 0.0
    out = [(0.0, la, lo, c)]
    t = 0.0
    for dur, r in plan:
        steps = int(round(dur / dt_s))
        for _ in range(steps):
            d = r * dt_s
            lo, la, _ = geod.fwd(lo, la, c + 0.5 * d, v_ms * dt_s)  # (the arc step's chord)
            c = (c + d) % 360.0
            t += dt_s
            out.append((t, la, lo, c))
    return np.array(out).T


def test_a_turn_and_a_hold_are_flown_within_100_m(tmp_path):
    """Issue 20's check: a generated level flight around a 90 deg turn and a holding pattern (its
    180 deg turns cut into 30 deg corners), turned into a scenario and flown: the twin's distance
    from the generated path stays within 100 m all the way (before: a 180 deg turn has no corner
    where its legs meet, and a wide corner lies kilometres off the arc)."""
    from viz_sim import units
    from viz_sim.physics.airspeed import cas_to_tas

    alt_ft = 10000.0
    v = float(cas_to_tas(250.0 * units.KT, alt_ft * units.FT))  # (the A320's schedule below FL100: 250 kt)
    t, lat, lon, trk = _turn_and_hold(v)
    stamps = [(dt.datetime(2019, 5, 2, 9, 0, tzinfo=dt.UTC) + dt.timedelta(seconds=float(s))).isoformat()
              for s in t]
    n = t.size
    path = _write(tmp_path / "hold.csv", {
        "timestamp": stamps, "icao24": ["3c0001"] * n, "callsign": ["HOLD1"] * n, "latitude": lat,
        "longitude": lon, "altitude": np.full(n, alt_ft), "groundspeed": np.full(n, v / units.KT),
        "track": trk, "vertical_rate": np.zeros(n)})
    assert main(["replay", str(path), "--fly", "--type", "HOLD1=A320", "--out", str(tmp_path / "out"),
                 "--no-progress"]) == 0
    e = pq.read_table(tmp_path / "out" / "errors.parquet").to_pandas()
    assert e.t_s.size >= n - 2
    assert np.abs(e.cross_track_m).max() <= 100.0, np.abs(e.cross_track_m).max()
    assert main(["tracks-to-scenario", str(path), "--out", str(tmp_path / "h.yaml"), "--type", "HOLD1=A320"]) == 0
    made = (tmp_path / "h.yaml").read_text()
    assert "bank_nom_deg: 25.0" in made  # (the bank it was generated at)
    assert f"leave_s: {t[-1]:.1f}\n" in made  # (its twin leaves where the real flight was last seen)


def _landing(n_air=300):
    """An arrival as receivers report it (1 s apart): a descent from 6,000 ft at 1,000 ft/min and 150
    kt, with a run of 6 garbage altitudes (7,950 ft) at 200-205 s, then 40 reports frozen at the
    last position (stale) with 35,000 ft, then a landing roll flickering between ground
    and airborne (3 airborne reports among ground ones)."""
    t0 = START.timestamp()
    k = np.arange(n_air)
    alt = 6000.0 - 1000.0 / 60.0 * k
    alt[200:206] = 7950.0
    lat = 47.2 + 0.000694 * k  # (about 150 kt north)
    cols = {"timestamp": list(t0 + k), "latitude": list(lat), "longitude": [8.56] * n_air, "altitude": list(alt),
            "groundspeed": [150.0] * n_air, "track": [0.0] * n_air, "vertical_rate": [-1000.0] * n_air,
            "onground": [False] * n_air}
    stale = 40
    cols["timestamp"] += list(t0 + n_air + np.arange(stale))
    cols["latitude"] += [lat[-1]] * stale
    cols["longitude"] += [8.56] * stale
    cols["altitude"] += [35000.0] * stale
    cols["groundspeed"] += [140.0] * stale
    cols["track"] += [0.0] * stale
    cols["vertical_rate"] += [-700.0] * stale
    cols["onground"] += [False] * stale
    roll = 20
    tr = t0 + n_air + stale + np.arange(roll)
    air = np.isin(np.arange(roll), [5, 6, 12])
    cols["timestamp"] += list(tr)
    cols["latitude"] += list(lat[-1] + 0.0004 * np.arange(1, roll + 1))
    cols["longitude"] += [8.56] * roll
    cols["altitude"] += list(np.where(air, 27325.0, -100.0))
    cols["groundspeed"] += [120.0] * roll
    cols["track"] += [0.0] * roll
    cols["vertical_rate"] += [0.0] * roll
    cols["onground"] += list(~air)
    n = len(cols["timestamp"])
    return {"icao24": ["4b1806"] * n, "callsign": ["SWR13"] * n, "typecode": ["A320"] * n, **cols}


def test_a_landing_as_receivers_report_it(tmp_path, capsys):
    """Real receivers' ways near the ground (seen in OpenSky's history): a run of bad altitudes, a
    stale position with a garbage altitude, a landing roll that flickers airborne. The first two are
    dropped (the median and the stale rules), the flicker is no flight; the flight descends to the
    ground and is never cleared up to 35,000 or 7,900 ft."""
    from viz_sim.io.tracks import read_tracks

    path = _write(tmp_path / "landing.csv", _landing())
    ts = read_tracks(path)
    assert len(ts.tracks) == 1, [t.flight_id for t in ts.tracks]
    trk = ts.tracks[0]
    assert np.all(trk.alt_m < 6001.0 * 0.3048)
    assert ts.dropped_spikes == 6 and ts.dropped_stale == 40  # (all but the position's first report)
    assert ts.dropped_short == 2 and ts.dropped_lone == 1  # (the flicker: 2 reports in a row, then 1)
    code = main(["tracks-to-scenario", str(path), "--out", str(tmp_path / "s.yaml")])
    line = _summary(capsys)
    assert code == 0 and "1 flights from 360 reports" in line, line
    assert "1 lone reports, 2 reports of pieces under 30 s, 40 stale positions" in line, line
    assert "6 spikes dropped" in line, line
    text = (tmp_path / "s.yaml").read_text()
    assert "35000" not in text and "7900" not in text and "7950" not in text


def test_the_twin_log_keeps_each_twin_while_it_flies():
    """TwinLog keeps only the flying twins' rows; each twin's series comes back in time order,
    exactly what it was given at its flying steps."""
    from types import SimpleNamespace

    from viz_sim.jobs.replay import TwinLog

    rng = np.random.default_rng(3)
    n, steps = 5, 40
    act = rng.random((steps, n)) < 0.6
    vals = rng.random((steps, 5, n))
    log = TwinLog()
    for i in range(steps):
        log(SimpleNamespace(t=float(i), active=act[i], lat=vals[i, 0], lon=vals[i, 1], h=vals[i, 2],
                            gs=vals[i, 3], vv=vals[i, 4]))
    for k in range(n):
        t, cols = log.twin(k)
        assert np.array_equal(t, np.flatnonzero(act[:, k]).astype(float))
        assert np.array_equal(cols, vals[act[:, k], :, k].T)
    with pytest.raises(RuntimeError):
        log(SimpleNamespace(t=99.0, active=act[0], lat=vals[0, 0], lon=vals[0, 1], h=vals[0, 2], gs=vals[0, 3],
                            vv=vals[0, 4]))
