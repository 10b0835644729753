"""WMM declination (the model of the date): the vectorised model and the interpolation grid against
pygeomag (the reference)."""

from __future__ import annotations

import datetime as dt
import time

import numpy as np
import pytest
from pygeomag import GeoMag

from viz_sim.physics.magnetic import DeclinationGrid, decimal_year, declination_deg, field_xyz
from viz_sim.units import DEG

GEOMAG = GeoMag(coefficients_file="wmm/WMM_2025.COF")
YEAR = 2026.4


def _ref_deg(lat_deg, lon_deg, h_m, year):
    """pygeomag's scalar declination, point by point (its altitude is in km above the ellipsoid)."""
    return np.array([GEOMAG.calculate(a, b, c / 1000.0, year).d for a, b, c in zip(lat_deg, lon_deg, h_m, strict=True)])


def _wrap_deg(x):
    return (np.asarray(x) + 180.0) % 360.0 - 180.0


def _random_points(box, n, seed, h_range=(0.0, 12000.0)):
    rng = np.random.default_rng(seed)
    lat_min, lat_max, lon_min, lon_max = box
    return rng.uniform(lat_min, lat_max, n), rng.uniform(lon_min, lon_max, n), rng.uniform(*h_range, n)


def test_exact_model_matches_pygeomag_worldwide():
    lat_deg, lon_deg, h_m = _random_points((-89.0, 89.0, -180.0, 180.0), 400, 1, (0.0, 20000.0))
    for year in (2025.0, 2027.7, 2030.0):
        err = _wrap_deg(declination_deg(lat_deg, lon_deg, h_m, year) - _ref_deg(lat_deg, lon_deg, h_m, year))
        assert np.abs(err).max() < 1e-6


def test_field_components_match_pygeomag():
    lat_deg, lon_deg, h_m = _random_points((-89.0, 89.0, -180.0, 180.0), 200, 2)
    x, y, z = field_xyz(lat_deg, lon_deg, h_m, YEAR)
    ref = [GEOMAG.calculate(a, b, c / 1000.0, YEAR) for a, b, c in zip(lat_deg, lon_deg, h_m, strict=True)]
    for got, name in ((x, "x"), (y, "y"), (z, "z")):
        np.testing.assert_allclose(got, [getattr(r, name) for r in ref], rtol=0, atol=1e-4)  # nT


REGIONS = {
    "europe": (42.0, 56.0, -8.0, 16.0),
    "us_east": (30.0, 45.0, -95.0, -70.0),
    "us_west": (32.0, 49.0, -125.0, -110.0),
    "alaska": (55.0, 72.0, -170.0, -140.0),
}


@pytest.mark.parametrize("region", list(REGIONS))
def test_grid_within_002_deg_mid_latitudes(region):
    box = REGIONS[region]
    grid = DeclinationGrid.build(YEAR, *box)
    lat_deg, lon_deg, h_m = _random_points(box, 1000, 3)
    got_deg = grid.declination_rad(lat_deg * DEG, lon_deg * DEG, h_m) / DEG
    err = np.abs(_wrap_deg(got_deg - _ref_deg(lat_deg, lon_deg, h_m, YEAR)))
    print(f"{region}: step {grid.step_deg} deg, max error {err.max():.4f} deg")
    assert err.max() < 0.02


NEAR_POLE = (80.0, 86.0, 90.0, 180.0)  # contains the north dip pole (~85.5 N, 136 E in 2026)


@pytest.mark.parametrize("min_horizontal_nt", [2000.0, 200.0])
def test_grid_near_north_magnetic_pole(min_horizontal_nt):
    # the guarantee holds where H >= min_horizontal_nt; H -> 0 at the dip pole, where D is undefined
    t0 = time.perf_counter()
    grid = DeclinationGrid.build(YEAR, *NEAR_POLE, min_horizontal_nt=min_horizontal_nt)
    t_build = time.perf_counter() - t0
    lat_deg, lon_deg, h_m = _random_points(NEAR_POLE, 3000, 4)
    x, y, _ = field_xyz(lat_deg, lon_deg, h_m, YEAR)
    ok = np.hypot(x, y) >= min_horizontal_nt
    got_deg = grid.declination_rad(lat_deg * DEG, lon_deg * DEG, h_m) / DEG
    err = np.abs(_wrap_deg(got_deg - _ref_deg(lat_deg, lon_deg, h_m, YEAR)))
    print(
        f"near pole, H >= {min_horizontal_nt:.0f} nT: step {grid.step_deg} deg, nodes {grid.x_nt.shape}, "
        f"build {t_build:.3f} s, max error {err[ok].max():.4f} deg over {ok.sum()} points "
        f"({(~ok).sum()} weaker-field points, max error there {err[~ok].max() if (~ok).any() else 0:.2f} deg)"
    )
    assert ok.sum() > 500
    assert err[ok].max() < 0.02


def test_grid_across_antimeridian():
    box = (50.0, 60.0, 170.0, 200.0)  # 170 E .. 160 W
    grid = DeclinationGrid.build(YEAR, *box)
    lat_deg, lon_deg, h_m = _random_points(box, 300, 5)
    lon_deg = _wrap_deg(lon_deg)  # callers pass [-180, 180)
    got_deg = grid.declination_rad(lat_deg * DEG, lon_deg * DEG, h_m) / DEG
    assert np.abs(_wrap_deg(got_deg - _ref_deg(lat_deg, lon_deg, h_m, YEAR))).max() < 0.02


def test_altitude_interpolated_between_and_clamped_outside_layers():
    grid = DeclinationGrid.build(YEAR, 40.0, 50.0, 0.0, 10.0, tol_deg=None)
    lat_rad, lon_rad = 45.2 * DEG, 5.3 * DEG
    d_lo, d_mid, d_hi = (grid.declination_rad(lat_rad, lon_rad, h) for h in (0.0, 6000.0, 12000.0))
    # X and Y are linear in h, the declination only nearly so
    assert abs(d_mid - 0.5 * (d_lo + d_hi)) < 1e-6
    assert grid.declination_rad(lat_rad, lon_rad, -400.0) == d_lo
    assert grid.declination_rad(lat_rad, lon_rad, 15000.0) == d_hi


def test_outside_grid_raises_naming_bounds():
    grid = DeclinationGrid.build(YEAR, 40.0, 50.0, 0.0, 10.0)
    with pytest.raises(ValueError, match=r"lat \[40.0, 50.0\] lon \[0.0, 10.0\]"):
        grid.declination_rad(np.array([45.0, 51.0]) * DEG, np.array([5.0, 5.0]) * DEG, 0.0)
    with pytest.raises(ValueError, match="outside the declination grid"):
        grid.declination_rad(45.0 * DEG, -1.0 * DEG, 0.0)


def test_date_sets_the_secular_variation():
    box = (42.0, 56.0, -8.0, 16.0)
    g25 = DeclinationGrid.build(dt.datetime(2025, 3, 1), *box)
    g29 = DeclinationGrid.build(dt.date(2029, 9, 1), *box)
    lat_deg, lon_deg, h_m = _random_points(box, 200, 6)
    d25 = g25.declination_rad(lat_deg * DEG, lon_deg * DEG, h_m) / DEG
    d29 = g29.declination_rad(lat_deg * DEG, lon_deg * DEG, h_m) / DEG
    # Europe's declination drifts east by ~0.1-0.2 deg/yr
    assert np.all(d29 - d25 > 0.2)
    ref29 = _ref_deg(lat_deg, lon_deg, h_m, decimal_year(dt.date(2029, 9, 1)))
    assert np.abs(_wrap_deg(d29 - ref29)).max() < 0.02
    assert g29.year == pytest.approx(2029.0 + 243.0 / 365.0)


def test_date_outside_every_model_raises():
    from viz_sim.errors import VizSimError

    for year in (2009.5, 2030.01):
        with pytest.raises(VizSimError, match=r"outside every World Magnetic Model .*2010\.0 to 2030\.0"):
            DeclinationGrid.build(year, 40.0, 50.0, 0.0, 10.0)


@pytest.mark.parametrize("year, cof", [(2012.3, "WMM_2010.COF"), (2018.6, "WMM_2015v2.COF"), (2015.0, "WMM_2015v2.COF"),
                                       (2022.1, "WMM_2020.COF"), (2027.9, "WMM_2025.COF"), (2030.0, "WMM_2025.COF")])
def test_the_model_of_the_date_matches_pygeomag(year, cof):
    """Each date is flown with the model whose life span holds it: exactly pygeomag's own calculation
    with that model's coefficients (the exact path), and within 0.01 deg on the step's grid."""
    ref = GeoMag(coefficients_file=f"wmm/{cof}")
    lat_deg, lon_deg, h_m = _random_points((-60.0, 70.0, -180.0, 180.0), 200, 3, (0.0, 12000.0))
    want = np.array([ref.calculate(a, b, c / 1000.0, year).d for a, b, c in zip(lat_deg, lon_deg, h_m, strict=True)])
    assert np.abs(_wrap_deg(declination_deg(lat_deg, lon_deg, h_m, year) - want)).max() < 1e-6
    box = REGIONS["europe"]
    grid = DeclinationGrid.build(year, *box)
    la, lo, hh = _random_points(box, 300, 4)
    near = np.array([ref.calculate(a, b, c / 1000.0, year).d for a, b, c in zip(la, lo, hh, strict=True)])
    assert np.abs(_wrap_deg(grid.declination_rad(la * DEG, lo * DEG, hh) / DEG - near)).max() < 0.01


def test_a_scenario_of_2019_flies_and_one_of_2005_is_refused(tmp_path, capsys):
    from pathlib import Path

    from viz_sim.cli import main

    text = (Path(__file__).resolve().parents[1] / "scenarios" / "crossing.yaml").read_text()
    for year, code in (("2019", 0), ("2005", 2)):
        scn = tmp_path / f"c{year}.yaml"
        scn.write_text(text.replace("start: 2026-06-01T12:00:00Z", f"start: {year}-06-01T12:00:00Z")
                       .replace("duration_s: 1800", "duration_s: 60"))
        capsys.readouterr()
        args = ["run", str(scn), "--out", str(tmp_path / year), "--no-record", "--no-progress", "--no-png"]
        assert main(args) == code
        if code:
            err = capsys.readouterr().err.strip().splitlines()
            assert len(err) == 1 and str(scn) in err[0] and "start" in err[0] and "2005" in err[0], err


def test_vectorised_call_timing():
    box = REGIONS["europe"]
    t0 = time.perf_counter()
    grid = DeclinationGrid.build(YEAR, *box)
    t_build = time.perf_counter() - t0
    lat_deg, lon_deg, h_m = _random_points(box, 10_000, 7)
    lat_rad, lon_rad = lat_deg * DEG, lon_deg * DEG
    grid.declination_rad(lat_rad, lon_rad, h_m)  # warm up
    n_rep = 50
    t0 = time.perf_counter()
    for _ in range(n_rep):
        d = grid.declination_rad(lat_rad, lon_rad, h_m)
    t_call = (time.perf_counter() - t0) / n_rep
    print(f"build {t_build * 1e3:.1f} ms; 10,000-point declination_rad {t_call * 1e3:.2f} ms")
    assert d.shape == (10_000,)


def test_tracks_of_2018_convert_with_the_declination_of_2018(tmp_path):
    """The generated example tracks moved to 2018: tracks-to-scenario works (it was a traceback) and
    each flight's magnetic heading is its true heading less WMM2015v2's declination there then."""
    import gzip
    from pathlib import Path

    import yaml

    from viz_sim.cli import main

    src = Path(__file__).resolve().parents[1] / "scenarios" / "tracks" / "generated.csv.gz"
    text = gzip.open(src, "rt").read().replace('"2026-06-01T', '"2018-06-01T')
    (tmp_path / "t2018.csv").write_text(text)
    out = tmp_path / "s.yaml"
    assert main(["tracks-to-scenario", str(tmp_path / "t2018.csv"), "--out", str(out), "--no-progress"]) == 0
    scn = yaml.safe_load(out.read_text())
    assert scn["start"].startswith("2018-06-01") if isinstance(scn["start"], str) else scn["start"].year == 2018
    ref = GeoMag(coefficients_file="wmm/WMM_2015v2.COF")
    ref25 = GeoMag(coefficients_file="wmm/WMM_2025.COF")
    year = decimal_year(dt.datetime(2018, 6, 1, 10, tzinfo=dt.UTC))
    checked = 0
    for f in scn["flights"]:
        p = f["position"]
        d18 = ref.calculate(p["lat_deg"], p["lon_deg"], p["alt_ft"] * 0.3048 / 1000.0, year).d
        d25 = ref25.calculate(p["lat_deg"], p["lon_deg"], p["alt_ft"] * 0.3048 / 1000.0, 2026.4).d
        assert abs(d18 - d25) > 0.5  # (the two dates' declinations differ: the check can tell them apart)
        # the scenario flies these flights from their heading: true = magnetic + the declination of 2018
        true_hdg = (f["heading_mag_deg"] + d18) % 360.0
        rows = [r.split(",") for r in text.splitlines()[1:] if f'"{f["callsign"]}"' in r]
        tracks = np.array([float(r[8]) for r in rows if float(r[7]) >= 100.0])  # airborne reports' true tracks
        assert abs(_wrap_deg(true_hdg - tracks[0])) < 1.0  # (calm air: heading = track at the first airborne report)
        checked += 1
    assert checked >= 3
