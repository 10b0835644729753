"""Flying through a weather file (issue 13): held against the uniform wind and dT_ISA it generalises,
scipy's RegularGridInterpolator on the file's own numbers, the wind triangle at every step, a
route held across a jet stream (geographiclib's distances), netCDF against GRIB2 and every file
layout the reader takes; bad files are one line and exit code 2, with nothing written."""

from __future__ import annotations

import datetime as dt
import json
from pathlib import Path

import numpy as np
import pytest

xr = pytest.importorskip("xarray")

from viz_sim.cli import main  # noqa: E402
from viz_sim.io.weather_files import era5_dataset, hourly, jet_stream_dataset, write_grib, write_netcdf  # noqa: E402
from viz_sim.scenario.loader import load_scenario_with_bada  # noqa: E402
from viz_sim.sim.build import build  # noqa: E402
from viz_sim.sim.loop import run  # noqa: E402
from viz_sim.sim.state import LANDED  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
KT, FT = 1852.0 / 3600.0, 0.3048
START = dt.datetime(2026, 6, 1, 11, 0, tzinfo=dt.UTC)
LAT = np.arange(55.0, 44.99, -0.5)  # north to south (ERA5's order)
LON = np.arange(2.0, 14.01, 0.5)
LEVELS = np.array([1000, 925, 850, 700, 500, 400, 300, 250, 200, 150], float)
#: ISA written out (not viz-sim's model): the tests' own reference atmosphere
T0, P0, LAPSE, R, G, T11, P11 = 288.15, 101325.0, 0.0065, 287.05287, 9.80665, 216.65, 22632.06

SCENARIO = """name: weather test
start: 2026-06-01T12:00:00Z
duration_s: {duration}
dt_s: 1
origin: {{lat_deg: 50.0, lon_deg: 8.0}}
{air}
fixes:
  XING: {{lat_deg: 50.0, lon_deg: 8.0}}
  SOUTH: {{lat_deg: 47.5, lon_deg: 8.0}}
  NORTH: {{lat_deg: 52.5, lon_deg: 8.0}}
  WEST: {{lat_deg: 50.0, lon_deg: 5.0}}
  EAST: {{lat_deg: 50.0, lon_deg: 11.5}}
runways:
  R25: {{threshold: {{lat_deg: 50.03, lon_deg: 8.57}}, elevation_ft: 364, course_mag_deg: 249}}
flights:
  - {{callsign: NB1, type: A320, phase: cruise, position: {{fix: SOUTH, alt_ft: 35000}}, heading_mag_deg: 358,
     ias_kt: 260, route: [{{fix: XING}}, {{fix: NORTH}}]}}
  - {{callsign: EB1, type: B738, phase: cruise, position: {{fix: WEST, alt_ft: 34000}}, heading_mag_deg: 88,
     ias_kt: 270, route: [{{fix: XING}}, {{fix: EAST}}]}}
  - {{callsign: CL1, type: A332, phase: climb, position: {{lat_deg: 49.5, lon_deg: 9.0, alt_ft: 8000}},
     heading_mag_deg: 250, ias_kt: 290, cleared_alt_ft: 33000}}
  - {{callsign: DS1, type: E190, phase: descent, position: {{lat_deg: 51.0, lon_deg: 6.0, alt_ft: 36000}},
     heading_mag_deg: 120, ias_kt: 280, cleared_alt_ft: 12000, spawn_s: 60}}
  - {{callsign: AP1, type: A321, phase: approach, position: {{lat_deg: 50.09, lon_deg: 8.85, alt_ft: 4000}},
     heading_mag_deg: 249, ias_kt: 180}}
"""
#: the state fields two runs must agree on
FIELDS = ("lat", "lon", "h", "hdg_mag", "ias", "tas", "gs", "track_true", "bank", "vv", "av", "mass", "fuel_flow")


def std_temperature(p_pa):
    return np.where(p_pa > P11, T0 * (p_pa / P0) ** (LAPSE * R / G), T11)


def std_pressure(h_m):
    return np.where(h_m < 11000.0, P0 * (1.0 - LAPSE * h_m / T0) ** (G / (LAPSE * R)),
                    P11 * np.exp(-G * (h_m - 11000.0) / (R * T11)))


def scenario(tmp_path, name, air="", duration=900, weather_file=None):
    if weather_file is not None:
        air += f"\nweather: {{file: {weather_file}}}"
    path = tmp_path / name
    path.write_text(SCENARIO.format(air=air, duration=duration))
    return path


def fly(path, weather=None):
    scn, bada = load_scenario_with_bada(path)
    if weather is not None:
        from viz_sim.scenario.loader import with_weather

        scn = with_weather(scn, weather)
    sim = build(scn, bada)
    states = []
    res = run(sim, observers=[lambda s, m: states.append(s)])
    return sim, states, res


def uniform_file(path, u_ms, v_ms, dt_isa_k, dtype=np.float64):
    shape = (4, LEVELS.size, LAT.size, LON.size)
    t = np.broadcast_to((std_temperature(LEVELS * 100.0) + dt_isa_k)[None, :, None, None], shape)
    write_netcdf(era5_dataset(np.full(shape, u_ms), np.full(shape, v_ms), t, LAT, LON, LEVELS, hourly(START, 4),
                              dtype=dtype), path)
    return path


def same_runs(a, b, rtol=1e-9, atol=1e-9):
    assert len(a) == len(b)
    for sa, sb in zip(a, b, strict=True):
        for k in FIELDS:
            np.testing.assert_allclose(getattr(sb, k), getattr(sa, k), rtol=rtol, atol=atol, err_msg=f"{k} t={sa.t}")
        assert np.array_equal(sa.phase, sb.phase), sa.t


def test_uniform_field_flies_as_the_wind_block(tmp_path):
    wind = "wind: {direction_deg: 250, speed_kt: 40}"
    d = np.radians(250.0)  # from 250 deg true: the air moves toward 70 deg
    f = uniform_file(tmp_path / "u.nc", -40 * KT * np.sin(d), -40 * KT * np.cos(d), 0.0)
    _, block, _ = fly(scenario(tmp_path, "block.yaml", wind))
    sim, field, res = fly(scenario(tmp_path, "field.yaml", weather_file=f))
    assert sim.config.weather is not None and res.weather_outside == 0
    same_runs(block, field)
    last = field[-1]
    assert np.any(last.phase == LANDED)  # the approach landed through the file's wind too
    np.testing.assert_allclose(last.wind_n[last.spawned], -40 * KT * np.cos(d), rtol=1e-12)


def test_isa_plus_10_field_flies_as_dt_isa_10(tmp_path):
    f = uniform_file(tmp_path / "t.nc", 0.0, 0.0, 10.0)
    _, block, _ = fly(scenario(tmp_path, "block.yaml", "atmosphere: {dt_isa_k: 10}"))
    _, field, _ = fly(scenario(tmp_path, "field.yaml", weather_file=f))
    same_runs(block, field)
    np.testing.assert_allclose(field[-1].dt_isa[field[-1].spawned], 10.0, atol=1e-9)


@pytest.fixture(scope="module")
def jet(tmp_path_factory):
    """A run through the analytic jet stream (netCDF), its states, and the file."""
    d = tmp_path_factory.mktemp("jet")
    f = d / "jet.nc"
    write_netcdf(jet_stream_dataset(LAT, LON, LEVELS, START, 4), f)
    sim, states, res = fly(scenario(d, "jet.yaml", duration=1500, weather_file=f))
    return sim, states, res, f


def reference_interpolator(path):
    """scipy's RegularGridInterpolator on the file's numbers: u, v and the temperature's deviation from
    ISA, linear in time, ln p, latitude and longitude."""
    from scipy.interpolate import RegularGridInterpolator

    ds = xr.open_dataset(path).sortby("latitude")
    t_s = (ds.valid_time.values - np.datetime64("2026-06-01T12:00:00", "ns")) / np.timedelta64(1, "s")
    p = ds.pressure_level.values * 100.0
    order = np.argsort(p)
    axes = (t_s, np.log(p[order]), ds.latitude.values, ds.longitude.values)
    dev = ds.t.values.astype(float) - std_temperature(p)[None, :, None, None]
    return {k: RegularGridInterpolator(axes, a[:, order], method="linear")
            for k, a in (("u", ds.u.values.astype(float)), ("v", ds.v.values.astype(float)), ("dev", dev))}


def test_interpolation_matches_scipy(jet):
    _, states, res, f = jet
    ref = reference_interpolator(f)
    assert res.weather_outside == 0
    n = 0
    for s0, s1 in zip(states[:-1], states[1:], strict=True):
        k = s0.spawned & (s0.phase != LANDED)  # the aircraft the step moved, from s0's position
        pts = np.column_stack([np.full(k.sum(), s0.t), np.log(std_pressure(s0.h[k])), np.degrees(s0.lat[k]),
                               np.degrees(s0.lon[k])])
        np.testing.assert_allclose(s1.wind_e[k], ref["u"](pts), rtol=1e-9, atol=1e-9)
        np.testing.assert_allclose(s1.wind_n[k], ref["v"](pts), rtol=1e-9, atol=1e-9)
        np.testing.assert_allclose(s1.dt_isa[k], ref["dev"](pts), rtol=1e-9, atol=1e-9)
        n += int(k.sum())
    assert n > 5000
    # the field is not trivial where they flew: a jet and a front
    assert max(np.abs(s.wind_e).max() for s in states) > 100 * KT
    assert max(np.ptp(s.dt_isa[s.spawned]) for s in states) > 1.0


def test_ground_speed_is_the_wind_triangle_and_the_route_is_held(jet):
    """GS = sqrt(TAS^2 - crosswind^2) + tailwind with the reference wind at the step's start (for the
    eastbound flight, nearly along the jet: TAS + the along-track wind); the northbound flight crosses
    the jet on its meridian route within 0.1 NM."""
    from geographiclib.geodesic import Geodesic

    sim, states, _, f = jet
    ref = reference_interpolator(f)
    worst = {}
    for cs in ("NB1", "EB1"):
        i = sim.callsigns.index(cs)
        err = []
        for s0, s1 in zip(states[:-1], states[1:], strict=True):
            if not s0.spawned[i] or s0.phase[i] == LANDED:
                continue
            pt = [[s0.t, np.log(std_pressure(s0.h[i])), np.degrees(s0.lat[i]), np.degrees(s0.lon[i])]]
            wu, wv = ref["u"](pt)[0], ref["v"](pt)[0]
            trk = s1.track_true[i]
            along = wv * np.cos(trk) + wu * np.sin(trk)
            cross = wu * np.cos(trk) - wv * np.sin(trk)
            err.append(abs(s1.gs[i] - (np.sqrt(s1.tas[i] ** 2 - cross**2) + along)) / KT)
        worst[cs] = max(err)
        assert worst[cs] < 0.1, (cs, worst[cs])
    # the route: direct to XING from where the first minute left it (it spawned on the leg with its
    # heading, not its track: the first minute's drift), then the meridian XING -> NORTH
    i = sim.callsigns.index("NB1")
    geod = Geodesic.WGS84

    def cross_track_nm(a, b, p):
        ab, ap = geod.Inverse(*a, *b), geod.Inverse(*a, *p)
        return abs(np.arcsin(np.sin(ap["s12"] / 6371e3) * np.sin(np.radians(ap["azi1"] - ab["azi1"])))) * 6371e3 / 1852

    pos = [(float(np.degrees(s.lat[i])), float(np.degrees(s.lon[i]))) for s in states]
    start = pos[60]
    off1 = [cross_track_nm(start, (50.0, 8.0), p) for p in pos[61:] if p[0] < 49.95]
    off2 = [cross_track_nm((50.0, 8.0), (52.5, 8.0), p) for p in pos if 50.05 < p[0] < 52.4]
    assert len(off1) > 600 and len(off2) > 300
    assert max(off1) < 0.1 and max(off2) < 0.1, (max(off1), max(off2))
    assert cross_track_nm((47.5, 8.0), (50.0, 8.0), start) < 0.5  # (the first minute's drift: 0.27 NM)
    e = sim.callsigns.index("EB1")
    tail = [(s.wind_n[e] * np.cos(s.track_true[e]) + s.wind_e[e] * np.sin(s.track_true[e])) / KT for s in states[1:]]
    assert np.mean(tail) > 60.0  # it rode the jet


def test_netcdf_grib_and_other_layouts_fly_the_same(tmp_path):
    """The example scenario through its generated file, the same numbers as GRIB2 analyses (ERA5's
    GRIB: cfgrib's time, isobaricInhPa), as a GRIB2 forecast at hourly steps (a GFS run: time, step,
    valid_time), and as netCDF with those names, latitudes ascending, longitudes in 0..360 (the
    region crosses 0 E) and the dimensions in another order: identical trajectories."""
    import pyarrow.parquet as pq

    src = ROOT / "scenarios" / "weather" / "jet_stream.nc"
    ds = xr.open_dataset(src)
    write_grib(ds, tmp_path / "jet.grib2")
    write_grib(ds, tmp_path / "gfs.grib2", forecast=True)
    other = (ds.rename({"valid_time": "time", "pressure_level": "isobaricInhPa"}).sortby("latitude")
             .assign_coords(longitude=np.mod(ds.longitude.values, 360.0)).sortby("longitude")
             .sortby("isobaricInhPa").transpose("latitude", "longitude", "isobaricInhPa", "time"))
    write_netcdf(other, tmp_path / "other.nc")
    scn = ROOT / "scenarios" / "jet_stream.yaml"
    tables = {}
    for name, f in (("nc", src), ("grib", tmp_path / "jet.grib2"), ("gfs", tmp_path / "gfs.grib2"),
                    ("other", tmp_path / "other.nc")):
        out = tmp_path / name
        assert main(["run", str(scn), "--weather", str(f), "--out", str(out), "--no-record", "--no-progress",
                     "--no-png"]) == 0
        tables[name] = pq.read_table(out / "trajectories.parquet")
        summ = json.loads((out / "summary.json").read_text())
        assert summ["weather"]["file"] == str(f.resolve()) and summ["weather"]["outside_aircraft_steps"] == 0
    assert summ["weather"]["engine"] == "netcdf" and summ["weather"]["n_times"] == 2
    assert tables["nc"].num_rows > 20000
    assert tables["grib"].equals(tables["nc"])
    assert tables["gfs"].equals(tables["nc"])
    assert tables["other"].equals(tables["nc"])
    assert not (tmp_path / "jet.grib2.idx").exists() and not list(tmp_path.glob("*.idx"))  # nothing beside it


def _bad(tmp_path, name, change):
    ds = jet_stream_dataset(LAT, LON, LEVELS, START, 4)
    path = tmp_path / name
    out = change(ds)
    if isinstance(out, bytes):
        path.write_bytes(out)
    else:
        write_netcdf(out, path)
    return path


def _set(ds, var, **attrs):
    ds[var].attrs.update(attrs)
    return ds


def _nan(ds):
    t = ds.t.values.copy()
    t[1, 3, 10, 12] = np.nan  # 12:00 UTC, 700 hPa, 50 N 8 E
    return ds.assign(t=(ds.t.dims, t, ds.t.attrs))


BAD = {
    "missing_t": (lambda ds: ds.drop_vars("t"), "t: no variable t (temperature)"),
    "units_t": (lambda ds: _set(ds, "t", units="degC"), "t: units 'degC'; expected K"),
    "units_u": (lambda ds: _set(ds, "u", units="kt"), "u: units 'kt'; expected m s**-1"),
    "region": (lambda ds: ds.sel(latitude=slice(55, 49)), "latitude: covers 49 to 55 deg; the scenario needs 47.00"),
    "times": (lambda ds: ds.isel(valid_time=slice(2, 4)), "times 2026-06-01T13:00Z to 2026-06-01T14:00Z; the "
              "scenario runs 2026-06-01T12:00Z to 2026-06-01T12:15Z"),
    "levels": (lambda ds: ds.sel(pressure_level=[1000.0, 925.0, 850.0, 700.0, 500.0]),
               "pressure_level: levels 1000 hPa to 500 hPa; the flights need 1000 hPa to 227 hPa (pressure altitudes "
               "364 ft to 36,000 ft"),
    "nan": (_nan, "t: 1 NaN values where the scenario needs it, the first at 2026-06-01T12:00Z, 700 hPa, 50 N 8 E"),
    "corrupt": (lambda ds: b"this is not a weather file\n" * 10, "not a netCDF or GRIB file"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_weather_files_exit_2_with_one_line_and_write_nothing(tmp_path, capsys, case):
    change, expected = BAD[case]
    f = _bad(tmp_path, f"{case}.nc", change)
    s = scenario(tmp_path, "s.yaml")
    out = tmp_path / "out"
    code = main(["run", str(s), "--weather", str(f), "--out", str(out), "--no-progress"])
    err = capsys.readouterr().err.strip()
    assert code == 2
    assert len(err.splitlines()) == 1 and "Traceback" not in err, err
    assert str(f) in err and expected in err, err
    assert not out.exists() and not list(tmp_path.glob("*.rrd"))


def test_weather_key_is_checked(tmp_path, capsys):
    f = uniform_file(tmp_path / "u.nc", 5.0, 0.0, 0.0)
    both = scenario(tmp_path, "both.yaml", "wind: {direction_deg: 250, speed_kt: 40}", weather_file=f)
    assert main(["validate", str(both)]) == 2
    assert "wind: a uniform wind and a weather file" in capsys.readouterr().err
    missing = scenario(tmp_path, "missing.yaml", weather_file="nowhere.nc")
    assert main(["validate", str(missing)]) == 2
    assert "weather.file: expected an existing weather file, got 'nowhere.nc'" in capsys.readouterr().err
    bad_engine = scenario(tmp_path, "engine.yaml", f"weather: {{file: {f.name}, engine: hdf}}")
    assert main(["validate", str(bad_engine)]) == 2
    assert "weather.engine" in capsys.readouterr().err
    ok = scenario(tmp_path, "ok.yaml", weather_file=f.name)  # relative to the scenario's folder
    assert main(["validate", str(ok)]) == 0
    assert "weather" in capsys.readouterr().out


def test_outputs_carry_the_air(jet, tmp_path):
    """trajectories.parquet and the Rerun recording: the wind, its along-track part, dT_ISA."""
    import pyarrow.parquet as pq
    from rerun.chunk import RrdReader

    f = jet[3]
    s = scenario(tmp_path, "s.yaml", duration=300, weather_file=f)
    out = tmp_path / "out"
    assert main(["run", str(s), "--out", str(out), "--save", str(out / "s.rrd"), "--no-progress", "--no-png"]) == 0
    t = pq.read_table(out / "trajectories.parquet").to_pandas()
    for c in ("wind_u_kt", "wind_v_kt", "tailwind_kt", "dt_isa_k", "temp_k"):
        assert c in t.columns and t[c].notna().all()
    trk = np.radians(t.track_deg.to_numpy(float))
    np.testing.assert_allclose(t.tailwind_kt, t.wind_v_kt * np.cos(trk) + t.wind_u_kt * np.sin(trk), atol=0.01)
    assert t.wind_u_kt.abs().max() > 50
    entities = {ch.entity_path for ch in RrdReader(out / "s.rrd").stream()}
    assert "/world/wind" in entities and any(e.startswith("/plots/tailwind/") for e in entities)


def test_tracks_to_scenario_takes_the_wind_out_of_the_ground_speed(tmp_path):
    """With --weather, each flight's heading and IAS are its first report's ground velocity less the
    file's wind (vector arithmetic and the compressible CAS formula written out here), and the
    scenario flies through the file."""
    import pandas as pd
    from pygeomag import GeoMag

    tracks = ROOT / "scenarios" / "tracks" / "generated.csv.gz"
    lat, lon = np.arange(54.0, 48.99, -0.5), np.arange(-5.0, 3.01, 0.5)
    wind_e, wind_n = 20.0, -10.0  # m/s: toward east-south-east
    shape = (4, LEVELS.size, lat.size, lon.size)
    t = np.broadcast_to((std_temperature(LEVELS * 100.0) + 5.0)[None, :, None, None], shape)
    f = tmp_path / "w.nc"
    write_netcdf(era5_dataset(np.full(shape, wind_e), np.full(shape, wind_n), t, lat, lon, LEVELS,
                              hourly(dt.datetime(2026, 6, 1, 9, tzinfo=dt.UTC), 4), dtype=np.float64), f)
    out = tmp_path / "s.yaml"
    assert main(["tracks-to-scenario", str(tracks), "--out", str(out), "--weather", str(f), "--no-progress"]) == 0
    scn, _ = load_scenario_with_bada(out)
    assert scn.weather is not None and scn.weather.file == f.resolve()
    df = pd.read_csv(tracks)
    for fl in scn.flights:
        rows = df[df.callsign == fl.callsign]
        first = rows[rows.groundspeed >= 100].iloc[0]
        trk = np.radians(first.track)
        gs = first.groundspeed * KT
        e, n = gs * np.sin(trk) - wind_e, gs * np.cos(trk) - wind_n
        tas, hdg_true = np.hypot(e, n), np.degrees(np.arctan2(e, n)) % 360
        when = dt.datetime.fromisoformat(str(first.timestamp).replace("Z", "+00:00"))
        year = when.year + (when - dt.datetime(when.year, 1, 1, tzinfo=dt.UTC)) / dt.timedelta(days=365)
        decl = GeoMag().calculate(first.latitude, first.longitude, first.altitude * FT / 1000.0, year).d
        err = (np.degrees(fl.heading_mag_rad) - (hdg_true - decl) + 180) % 360 - 180
        assert abs(err) < 0.05, (fl.callsign, err)
        h = first.altitude * FT
        p = std_pressure(h)
        # the paper's atmosphere at dT_ISA +5 (its tropopause moves up by 5 K / 6.5 K/km: GEN202's FL368 is
        # below it, 220.2 K; the field's own temperature there is 221.65 K, ISA's stratosphere + 5)
        rho = p / (R * max(T0 + 5.0 - LAPSE * h, T11))
        qc = p * ((1 + rho * tas**2 / (7 * p)) ** 3.5 - 1)  # impact pressure of the TAS, then its CAS
        cas = np.sqrt(7 * R * T0 * ((1 + qc / P0) ** (1 / 3.5) - 1))
        assert abs(fl.ias_ms - cas) < 0.05 * KT, (fl.callsign, fl.ias_ms / KT, cas / KT)
    assert "less the wind" in out.read_text()


def test_dt_isa_k_is_an_offset_on_the_file(tmp_path):
    """atmosphere.dt_isa_k with a weather file: a day that much warmer than the file's."""
    f = uniform_file(tmp_path / "t.nc", 0.0, 0.0, 4.0)
    _, block, _ = fly(scenario(tmp_path, "block.yaml", "atmosphere: {dt_isa_k: 10}", duration=300))
    _, field, _ = fly(scenario(tmp_path, "field.yaml", "atmosphere: {dt_isa_k: 6}", duration=300, weather_file=f))
    same_runs(block, field)


def test_compare_montecarlo_and_replay_take_weather(tmp_path, capsys):
    f = tmp_path / "jet.nc"
    write_netcdf(jet_stream_dataset(LAT, LON, LEVELS, START, 4), f)
    s = scenario(tmp_path, "s.yaml", duration=300)
    assert main(["compare", str(s), "--mix", "a=A320:1", "--mix", "b=B772:1", "--weather", str(f), "--out",
                 str(tmp_path / "cmp"), "--no-progress"]) == 0
    assert (tmp_path / "cmp" / "compare.csv").is_file()
    assert main(["montecarlo", str(s), "--runs", "2", "--weather", str(f), "--out", str(tmp_path / "mc"),
                 "--no-progress"]) == 0
    runs = json.loads((tmp_path / "mc" / "summary.json").read_text())
    assert runs["results"][0]["replications"] == 2 and runs["weather_file"] == str(f.resolve())
    capsys.readouterr()
    tracks = ROOT / "scenarios" / "tracks" / "generated.csv.gz"
    assert main(["replay", str(tracks), "--save", str(tmp_path / "r.rrd"), "--weather", str(f)]) == 2
    assert "--weather: the weather is for the twins: give --fly or --scenario with it" in capsys.readouterr().err
    assert not (tmp_path / "r.rrd").exists()
