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
