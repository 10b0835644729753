"""``viz-sim bench``: the cost per aircraft-step and peak memory of synthetic mixed fleets.

Each N runs in its own process (so its peak RSS is its own): a mixed fleet of open-fleet types,
a third each climbing, cruising and descending, at a busy en-route density (one aircraft per
250 NM^2, about twice core-Europe's peak) at every N, flown for ``sim_s`` at 1 s with separation
detection (losses and predicted conflicts) on every step.

Layout of the synthetic fleet (:func:`fleet_disc`, :func:`fleet_layout`): one replication, one
contiguous region, a spherical cap ("disc") of area ``N * 250 NM^2`` on a sphere of the Earth's mean
radius, with the aircraft uniform by area on it (the cosine of the angular distance from the centre
uniform, the bearing uniform), so the density is the same everywhere in the disc and at every N;
altitudes uniform in 3,000-39,000 ft. The centre is 50 N 8 E while the disc fits under 60 N
(N up to about 4,500), else it moves south just enough that its northern edge is at 60 N:

=======  ===================  ==========  ================
N        radius               centre      latitudes
=======  ===================  ==========  ================
1,000    4.7 deg (282 NM)     50.0 N 8 E  45.3 N to 54.7 N
10,000   14.9 deg (894 NM)    45.1 N 8 E  30.2 N to 60 N
50,000   33.7 deg (2,022 NM)  26.3 N 8 E  7.4 S to 60 N
100,000  48.4 deg (2,905 NM)  11.6 N 8 E  36.8 S to 60 N
=======  ===================  ==========  ================

Every aircraft starts between -60 and +60 deg latitude, which holds the disc up to a radius of
60 deg: at most :data:`MAX_N` (148,711) aircraft. Why one disc and not tiles: aircraft interact
only within their replication, and one region has no tile borders across which neighbours would be
missed; the separation search hashes the aircraft on the tangent plane at their mean position, and a
disc about that point is the most compact shape for it (at the edge of the 100,000 disc cells are
compressed by cos 48 deg = 0.66 radially, so hold up to 1.5 times the aircraft of a central cell);
and the scenario builder's WMM declination grid over the disc's bounding box plus the distance an
airliner flies in ``sim_s`` stays small (100,000 for 1 h: 120 x 167 nodes at 1 deg, some 0.3 s).
The scenario's origin is the disc's centre and its ``fleet.region`` the disc's bounding box: the
fleet generator draws the types, altitudes, headings and masses, and its positions (uniform in
degrees over the box) are replaced by the disc's.
"""

from __future__ import annotations

import contextlib
import datetime
import json
import math
import resource
import subprocess
import sys
import tempfile
import time
from dataclasses import replace
from importlib import resources
from pathlib import Path

import numpy as np

from viz_sim import units
from viz_sim.errors import VizSimError
from viz_sim.performance.bada3 import load_bada_dir
from viz_sim.physics.geodesy import EARTH_MEAN_RADIUS_M
from viz_sim.physics.jit import one_core
from viz_sim.scenario.loader import load_scenario_text
from viz_sim.sim.build import Simulation, build
from viz_sim.sim.loop import run
from viz_sim.sim.state import CLIMB, CRUISE, DESCENT

MIX = {"A320": 0.25, "B738": 0.2, "E190": 0.15, "A321": 0.1, "A332": 0.1, "B772": 0.1, "B744": 0.1}
NM2_PER_AIRCRAFT = 250.0
#: the Earth's mean radius (IUGG), NM
EARTH_RADIUS_NM = EARTH_MEAN_RADIUS_M / units.NM
#: the disc's centre while it fits under LAT_LIMIT_DEG
CENTRE_LAT_DEG, CENTRE_LON_DEG = 50.0, 8.0
#: every aircraft starts within +-LAT_LIMIT_DEG
LAT_LIMIT_DEG = 60.0
#: the most aircraft a disc within +-LAT_LIMIT_DEG holds at NM2_PER_AIRCRAFT (radius LAT_LIMIT_DEG)
MAX_N = int(2 * math.pi * EARTH_RADIUS_NM**2 * (1 - math.cos(math.radians(LAT_LIMIT_DEG))) / NM2_PER_AIRCRAFT)


def fleet_disc(n: int) -> tuple[float, float, float]:
    """``(centre_lat_deg, centre_lon_deg, radius_deg)`` of the disc holding ``n`` aircraft at
    :data:`NM2_PER_AIRCRAFT` (see the module docstring)."""
    if not 1 <= n <= MAX_N:
        raise VizSimError(f"expected 1 to {MAX_N:,} aircraft (one per {NM2_PER_AIRCRAFT:g} NM^2 within "
                          f"+-{LAT_LIMIT_DEG:g} deg latitude), got {n:,}", field="--n")
    area = n * NM2_PER_AIRCRAFT
    radius = math.degrees(math.acos(1.0 - area / (2 * math.pi * EARTH_RADIUS_NM**2)))
    return min(CENTRE_LAT_DEG, LAT_LIMIT_DEG - radius), CENTRE_LON_DEG, radius


def fleet_layout(n: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """``(lat_deg, lon_deg)`` of ``n`` aircraft uniform by area on :func:`fleet_disc` (a sphere)."""
    lat_c, lon_c, radius = fleet_disc(n)
    rng = np.random.default_rng(seed)
    cos_d = rng.uniform(math.cos(math.radians(radius)), 1.0, n)
    sin_d = np.sqrt(1.0 - cos_d**2)
    bearing = rng.uniform(0.0, 2 * np.pi, n)
    p = math.radians(lat_c)
    sin_lat = np.clip(math.sin(p) * cos_d + math.cos(p) * sin_d * np.cos(bearing), -1.0, 1.0)
    dlon = np.arctan2(np.sin(bearing) * sin_d * math.cos(p), cos_d - math.sin(p) * sin_lat)
    return np.degrees(np.arcsin(sin_lat)), lon_c + np.degrees(dlon)


def disc_box(n: int) -> tuple[float, float, float, float]:
    """``(lat_min, lat_max, lon_min, lon_max)`` (deg) bounding :func:`fleet_disc`."""
    lat_c, lon_c, radius = fleet_disc(n)
    half_lon = math.degrees(math.asin(min(1.0, math.sin(math.radians(radius)) / math.cos(math.radians(lat_c)))))
    return lat_c - radius, lat_c + radius, lon_c - half_lon, lon_c + half_lon


def synthetic_scenario(n: int, sim_s: float, seed: int = 0) -> str:
    """The bench's scenario text: origin at the disc's centre, ``fleet.region`` its bounding box
    (:func:`synthetic_simulation` moves the aircraft onto the disc)."""
    lat_c, lon_c, _ = fleet_disc(n)
    lat_lo, lat_hi, lon_lo, lon_hi = disc_box(n)
    mix = ", ".join(f"{k}: {v}" for k, v in MIX.items())
    return f"""name: bench {n}
start: 2026-06-01T12:00:00Z
duration_s: {sim_s}
dt_s: 1
origin: {{lat_deg: {lat_c:.4f}, lon_deg: {lon_c:.4f}}}
seed: {seed}
fleet:
  count: {n}
  mix: {{{mix}}}
  spawn_window_s: [0, 0]
  region: {{lat_min_deg: {lat_lo:.4f}, lat_max_deg: {lat_hi:.4f},
           lon_min_deg: {lon_lo:.4f}, lon_max_deg: {lon_hi:.4f}}}
  alt_ft: [3000, 39000]
  phase: cruise
  heading: {{heading_mag_deg: [0, 360]}}
  mass_fraction: [0.2, 0.8]
"""


def synthetic_simulation(n: int, sim_s: float, bada, seed: int = 0, weather_dir=None) -> Simulation:
    """The bench's fleet built: :func:`synthetic_scenario` with the aircraft on :func:`fleet_layout`
    (the declination grid is built over where they are), a third each climbing to 39,000 ft, cruising
    and descending to 3,000 ft. ``weather_dir``: fly through :func:`bench_weather` written there."""
    scn = load_scenario_text(synthetic_scenario(n, sim_s, seed), f"<bench {n}>", bada)
    lat, lon = fleet_layout(n, seed)
    flights = tuple(replace(f, lat_deg=float(a), lon_deg=float(b)) for f, a, b in zip(scn.flights, lat, lon,
                                                                                       strict=True))
    scn = replace(scn, flights=flights)
    grid = None
    if weather_dir is not None:
        scn, grid = bench_weather(scn, bada, weather_dir)
    sim = build(scn, bada, weather=grid)
    rng = np.random.default_rng(1)
    phase = rng.choice([CLIMB, CRUISE, DESCENT], size=n).astype(np.int8)
    alt_cmd = np.where(phase == CLIMB, 39000 * units.FT,
                       np.where(phase == DESCENT, 3000 * units.FT, np.nan))
    return replace(sim, state=sim.state.replace(phase=phase, alt_cmd=alt_cmd))


#: the bench's weather: ERA5's hourly fields for a day, at 0.25 deg, on 10 pressure levels
WEATHER_STEP_DEG, WEATHER_HOURS = 0.25, 25
WEATHER_LEVELS_HPA = (1000, 925, 850, 700, 500, 400, 300, 250, 200, 150)


def bench_weather(scn, bada, folder):
    """A GENERATED day of weather (:func:`viz_sim.io.weather_files.jet_stream_dataset`) over the
    region the fleet can reach, written as netCDF to ``folder`` and read back whole (all its 25
    hours, not only the run's window, so the memory a day of fields takes is in the figures):
    ``(scenario with it, WeatherGrid)``."""
    from viz_sim.io.weather_files import jet_stream_dataset, write_netcdf
    from viz_sim.scenario.schema import WeatherSpec
    from viz_sim.scenario.weather import read_weather
    from viz_sim.sim.build import reach_box, weather_need

    lat0, lat1, lon0, lon1 = reach_box(scn)
    step = WEATHER_STEP_DEG
    lat = np.arange(math.ceil(lat1 / step) + 1, math.floor(lat0 / step) - 2, -1) * step  # north to south
    lon = np.arange(math.floor(lon0 / step) - 1, math.ceil(lon1 / step) + 2) * step
    path = Path(folder) / "bench_weather.nc"
    write_netcdf(jet_stream_dataset(lat, lon, WEATHER_LEVELS_HPA, scn.start, WEATHER_HOURS), path)
    scn = replace(scn, weather=WeatherSpec(path, "netcdf"))
    need = weather_need(scn, bada)
    day = replace(need, end=scn.start + datetime.timedelta(hours=WEATHER_HOURS - 1),
                  p_bottom_pa=max(need.p_bottom_pa, WEATHER_LEVELS_HPA[0] * 100.0))  # (all 10 levels)
    return scn, read_weather(scn.weather, day)


def bench_one(n: int, sim_s: float, record_every: int = 0, weather: bool = False) -> dict:
    """Build and fly one synthetic fleet; returns the measured figures. ``record_every`` > 0: with
    the Rerun recording (every K-th step) to a temporary .rrd, whose size is reported. ``weather``:
    through :func:`bench_weather` (its size is reported)."""
    bada = load_bada_dir()
    with tempfile.TemporaryDirectory() as tmp:
        sim = synthetic_simulation(n, sim_s, bada, weather_dir=tmp if weather else None)
        wx = sim.config.weather
        file_mb = round((Path(tmp) / "bench_weather.nc").stat().st_size / 1e6, 1) if weather else None
        return {**_fly(sim, sim_s, record_every), "weather": weather, "weather_file_mb": file_mb,
                "weather_grid_mb": None if wx is None else round(wx.nbytes / 1e6, 1),
                "weather_grid": None if wx is None else f"{wx.data.shape[0]} times x {wx.data.shape[1]} levels x "
                                                        f"{wx.n_lat} x {wx.n_lon} at {wx.dlat_deg:g} deg"}


def _fly(sim, sim_s, record_every) -> dict:
    n = sim.n_per_rep
    warm = replace(sim, scenario=replace(sim.scenario, duration_s=5.0))
    run(warm)  # compile / warm the caches outside the timing
    rrd_mb = None
    if record_every:
        from viz_sim.io.rerun_out import RecordTo
        from viz_sim.jobs.common import run_recorded

        with tempfile.TemporaryDirectory() as tmp:
            path = Path(tmp) / "bench.rrd"
            t0 = time.perf_counter()
            res, recording = run_recorded(sim, RecordTo(save=path, every=record_every), echo=lambda *_: None)
            recording.close()
            wall = time.perf_counter() - t0
            rrd_mb = round(path.stat().st_size / 1e6, 1)
    else:
        t0 = time.perf_counter()
        res = run(sim)
        wall = time.perf_counter() - t0
    rss_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    lat_c, _, radius = fleet_disc(n)
    return {"n": n, "sim_s": sim_s, "wall_s": round(wall, 3), "record_every": record_every, "rrd_mb": rrd_mb,
            "aircraft_steps": res.aircraft_steps,
            "aircraft_steps_per_s": round(res.aircraft_steps / wall, 1),
            "ns_per_aircraft_step": round(wall * 1e9 / max(res.aircraft_steps, 1), 1),
            "peak_rss_mb": round(rss_mb, 1), "losses_of_separation": int(
                np.count_nonzero(res.events["kind"] == "los")) if len(res.events) else 0,
            "disc_centre_lat_deg": round(lat_c, 2), "disc_radius_deg": round(radius, 2)}


def profile_one(n: int, sim_s: float, record_every: int = 0) -> dict:
    """Build and fly one synthetic fleet as :func:`bench_one` does, with the run loop's parts timed
    and the step's stages counted (:func:`viz_sim.sim.loop.run`'s ``timings``): the shares of the
    wall time (:func:`profile_rows`)."""
    from viz_sim.sim.step import STAGES

    bada = load_bada_dir()
    sim = synthetic_simulation(n, sim_s, bada)
    run(replace(sim, scenario=replace(sim.scenario, duration_s=5.0)))  # (compiling, outside the timing)
    timings: dict = {}
    t0 = time.perf_counter()
    if record_every:
        from viz_sim.io.rerun_out import RecordTo
        from viz_sim.jobs.common import run_recorded

        with tempfile.TemporaryDirectory() as tmp:
            res, recording = run_recorded(sim, RecordTo(save=Path(tmp) / "bench.rrd", every=record_every),
                                          echo=lambda *_: None, timings=timings)
            recording.close()
    else:
        res = run(sim, timings=timings)
    wall = time.perf_counter() - t0
    stepper = timings.pop("stepper")
    monitor_parts = timings.pop("separation")
    stage_cycles = stepper.cycles.sum(axis=0)
    return {"n": n, "sim_s": sim_s, "record_every": record_every, "wall_s": round(wall, 3),
            "aircraft_steps": res.aircraft_steps,
            "ns_per_aircraft_step": round(wall * 1e9 / max(res.aircraft_steps, 1), 1),
            "loop_s": {k: round(v, 4) for k, v in timings.items()}, "kernel_s": round(stepper.kernel_s, 4),
            "separation_s": {k: round(v, 4) for k, v in monitor_parts.items()},
            "stage_cycles": {k: int(c) for k, c in zip(STAGES, stage_cycles, strict=True)}}


#: ``bench --profile``'s rows: (name, what it holds)
PROFILE_ROWS = (
    ("step: record copy", "a flying aircraft's record into the new state"),
    ("step: air", "pressure, weather, air data"),
    ("step: reads", "its fields and tables first read (memory), the phase"),
    ("step: declination", "the magnetic variation at the aircraft"),
    ("step: guidance", "route, approach geometry, commanded heading"),
    ("step: speed", "schedule and target CAS"),
    ("step: vertical", "BADA Vv/av, kinematic, flip-flop"),
    ("step: fuel", "BADA 3.9 fuel flow, mass"),
    ("step: roll, turn", "bank command, roll, heading (the lateral law)"),
    ("step: position", "the move on the ellipsoid, touchdown, new state"),
    ("step: not flying", "unspawned and landed aircraft"),
    ("step: Python", "the step's wrapper: state records in and out"),
    ("sep: losses", "candidate pairs kept by skin, the closest approaches"),
    ("sep: events", "the losses' start/end tracking"),
    ("sep: wake", "wake infringements on final"),
    ("sep: predicted", "the conflict probe (every probe_s) and its tracking"),
    ("sep: other", "the monitor's input, the rest of observe"),
    ("commands", "scheduled commands, min-mass events"),
    ("observers", "recording and writers"),
    ("loop", "counting, progress, the rest of the loop"),
)


def profile_rows(m: dict) -> list[tuple[str, float, float]]:
    """(name, seconds, share of the wall) per PROFILE_ROWS from a :func:`profile_one` result: the
    kernel's wall split by its stages' cycle counts (summed over both threads' aircraft), the
    separation monitor's parts timed in it, the rest timed in the run loop; the last row, what no
    part holds (the wall less the parts)."""
    cyc = np.array(list(m["stage_cycles"].values()), dtype=float)
    kernel = m["kernel_s"]
    stage_s = kernel * cyc / cyc.sum() if cyc.sum() > 0 else np.zeros_like(cyc)
    lp = m["loop_s"]
    sp = m.get("separation_s", {})
    parts = [sp.get(k, 0.0) for k in ("losses", "events", "wake", "predicted")]
    secs = [*stage_s, lp["step"] - kernel, *parts, lp["monitor"] - sum(parts), lp["commands"], lp["observers"],
            lp["loop"]]
    rows = [(name, float(x), float(x) / m["wall_s"]) for (name, _), x in zip(PROFILE_ROWS, secs, strict=True)]
    rest = m["wall_s"] - sum(secs)
    return [*rows, ("unaccounted", rest, rest / m["wall_s"])]


def bench_profile(ns, sim_s, echo=print, as_json=False, record_every=0) -> list[dict]:
    """``bench --profile``: each N in a fresh process (:func:`profile_one`); per N a table of the wall
    time's shares (:func:`profile_rows`), or JSON."""
    for n in ns:
        fleet_disc(n)
    out = []
    for n in ns:
        m = _measure(n, sim_s, record_every, profile=True)
        m["shares"] = {name: round(share, 4) for name, _s, share in profile_rows(m)}
        out.append(m)
        if as_json:
            continue
        echo(f"N = {n:,}, {sim_s:g} s at 1 s{f', recording every {record_every}' if record_every else ''}: "
             f"wall {m['wall_s']:.2f} s, {m['ns_per_aircraft_step']:.0f} ns per aircraft-step")
        echo(f"  {'part':<18} {'s':>8} {'share':>7}  what")
        what = dict(PROFILE_ROWS)
        for name, secs, share in profile_rows(m):
            echo(f"  {name:<18} {secs:>8.3f} {100 * share:>6.1f}%  {what.get(name, '')}")
    return out


def _measure(n, sim_s, record_every=0, weather=False, profile=False) -> dict:
    cmd = [sys.executable, "-m", "viz_sim.jobs.bench", str(n), str(sim_s), str(record_every), str(int(weather)),
           str(int(profile))]
    out = subprocess.run(cmd, capture_output=True, text=True, check=False)
    if out.returncode != 0:
        raise RuntimeError(f"bench N={n} failed: {out.stderr.strip().splitlines()[-1:]}")
    return json.loads(out.stdout.strip().splitlines()[-1])


def bench(ns, sim_s, echo=print, as_json=False, record_every=0, weather_pairs=0) -> list[dict]:
    """Run each N in a fresh process; print a table (or collect JSON). ``record_every`` > 0: also
    fly each N with the Rerun recording, in its own process, and report what it adds. The wall time
    (and so aircraft-steps/s and ns per aircraft-step) covers the steps and the separation
    detection, not building the fleet nor compiling. ``weather_pairs`` > 0: fly each N that many
    times without and with :func:`bench_weather`, interleaved (plain, weather, plain, ...), each in
    its own process, and report the medians, their ratio and the weather's memory."""
    for n in ns:
        fleet_disc(n)  # a size the layout cannot hold fails here, before any run
    rows = []
    if not as_json:
        head = (f"{'N':>7} {'sim_s':>6} {'wall_s':>8} {'aircraft-steps/s':>17} {'ns/aircraft-step':>17} "
                f"{'peak RSS MB':>12}")
        if record_every:
            head += f" {'record +s':>10} {'rrd MB':>7} {'RSS rec MB':>11}"
        if weather_pairs:
            head += f" {'weather wall_s':>15} {'weather/plain':>14} {'grid MB':>8} {'RSS wx MB':>10}"
        echo(head)
    for n in ns:
        if weather_pairs:
            plain, wx = [], []
            for _ in range(weather_pairs):
                plain.append(_measure(n, sim_s))
                wx.append(_measure(n, sim_s, weather=True))
            walls = sorted(r["wall_s"] for r in plain)
            row = min(plain, key=lambda r: abs(r["wall_s"] - float(np.median(walls))))
            w_wall = float(np.median([r["wall_s"] for r in wx]))
            row.update(weather_wall_s=round(w_wall, 3),
                       weather_ratio=round(w_wall / float(np.median(walls)), 3),
                       weather_walls_s=[r["wall_s"] for r in wx], plain_walls_s=[r["wall_s"] for r in plain],
                       weather_grid=wx[0]["weather_grid"], weather_grid_mb=wx[0]["weather_grid_mb"],
                       weather_file_mb=wx[0]["weather_file_mb"],
                       weather_peak_rss_mb=max(r["peak_rss_mb"] for r in wx))
        else:
            row = _measure(n, sim_s)
        if record_every:
            rec = _measure(n, sim_s, record_every)
            row.update(record_every=record_every, record_extra_s=round(rec["wall_s"] - row["wall_s"], 3),
                       rrd_mb=rec["rrd_mb"], record_peak_rss_mb=rec["peak_rss_mb"])
        rows.append(row)
        if not as_json:
            line = (f"{n:>7} {sim_s:>6g} {row['wall_s']:>8.2f} {row['aircraft_steps_per_s']:>17,.0f} "
                    f"{row['ns_per_aircraft_step']:>17,.0f} {row['peak_rss_mb']:>12.0f}")
            if record_every:
                line += f" {row['record_extra_s']:>10.2f} {row['rrd_mb']:>7.1f} {row['record_peak_rss_mb']:>11.0f}"
            if weather_pairs:
                line += (f" {row['weather_wall_s']:>15.2f} {row['weather_ratio']:>14.3f} {row['weather_grid_mb']:>8.0f}"
                         f" {row['weather_peak_rss_mb']:>10.0f}")
            echo(line)
    if weather_pairs and not as_json and rows:
        echo(f"weather: {rows[-1]['weather_grid']} (a GENERATED day, {rows[-1]['weather_file_mb']:g} MB of netCDF); "
             f"{weather_pairs} interleaved pairs per N, medians")
    return rows


#: the example scenarios ship in the wheel as ``viz_sim/_scenarios`` (pyproject: force-include of scenarios/)
SCENARIOS_PACKAGE, SCENARIOS_DIR = "viz_sim", "_scenarios"


def packaged_scenario(name: str):
    """The example scenario ``name``: the wheel's copy (``viz_sim/_scenarios``, through
    importlib.resources), else the source checkout's ``scenarios/`` (an editable install imports
    viz_sim from the repository), as the open fleet is found."""
    wheel = resources.files(SCENARIOS_PACKAGE).joinpath(SCENARIOS_DIR, name)
    if wheel.is_file():
        return wheel
    return Path(__file__).resolve().parents[2] / "scenarios" / name


ARRIVALS = packaged_scenario("arrivals.yaml")


def bench_montecarlo(runs: int = 1000, workers=None, echo=print, as_json=False, processes=None) -> dict:
    """``runs`` replications of the example arrival stream (20 flights, 40 min at 1 s) on this machine
    (``processes``: as :func:`viz_sim.jobs.study.run_study` chooses by default), or on ``workers`` local
    Dask workers: wall time, runs/s and aircraft-steps/s. The timing holds the start of the worker
    processes: forked from this one where they can be (:func:`viz_sim.jobs.processes.can_fork`;
    they start with what it loaded), else spawned (they load the kernels this process compiled).
    The warm-up flies the kernels the study will: on one core when it shares its chunks between
    processes (numba's threads unstarted, so it can fork), with all threads when it flies alone."""
    if not ARRIVALS.is_file():
        raise VizSimError(f"the example scenario {ARRIVALS.name} is not installed with viz_sim (no {ARRIVALS})",
                          field="--montecarlo")
    from viz_sim.jobs.study import Source, default_processes, run_study

    shared = workers is None and (processes or default_processes(Source.read(ARRIVALS).load(None)[0], runs)) > 1
    with one_core() if shared else contextlib.nullcontext():  # compile / warm outside the timing
        run_study(ARRIVALS, 2, progress=False, processes=1)
    t0 = time.perf_counter()
    res = run_study(ARRIVALS, runs, workers=workers, progress=False, processes=processes).report()
    wall = time.perf_counter() - t0
    sim_s = res["duration_s"]
    rss_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    row = {"runs": runs, "sim_s": sim_s, "flights_per_run": res["flights_per_run"], "workers": workers,
           "processes": res["timing"]["processes"],
           "wall_s": round(wall, 3), "runs_per_s": round(runs / wall, 1),
           "aircraft_steps": res["timing"]["aircraft_steps"],
           "aircraft_steps_per_s": round(res["timing"]["aircraft_steps"] / wall, 1), "peak_rss_mb": round(rss_mb, 1),
           "child_peak_rss_mb": round(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024.0, 1)
           if res["timing"]["processes"] > 1 else 0.0}
    if not as_json:
        where = (f"{workers} Dask workers" if workers is not None else
                 f"{row['processes']} process{'es' if row['processes'] != 1 else ''}")
        echo(f"{runs} replications of {ARRIVALS.name} ({row['flights_per_run']} flights, {sim_s:g} s at 1 s): "
             f"{wall:.2f} s, {row['runs_per_s']:.0f} runs/s, {row['aircraft_steps_per_s']:,.0f} aircraft-steps/s, "
             f"on {where}, peak RSS {rss_mb:.0f} MB"
             + (f" (a worker process: {row['child_peak_rss_mb']:.0f} MB)" if row["child_peak_rss_mb"] else ""))
    return row


if __name__ == "__main__":  # one measurement per process: viz_sim.jobs.bench N SIM_S [RECORD_EVERY [WEATHER [PROFILE]]]
    _n, _sim_s = int(sys.argv[1]), float(sys.argv[2])
    _every = int(sys.argv[3]) if len(sys.argv) > 3 else 0
    if len(sys.argv) > 5 and int(sys.argv[5]):
        print(json.dumps(profile_one(_n, _sim_s, _every)))
    else:
        print(json.dumps(bench_one(_n, _sim_s, _every, bool(int(sys.argv[4])) if len(sys.argv) > 4 else False)))
