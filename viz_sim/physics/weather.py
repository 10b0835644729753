"""Gridded weather (wind and temperature on pressure levels, ERA5/GFS style) at an aircraft's place.

A :class:`WeatherGrid` holds, on a regular latitude/longitude grid, at pressure levels and times:
the wind's east and north components (m/s) and the temperature's deviation from the ICAO standard
atmosphere at the level's pressure altitude (K). :func:`weather_s` interpolates them at one point:
linearly in time, linearly in log pressure (pressure altitude gives the pressure directly, Eq. A-1
of BADA 3: p does not depend on dT_ISA), bilinearly in latitude and longitude.

Why the deviation and not the temperature: the standard temperature is curved in log p (about
0.03 K between 300 and 250 hPa, a kink at the tropopause); interpolating the deviation keeps the
standard structure exact, so a field of ISA + c is c everywhere. The deviation at the aircraft is
its dT_ISA: the step's atmosphere, TAS/Mach, thrust and fuel take it as they take ``dt_isa_k``.

Outside the grid the nearest values are held and the point is reported as outside (the step counts
those aircraft-steps); below the lowest level (higher pressure) they are held without being counted
down to ``hold_below_pa`` beyond it (ERA5 and GFS stop at 1000 hPa, pressure altitude 364 ft).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from viz_sim.physics.atmosphere import pressure_altitude_of_s, pressure_s, std_temperature_s
from viz_sim.physics.jit import elementwise, jit
from viz_sim.units import DEG

RAD_TO_DEG = 1.0 / DEG

U, V, DT = range(3)  # the last axis of WeatherGrid.data: east wind, north wind (m/s), dT_ISA (K)


@dataclass(frozen=True)
class WeatherGrid:
    """Weather on a regular lat/lon grid (ascending) at pressure levels (ascending) and times.

    ``data[time, level, lat, lon, (U, V, DT)]``. Longitudes run east from ``lon0_deg`` (taken
    modulo 360, so a grid may cross the antimeridian). ``t_s``: seconds from the scenario's start.
    """

    t_s: np.ndarray  # (n_t,) ascending
    p_pa: np.ndarray  # (n_p,) ascending (the top level first)
    lat0_deg: float
    dlat_deg: float
    n_lat: int
    lon0_deg: float
    dlon_deg: float
    n_lon: int
    data: np.ndarray  # (n_t, n_p, n_lat, n_lon, 3) float64
    hold_below_pa: float = 0.0
    source: dict | None = None  # what the reader says of it: file, engine, coverage (summary.json)

    def table(self) -> WeatherTable:
        """The grid as the step takes it (the data flat: the step computes its offsets)."""
        n_t, n_p = self.data.shape[:2]
        s_i = 3 * self.n_lon
        s_k = s_i * self.n_lat
        s_t = s_k * n_p
        g = np.array([self.lat0_deg, 1.0 / self.dlat_deg, self.n_lat, self.lon0_deg, 1.0 / self.dlon_deg,
                      self.n_lon, math.log(self.p_pa[-1] + self.hold_below_pa), s_t if n_t > 1 else 0,
                      s_k if n_p > 1 else 0, s_i], float)
        return WeatherTable(g, np.ascontiguousarray(self.t_s, float), np.ascontiguousarray(np.log(self.p_pa)),
                            np.ascontiguousarray(self.data, float).reshape(-1))

    def at(self, lat_rad, lon_rad, h_m, t_s):
        """``(u, v, dt_isa, outside)`` at geodetic lat/lon (rad), pressure altitude h (m) and time
        (:func:`weather_s` over arrays)."""
        lat, lon, h, t = np.broadcast_arrays(*(np.asarray(a, dtype=float) for a in (lat_rad, lon_rad, h_m, t_s)))
        flat = [np.array(a, dtype=float).reshape(-1) for a in (lat, lon, h, t)]
        out = np.empty((4, flat[0].size))
        _weather_loop(*flat, self.table(), out)
        u, v, d, o = (x.reshape(lat.shape) for x in out)
        return u, v, d, o != 0.0

    @property
    def nbytes(self) -> int:
        return int(self.data.nbytes + self.t_s.nbytes + self.p_pa.nbytes)


class WeatherTable(NamedTuple):
    """A :class:`WeatherGrid` for compiled code: ``grid`` = (lat0, 1/dlat, n_lat, lon0, 1/dlon,
    n_lon, ln(p of the lowest level + hold), and the strides of a time, a level and a latitude in
    ``data``) in degrees and Pa; ``t`` the times (s), ``lnp`` the levels' ln p (ascending),
    ``data`` :attr:`WeatherGrid.data` flat."""

    grid: np.ndarray
    t: np.ndarray
    lnp: np.ndarray
    data: np.ndarray


def no_weather() -> WeatherTable:
    """The step's weather argument when the scenario has no weather file (never read)."""
    return WeatherTable(np.array([0.0, 1.0, 2.0, 0.0, 1.0, 2.0, 0.0, 0.0, 24.0, 6.0]), np.zeros(1), np.zeros(2),
                        np.zeros(2 * 2 * 2 * 3))


@jit(inline="always")
def bracket_s(x, xs):
    """``(k, w, outside)``: x lies between xs[k] and xs[k + 1] at weight w (clamped to [0, 1]
    outside, where ``outside`` is True); xs ascending."""
    n = xs.size
    if n == 1:
        return 0, 0.0, x != xs[0]
    if x <= xs[0]:
        return 0, 0.0, x < xs[0]
    if x >= xs[n - 1]:
        return n - 2, 1.0, x > xs[n - 1]
    lo, hi = 0, n - 1
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if xs[mid] <= x:
            lo = mid
        else:
            hi = mid
    return lo, (x - xs[lo]) / (xs[lo + 1] - xs[lo]), False


@jit(inline="always")
def _cell_s(f, n):
    """A fractional grid index, clamped: ``(index of the cell's first node, weight, outside)``."""
    if f <= 0.0:
        return 0, 0.0, f < 0.0
    if f >= n - 1:
        return n - 2, 1.0, f > n - 1
    i = int(f)
    return i, f - i, False


@jit(inline="always")
def level_s(lnp_axis, g, lnp):
    """``(k, w, outside)``: the levels k, k + 1 around ln p (the step keeps it while the
    altitude is unchanged), outside the levels but for the hold below the lowest."""
    k, w, _o = bracket_s(lnp, lnp_axis)
    return k, w, lnp < lnp_axis[0] or lnp > g[6]


#: the 16 nodes around a point (2 times x 2 levels x 2 latitudes x 2 longitudes) x (U, V, DT), in
#: that order: what :func:`gather_s` copies out of the grid and :func:`blend_s` weighs
N_NODES = 48


@jit(inline="always")
def cell_s(g, lat, lon):
    """``(ii, wi, jj, wj, outside)``: the lat/lon cell around geodetic lat/lon (rad) and the weights
    in it; the nearest edge held outside the grid (``outside`` True). Longitudes are taken modulo
    360 east of the grid's west edge."""
    n_lat, n_lon = int(g[2]), int(g[5])
    ii, wi, out_i = _cell_s((lat * RAD_TO_DEG - g[0]) * g[1], n_lat)
    x = lon * RAD_TO_DEG - g[3]
    x -= 360.0 * math.floor(x * (1.0 / 360.0))  # [0, 360)
    fj = x * g[4]
    out_j = False
    if fj > n_lon - 1:  # outside in longitude: hold the nearer edge (east of it, or west of the start)
        out_j = True
        fj = n_lon - 1.0 if fj - (n_lon - 1) < 360.0 * g[4] - fj else 0.0
    jj, wj, _o = _cell_s(fj, n_lon)
    return ii, wi, jj, wj, out_i or out_j


@jit(inline="always")
def gather_s(g, d, it, k, ii, jj, nodes):
    """Copy the 16 nodes around (time it, level k, cell ii, jj) out of the flat grid ``d`` into
    ``nodes`` (:data:`N_NODES` values)."""
    s_t, s_k, s_i = int(g[7]), int(g[8]), int(g[9])
    o = it * s_t + k * s_k + ii * s_i + jj * 3
    n = 0
    for a in range(2):
        for b in range(2):
            for c in range(2):
                base = o + a * s_t + b * s_k + c * s_i
                for m in range(6):  # (two longitudes x three quantities: contiguous in the grid)
                    nodes[n + m] = d[base + m]
                n += 6


@jit(inline="always")
def blend_s(nodes, wt, wk, wi, wj):
    """``(u, v, dt_isa)``: the 16 ``nodes`` of :func:`gather_s` weighted linearly in time (wt), in
    ln p (wk), in latitude (wi) and longitude (wj): each node by the product of its four weights."""
    u = v = d = 0.0
    n = 0
    for a in range(2):
        qa = wt if a else 1.0 - wt
        for b in range(2):
            qb = qa * (wk if b else 1.0 - wk)
            for c in range(2):
                qc = qb * (wi if c else 1.0 - wi)
                w0, w1 = qc * (1.0 - wj), qc * wj
                u += w0 * nodes[n] + w1 * nodes[n + 3]
                v += w0 * nodes[n + 1] + w1 * nodes[n + 4]
                d += w0 * nodes[n + 2] + w1 * nodes[n + 5]
                n += 6
    return u, v, d


@jit(inline="always")
def weather_s(g, d, lat, lon, it, wt, k, wk, nodes):
    """``(u, v, dt_isa, outside)`` at geodetic lat/lon (rad), between the times it, it + 1 at weight
    wt (:func:`bracket_s` of the time: the same for every aircraft of a step) and the levels k, k + 1
    at weight wk in ln p (:func:`level_s`): east and north wind (m/s) and the temperature's
    deviation from the standard atmosphere (K), linear in t, linear in ln p, bilinear in lat/lon;
    the nearest values held outside the lat/lon grid (``outside`` True). ``nodes``: room for
    :data:`N_NODES` values (:func:`gather_s`). The step does the same in its parts, gathering only
    when an aircraft's cell, levels or times change.

    ``g``, ``d``: the grid and data of a :class:`WeatherTable`, passed one by one (compiled code that
    takes an array out of a tuple for every aircraft pays its reference counting each time)."""
    ii, wi, jj, wj, out = cell_s(g, lat, lon)
    gather_s(g, d, it, k, ii, jj, nodes)
    u, v, dti = blend_s(nodes, wt, wk, wi, wj)
    return u, v, dti, out


@jit(nrt=True)  # (makes an array)
def _weather_loop(lat, lon, h, t, wx, out):
    g, t_axis, lnp_axis, data = wx.grid, wx.t, wx.lnp, wx.data
    nodes = np.empty(N_NODES)
    for i in range(lat.size):
        it, wt, out_t = bracket_s(t[i], t_axis)
        k, wk, out_p = level_s(lnp_axis, g, math.log(pressure_s(h[i])))
        u, v, d, o = weather_s(g, data, lat[i], lon[i], it, wt, k, wk, nodes)
        out[0, i], out[1, i], out[2, i], out[3, i] = u, v, d, 1.0 if (o or out_t or out_p) else 0.0


@jit
def std_temperature_at_pressure_s(p):
    """The standard atmosphere's temperature (K) at pressure p (Pa): what a level's deviation is
    taken from."""
    return std_temperature_s(pressure_altitude_of_s(p))


std_temperature_at_pressure = elementwise(std_temperature_at_pressure_s)
