"""Wake turbulence infringements on final: a follower in trail behind a leader on the same final
approach closer than the wake minimum of their (leader, follower) categories.

The geometry (ICAO Doc 4444 5.8 / 8.7.3.4, "directly behind ... at the same altitude or less than
300 m (1,000 ft) below"): both aircraft in the approach phase on the same runway (same
replication), the follower farther from the threshold along the final course than the leader, not
1,000 ft or more below it (anywhere above it counts: on a glide path the follower is above), and
their horizontal distance below the runway's wake minimum for the pair. On a runway spaced by time
(``spacing: time``, time-based separation) the minimum is a time: the follower infringes when its
time behind the leader at its ground speed, d / GS, is less than the time the distance minimum takes
in calm air at its airspeed, S / TAS; so the distance checked is S GS / TAS (shorter in a headwind,
longer in a tailwind), the same definition the arrival manager spaces such a runway by. A cell without a wake
minimum (0) never infringes; the minimum radar separation is not a wake minimum and is not checked
here (losses of separation are the monitor's).

One compiled pass a step (:func:`wake_pairs`): the along-track distance to go of every aircraft on
a final from the same ECEF ground points the separation monitor uses (the threshold's tangent
plane), their order by (replication, runway, distance to go), then each follower checked against
the aircraft ahead of it on its final within the largest minimum of the runway's table.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from viz_sim.physics.geodesy import ground_ecef
from viz_sim.physics.jit import elementwise, jit
from viz_sim.separation.search import _ID_BITS, TOL_M, pair_key_s

#: the follower may be at most this far below the leader (m): ICAO's 1,000 ft
WAKE_BELOW_M = 304.8
#: per-aircraft category columns: RECAT-EU then ICAO (``scheme`` of a runway indexes them)
SCHEME_COLUMN = {"recat_eu": 0, "icao": 1}


@njit(cache=True)
def _pairs_sorted(order, rep, rwy, to_go, h, x, y, z, cat, scheme, minimum_m, reach_m, below_m, ratio):
    """The infringing (leader, follower) pairs among ``order`` (aircraft indices sorted by
    replication, runway and distance to go): (leader, follower, d_h, d_v, required), m; each
    follower's minimum scaled by its ``ratio`` (GS / TAS on a runway spaced by time, else 1).
    Two passes, a count and then the pairs into arrays of that size (growing arrays inside the
    loop cost their reference counts on every pass through it: 15x slower)."""
    none_i, none_f = np.empty(0, np.int64), np.empty(0, np.float64)
    m = _scan(order, rep, rwy, to_go, h, x, y, z, cat, scheme, minimum_m, reach_m, below_m, ratio,
              none_i, none_i, none_f, none_f, none_f, False)
    lead, foll = np.empty(m, np.int64), np.empty(m, np.int64)
    dh, dv, req = np.empty(m, np.float64), np.empty(m, np.float64), np.empty(m, np.float64)
    _scan(order, rep, rwy, to_go, h, x, y, z, cat, scheme, minimum_m, reach_m, below_m, ratio,
          lead, foll, dh, dv, req, True)
    return lead, foll, dh, dv, req


@njit(cache=True)
def _scan(order, rep, rwy, to_go, h, x, y, z, cat, scheme, minimum_m, reach_m, below_m, ratio,
          lead, foll, dh, dv, req, write):
    """The number of infringing pairs of :func:`_pairs_sorted`; with ``write``, also the pairs
    into the given arrays (of that size)."""
    n = order.shape[0]
    m = 0
    for kf in range(1, n):
        f = order[kf]
        r = rwy[f]
        s = scheme[r]
        kl = kf - 1
        while kl >= 0:
            ld = order[kl]
            if rep[ld] != rep[f] or rwy[ld] != r or to_go[f] - to_go[ld] > reach_m[r] * ratio[f]:
                break
            kl -= 1
            if not to_go[f] > to_go[ld]:  # (side by side: neither is in trail)
                continue
            if h[ld] - h[f] >= below_m:
                continue
            need = minimum_m[r, cat[ld, s], cat[f, s]] * ratio[f]
            if need <= 0.0:
                continue
            d = np.sqrt((x[f] - x[ld]) ** 2 + (y[f] - y[ld]) ** 2 + (z[f] - z[ld]) ** 2)
            if d < need - TOL_M:
                if write:
                    lead[m], foll[m], dh[m], dv[m], req[m] = ld, f, d, abs(h[f] - h[ld]), need
                m += 1
    return m


@jit(inline="always")
def to_go_s(x, y, z, tx, ty, tz, ux, uy, uz):
    """Distance to go to the threshold along the final course (m, > 0 before it) of a ground ECEF
    point (x, y, z), in the threshold's tangent plane: minus its offset from the threshold
    (tx, ty, tz) projected on the course's unit vector (ux, uy, uz)."""
    return -((x - tx) * ux + (y - ty) * uy + (z - tz) * uz)


_to_go = elementwise(to_go_s)


def along_to_go(x, y, z, rwy, thr_xyz, course_xyz) -> np.ndarray:
    """:func:`to_go_s` of each aircraft (ground ECEF points ``x, y, z``) on its runway ``rwy``
    (>= 0; ``thr_xyz``, ``course_xyz``: (n_rwy, 3), :func:`runway_axes`)."""
    r = np.maximum(rwy, 0)
    t, u = thr_xyz[r], course_xyz[r]
    return _to_go(x, y, z, t[..., 0], t[..., 1], t[..., 2], u[..., 0], u[..., 1], u[..., 2])


def runway_axes(rwy_lat, rwy_lon, rwy_course_true):
    """(thr_xyz, course_xyz), each (n_rwy, 3): the thresholds' ground ECEF points and the final
    courses' unit vectors there, as :func:`along_to_go` takes them."""
    x, y, z, vx, vy, vz = ground_ecef(np.asarray(rwy_lat, float), np.asarray(rwy_lon, float),
                                      np.asarray(rwy_course_true, float), np.ones(np.size(rwy_lat)))
    return np.stack([x, y, z], axis=1).reshape(-1, 3), np.stack([vx, vy, vz], axis=1).reshape(-1, 3)


def wake_pairs(rep, rwy, on_final, x, y, z, h, cat, scheme, minimum_m, thr_xyz, course_xyz,
               below_m=WAKE_BELOW_M, ratio=None):
    """Wake infringements of one step, all arrays.

    ``rep``, ``rwy`` (runway index, -1 none), ``on_final`` (bool: flying, in the approach phase),
    ``x, y, z`` (ground ECEF points, m), ``h`` (m) and ``cat`` ((N, 2) category indices, RECAT-EU
    and ICAO) per aircraft; per runway: ``scheme`` (the column of ``cat``, -1: no wake check),
    ``minimum_m`` ((n_rwy, K, K) leader x follower wake minima, m, 0: none), ``thr_xyz`` and
    ``course_xyz`` ((n_rwy, 3): the threshold's ground ECEF point and the final course's unit
    vector there); ``ratio``: per aircraft, the factor of its minima (GS / TAS on a runway spaced
    by time; None: 1). Returns (leader, follower, d_h, d_v, required) of the infringing pairs."""
    ratio = np.ones(len(rwy)) if ratio is None else ratio
    c = np.ascontiguousarray  # (one compiled specialisation of the pass, whatever the layout given)
    return _wake_pass(c(rep, np.int64), c(rwy, np.int64), c(on_final, np.bool_), c(x, np.float64),
                      c(y, np.float64), c(z, np.float64), c(h, np.float64), c(cat, np.int64),
                      c(scheme, np.int64), c(minimum_m, np.float64), c(thr_xyz, np.float64),
                      c(course_xyz, np.float64), float(below_m), c(ratio, np.float64))


#: replications' finals holding at most this many aircraft are put in order by insertion (else merge sort)
_SMALL = 16


@njit(cache=True)
def _wake_pass(rep, rwy, on_final, x, y, z, h, cat, scheme, minimum_m, thr_xyz, course_xyz, below_m, ratio):
    """:func:`wake_pairs` in one compiled pass: the aircraft on a checked final, their distance to
    go (:func:`to_go_s`), their order by (replication, runway, distance to go) as a
    stable sort gives it (``np.lexsort``'s; by insertion within each replication's few, when the
    replications come in index order as the fleet builder lays them out), then the pairs."""
    n_all = rwy.shape[0]
    idx = np.empty(n_all, np.int64)
    n = 0
    for i in range(n_all):
        if on_final[i] and rwy[i] >= 0 and scheme[rwy[i]] >= 0:
            idx[n] = i
            n += 1
    if n < 2:  # (no pair on any final: most steps before the first arrivals)
        none_i, none_f = np.empty(0, np.int64), np.empty(0, np.float64)
        return none_i, none_i.copy(), none_f, none_f.copy(), none_f.copy()
    to_go = np.zeros(n_all)
    rising = True
    for k in range(n):
        i = idx[k]
        r = rwy[i]
        to_go[i] = to_go_s(x[i], y[i], z[i], thr_xyz[r, 0], thr_xyz[r, 1], thr_xyz[r, 2], course_xyz[r, 0],
                           course_xyz[r, 1], course_xyz[r, 2])
        if k > 0 and rep[i] < rep[idx[k - 1]]:
            rising = False
    order = idx[:n].copy()
    if rising:  # replications in order: each one's few sorted by insertion, stably
        g0 = 0
        while g0 < n:
            g1 = g0 + 1
            while g1 < n and rep[order[g1]] == rep[order[g0]]:
                g1 += 1
            if g1 - g0 <= _SMALL:
                for k in range(g0 + 1, g1):
                    v = order[k]
                    q = k - 1
                    while q >= g0 and _before(v, order[q], rep, rwy, to_go):
                        order[q + 1] = order[q]
                        q -= 1
                    order[q + 1] = v
            else:
                _merge_sort(order, g0, g1, rep, rwy, to_go)
            g0 = g1
    else:
        _merge_sort(order, 0, n, rep, rwy, to_go)
    n_rwy = minimum_m.shape[0]
    reach = np.zeros(n_rwy)
    for r in range(n_rwy):
        reach[r] = minimum_m[r].max() if minimum_m[r].size else 0.0
    return _pairs_sorted(order, rep, rwy, to_go, h, x, y, z, cat, scheme, minimum_m, reach, below_m, ratio)


@njit(cache=True)
def _wake_of_state(rec, active, approach, time_based, rep, x, y, z, h, cat, scheme, minimum_m, thr_xyz,
                   course_xyz, below_m):
    """:func:`_wake_pass` of a state's records ``rec`` (:data:`viz_sim.sim.state.STATE_DTYPE`) and
    its ``active`` flags: the aircraft on a final (flying, in phase ``approach``), their runways and
    ratios (GS / TAS on a runway spaced by time, ``time_based``; else 1) gathered in the same call,
    so a step pays one dispatch and no numpy passes over the records' strided fields."""
    n = rec.shape[0]
    on_final = np.zeros(n, np.bool_)
    rwy = np.full(n, -1, np.int64)  # (the pass reads the runways of the aircraft on a final only)
    ratio = np.ones(n)
    for i in range(n):
        if active[i] and rec[i].phase == approach:  # (only flying aircraft's records read: most slots idle)
            r = rec[i].rwy
            rwy[i] = r
            on_final[i] = True
            if r >= 0 and time_based[r] and rec[i].tas > 0.0:
                ratio[i] = rec[i].gs / rec[i].tas
    return _wake_pass(rep, rwy, on_final, x, y, z, h, cat, scheme, minimum_m, thr_xyz, course_xyz, below_m, ratio)


@njit(cache=True)
def _unseen(known, ids, lead, foll):
    """The wake pairs (indices ``lead``, ``foll`` into ``ids``): their keys (min id << 31 | max id),
    their leaders' and followers' ids, and which keys are not in the sorted ``known``."""
    m = lead.size
    key = np.empty(m, np.int64)
    lead_id = np.empty(m, np.int64)
    foll_id = np.empty(m, np.int64)
    new = np.zeros(m, np.bool_)
    for q in range(m):
        a, b = ids[lead[q]], ids[foll[q]]
        lead_id[q], foll_id[q] = a, b
        k = pair_key_s(a, b)
        key[q] = k
        pos = np.searchsorted(known, k)
        new[q] = pos == known.size or known[pos] != k
    return key, lead_id, foll_id, new


@njit(cache=True)
def _merged(k0, lead0, foll0, req0, key, lead, foll, req, new):
    """The kept pairs (sorted by key ``k0``, with their leaders, followers and minima) and the pairs
    ``new`` marks (keys not in ``k0``), merged in key order; a key new more than once is taken at its
    first place."""
    sel = np.flatnonzero(new)
    o = sel[np.argsort(key[sel], kind="mergesort")]  # (stable: the first of equal keys first)
    m = 0
    for q in range(o.size):  # (keep the first of each key)
        if q == 0 or key[o[q]] != key[o[q - 1]]:
            o[m] = o[q]
            m += 1
    n = k0.size + m
    k, ld, fl, rq = np.empty(n, np.int64), np.empty(n, np.int64), np.empty(n, np.int64), np.empty(n)
    a = b = 0
    for p in range(n):
        if b == m or (a < k0.size and k0[a] < key[o[b]]):
            k[p], ld[p], fl[p], rq[p] = k0[a], lead0[a], foll0[a], req0[a]
            a += 1
        else:
            c = o[b]
            k[p], ld[p], fl[p], rq[p] = key[c], lead[c], foll[c], req[c]
            b += 1
    return k, ld, fl, rq


@njit(cache=True, inline="always")
def _before(a, b, rep, rwy, to_go):
    """Whether aircraft a comes before b by (replication, runway, distance to go, index): the order
    a stable sort of increasing indices gives (``np.lexsort``'s)."""
    if rep[a] != rep[b]:
        return rep[a] < rep[b]
    if rwy[a] != rwy[b]:
        return rwy[a] < rwy[b]
    if to_go[a] != to_go[b]:
        return to_go[a] < to_go[b]
    return a < b


@njit(cache=True)
def _merge_sort(order, g0, g1, rep, rwy, to_go):
    """``order[g0:g1]`` sorted in place by :func:`_before` (bottom-up merges)."""
    m = g1 - g0
    src = order[g0:g1].copy()
    dst = np.empty(m, np.int64)
    w = 1
    while w < m:
        for lo in range(0, m, 2 * w):
            mid, hi = min(lo + w, m), min(lo + 2 * w, m)
            i, j, k = lo, mid, lo
            while i < mid and j < hi:
                if _before(src[j], src[i], rep, rwy, to_go):
                    dst[k] = src[j]
                    j += 1
                else:
                    dst[k] = src[i]
                    i += 1
                k += 1
            while i < mid:
                dst[k] = src[i]
                i += 1
                k += 1
            while j < hi:
                dst[k] = src[j]
                j += 1
                k += 1
        src, dst = dst, src
        w *= 2
    order[g0:g1] = src


class WakeCheck:
    """The wake check of a fleet: per-aircraft categories and the runways' minima (see
    :func:`wake_pairs`), called by the separation monitor each step; it remembers each pair's
    leader, follower and required minimum so its events can name them (:meth:`label`)."""

    def __init__(self, cat, scheme, minimum_m, rwy_lat, rwy_lon, rwy_course_true, approach_phase: int,
                 time_based=None):
        """``time_based``: per runway, whether it is spaced by time (its minima as times, see the
        module's docstring); None: none is."""
        self.cat = np.ascontiguousarray(cat, np.int64)
        self.time_based = np.zeros(len(np.atleast_1d(scheme)), bool) if time_based is None else \
            np.asarray(time_based, bool)
        # (contiguous, as the compiled pass takes them every step: no copies then)
        self.scheme = np.ascontiguousarray(scheme, np.int64)
        self.minimum_m = np.ascontiguousarray(minimum_m, np.float64)
        self.thr_xyz, self.course_xyz = (np.ascontiguousarray(a) for a in runway_axes(rwy_lat, rwy_lon,
                                                                                      rwy_course_true))
        self.approach = int(approach_phase)
        self._key = np.zeros(0, np.int64)  # sorted pair keys (min id << 31 | max id) seen so far
        self._lead = np.zeros(0, np.int64)  # their leader's and follower's ids, required minimum (m)
        self._foll = np.zeros(0, np.int64)
        self._req = np.zeros(0)

    @property
    def enabled(self) -> bool:
        return bool((self.scheme >= 0).any())

    def pairs(self, state, x, y, z, h, active, rep, ids):
        """The infringing pairs of ``state`` as indices (leader, follower, d_h, d_v, required)."""
        c = np.ascontiguousarray  # (no copies for the monitor's arrays; one specialisation)
        out = _wake_of_state(state.records(), c(active, np.bool_), self.approach, self.time_based, c(rep, np.int64),
                             c(x, np.float64), c(y, np.float64), c(z, np.float64), c(h, np.float64), self.cat,
                             self.scheme, self.minimum_m, self.thr_xyz, self.course_xyz, WAKE_BELOW_M)
        if out[0].size:
            self._remember(*_unseen(self._key, c(ids, np.int64), out[0], out[1]), out[4])
        return out

    def _remember(self, key, lead, foll, new, req):
        """Keep the pairs ``new`` marks (their keys not kept yet: :func:`_unseen`), each once."""
        if new.any():  # (a pair is new at its first step only; in a Monte Carlo chunk, most steps)
            self._key, self._lead, self._foll, self._req = _merged(self._key, self._lead, self._foll, self._req,
                                                                   key, lead, foll, req, new)

    def label(self, events) -> None:
        """Write leader (``a``), follower (``b``) and the required minimum (``required_m``) into
        the ``wake`` events of ``events`` (in place), as first seen for each pair."""
        w = np.flatnonzero(events["kind"] == "wake")
        if not w.size:
            return
        key = (events["a"][w] << _ID_BITS) | events["b"][w]
        pos = np.searchsorted(self._key, key)
        events["a"][w] = self._lead[pos]
        events["b"][w] = self._foll[pos]
        events["required_m"][w] = self._req[pos]
