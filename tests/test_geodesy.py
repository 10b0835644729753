"""WGS-84 geodesy against pyproj (the reference) and an independent exact rhumb line."""

from __future__ import annotations

import numpy as np
import pytest
from geographiclib.geodesic import Geodesic
from pyproj import Geod, Transformer
from scipy.optimize import brentq

from viz_sim.physics import geodesy
from viz_sim.units import DEG

GEOD = Geod(ellps="WGS84")
SPEED = 250.0  # m/s
DT = 1.0  # s
N_STEPS = 3600  # 1 h
DIST = SPEED * DT * N_STEPS  # 900 km
TRACKS_DEG = np.array([0.0, 45.0, 90.0, 135.0, 290.0])
LATS0_DEG = np.array([0.0, 45.0, 70.0])


def _cases():
    """Every (start latitude, track) pair as flat arrays; the longitude differs per case to exercise it."""
    lat0_deg, trk_deg = (a.ravel() for a in np.meshgrid(LATS0_DEG, TRACKS_DEG, indexing="ij"))
    lon0_deg = np.linspace(-170.0, 170.0, lat0_deg.size)
    return lat0_deg, lon0_deg, trk_deg


def _meridian_arc(lat_deg):
    """Meridian arc length from the equator, m, from pyproj's geodesic along a meridian (not our radii)."""
    _, _, s = GEOD.inv(0.0, 0.0, 0.0, lat_deg)
    return np.sign(lat_deg) * s


def _isometric_lat(lat_rad):
    """psi = atanh(sin phi) - e atanh(e sin phi) (Snyder, *Map Projections*, eq. 3-7 rearranged)."""
    e = np.sqrt(GEOD.es)
    s = np.sin(lat_rad)
    return np.arctanh(s) - e * np.arctanh(e * s)


def _exact_rhumb_end(lat0_deg, lon0_deg, trk_deg, dist):
    """End point of a rhumb line on the ellipsoid: dm = s cos(a), dlambda = tan(a) dpsi (Snyder ch. 3)."""
    trk_rad = trk_deg * DEG
    cos_a = np.cos(trk_rad)
    if abs(cos_a) < 1e-12:  # along a parallel: dlambda = s / (N cos phi)
        lat0_rad = lat0_deg * DEG
        r_par = GEOD.a * np.cos(lat0_rad) / np.sqrt(1.0 - GEOD.es * np.sin(lat0_rad) ** 2)
        dlon_rad = np.sign(np.sin(trk_rad)) * dist / r_par
        return lat0_deg, (lon0_deg + dlon_rad / DEG + 180.0) % 360.0 - 180.0
    m_target = _meridian_arc(lat0_deg) + dist * cos_a
    lat1_deg = brentq(lambda p: _meridian_arc(p) - m_target, -89.9, 89.9, xtol=1e-13, rtol=1e-15)
    dpsi = _isometric_lat(lat1_deg * DEG) - _isometric_lat(lat0_deg * DEG)
    dlon_deg = np.tan(trk_rad) * dpsi / DEG
    return lat1_deg, (lon0_deg + dlon_deg + 180.0) % 360.0 - 180.0


def test_radii_at_equator_and_pole():
    m, n = geodesy.radii(np.array([0.0, 90.0 * DEG]))
    a, b = geodesy.A_WGS84, geodesy.B_WGS84
    np.testing.assert_allclose(n, [a, a * a / b], rtol=1e-14)
    np.testing.assert_allclose(m, [b * b / a, a * a / b], rtol=1e-14)


def test_rhumb_line_within_1m_after_1h():
    lat0_deg, lon0_deg, trk_deg = _cases()
    lat, lon = lat0_deg * DEG, lon0_deg * DEG
    v_n, v_e = SPEED * np.cos(trk_deg * DEG), SPEED * np.sin(trk_deg * DEG)
    for _ in range(N_STEPS):
        lat, lon = geodesy.advance(lat, lon, 0.0, v_n, v_e, DT)
    exact = [_exact_rhumb_end(*case, DIST) for case in zip(lat0_deg, lon0_deg, trk_deg, strict=True)]
    lat_x, lon_x = (np.array(c) for c in zip(*exact, strict=True))
    _, _, err = GEOD.inv(lon / DEG, lat / DEG, lon_x, lat_x)
    print(f"rhumb line end-point error, m: max {err.max():.2e}")
    assert err.max() < 1.0


def _track_to(lat_rad, lon_rad, lat_dest_deg, lon_dest_deg):
    az_deg, _, _ = GEOD.inv(lon_rad / DEG, lat_rad / DEG, lon_dest_deg, lat_dest_deg)
    return az_deg * DEG


def test_geodesic_steering_within_1m_after_1h():
    lat0_deg, lon0_deg, az0_deg = _cases()
    # a destination beyond the flown distance, so the aircraft is still steering toward it at the end
    lon_d, lat_d, _ = GEOD.fwd(lon0_deg, lat0_deg, az0_deg, np.full_like(az0_deg, 2.0 * DIST))
    lat, lon = lat0_deg * DEG, lon0_deg * DEG
    max_dev, max_xtrack = 0.0, 0.0
    for k in range(1, N_STEPS + 1):
        # predictor half step with the track at the start, then the track toward the destination at mid-step
        trk = _track_to(lat, lon, lat_d, lon_d)
        lat_m, lon_m = geodesy.advance(lat, lon, 0.0, SPEED * np.cos(trk), SPEED * np.sin(trk), 0.5 * DT)
        trk = _track_to(lat_m, lon_m, lat_d, lon_d)
        lat, lon = geodesy.advance(lat, lon, 0.0, SPEED * np.cos(trk), SPEED * np.sin(trk), DT)
        # deviation from the exact geodesic point at the same distance (bounds the cross-track error)
        lon_x, lat_x, _ = GEOD.fwd(lon0_deg, lat0_deg, az0_deg, np.full_like(az0_deg, SPEED * DT * k))
        _, _, dev = GEOD.inv(lon / DEG, lat / DEG, lon_x, lat_x)
        max_dev = max(max_dev, dev.max())
        if k % 60 == 0:
            for i in range(lat.size):
                g = Geodesic.WGS84.Inverse(
                    lat0_deg[i], lon0_deg[i], lat[i] / DEG, lon[i] / DEG, Geodesic.AZIMUTH | Geodesic.REDUCEDLENGTH
                )
                # lateral offset ~ reduced length m12 x azimuth error, to first order (Karney 2013)
                dazi_rad = (g["azi1"] - az0_deg[i] + 180.0) % 360.0 - 180.0
                max_xtrack = max(max_xtrack, abs(g["m12"] * dazi_rad * DEG))
    print(f"geodesic: max deviation {max_dev:.2e} m, max cross-track {max_xtrack:.2e} m, end error {dev.max():.2e} m")
    assert dev.max() < 1.0
    assert max_dev < 1.0
    assert max_xtrack < 1.0


def test_height_scales_the_step():
    # at height h the same ground speed sweeps a smaller angle: dphi = v dt / (M + h)
    lat0 = np.array([10.0, 50.0]) * DEG
    lat1, _ = geodesy.advance(lat0, 0.0, 11000.0, 250.0, 0.0, 1.0)
    m, _ = geodesy.radii(lat0 + 0.5 * (lat1 - lat0))
    np.testing.assert_allclose(lat1 - lat0, 250.0 / (m + 11000.0), rtol=1e-12)


def test_longitude_wraps_across_antimeridian():
    lon0_deg = np.array([179.999, -179.999])
    v_e = np.array([250.0, -250.0])
    _, lon = geodesy.advance(0.0, lon0_deg * DEG, 0.0, 0.0, v_e, 10.0)
    assert np.all(lon >= -np.pi) and np.all(lon < np.pi)
    dlon_deg = v_e * 10.0 / geodesy.A_WGS84 / DEG  # on the equator N = a
    np.testing.assert_allclose(lon / DEG, lon0_deg + dlon_deg - np.sign(v_e) * 360.0, atol=1e-9)


@pytest.fixture
def points():
    rng = np.random.default_rng(7)
    n = 500
    return rng.uniform(-89.0, 89.0, n), rng.uniform(-180.0, 180.0, n), rng.uniform(-500.0, 15000.0, n)


def test_ecef_matches_pyproj(points):
    lat_deg, lon_deg, h_m = points
    tr = Transformer.from_crs("EPSG:4979", "EPSG:4978", always_xy=True)
    x_ref, y_ref, z_ref = tr.transform(lon_deg, lat_deg, h_m)
    x, y, z = geodesy.ecef(lat_deg * DEG, lon_deg * DEG, h_m)
    for got, ref in ((x, x_ref), (y, y_ref), (z, z_ref)):
        np.testing.assert_allclose(got, ref, rtol=0, atol=1e-3)


@pytest.mark.parametrize("origin", [(0.0, 0.0, 0.0), (51.47, -0.46, 25.0), (-33.9, 151.2, 6.0), (78.2, 15.5, 30.0)])
def test_enu_matches_pyproj_topocentric(origin):
    lat0_deg, lon0_deg, h0_m = origin
    rng = np.random.default_rng(11)
    n = 500
    # points up to ~5 deg around the origin (a scenario region), from the ground to FL450
    lat_deg = np.clip(lat0_deg + rng.uniform(-5.0, 5.0, n), -89.0, 89.0)
    lon_deg = lon0_deg + rng.uniform(-5.0, 5.0, n)
    h_m = rng.uniform(0.0, 13700.0, n)
    tr = Transformer.from_pipeline(
        "+proj=pipeline +step +proj=unitconvert +xy_in=deg +xy_out=rad +step +proj=cart +ellps=WGS84 "
        f"+step +proj=topocentric +ellps=WGS84 +lat_0={lat0_deg} +lon_0={lon0_deg} +h_0={h0_m}"
    )
    e_ref, n_ref, u_ref = tr.transform(lon_deg, lat_deg, h_m)
    e, nn, u = geodesy.enu(lat_deg * DEG, lon_deg * DEG, h_m, lat0_deg * DEG, lon0_deg * DEG, h0_m)
    for got, ref in ((e, e_ref), (nn, n_ref), (u, u_ref)):
        np.testing.assert_allclose(got, ref, rtol=0, atol=1e-3)


def test_great_circle_offset_against_geographiclib():
    """Points off a 60 km WGS-84 geodesic by a Direct at its azimuth + 90 deg (geographiclib): the
    great circle's cross- and along-track offsets on the mean sphere within 0.3 % (the sphere)."""
    import math

    g = Geodesic.WGS84
    great_circle_offset_s = geodesy.great_circle_offset_s
    line = g.DirectLine(50.0, 5.0, 150.0, 60000.0)
    end = line.Position(60000.0)
    for s, off in [(20000.0, 300.0), (45000.0, -800.0), (5000.0, 2500.0)]:
        p = line.Position(s)
        q = g.Direct(p["lat2"], p["lon2"], p["azi2"] + 90.0, off)
        cross, along = great_circle_offset_s(math.radians(50.0), math.radians(5.0), math.radians(end["lat2"]),
                                             math.radians(end["lon2"]), math.radians(q["lat2"]),
                                             math.radians(q["lon2"]))
        assert cross == pytest.approx(off, rel=3e-3) and along == pytest.approx(s, rel=3e-3)


def test_route_constants_give_each_leg_s_offsets_bit_for_bit():
    """The route table's constants (the step reads them instead of computing them every step): per row
    the bearing to the next row is bearing_distance_s's, and the leg from the row before, given by its
    start's cosine and sine and initial bearing, offsets a point exactly as great_circle_offset_s of
    the leg's two ends does; the initial bearing is geographiclib's on the sphere's scale (0.5 deg)."""
    import math

    from viz_sim.sim.guidance import route_constants
    from viz_sim.sim.state import ROUTE_DTYPE

    rng = np.random.default_rng(5)
    n = 12
    route = np.zeros(n, ROUTE_DTYPE).view(np.recarray)
    route.lat = np.radians(rng.uniform(30.0, 60.0, n))
    route.lon = np.radians(rng.uniform(-10.0, 20.0, n))
    route_constants(route)
    for k in range(1, n):
        lat1, lon1, lat2, lon2 = route.lat[k - 1], route.lon[k - 1], route.lat[k], route.lon[k]
        assert route.brg_next[k - 1] == geodesy.bearing_distance_s(lat1, lon1, lat2, lon2)[0]
        azi = Geodesic.WGS84.Inverse(math.degrees(lat1), math.degrees(lon1), math.degrees(lat2),
                                     math.degrees(lon2))["azi1"]
        assert abs((math.degrees(route.leg_b12[k]) - azi + 180.0) % 360.0 - 180.0) < 0.5
        for lat, lon in zip(rng.uniform(30.0, 60.0, 5), rng.uniform(-10.0, 20.0, 5), strict=True):
            p = (math.radians(lat), math.radians(lon))
            assert geodesy.great_circle_offset_b_s(lat1, lon1, route.leg_c1[k], route.leg_s1[k], route.leg_b12[k],
                                                   *p) == geodesy.great_circle_offset_s(lat1, lon1, lat2, lon2, *p)


def test_runway_constants_give_the_threshold_s_tangent_frame_bit_for_bit():
    """A runway's constants (radii and cos of the threshold's latitude, sin and cos of its course)
    put a point where local_offset_s from the threshold puts it, bit for bit, rotated onto the course."""
    import math

    from viz_sim.sim.guidance import runway_constants, runway_offset_s
    from viz_sim.sim.state import RUNWAY_DTYPE

    rwy = np.zeros(1, RUNWAY_DTYPE).view(np.recarray)
    rwy.lat, rwy.lon, rwy.course_true = math.radians(51.4648), math.radians(-0.4341), math.radians(268.65)
    runway_constants(rwy)
    crs = rwy.course_true[0]
    for lat, lon in ((51.47, -0.2), (51.3, 0.1), (51.5, -0.5)):
        p = (math.radians(lat), math.radians(lon))
        dn, de = geodesy.local_offset_s(rwy.lat[0], rwy.lon[0], *p)
        assert runway_offset_s(*p, rwy[0]) == (-(de * math.sin(crs) + dn * math.cos(crs)),
                                               de * math.cos(crs) - dn * math.sin(crs))


def test_mod_s_is_the_formula_bit_for_bit_and_python_modulo_inside_the_period():
    """mod_s returns an x inside (0, 0.999 m) unchanged, without dividing: the same bits as the
    formula x - m floor(x / m) everywhere (computed here by numpy; zeros by value, their sign being
    free under the step's fast-math flags), and as Python's exact % inside. (Not beyond |x / m| of
    2**63: numba's floor is an int64 there, as it always was.)"""
    from numba import njit

    @njit
    def loop(xs, m, out):
        for k in range(xs.size):
            out[k] = geodesy.mod_s(xs[k], m)

    rng = np.random.default_rng(7)
    for m in (2.0 * np.pi, 360.0, 1.0):
        edge = np.array([0.999 * m, m, 0.0, -0.0, 5e-324, -5e-324])
        near = np.concatenate([np.nextafter(edge, -np.inf), edge, np.nextafter(edge, np.inf)])
        xs = np.concatenate([rng.uniform(-3 * m, 4 * m, 20_000), rng.uniform(0.99 * m, 1.01 * m, 5_000),
                             rng.uniform(-1e-9, 1e-9, 1_000), near, [1e15, -1e15, np.nan]])
        out = np.empty_like(xs)
        loop(xs, m, out)
        with np.errstate(invalid="ignore"):
            formula = xs - m * np.floor(xs / m)
        nan = np.isnan(formula)
        assert np.isnan(out[nan]).all()
        nonzero = ~nan & (formula != 0.0)
        assert np.array_equal(out.view(np.int64)[nonzero], formula.view(np.int64)[nonzero])
        assert (out[~nan & ~nonzero] == 0.0).all()
        inside = (xs > 0) & (xs < 0.999 * m)
        assert inside.sum() > 5_000
        assert all(o == x % m == x for o, x in zip(out[inside].tolist(), xs[inside].tolist(), strict=True))
