"""WGS-84 geodesy for the position integrator: radii of curvature, a midpoint position step, ECEF and ENU.

Angles are radians, lengths metres. Formulas: NIMA TR8350.2 (WGS-84 definition, radii of curvature
and geodetic->ECEF, ch. 3-4) and Torge & Mueller, *Geodesy* (4th ed.) 6.2 for M and N; the ENU
rotation is the standard one (e.g. Hofmann-Wellenhof et al., *GNSS*, local-level frame). Compiled
scalar functions (``*_s``, what the step calls) and their array forms.
"""

from __future__ import annotations

import math

from viz_sim.physics.jit import elementwise, jit

# WGS-84 defining parameters (NIMA TR8350.2)
A_WGS84 = 6378137.0  # m, semi-major axis
F_WGS84 = 1.0 / 298.257223563  # flattening
E2_WGS84 = F_WGS84 * (2.0 - F_WGS84)  # first eccentricity squared
B_WGS84 = A_WGS84 * (1.0 - F_WGS84)  # m, semi-minor axis
TWO_PI = 2.0 * math.pi
EARTH_MEAN_RADIUS_M = 6371008.8  # m, IUGG mean radius (R1 = (2a + b) / 3): the great-circle sphere


@jit
def mod_s(x, m):
    """Python's x % m for m > 0, without the slow generic float modulo. An x already in
    (0, 0.999 m), as most angles the step wraps are, comes back as it is without the division:
    there x / m < 1 in floating point, so the formula's floor is 0 and it gives x - m * 0 = x."""
    if 0.0 < x < 0.999 * m:
        return x
    return x - m * math.floor(x / m)


@jit
def wrap_pi_s(a):
    """Angle (difference) wrapped to [-pi, pi)."""
    return mod_s(a + math.pi, TWO_PI) - math.pi


@jit
def wrap_2pi_s(a):
    return mod_s(a, TWO_PI)


@jit
def radii_s(sin_lat):
    """Meridional (M) and prime-vertical (N) radii of curvature, m, from s = sin(geodetic latitude):
    ``N = a / sqrt(1 - e^2 s^2)``, ``M = a (1 - e^2) / (1 - e^2 s^2)^(3/2)`` (TR8350.2 ch. 4)."""
    w2 = 1.0 - E2_WGS84 * sin_lat * sin_lat
    n = A_WGS84 / math.sqrt(w2)
    return n * (1.0 - E2_WGS84) / w2, n


@jit
def sin_cos_add_s(s, c, d):
    """sin, cos of (x + d) from s = sin x, c = cos x, for |d| < ~1e-3 rad (a step's change of
    latitude is ~1e-5 rad): the series are then exact to rounding."""
    d2 = d * d
    sin_d, cos_d = d * (1.0 - d2 / 6.0 * (1.0 - d2 / 20.0)), 1.0 - 0.5 * d2 * (1.0 - d2 / 12.0)
    return s * cos_d + c * sin_d, c * cos_d - s * sin_d


@jit
def advance_sc_s(lat, lon, s0, c0, h, v_north, v_east, dt):
    """Second-order (midpoint) step of geodetic position under a ground velocity, given s0, c0 =
    sin, cos of ``lat``: ``(lat_new, lon_new, lat_mid, sin and cos of lat_mid)``.

    The kinematic equations on the ellipsoid at height h (e.g. Farrell, *Aided Navigation*, ch. 2):
    ``dphi/dt = v_n / (M + h)``, ``dlambda/dt = v_e / ((N + h) cos phi)``. The radii depend on
    latitude only, so a half step with the radii at the start gives the mid latitude, and the full
    step uses the radii and cos(phi) there (explicit midpoint rule, local error O(dt^3)); v_n, v_e are
    the mid-step velocity. Not defined at the poles; the longitude is wrapped to [-pi, pi).
    """
    lat_mid = lat + 0.5 * dt * v_north / (radii_s(s0)[0] + h)
    s_mid, c_mid = sin_cos_add_s(s0, c0, lat_mid - lat)
    m_mid, n_mid = radii_s(s_mid)
    lat_new = lat + dt * v_north / (m_mid + h)
    lon_new = wrap_pi_s(lon + dt * v_east / ((n_mid + h) * c_mid))
    return lat_new, lon_new, lat_mid, s_mid, c_mid


@jit
def advance_s(lat, lon, h, v_north, v_east, dt):
    """:func:`advance_sc_s` from the latitude alone: ``(lat_new, lon_new)``."""
    r = advance_sc_s(lat, lon, math.sin(lat), math.cos(lat), h, v_north, v_east, dt)
    return r[0], r[1]


@jit
def ecef_sc_s(sp, cp, sl, cl, h):
    """Geodetic -> Earth-centred Earth-fixed (x, y, z), m, from the sines and cosines of latitude
    and longitude (TR8350.2 ch. 4)."""
    n = A_WGS84 / math.sqrt(1.0 - E2_WGS84 * sp * sp)
    return (n + h) * cp * cl, (n + h) * cp * sl, (n * (1.0 - E2_WGS84) + h) * sp


@jit
def ecef_s(lat, lon, h):
    return ecef_sc_s(math.sin(lat), math.cos(lat), math.sin(lon), math.cos(lon), h)


@jit
def enu_velocity_to_ecef_s(sp, cp, sl, cl, v_north, v_east):
    """A horizontal velocity (north, east) at a point, in ECEF axes (the local-level rotation)."""
    return -sp * cl * v_north - sl * v_east, -sp * sl * v_north + cl * v_east, cp * v_north


@jit
def ground_ecef_sc_s(sp, cp, sl, cl, v_north, v_east):
    """The separation monitor's input for one aircraft: its ground point (h = 0) and ground
    velocity in ECEF, ``(x, y, z, vx, vy, vz)``."""
    x, y, z = ecef_sc_s(sp, cp, sl, cl, 0.0)
    vx, vy, vz = enu_velocity_to_ecef_s(sp, cp, sl, cl, v_north, v_east)
    return x, y, z, vx, vy, vz


@jit
def ground_ecef_s(lat, lon, track, gs):
    return ground_ecef_sc_s(math.sin(lat), math.cos(lat), math.sin(lon), math.cos(lon),
                            gs * math.cos(track), gs * math.sin(track))


@jit
def enu_s(lat, lon, h, lat0, lon0, h0):
    """Local east-north-up coordinates (e, n, u), m, of a point about the origin (lat0, lon0, h0):
    the ECEF difference rotated into the origin's local frame (Hofmann-Wellenhof et al.; the same
    as PROJ's ``+proj=topocentric``)."""
    x, y, z = ecef_s(lat, lon, h)
    x0, y0, z0 = ecef_s(lat0, lon0, h0)
    dx, dy, dz = x - x0, y - y0, z - z0
    sp, cp = math.sin(lat0), math.cos(lat0)
    sl, cl = math.sin(lon0), math.cos(lon0)
    return (-sl * dx + cl * dy, -sp * cl * dx - sp * sl * dy + cp * dz,
            cp * cl * dx + cp * sl * dy + sp * dz)


@jit
def local_offset_s(lat, lon, lat_to, lon_to):
    """(north, east) metres from (lat, lon) to (lat_to, lon_to) in the local tangent frame on the
    WGS-84 radii at (lat, lon): exact to well under 0.1 % over the tens of NM guidance looks ahead."""
    return local_offset_sc_s(lat, lon, math.sin(lat), math.cos(lat), lat_to, lon_to)


@jit(inline="always")
def local_offset_sc_s(lat, lon, sin_lat, cos_lat, lat_to, lon_to):
    """:func:`local_offset_s` given the sine and cosine of ``lat`` (a step computes them once for
    all its geometry)."""
    m, n = radii_s(sin_lat)
    return local_offset_at_s(lat, lon, m, n, cos_lat, lat_to, lon_to)


@jit(inline="always")
def local_offset_at_s(lat, lon, m, n, cos_lat, lat_to, lon_to):
    """:func:`local_offset_s` from a point whose radii ``m``, ``n`` (:func:`radii_s`) and cos(lat)
    are given: a runway threshold's, computed once."""
    return (lat_to - lat) * m, wrap_pi_s(lon_to - lon) * n * cos_lat


@jit
def bearing_distance_s(lat, lon, lat_to, lon_to):
    """True bearing (rad) and distance (m) to a point, local tangent frame."""
    return bearing_distance_sc_s(lat, lon, math.sin(lat), math.cos(lat), lat_to, lon_to)


@jit(inline="always")
def bearing_distance_sc_s(lat, lon, sin_lat, cos_lat, lat_to, lon_to):
    """:func:`bearing_distance_s` given the sine and cosine of ``lat``."""
    dn, de = local_offset_sc_s(lat, lon, sin_lat, cos_lat, lat_to, lon_to)
    return wrap_2pi_s(math.atan2(de, dn)), math.hypot(dn, de)


@jit(inline="always")
def initial_bearing_s(c1, s1, lon1, lat2, lon2):
    """Initial great-circle bearing (rad, atan2's range) from the point of latitude sin ``s1``, cos
    ``c1`` and longitude ``lon1`` (rad) to (lat2, lon2)."""
    return initial_bearing_sc_s(c1, s1, lon1, math.sin(lat2), math.cos(lat2), lon2)


@jit(inline="always")
def initial_bearing_sc_s(c1, s1, lon1, s2, c2, lon2):
    """:func:`initial_bearing_s` to the point of latitude sine ``s2``, cosine ``c2`` and longitude
    ``lon2``."""
    d_lon = lon2 - lon1
    return math.atan2(math.sin(d_lon) * c2, c1 * s2 - s1 * c2 * math.cos(d_lon))


@jit
def great_circle_offset_s(lat1, lon1, lat2, lon2, lat, lon):
    """(cross-track, along-track) metres of (lat, lon) from the great circle from (lat1, lon1)
    toward (lat2, lon2): cross = asin(sin d13 sin(b13 - b12)) R (> 0 right of it), along = d13
    cos(b13 - b12) R, with d13 and b13 the angular distance (haversine) and initial bearing from
    the first point to (lat, lon), b12 to the second; a sphere of the mean radius (0.3 % of the
    offset from the ellipsoid's), where a tangent frame bends a 60 km line by tens of metres."""
    c1, s1 = math.cos(lat1), math.sin(lat1)
    return great_circle_offset_b_s(lat1, lon1, c1, s1, initial_bearing_s(c1, s1, lon1, lat2, lon2), lat, lon)


@jit(inline="always")
def great_circle_offset_b_s(lat1, lon1, c1, s1, b12, lat, lon):
    """:func:`great_circle_offset_s` of a great circle given by its first point (lat1, lon1; ``c1``,
    ``s1`` the cosine and sine of lat1) and its initial bearing ``b12`` (:func:`initial_bearing_s`
    to the second): what a route leg's constants give once for all its steps."""
    return great_circle_offset_bsc_s(lat1, lon1, c1, s1, b12, lat, lon, math.sin(lat), math.cos(lat))


@jit(inline="always")
def great_circle_offset_bsc_s(lat1, lon1, c1, s1, b12, lat, lon, sin_lat, cos_lat):
    """:func:`great_circle_offset_b_s` given the sine and cosine of ``lat``."""
    d_lon3 = lon - lon1
    b13 = initial_bearing_sc_s(c1, s1, lon1, sin_lat, cos_lat, lon)
    hav = math.sin(0.5 * (lat - lat1)) ** 2 + c1 * cos_lat * math.sin(0.5 * d_lon3) ** 2
    d13 = 2.0 * math.asin(min(math.sqrt(hav), 1.0))
    return (math.asin(math.sin(d13) * math.sin(b13 - b12)) * EARTH_MEAN_RADIUS_M,
            d13 * EARTH_MEAN_RADIUS_M * math.cos(b13 - b12))


@jit
def _radii_lat(lat):
    return radii_s(math.sin(lat))


# array forms
radii = elementwise(_radii_lat, 2)
advance = elementwise(advance_s, 2)
ecef = elementwise(ecef_s, 3)
enu = elementwise(enu_s, 3)
ground_ecef = elementwise(ground_ecef_s, 6)
