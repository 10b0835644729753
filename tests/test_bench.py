"""``viz-sim bench``: the synthetic fleet's layout (no flying, no timing) and the packaged example
scenario of ``bench --montecarlo``."""

from __future__ import annotations

import math
import os
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial import cKDTree

from viz_sim.errors import VizSimError
from viz_sim.jobs import bench

ROOT = Path(__file__).resolve().parents[1]
R_NM = bench.EARTH_RADIUS_NM
#: the radius (NM) of the neighbourhoods the local density is counted in
PROBE_NM = 60.0
#: the local density at N = 100,000 (by latitude band) stays within this factor of N = 1,000's
DENSITY_FACTOR = 1.15


def _unit(lat_deg, lon_deg):
    la, lo = np.radians(lat_deg), np.radians(lon_deg)
    return np.column_stack([np.cos(la) * np.cos(lo), np.cos(la) * np.sin(lo), np.sin(la)])


def _local_density(n):
    """(lat_deg, aircraft per NM^2) around each aircraft at least PROBE_NM inside the disc: the
    other aircraft within PROBE_NM over the spherical area of that neighbourhood."""
    lat, lon = bench.fleet_layout(n)
    lat_c, lon_c, radius = bench.fleet_disc(n)
    p = _unit(lat, lon)
    from_centre = np.arccos(np.clip(p @ _unit(lat_c, lon_c)[0], -1, 1)) * R_NM
    inner = from_centre <= radius * math.pi / 180 * R_NM - PROBE_NM
    chord = 2 * math.sin(PROBE_NM / R_NM / 2)
    count = cKDTree(p).query_ball_point(p[inner], chord, return_length=True) - 1
    area = 2 * math.pi * R_NM**2 * (1 - math.cos(PROBE_NM / R_NM))
    return lat[inner], count / area


def test_layout_100k_stays_within_the_latitude_limits():
    lat_c, lon_c, radius = bench.fleet_disc(100_000)
    lat, lon = bench.fleet_layout(100_000)
    assert lat.shape == lon.shape == (100_000,)
    assert np.all(np.abs(lat) <= bench.LAT_LIMIT_DEG)
    assert lat.max() > bench.LAT_LIMIT_DEG - 0.5  # the disc reaches its limit, no further
    d = np.degrees(np.arccos(np.clip(_unit(lat, lon) @ _unit(lat_c, lon_c)[0], -1, 1)))
    assert d.max() <= radius + 1e-9
    lat_lo, lat_hi, lon_lo, lon_hi = bench.disc_box(100_000)  # the scenario's fleet.region
    assert lat_lo - 1e-9 <= lat.min() and lat.max() <= lat_hi + 1e-9
    assert lon_lo - 1e-9 <= lon.min() and lon.max() <= lon_hi + 1e-9


@pytest.mark.parametrize("n", [1_000, 10_000, 100_000])
def test_layout_holds_250_nm2_per_aircraft(n):
    _, _, radius = bench.fleet_disc(n)
    area = 2 * math.pi * R_NM**2 * (1 - math.cos(math.radians(radius)))
    assert area / n == pytest.approx(bench.NM2_PER_AIRCRAFT, rel=1e-9)


def test_density_at_100k_matches_1k_in_every_latitude_band():
    lat1, rho1 = _local_density(1_000)
    ref = rho1.mean()
    assert ref == pytest.approx(1 / bench.NM2_PER_AIRCRAFT, rel=0.1)
    lat, rho = _local_density(100_000)
    edges = np.linspace(lat.min(), lat.max(), 9)
    band = np.clip(np.digitize(lat, edges) - 1, 0, len(edges) - 2)
    means = np.array([rho[band == b].mean() for b in range(len(edges) - 1)])
    # uniform in degrees instead of by area would put 1 / cos(lat) more aircraft near 60 N than at
    # the equator (x 2): each band must match N = 1,000 within DENSITY_FACTOR
    assert np.all(means <= ref * DENSITY_FACTOR) and np.all(means >= ref / DENSITY_FACTOR), (means * 250, ref * 250)


def test_declination_grid_holds_the_100k_fleet_and_where_it_can_fly():
    from viz_sim.performance.bada3 import load_bada_dir
    from viz_sim.scenario.loader import load_scenario_text
    from viz_sim.sim.build import declination_grid

    n, sim_s = 100_000, 3600.0
    bada = load_bada_dir()
    scn = load_scenario_text(bench.synthetic_scenario(n, sim_s), "<bench>", bada)
    lat, lon = bench.fleet_layout(n)
    from dataclasses import replace

    scn = replace(scn, flights=tuple(replace(f, lat_deg=float(a), lon_deg=float(b))
                                     for f, a, b in zip(scn.flights, lat, lon, strict=True)))
    grid = declination_grid(scn)
    reach = 320.0 * sim_s / 111e3  # degrees of latitude an airliner covers in sim_s
    assert grid.lat0_deg <= lat.min() - reach and grid.lat_max_deg >= lat.max() + reach
    assert grid.lat_max_deg < 89.0 and grid.lat0_deg > -89.0  # the builder's margin was not clipped
    lon_reach = reach / math.cos(math.radians(bench.LAT_LIMIT_DEG + reach))
    assert grid.lon0_deg <= lon.min() - lon_reach and grid.lon_max_deg >= lon.max() + lon_reach
    assert grid.lon_max_deg - grid.lon0_deg < 300.0  # a box, not the whole-globe fallback


def test_sizes_the_layout_cannot_hold_fail_before_any_run():
    bench.fleet_disc(bench.MAX_N)
    with pytest.raises(VizSimError, match="--n|aircraft"):
        bench.bench([1000, bench.MAX_N + 1], 10.0, echo=lambda *_: None)


def test_packaged_example_scenario_is_found_through_importlib_resources(tmp_path):
    """Lay viz_sim out as the wheel does (``packages`` plus pyproject's ``force-include``) and import
    it from there: ``bench.ARRIVALS`` is the installed copy of scenarios/arrivals.yaml."""
    wheel = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["hatch"]["build"]["targets"]["wheel"]
    site = tmp_path / "site"
    for pkg in wheel["packages"]:
        shutil.copytree(ROOT / pkg, site / pkg, ignore=shutil.ignore_patterns("__pycache__"))
    for src, dest in wheel["force-include"].items():
        (shutil.copytree if (ROOT / src).is_dir() else shutil.copy)(ROOT / src, site / dest)
    assert f"{bench.SCENARIOS_PACKAGE}/{bench.SCENARIOS_DIR}" in wheel["force-include"].values()
    code = ("import viz_sim; from viz_sim.jobs import bench; "
            "print(viz_sim.__file__); print(bench.ARRIVALS); print(bench.ARRIVALS.is_file())")
    env = {**os.environ, "PYTHONPATH": str(site)}
    out = subprocess.run([sys.executable, "-c", code], cwd=site, env=env, capture_output=True, text=True,
                         check=True).stdout.split("\n")
    assert Path(out[0]).is_relative_to(site)  # imported from the wheel's layout, not the repository
    assert Path(out[1]) == site / "viz_sim" / "_scenarios" / "arrivals.yaml"
    assert out[2] == "True"
    assert Path(out[1]).read_text() == (ROOT / "scenarios" / "arrivals.yaml").read_text()


def test_the_example_scenario_is_found_in_a_source_checkout_too():
    """An editable install (CI's) imports viz_sim from the repository: the example arrival stream is
    the checkout's scenarios/arrivals.yaml, as the open fleet is its bada/."""
    from viz_sim.jobs import bench

    assert bench.ARRIVALS.is_file()
    assert "Arrival stream" in bench.ARRIVALS.read_text()
