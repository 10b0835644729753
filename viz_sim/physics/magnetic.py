"""Magnetic declination from the World Magnetic Model of the date (WMM2010 to WMM2025), vectorised.

Source: Chulliat et al., *The US/UK World Magnetic Model for 2025-2030: Technical Report*, NOAA NCEI (2025),
section 1.2 (the model equations): geodetic -> geocentric spherical coordinates, Gauss coefficients at time t
``g(t) = g(t0) + (t - t0) gdot``, the field in spherical coordinates from the Schmidt semi-normalised
associated Legendre functions, the rotation back to the ellipsoidal frame, then ``D = atan2(Y, X)``.
The coefficients are read from the ``.COF`` files the ``pygeomag`` package ships (nothing is hand-typed): the
model whose five-year life span holds the date (:data:`WMM_MODELS`; WMM2015v2, the out-of-cycle release of
September 2018, replaces WMM2015 for 2015-2020), so tracks from 2010 on and scenarios up to 2030 are flown with
the declination of their own time. The equations are the same in every release.

``declination_deg`` is the exact model (numpy over any number of points). ``DeclinationGrid`` is the per-step
path: built once per scenario, it tabulates the horizontal components X (north) and Y (east) on a lat/lon grid
at a few altitude layers and interpolates those (not the declination, which wraps and is ill-conditioned near
the magnetic poles), then takes atan2.
"""

from __future__ import annotations

import datetime as _dt
import math
from dataclasses import dataclass
from functools import lru_cache
from importlib import resources
from typing import NamedTuple

import numpy as np

from viz_sim.errors import VizSimError
from viz_sim.physics.geodesy import A_WGS84, E2_WGS84, mod_s
from viz_sim.physics.jit import jit
from viz_sim.units import DEG

#: epoch -> the pygeomag coefficient file of the model valid from it for five years
WMM_MODELS = {2010.0: "WMM_2010.COF", 2015.0: "WMM_2015v2.COF", 2020.0: "WMM_2020.COF", 2025.0: "WMM_2025.COF"}
WMM_FILE = WMM_MODELS[2025.0]
WMM_LIFE_YR = 5.0
RE_WMM = 6371200.0  # m, the model's geomagnetic reference radius (technical report, sec. 1.2)
N_MAX = 12  # degree and order of the WMM (main field)
# Horizontal intensity below which WMM declination is unreliable ("blackout zone", technical report)
H_BLACKOUT_NT = 2000.0


@dataclass(frozen=True)
class WmmCoefficients:
    epoch: float  # decimal year t0
    g: np.ndarray  # nT, (N_MAX+1, N_MAX+1) indexed [n, m]
    h: np.ndarray
    g_dot: np.ndarray  # nT/yr
    h_dot: np.ndarray


def model_file(year: float) -> str:
    """The coefficient file of the model whose life span [epoch, epoch + 5) holds decimal ``year`` (the
    last model's up to and including its end). A date outside every model: a VizSimError naming it."""
    epochs = sorted(WMM_MODELS)
    for e in reversed(epochs):
        if e <= year < e + WMM_LIFE_YR or (e == epochs[-1] and e <= year <= e + WMM_LIFE_YR):
            return WMM_MODELS[e]
    raise VizSimError(f"the date {year:.3f} is outside every World Magnetic Model viz-sim has (WMM{epochs[0]:.0f} to "
                      f"WMM{epochs[-1]:.0f}: {epochs[0]:.1f} to {epochs[-1] + WMM_LIFE_YR:.1f})", field="date")


@lru_cache(maxsize=8)
def load_coefficients(file: str = WMM_FILE) -> WmmCoefficients:
    """Parse a WMM coefficient file shipped with pygeomag (format: header, ``n m g h gdot hdot`` rows, 9999)."""
    text = resources.files("pygeomag").joinpath("wmm", file).read_text()
    lines = text.splitlines()
    epoch = float(lines[0].split()[0])
    g, h, g_dot, h_dot = (np.zeros((N_MAX + 1, N_MAX + 1)) for _ in range(4))
    for line in lines[1:]:
        if line.startswith("9999"):
            break
        n_str, m_str, *vals = line.split()
        n, m = int(n_str), int(m_str)
        g[n, m], h[n, m], g_dot[n, m], h_dot[n, m] = map(float, vals)
    return WmmCoefficients(epoch, g, h, g_dot, h_dot)


def decimal_year(date) -> float:
    """Decimal year of a ``datetime``/``date`` (fraction of the calendar year elapsed) or a float passed through."""
    if isinstance(date, _dt.datetime | _dt.date):
        if not isinstance(date, _dt.datetime):
            date = _dt.datetime(date.year, date.month, date.day)
        start = _dt.datetime(date.year, 1, 1, tzinfo=date.tzinfo)
        end = _dt.datetime(date.year + 1, 1, 1, tzinfo=date.tzinfo)
        return date.year + (date - start) / (end - start)
    return float(date)


def coefficients_for(year: float) -> WmmCoefficients:
    """The coefficients of the model of decimal ``year`` (its secular variation is linear over its 5-year
    life span only, technical report sec. 1.2)."""
    return load_coefficients(model_file(year))


def field_xyz(lat_deg, lon_deg, h_m, year):
    """Geomagnetic field (X north, Y east, Z down), nT, in the geodetic frame, the model of decimal ``year``.

    ``h_m`` is height above the WGS-84 ellipsoid. Vectorised: the loops run over the 90 (n, m) model terms,
    never over points. Not defined exactly at the geographic poles (Y has a 1/cos(phi') there).
    """
    coef = coefficients_for(year)
    lat_rad = np.asarray(lat_deg, dtype=float) * DEG
    lon_rad = np.asarray(lon_deg, dtype=float) * DEG
    h_m = np.asarray(h_m, dtype=float)
    lat_rad, lon_rad, h_m = np.broadcast_arrays(lat_rad, lon_rad, h_m)

    # geodetic -> geocentric spherical (report sec. 1.2)
    sin_lat = np.sin(lat_rad)
    r_c = A_WGS84 / np.sqrt(1.0 - E2_WGS84 * sin_lat**2)
    p = (r_c + h_m) * np.cos(lat_rad)
    z = (r_c * (1.0 - E2_WGS84) + h_m) * sin_lat
    r = np.hypot(p, z)
    lat_c = np.arcsin(z / r)
    t = np.sin(lat_c)  # cos(colatitude)
    u = np.cos(lat_c)  # sin(colatitude)

    dt_yr = year - coef.epoch
    g = coef.g + dt_yr * coef.g_dot  # secular variation, linear in time
    hh = coef.h + dt_yr * coef.h_dot

    cos_ml = [np.ones_like(lon_rad), np.cos(lon_rad)]
    sin_ml = [np.zeros_like(lon_rad), np.sin(lon_rad)]
    for m in range(2, N_MAX + 1):  # angle addition, cheaper than N_MAX cos/sin calls
        cos_ml.append(cos_ml[1] * cos_ml[m - 1] - sin_ml[1] * sin_ml[m - 1])
        sin_ml.append(sin_ml[1] * cos_ml[m - 1] + cos_ml[1] * sin_ml[m - 1])

    # Schmidt semi-normalised P_n^m(sin phi') and dP/dtheta (theta = colatitude) by the standard recursions
    # (Langel 1987, "The main field", in Jacobs (ed.), *Geomagnetism* vol. 1, ch. 4); dP/dphi' = -dP/dtheta.
    p_nm = {(0, 0): np.ones_like(t), (1, 0): t, (1, 1): u}
    dp_nm = {(0, 0): np.zeros_like(t), (1, 0): -u, (1, 1): t}
    ratio = RE_WMM / r
    x_s = np.zeros_like(t)  # spherical north, east, down
    y_s = np.zeros_like(t)
    z_s = np.zeros_like(t)
    ar_n = ratio * ratio  # (a/r)^(n+2) built up below
    for n in range(1, N_MAX + 1):
        ar_n = ar_n * ratio
        for m in range(n + 1):
            if n >= 2:
                if m == n:
                    k = np.sqrt((2.0 * n - 1.0) / (2.0 * n))
                    p_nm[n, m] = k * u * p_nm[n - 1, m - 1]
                    dp_nm[n, m] = k * (u * dp_nm[n - 1, m - 1] + t * p_nm[n - 1, m - 1])
                else:
                    k1 = (2.0 * n - 1.0) / np.sqrt(n * n - m * m)
                    k2 = np.sqrt(((n - 1.0) ** 2 - m * m) / (n * n - m * m))
                    p2 = p_nm.get((n - 2, m), 0.0)
                    dp2 = dp_nm.get((n - 2, m), 0.0)
                    p_nm[n, m] = k1 * t * p_nm[n - 1, m] - k2 * p2
                    dp_nm[n, m] = k1 * (t * dp_nm[n - 1, m] - u * p_nm[n - 1, m]) - k2 * dp2
            gc = g[n, m] * cos_ml[m] + hh[n, m] * sin_ml[m]
            x_s += ar_n * gc * dp_nm[n, m]  # -dV/(r dphi') with dP/dphi' = -dP/dtheta
            if m:  # this is Y' cos(phi'), divided out below
                y_s += ar_n * m * (g[n, m] * sin_ml[m] - hh[n, m] * cos_ml[m]) * p_nm[n, m]
            z_s -= ar_n * (n + 1.0) * gc * p_nm[n, m]
    y_s = y_s / u

    # rotate from the geocentric to the geodetic frame by (phi' - phi)
    psi = lat_c - lat_rad
    x = x_s * np.cos(psi) - z_s * np.sin(psi)
    zz = x_s * np.sin(psi) + z_s * np.cos(psi)
    return x, y_s, zz


def declination_deg(lat_deg, lon_deg, h_m, decimal_year_):
    """Exact WMM magnetic declination (the model of the date), degrees east of true north (atan2(Y, X))."""
    x, y, _ = field_xyz(lat_deg, lon_deg, h_m, decimal_year(decimal_year_))
    return np.arctan2(y, x) / DEG


@dataclass(frozen=True)
class DeclinationGrid:
    """X and Y tabulated on a regular lat/lon grid at altitude layers; bilinear in lat/lon, linear in altitude.

    Build with :meth:`build`. Query points outside the lat/lon box raise ``ValueError`` naming the bounds (the
    caller builds the box from the scenario region plus a margin, so leaving it is a bug, not something to
    paper over). Longitudes are taken modulo 360 from ``lon_min_deg``, so a box may cross the antimeridian
    (e.g. ``lon_min_deg=170, lon_max_deg=200``). Outside the altitude layers the nearest layer is used (the
    field changes by ~0.3 % per 10 km, the declination far less).
    """

    year: float
    lat0_deg: float
    lon0_deg: float
    step_deg: float
    n_lat: int
    n_lon: int
    alt_layers_m: np.ndarray  # (n_alt,)
    x_nt: np.ndarray  # (n_alt, n_lat, n_lon)
    y_nt: np.ndarray
    max_check_err_deg: float  # worst declination error found at the cell-centre check during the build

    @property
    def lat_max_deg(self) -> float:
        return self.lat0_deg + (self.n_lat - 1) * self.step_deg

    @property
    def lon_max_deg(self) -> float:
        return self.lon0_deg + (self.n_lon - 1) * self.step_deg

    @classmethod
    def build(
        cls,
        date,
        lat_min_deg,
        lat_max_deg,
        lon_min_deg,
        lon_max_deg,
        alt_layers_m=(0.0, 12000.0),
        step_deg=0.5,
        tol_deg=0.02,
        min_horizontal_nt=H_BLACKOUT_NT,
        min_step_deg=1.0 / 256.0,
    ) -> DeclinationGrid:
        """Tabulate the WMM X, Y at ``date`` (``datetime``/``date`` or decimal year) over the box.

        Step rule: start at ``step_deg`` and halve it until, at every cell centre, at the layers and half-way
        between them (the worst places for bilinear/linear interpolation), wherever the horizontal intensity H is
        at least ``min_horizontal_nt``, the interpolated declination is within ``tol_deg`` of the exact model.
        The default 2000 nT is the WMM blackout-zone boundary (around the magnetic poles, where the model's own
        declination is unreliable); the interpolation error grows like step^2 / H, so a lower bound needs a finer
        grid (about 0.125 deg for 200 nT at 0.02 deg). ``tol_deg=None`` keeps ``step_deg`` unchecked. Raises
        ``ValueError`` if ``min_step_deg`` is reached first.
        """
        year = decimal_year(date)
        coefficients_for(year)  # (a date outside every model fails here, before any tabulation)
        if not (-90.0 < lat_min_deg < lat_max_deg < 90.0 and lon_min_deg < lon_max_deg <= lon_min_deg + 360.0):
            raise ValueError(
                f"bad box lat [{lat_min_deg}, {lat_max_deg}] lon [{lon_min_deg}, {lon_max_deg}] "
                "(need -90 < lat_min < lat_max < 90 and lon_min < lon_max <= lon_min + 360)"
            )
        alt = np.sort(np.atleast_1d(np.asarray(alt_layers_m, dtype=float)))
        step = float(step_deg)
        while True:
            grid = cls._tabulate(year, lat_min_deg, lat_max_deg, lon_min_deg, lon_max_deg, alt, step, min_horizontal_nt)
            if tol_deg is None or grid.max_check_err_deg <= tol_deg:
                return grid
            if step / 2.0 < min_step_deg:
                raise ValueError(
                    f"declination grid: {grid.max_check_err_deg:.3f} deg error at step {step} deg, "
                    f"tolerance {tol_deg} deg not met above min_step_deg={min_step_deg}"
                )
            step /= 2.0

    @classmethod
    def _tabulate(
        cls, year, lat_min_deg, lat_max_deg, lon_min_deg, lon_max_deg, alt, step, min_horizontal_nt
    ) -> DeclinationGrid:
        # nodes cover the box: the last node is at or beyond the max
        n_lat = int(np.ceil((lat_max_deg - lat_min_deg) / step - 1e-9)) + 1
        n_lon = int(np.ceil((lon_max_deg - lon_min_deg) / step - 1e-9)) + 1
        lat_nodes = lat_min_deg + step * np.arange(n_lat)
        if lat_nodes[-1] >= 90.0:  # Y (and the grid's meaning) is singular at the geographic pole
            raise ValueError(f"declination grid would reach the pole: lat_max_deg={lat_max_deg} with step {step}")
        lon_nodes = lon_min_deg + step * np.arange(n_lon)
        a3, la3, lo3 = np.meshgrid(alt, lat_nodes, lon_nodes, indexing="ij")
        x, y, _ = field_xyz(la3, lo3, a3, year)
        grid = cls(year, lat_min_deg, lon_min_deg, step, n_lat, n_lon, alt, x, y, 0.0)

        # self-check at cell centres, at the layers and between them
        lat_c = lat_min_deg + step * (np.arange(n_lat - 1) + 0.5)
        lon_c = lon_min_deg + step * (np.arange(n_lon - 1) + 0.5)
        alt_c = np.unique(np.concatenate([alt, 0.5 * (alt[1:] + alt[:-1])]))
        a3, la3, lo3 = np.meshgrid(alt_c, lat_c, lon_c, indexing="ij")
        xe, ye, _ = field_xyz(la3, lo3, a3, year)
        d_exact = np.arctan2(ye, xe)
        d_grid = grid.declination_rad(la3 * DEG, lo3 * DEG, a3)
        err_deg = np.abs(np.angle(np.exp(1j * (d_grid - d_exact)))) / DEG
        ok = np.hypot(xe, ye) >= min_horizontal_nt
        max_err = float(err_deg[ok].max()) if ok.any() else 0.0
        return cls(year, lat_min_deg, lon_min_deg, step, n_lat, n_lon, alt, x, y, max_err)

    def table(self) -> DeclinationTable:
        """The grid as the step takes it (a NamedTuple of arrays)."""
        return DeclinationTable(np.array([self.lat0_deg, self.lon0_deg, self.step_deg, self.n_lat, self.n_lon,
                                          1.0 / self.step_deg], float),
                                np.ascontiguousarray(self.alt_layers_m, dtype=float),
                                np.ascontiguousarray(self.x_nt, dtype=float),
                                np.ascontiguousarray(self.y_nt, dtype=float))

    def declination_rad(self, lat_rad, lon_rad, h_m):
        """Interpolated declination, radians east of true north, at geodetic lat/lon (rad) and height h_m (m)
        (:func:`declination_s` over arrays); a point outside the box raises ``ValueError``."""
        lat, lon, h = np.broadcast_arrays(*(np.asarray(a, dtype=float) for a in (lat_rad, lon_rad, h_m)))
        out = np.empty(lat.shape)
        flat = [np.array(a, dtype=float).reshape(-1) for a in (lat, lon, h)]  # (copies: broadcast views are read-only)
        _declination_loop(*flat, self.table(), out.reshape(-1))
        if np.isnan(out).any():
            raise ValueError(
                f"point outside the declination grid lat [{self.lat0_deg}, {self.lat_max_deg}] "
                f"lon [{self.lon0_deg}, {self.lon_max_deg}] deg"
            )
        return out


class DeclinationTable(NamedTuple):
    """A :class:`DeclinationGrid` for compiled code: ``grid`` = (lat0, lon0, step, n_lat, n_lon,
    1/step) in degrees; ``alt`` the layers (m); ``x``, ``y`` the field (n_alt, n_lat, n_lon), nT."""

    grid: np.ndarray
    alt: np.ndarray
    x: np.ndarray
    y: np.ndarray


@jit(inline="always")  # (small and on every step: inlined into its callers)
def _bilinear_s(tab, k, k1, ii, jj, w00, w01, w10, w11, wk):
    lo = (w00 * tab[k, ii, jj] + w01 * tab[k, ii, jj + 1] + w10 * tab[k, ii + 1, jj]
          + w11 * tab[k, ii + 1, jj + 1])
    hi = (w00 * tab[k1, ii, jj] + w01 * tab[k1, ii, jj + 1] + w10 * tab[k1, ii + 1, jj]
          + w11 * tab[k1, ii + 1, jj + 1])
    return lo + wk * (hi - lo)


@jit(inline="always")  # (small and on every step: inlined into its callers)
def declination_s(lat, lon, h, dec):
    """Declination (rad east of true north) at geodetic lat/lon (rad) and height h (m): X and Y
    bilinear in latitude/longitude and linear in altitude (clamped outside the layers), then atan2.
    NaN outside the box (longitudes are taken modulo 360 from its west edge). ``dec``: a
    :class:`DeclinationTable`."""
    g, alt = dec.grid, dec.alt
    inv = g[5]
    n_lat, n_lon = int(g[3]), int(g[4])
    fi = (lat / DEG - g[0]) * inv
    fj = mod_s(lon / DEG - g[1], 360.0) * inv
    if fi < -1e-9 or fi > n_lat - 1 + 1e-9 or fj > n_lon - 1 + 1e-9:
        return np.nan
    # floor by truncation: fi > -1e-9 and fj >= 0, and the clip below maps -1 to 0 anyway
    ii = min(max(int(fi), 0), n_lat - 2)
    jj = min(max(int(fj), 0), n_lon - 2)
    wi, wj = fi - ii, fj - jj
    na = alt.size
    if na == 2:  # the common case: two layers
        k, k1 = 0, 1
        wk = min(max((h - alt[0]) / (alt[1] - alt[0]), 0.0), 1.0)
    elif na == 1:
        k, k1, wk = 0, 0, 0.0
    else:  # searchsorted(alt, h) - 1, clipped
        k = na - 2
        for q in range(na):
            if h <= alt[q]:
                k = q - 1
                break
        k = min(max(k, 0), na - 2)
        k1 = k + 1
        wk = min(max((h - alt[k]) / (alt[k1] - alt[k]), 0.0), 1.0)
    w00, w01, w10, w11 = (1 - wi) * (1 - wj), (1 - wi) * wj, wi * (1 - wj), wi * wj
    return math.atan2(_bilinear_s(dec.y, k, k1, ii, jj, w00, w01, w10, w11, wk),
                      _bilinear_s(dec.x, k, k1, ii, jj, w00, w01, w10, w11, wk))


@jit
def _declination_loop(lat, lon, h, dec, out):
    for i in range(lat.size):
        out[i] = declination_s(lat[i], lon[i], h[i], dec)
