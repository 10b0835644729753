"""Verlet pair lists: the candidate pairs of a separation check, kept from step to step.

A fresh pair search (:func:`viz_sim.separation.search.pairs_within`) hashes every aircraft and sweeps the
neighbour cells; between two steps the aircraft move a few hundred metres, so the same candidates
serve many steps. A list built with reach ``R + skin`` holds every pair that is closer than ``R``
*now*, as long as no aircraft has moved more than ``skin / 2`` since the build (triangle inequality:
``d_now >= d_build - |move_i| - |move_j|``, for the ECEF chord as for the altitude difference). It is
rebuilt as soon as that fails, so the pairs found are exactly those of a fresh search at every step
(the neighbour list of molecular dynamics; Verlet 1967). An aircraft that becomes active (a spawn:
in an arrival stream or a Monte Carlo batch, one somewhere nearly every step) joins the build with
its position now as its reference and its pairs with every aircraft within the list's reach of their
references, which keeps the same guarantee without a rebuild.

The monitor keeps one for the losses of separation and the closest-approach tracking (reach three
horizontal minima and one vertical minimum). The predicted-conflict probe does not use one: its reach
(``h + 2 v_max T``, some 70 km, and a vertical reach set by the fastest climber) makes the list long
and a single vertical-rate change anywhere forces a rebuild; measured, that was slower than a fresh
search every probe.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from viz_sim.physics.jit import on_one_core
from viz_sim.separation import search as sep
from viz_sim.separation.search import _EMPTY_F, _EMPTY_I, TOL_M

#: rounding allowance (m) on the displacement test
_EPS_M = 1e-3
#: pairs per parallel chunk of a list evaluation
_CHUNK = 4096
#: aircraft that appeared since the build are added to the list (each checked against every
#: aircraft) while that is at most this many checks; more, and the list is rebuilt
APPEAR_CHECKS = 2_000_000
#: a list of up to this many pairs is tested on one core (_near_serial), a longer one on all
SERIAL_PAIRS = _CHUNK


@njit(cache=True)
def _appeared(x, y, z, alt, xb, yb, zb, altb, active, active_b, lim_h2, lim_v):
    """The aircraft that became active since the build (sorted), or ``[-1]`` if one of the others
    moved more than the limits (the list must then be rebuilt)."""
    n = 0
    for k in range(x.shape[0]):
        if active[k]:
            if not active_b[k]:
                n += 1
                continue
            dx, dy, dz = x[k] - xb[k], y[k] - yb[k], z[k] - zb[k]
            if dx * dx + dy * dy + dz * dz > lim_h2 or abs(alt[k] - altb[k]) > lim_v:
                return np.full(1, -1, np.int64)
    out = np.empty(n, np.int64)
    m = 0
    for k in range(x.shape[0]):
        if active[k] and not active_b[k]:
            out[m] = k
            m += 1
    return out


@njit(cache=True)
def _add_appeared(new, x, y, z, alt, rep, xb, yb, zb, altb, active_b, reach_h2, reach_v):
    """Take the aircraft ``new`` into the list's build (their reference positions: now) and return
    their candidate pairs (i, j): each with every aircraft of its replication in the build within
    the list's reaches of the references, so that the list holds what a build now would need
    (the triangle inequality then holds from each aircraft's own reference, as for the others)."""
    for k in new:
        xb[k], yb[k], zb[k], altb[k], active_b[k] = x[k], y[k], z[k], alt[k], True
    cap = 16
    oi = np.empty(cap, np.int64)
    oj = np.empty(cap, np.int64)
    m = 0
    for q in range(new.shape[0]):
        k = new[q]
        for j in range(x.shape[0]):
            if j == k or not active_b[j] or rep[j] != rep[k]:
                continue
            if j < k and _is_in(new, q, j):  # (a pair of two new ones: taken once, from the later)
                continue
            if abs(altb[j] - altb[k]) > reach_v:
                continue
            dx, dy, dz = xb[j] - xb[k], yb[j] - yb[k], zb[j] - zb[k]
            if dx * dx + dy * dy + dz * dz > reach_h2:
                continue
            if m == cap:
                cap *= 2
                oi2, oj2 = np.empty(cap, np.int64), np.empty(cap, np.int64)
                oi2[:m], oj2[:m] = oi[:m], oj[:m]
                oi, oj = oi2, oj2
            oi[m], oj[m] = k, j
            m += 1
    return oi[:m], oj[:m]


@njit(cache=True)
def _is_in(new, q, j):
    """Whether j is one of new[:q] (sorted)."""
    lo, hi = 0, q
    while lo < hi:
        mid = (lo + hi) // 2
        if new[mid] < j:
            lo = mid + 1
        else:
            hi = mid
    return lo < q and new[lo] == j


@njit(cache=True, inline="always")
def _near_rows(k0, k1, ci, cj, x, y, z, alt, active, h2, v, oi, oj, od2, odv):
    """Listed pairs k0 <= k < k1 closer than sqrt(h2) and v now (both active), written from k0 on
    into (oi, oj, od2, odv); returns how many."""
    c = k0
    for k in range(k0, k1):
        a, b = ci[k], cj[k]
        if not (active[a] and active[b]):
            continue
        dv = abs(alt[b] - alt[a])
        if dv >= v:
            continue
        dx, dy, dz = x[b] - x[a], y[b] - y[a], z[b] - z[a]
        d2 = dx * dx + dy * dy + dz * dz
        if d2 >= h2:
            continue
        oi[c], oj[c], od2[c], odv[c] = a, b, d2, dv
        c += 1
    return c - k0


@njit(cache=True, parallel=True)
def _near(ci, cj, x, y, z, alt, active, h2, v):
    """The listed pairs closer than sqrt(h2) and v now (both active): (i, j, d^2, dv); chunks of
    the list on the cores."""
    m = ci.shape[0]
    n_chunk = (m + _CHUNK - 1) // _CHUNK
    oi = np.empty(m, dtype=np.int64)
    oj = np.empty(m, dtype=np.int64)
    od2 = np.empty(m, dtype=np.float64)
    odv = np.empty(m, dtype=np.float64)
    cnt = np.zeros(n_chunk, dtype=np.int64)
    for r in prange(n_chunk):
        cnt[r] = _near_rows(r * _CHUNK, min(r * _CHUNK + _CHUNK, m), ci, cj, x, y, z, alt, active, h2, v,
                            oi, oj, od2, odv)
    k = _kept(cnt, m)
    return oi[k], oj[k], od2[k], odv[k]


@njit(cache=True)
def _near_serial(ci, cj, x, y, z, alt, active, h2, v):
    """:func:`_near` on one core, for a list of one chunk or less (a parallel region's launch, with
    the cores busy, costs more than the few pairs' test)."""
    m = ci.shape[0]
    oi = np.empty(m, dtype=np.int64)
    oj = np.empty(m, dtype=np.int64)
    od2 = np.empty(m, dtype=np.float64)
    odv = np.empty(m, dtype=np.float64)
    c = _near_rows(0, m, ci, cj, x, y, z, alt, active, h2, v, oi, oj, od2, odv)
    return oi[:c], oj[:c], od2[:c], odv[:c]


@njit(cache=True)
def _kept(cnt, m):
    """Positions of the entries the chunks kept: chunk r wrote cnt[r] entries from r * _CHUNK on."""
    out = np.empty(cnt.sum(), dtype=np.int64)
    p = 0
    for r in range(cnt.shape[0]):
        for k in range(r * _CHUNK, r * _CHUNK + cnt[r]):
            out[p] = k
            p += 1
    return out


class PairList:
    """Pairs within ``reach_h`` (ECEF chord) and ``reach_v`` (altitude), by a list kept between calls.

    :meth:`near` returns exactly what :func:`viz_sim.separation.search.pairs_within` would for the same
    reaches (the tests hold the two together), at the cost of one pass over the aircraft and one over
    the list on most steps. ``builds`` counts the (re)builds.
    """

    def __init__(self, reach_h_m: float, reach_v_m: float, skin_h_m: float, skin_v_m: float):
        if not (reach_h_m > 0 and reach_v_m > 0 and skin_h_m > 0 and skin_v_m > 0):
            raise ValueError("reaches and skins must be positive")
        self.reach_h, self.reach_v = float(reach_h_m), float(reach_v_m)
        self.skin_h, self.skin_v = float(skin_h_m), float(skin_v_m)
        self.builds = 0
        self.adds = 0  # (aircraft that appeared, added to the list without a rebuild)
        self._list = None
        self._cache = {}

    def _limits(self):
        half_h = max(0.5 * self.skin_h - _EPS_M, 0.0)
        half_v = max(0.5 * self.skin_v - _EPS_M, 0.0)
        return half_h * half_h, half_v

    def candidates(self, x, y, z, alt, rep, active):
        """The current candidate pairs ``(i, j)``, rebuilt if stale. Arrays as :meth:`near` passes
        them (contiguous float64, bool)."""
        lst = self._list
        if lst is not None and x.shape == lst[2].shape:
            lim_h2, lim_v = self._limits()
            new = _appeared(x, y, z, alt, *lst[2:6], active, lst[6], lim_h2, lim_v)
            if new.size == 0:
                return lst[0], lst[1]
            if new[0] >= 0 and new.size * x.size <= APPEAR_CHECKS:  # (spawns: added, not rebuilt)
                ai, aj = _add_appeared(new, x, y, z, alt, np.ascontiguousarray(rep, np.int64), *lst[2:7],
                                       (self.reach_h + self.skin_h) ** 2, self.reach_v + self.skin_v)
                self._list = (np.concatenate((lst[0], ai)), np.concatenate((lst[1], aj)), *lst[2:])
                self.adds += 1
                return self._list[0], self._list[1]
        ci, cj, _d2, _dv = sep.pairs_within(x, y, z, alt, rep, active, self.reach_h + self.skin_h,
                                            self.reach_v + self.skin_v, cache=self._cache)
        self._list = (np.ascontiguousarray(ci), np.ascontiguousarray(cj), x.copy(), y.copy(), z.copy(),
                      alt.copy(), active.copy())
        self.builds += 1
        return self._list[0], self._list[1]

    def near(self, x, y, z, alt, rep, active):
        """Pairs closer than the reaches now: ``(i, j, d_h^2, d_v)``, unordered, as
        :func:`viz_sim.separation.search.pairs_within` (thresholds less ``TOL_M``)."""
        x, y, z, alt = (np.ascontiguousarray(c, dtype=np.float64) for c in (x, y, z, alt))
        active = np.ascontiguousarray(active, dtype=np.bool_)
        ci, cj = self.candidates(x, y, z, alt, rep, active)
        if ci.size == 0:
            return _EMPTY_I, _EMPTY_I, _EMPTY_F, _EMPTY_F
        h, v = self.reach_h - TOL_M, self.reach_v - TOL_M
        if ci.size <= SERIAL_PAIRS or on_one_core():
            return _near_serial(ci, cj, x, y, z, alt, active, h * h, v)
        return _near(ci, cj, x, y, z, alt, active, h * h, v)
