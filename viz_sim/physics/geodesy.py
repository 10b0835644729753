"""WGS-84 geodesy for the position integrator: radii of curvature, a midpoint position step, ECEF and ENU.

Everything is vectorised over aircraft (numpy broadcasting, no loops); angles are radians, lengths metres.
Formulas: NIMA TR8350.2 (WGS-84 definition, radii of curvature and geodetic->ECEF, ch. 3-4) and
Torge & Mueller, *Geodesy* (4th ed.) 6.2 for M and N; the ENU rotation is the standard one
(e.g. Hofmann-Wellenhof et al., *GNSS*, local-level frame).
"""

from __future__ import annotations

import numpy as np

# WGS-84 defining parameters (NIMA TR8350.2)
A_WGS84 = 6378137.0  # m, semi-major axis
F_WGS84 = 1.0 / 298.257223563  # flattening
E2_WGS84 = F_WGS84 * (2.0 - F_WGS84)  # first eccentricity squared
B_WGS84 = A_WGS84 * (1.0 - F_WGS84)  # m, semi-minor axis

TWO_PI = 2.0 * np.pi


def radii(lat_rad):
    """Meridional (M) and prime-vertical (N) radii of curvature, m, at geodetic latitude ``lat_rad``.

    ``N = a / sqrt(1 - e^2 sin^2 phi)``, ``M = a (1 - e^2) / (1 - e^2 sin^2 phi)^(3/2)``
    (TR8350.2 ch. 4; Torge & Mueller 6.2).
    """
    s = np.sin(np.asarray(lat_rad, dtype=float))
    w2 = 1.0 - E2_WGS84 * s * s
    n = A_WGS84 / np.sqrt(w2)
    m = n * (1.0 - E2_WGS84) / w2
    return m, n


def wrap_lon_rad(lon_rad):
    """Longitude wrapped to [-pi, pi)."""
    return np.mod(np.asarray(lon_rad, dtype=float) + np.pi, TWO_PI) - np.pi


def advance(lat_rad, lon_rad, h_m, v_north, v_east, dt):
    """Second-order (midpoint) step of geodetic position under a ground velocity, returns ``(lat_rad, lon_rad)``.

    The kinematic equations on the ellipsoid at height h (e.g. Farrell, *Aided Navigation*, ch. 2):
    ``dphi/dt = v_n / (M + h)``, ``dlambda/dt = v_e / ((N + h) cos phi)``. The radii depend on latitude only,
    so a half step with the radii at the start latitude gives the mid latitude, and the full step uses the
    radii and cos(phi) there (explicit midpoint rule, local error O(dt^3)). ``v_north``/``v_east`` (m/s) are the
    components the caller evaluated at mid-step (so the whole scheme is RK2 when the velocity depends on
    position). Not defined at the geographic poles (cos phi = 0); the longitude is wrapped to [-pi, pi).
    """
    lat_rad = np.asarray(lat_rad, dtype=float)
    h_m = np.asarray(h_m, dtype=float)
    m0, _ = radii(lat_rad)
    lat_mid = lat_rad + 0.5 * dt * v_north / (m0 + h_m)
    m_mid, n_mid = radii(lat_mid)
    lat_new = lat_rad + dt * v_north / (m_mid + h_m)
    lon_new = np.asarray(lon_rad, dtype=float) + dt * v_east / ((n_mid + h_m) * np.cos(lat_mid))
    return lat_new, wrap_lon_rad(lon_new)


def ecef(lat_rad, lon_rad, h_m):
    """Geodetic -> Earth-centred Earth-fixed (x, y, z), m (TR8350.2 ch. 4)."""
    lat_rad = np.asarray(lat_rad, dtype=float)
    lon_rad = np.asarray(lon_rad, dtype=float)
    h_m = np.asarray(h_m, dtype=float)
    _, n = radii(lat_rad)
    cos_lat = np.cos(lat_rad)
    x = (n + h_m) * cos_lat * np.cos(lon_rad)
    y = (n + h_m) * cos_lat * np.sin(lon_rad)
    z = (n * (1.0 - E2_WGS84) + h_m) * np.sin(lat_rad)
    return x, y, z


def enu(lat_rad, lon_rad, h_m, lat0_rad, lon0_rad, h0_m):
    """Local east-north-up coordinates (e, n, u), m, of points about the origin (lat0, lon0, h0).

    Closed form: ECEF difference rotated into the origin's local frame
    ``e = -sin l0 dx + cos l0 dy``, ``n = -sin p0 cos l0 dx - sin p0 sin l0 dy + cos p0 dz``,
    ``u = cos p0 cos l0 dx + cos p0 sin l0 dy + sin p0 dz`` (Hofmann-Wellenhof et al.).
    This is the same as PROJ's ``+proj=topocentric``.
    """
    x, y, z = ecef(lat_rad, lon_rad, h_m)
    x0, y0, z0 = ecef(lat0_rad, lon0_rad, h0_m)
    dx, dy, dz = x - x0, y - y0, z - z0
    sp, cp = np.sin(lat0_rad), np.cos(lat0_rad)
    sl, cl = np.sin(lon0_rad), np.cos(lon0_rad)
    e = -sl * dx + cl * dy
    n = -sp * cl * dx - sp * sl * dy + cp * dz
    u = cp * cl * dx + cp * sl * dy + sp * dz
    return e, n, u
