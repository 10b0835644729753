"""Losses of separation, predicted conflicts and the events they make, for a whole Monte Carlo batch.

All replications of a batch live in one flat array of aircraft; ``rep`` says which replication each
aircraft belongs to, and aircraft interact only within their own replication. Only ``active``
aircraft (spawned and not yet landed) take part.

Geometry. ``x, y, z`` are the ECEF coordinates (m) of each aircraft's *ground* position (on the
ellipsoid, h = 0) and ``alt`` its pressure altitude (m). The horizontal distance of two aircraft is
the chord between their ground positions, which over 5-100 NM equals the arc length to better than
1e-6 relative; the vertical distance is ``|alt_i - alt_j|``. Both comparisons are strict (``<``),
and each threshold is reduced by :data:`TOL_M` (1 micrometre) so that aircraft exactly one
separation minimum apart -- two flight levels 1,000 ft apart, say, whose altitudes
``FL * 100 * FT`` differ by 304.79999999999995 m after rounding -- are not counted.

Pair search. Uniform spatial hashing on the ECEF coordinates: integer cell indices
``floor(x / cell)`` (and y, z) are combined with the replication into one int64 key per aircraft,
the aircraft are sorted by key, and each aircraft is compared only with the aircraft of its own cell
and of the 13 "forward" neighbour cells (the other 13 of the 26 neighbours see it as their forward
neighbour), so each candidate pair is examined once. Cost O(N log N) for bounded density, never an
N x N matrix. The inner loops run in numba (``@njit(cache=True)``); ``backend="numpy"`` runs a
vectorised numpy implementation of the same algorithm instead (same results, slower; the tests hold
both to a brute-force search).

* :func:`losses` -- pairs currently closer than both minima (cell size = ``h_sep_m``).
* :func:`predicted` -- pairs whose straight-line extrapolation violates both minima simultaneously
  within ``[0, lookahead_s]`` (hashed by the middles of the paths, cell size =
  ``h_sep_m + v_max lookahead_s``).
* :class:`EventTracker` -- turns each step's pairs into events (start, end, minimum distances).

Run ``python -m viz_sim.separation.search`` for a timing benchmark.
"""

from __future__ import annotations

import numpy as np
from numba import get_num_threads, njit, prange

from viz_sim.physics.jit import for_cores, on_one_core

#: Tolerance (m) subtracted from both separation minima before the strict comparison.
TOL_M = 1e-6

#: Pair-key packing of :class:`EventTracker`: ``key = min_id << 31 | max_id``; ids must be < 2**31.
_ID_BITS = 31

_EMPTY_I = np.empty(0, dtype=np.int64)
_EMPTY_F = np.empty(0, dtype=np.float64)


# ----------------------------------------------------------------------------------------------
# Spatial hashing
# ----------------------------------------------------------------------------------------------


def _frame(x, y, z, alt, active, alt_scale):
    """Hash coordinates ``(e, n, alt * alt_scale)``: the ECEF ground positions projected
    orthographically on the tangent plane at the active aircraft's mean position, and the altitude
    scaled so that one vertical reach spans one cell.

    The projection drops one component of each difference vector, so it never lengthens a distance:
    two aircraft within a chord ``d`` are within ``d`` in ``(e, n)`` too, and every pair the search
    must find still lies in neighbouring cells, wherever on the globe the aircraft are (far from the
    mean position cells only hold more aircraft). Hashing the altitude instead of the third ECEF
    axis lets the vertical minimum prune pairs before any distance is computed.
    """
    act = np.flatnonzero(active)
    if act.size == 0:
        return x, y, z
    cx, cy, cz = float(np.mean(x[act])), float(np.mean(y[act])), float(np.mean(z[act]))
    lon0 = np.arctan2(cy, cx)
    lat0 = np.arctan2(cz, np.hypot(cx, cy))
    sl, cl, sp, cp = np.sin(lon0), np.cos(lon0), np.sin(lat0), np.cos(lat0)
    e = -sl * x + cl * y
    n = -sp * cl * x - sp * sl * y + cp * z
    return e, n, np.asarray(alt, dtype=np.float64) * alt_scale


@njit(cache=True)
def _frame_nb(x, y, z, alt, active, alt_scale):
    """:func:`_frame` in two passes over the aircraft (the numpy one makes a dozen), for the active
    ones: the others' entries are left unset (the hash reads only the active aircraft's)."""
    n = x.shape[0]
    cx = cy = cz = 0.0
    m = 0
    for k in range(n):
        if active[k]:
            cx += x[k]
            cy += y[k]
            cz += z[k]
            m += 1
    if m == 0:
        return x, y, z
    cx, cy, cz = cx / m, cy / m, cz / m
    lon0 = np.arctan2(cy, cx)
    lat0 = np.arctan2(cz, np.hypot(cx, cy))
    sl, cl, sp, cp = np.sin(lon0), np.cos(lon0), np.sin(lat0), np.cos(lat0)
    e = np.empty(n)
    nn = np.empty(n)
    a = np.empty(n)
    for k in range(n):
        if not active[k]:
            continue
        e[k] = -sl * x[k] + cl * y[k]
        nn[k] = -sp * cl * x[k] - sp * sl * y[k] + cp * z[k]
        a[k] = alt[k] * alt_scale
    return e, nn, a


@njit(cache=True)
def _gather_probe(idx, x, y, z, vx, vy, vz, alt, vv):
    """The probe's eight columns in key order, in one pass."""
    m = idx.shape[0]
    out = np.empty((8, m))
    for k in range(m):
        i = idx[k]
        out[0, k], out[1, k], out[2, k], out[3, k] = x[i], y[i], z[i], vx[i]
        out[4, k], out[5, k], out[6, k], out[7, k] = vy[i], vz[i], alt[i], vv[i]
    return out[0], out[1], out[2], out[3], out[4], out[5], out[6], out[7]


def _check_cell(cell):
    if not cell > 0 or not np.isfinite(cell):
        raise ValueError(f"cell size must be positive and finite, got {cell}")


def _hash(x, y, z, rep, active, cell):
    """Sort the active aircraft by spatial-hash key (the numpy backend's; the compiled one is
    :func:`_hash_resumed`).

    Returns ``(idx, keys, nz, nyz)``: ``idx`` the original indices of the active aircraft in key
    order, ``keys`` their sorted int64 keys, and the key strides of one y and one x cell. Cell
    indices are offset by one inside a padded box, so ``key + dx * nyz + dy * nz + dz`` is the key
    of the neighbour cell (dx, dy, dz) in {-1, 0, 1}^3 and never aliases another cell or replication.
    Any key order gives the same pairs (the order within a cell is irrelevant: outputs are sorted by
    (i, j)).
    """
    _check_cell(cell)
    idx = np.flatnonzero(active)
    if idx.size == 0:
        return idx, _EMPTY_I, 1, 1
    x, y, z = (np.asarray(c, dtype=np.float64) for c in (x, y, z))
    keys, nz, nyz = _hash_keys_numpy(x, y, z, np.asarray(rep, dtype=np.int64), idx, 1.0 / cell)
    order = np.argsort(keys)
    return idx[order], keys[order], nz, nyz


def _key_space_check(nrep, nx, ny, nz):
    if float(nrep) * nx * ny * nz >= 2.0**62:
        raise ValueError("spatial-hash key space exceeds int64; use a larger cell or fewer replications")


def _hash_keys_numpy(x, y, z, rep, idx, inv):
    """The unsorted keys of the aircraft ``idx`` and the strides (nz, nyz): see :func:`_hash`."""
    c = np.empty((3, idx.size), dtype=np.int64)
    for k, coord in enumerate((x, y, z)):
        v = coord[idx]
        if not np.all(np.isfinite(v)):
            raise ValueError("non-finite position of an active aircraft")
        c[k] = np.floor(v * inv)
    lo = c.min(axis=1)
    span = c.max(axis=1) - lo + 3  # one padding cell on each side
    r = rep[idx]
    r0 = r.min()
    nrep = int(r.max() - r0) + 1
    nx, ny, nz = (int(s) for s in span)
    _key_space_check(nrep, nx, ny, nz)
    keys = (((r - r0) * nx + (c[0] - lo[0] + 1)) * ny + (c[1] - lo[1] + 1)) * nz + (c[2] - lo[2] + 1)
    return keys, nz, ny * nz


@njit(cache=True)
def _hash_keys(x, y, z, rep, idx, inv):
    """:func:`_hash_keys_numpy` in two passes over the aircraft instead of ~15 numpy passes."""
    m = idx.shape[0]
    c = np.empty((m, 3), dtype=np.int64)
    lo = np.empty(3, dtype=np.int64)
    hi = np.empty(3, dtype=np.int64)
    r0 = r1 = rep[idx[0]]
    for k in range(m):
        i = idx[k]
        for d, v in enumerate((x[i], y[i], z[i])):
            if not np.isfinite(v):
                raise ValueError("non-finite position of an active aircraft")
            cd = np.int64(np.floor(v * inv))
            c[k, d] = cd
            if k == 0 or cd < lo[d]:
                lo[d] = cd
            if k == 0 or cd > hi[d]:
                hi[d] = cd
        r0 = min(r0, rep[i])
        r1 = max(r1, rep[i])
    nx, ny, nz = hi[0] - lo[0] + 3, hi[1] - lo[1] + 3, hi[2] - lo[2] + 3  # one padding cell each side
    if float(r1 - r0 + 1) * nx * ny * nz >= 2.0**62:
        raise ValueError("spatial-hash key space exceeds int64; use a larger cell or fewer replications")
    keys = np.empty(m, dtype=np.int64)
    for k in range(m):
        keys[k] = (((rep[idx[k]] - r0) * nx + (c[k, 0] - lo[0] + 1)) * ny
                   + (c[k, 1] - lo[1] + 1)) * nz + (c[k, 2] - lo[2] + 1)
    return keys, nz, ny * nz


def _forward_offsets(nz, nyz):
    """Key ranges ``[k + lo, k + hi]`` of the 13 forward neighbour cells, as 4 contiguous runs.

    (0, 0, +1) is handled with the own cell; (0, +1, -1..1) and (+1, -1..1, -1..1) are runs of three
    consecutive keys each.
    """
    base = [nz, nyz - nz, nyz, nyz + nz]
    return np.array([[b - 1, b + 1] for b in base], dtype=np.int64)


@njit(cache=True, inline="always")
def _adv(ks, p, bound):
    """The first position >= p whose (sorted) key is >= bound."""
    n = ks.shape[0]
    while p < n and ks[p] < bound:
        p += 1
    return p


@njit(cache=True, inline="always")
def _next_runs(ks, k, offs, runs):
    """Candidate ranges of the cell with key ``k``, by a linear merge (no binary search).

    ``runs`` are the ranges of the previous cell (or lower bounds): ``(e0, s1, e1, .., s4, e4)``.
    An aircraft of the cell at position ``a`` must be compared with positions ``a + 1 : e0`` (rest
    of the own cell and cell (0, 0, +1)) and ``s_r : e_r`` for the four forward runs. Keys grow with
    the cell, so every boundary only moves forward: O(N) over all cells.
    """
    e0, s1, e1, s2, e2, s3, e3, s4, e4 = runs
    e0 = _adv(ks, e0, k + 2)
    s1 = _adv(ks, s1, k + offs[0, 0])
    e1 = _adv(ks, max(e1, s1), k + offs[0, 1] + 1)
    s2 = _adv(ks, s2, k + offs[1, 0])
    e2 = _adv(ks, max(e2, s2), k + offs[1, 1] + 1)
    s3 = _adv(ks, s3, k + offs[2, 0])
    e3 = _adv(ks, max(e3, s3), k + offs[2, 1] + 1)
    s4 = _adv(ks, s4, k + offs[3, 0])
    e4 = _adv(ks, max(e4, s4), k + offs[3, 1] + 1)
    return e0, s1, e1, s2, e2, s3, e3, s4, e4


@njit(cache=True, inline="always")
def _cell_runs(ks, p, offs, cs, runs):
    """The cell that starts at position ``p`` and its candidate ranges: ``(q, runs)``, the cell
    being ``p:q`` and ``runs`` as :func:`_next_runs` gives them, from the table ``cs`` of each key's
    first position (:func:`_cell_starts`) when it is not empty, else by :func:`_next_runs` from the
    previous cell's ``runs``. The same positions either way."""
    k = ks[p]
    if cs.shape[0] == 0:
        return _adv(ks, p, k + 1), _next_runs(ks, k, offs, runs)
    c = k - ks[0]
    return cs[c + 1], (cs[c + 2], cs[c + offs[0, 0]], cs[c + offs[0, 1] + 1], cs[c + offs[1, 0]],
                       cs[c + offs[1, 1] + 1], cs[c + offs[2, 0]], cs[c + offs[2, 1] + 1], cs[c + offs[3, 0]],
                       cs[c + offs[3, 1] + 1])


#: the cells' table of :func:`_cell_starts` is built when it has at most this many entries per aircraft
CELL_TABLE_PER_AIRCRAFT = 16


@njit(cache=True)
def _cell_starts(ks, offs, max_size):
    """For sorted keys ``ks``, the first position whose key is at least ``ks[0] + e``, for every
    ``e`` from 0 to the last key a cell's neighbour runs name (:func:`_next_runs`): the runs' ends
    then come from the table, not from nine pointers advanced cell by cell (on a probe of the
    10,000-aircraft bench fleet, some 8,200 cells, the kernel took 556-651 us instead of 876-1,035).
    Empty when the table would hold more than ``max_size`` entries (sparse keys, as a Monte Carlo
    chunk's replications make them; :data:`CELL_TABLE_PER_AIRCRAFT`), or there are no keys."""
    n = ks.shape[0]
    if n == 0:
        return np.empty(0, np.int64)
    size = ks[n - 1] - ks[0] + offs[3, 1] + 3
    if size > max_size:
        return np.empty(0, np.int64)
    cs = np.full(size, n, np.int64)
    k0 = ks[0]
    for p in range(n - 1, -1, -1):
        cs[ks[p] - k0] = p
    for e in range(size - 2, -1, -1):
        cs[e] = min(cs[e], cs[e + 1])
    return cs


@njit(cache=True)
def _spans(ks, n_span):
    """Split the sorted positions into ``n_span`` runs of whole cells, of about equal size, for the
    threads of the pair searches: span ``r`` is positions ``pb[r]:pb[r + 1]``."""
    n = ks.shape[0]
    pb = np.empty(n_span + 1, dtype=np.int64)
    for r in range(n_span + 1):
        p = (n * r) // n_span
        while 0 < p < n and ks[p] == ks[p - 1]:  # forward to the start of a cell
            p += 1
        pb[r] = p
    return pb


def _n_span(n):
    threads = 1 if on_one_core() else get_num_threads()  # (get_num_threads starts numba's threads)
    return max(1, min(n // 256, 4 * threads))  # a few spans per thread balance the load


@njit(cache=True)
def _losses_span(ks, p0, p1, offs, cs, xs, ys, zs, alts, h2, v, oa, ob, od2, odv):
    """Loss pairs of the aircraft at positions p0:p1 (whole cells) into oa.. (as many as fit);
    returns how many there are (more than fit: call again with larger outputs). The cells' runs
    from ``cs`` (:func:`_cell_runs`)."""
    cap = oa.shape[0]
    cnt = 0
    runs = (p0, p0, p0, p0, p0, p0, p0, p0, p0)  # lower bounds of every range
    p = p0
    while p < p1:
        q, runs = _cell_runs(ks, p, offs, cs, runs)  # the cell is p:q
        e0, s1, e1, s2, e2, s3, e3, s4, e4 = runs
        for a in range(p, q):
            xa = xs[a]
            ya = ys[a]
            za = zs[a]
            ha = alts[a]
            for b0, b1 in ((a + 1, e0), (s1, e1), (s2, e2), (s3, e3), (s4, e4)):
                for b in range(b0, b1):
                    dv = abs(alts[b] - ha)
                    if dv >= v:
                        continue
                    dx = xs[b] - xa
                    dy = ys[b] - ya
                    dz = zs[b] - za
                    d2 = dx * dx + dy * dy + dz * dz
                    if d2 >= h2:
                        continue
                    if cnt < cap:
                        oa[cnt] = a
                        ob[cnt] = b
                        od2[cnt] = d2
                        odv[cnt] = dv
                    cnt += 1
        p = q
    return cnt


@njit(cache=True, parallel=True)
def _losses_kernel(ks, xs, ys, zs, alts, offs, h2, v, n_span, max_table):
    """Loss pairs among aircraft sorted by key; returns sorted positions (a, b) and d2, dv.
    Spans of cells in parallel, each into its own outputs (run again if they overflow); the cells'
    runs from a table of at most ``max_table`` entries (:func:`_cell_starts`) where it fits."""
    n = ks.shape[0]
    pb = _spans(ks, n_span)
    cap = 64 + n // n_span
    oa = np.empty((n_span, cap), dtype=np.int64)
    ob = np.empty((n_span, cap), dtype=np.int64)
    od2 = np.empty((n_span, cap), dtype=np.float64)
    odv = np.empty((n_span, cap), dtype=np.float64)
    cnt = np.zeros(n_span, dtype=np.int64)
    cs = _cell_starts(ks, offs, max_table)
    for r in prange(n_span):
        cnt[r] = _losses_span(ks, pb[r], pb[r + 1], offs, cs, xs, ys, zs, alts, h2, v,
                              oa[r], ob[r], od2[r], odv[r])
    tot = cnt.sum()
    ra = np.empty(tot, dtype=np.int64)
    rb = np.empty(tot, dtype=np.int64)
    rd2 = np.empty(tot, dtype=np.float64)
    rdv = np.empty(tot, dtype=np.float64)
    k = 0
    for r in range(n_span):
        m = cnt[r]
        if m <= cap:
            ra[k:k + m], rb[k:k + m], rd2[k:k + m], rdv[k:k + m] = oa[r, :m], ob[r, :m], od2[r, :m], odv[r, :m]
        else:  # overflow: this span again, straight into the result
            _losses_span(ks, pb[r], pb[r + 1], offs, cs, xs, ys, zs, alts, h2, v,
                         ra[k:k + m], rb[k:k + m], rd2[k:k + m], rdv[k:k + m])
        k += m
    return ra, rb, rd2, rdv


@njit(cache=True, inline="always")
def _conflict(dpx, dpy, dpz, dvx, dvy, dvz, dz, dvv, h2, v, T, exclude_los):
    """Predicted-conflict test of one pair: returns (hit, t_cpa, d_h^2, d_v) (see :func:`predicted`)."""
    inf = np.inf
    if abs(dz) >= v + abs(dvv) * T:  # cheap necessary condition, no division
        return False, 0.0, 0.0, 0.0
    # vertical interval |dz + dvv t| < v
    if dvv == 0.0:
        if abs(dz) >= v:
            return False, 0.0, 0.0, 0.0
        s1 = -inf
        s2 = inf
    else:
        s1 = (-v - dz) / dvv
        s2 = (v - dz) / dvv
        if dvv < 0.0:
            s1, s2 = s2, s1
        if s2 <= 0.0 or s1 >= T:
            return False, 0.0, 0.0, 0.0
    # horizontal interval |dp + dv t|^2 < h^2
    d2 = dpx * dpx + dpy * dpy + dpz * dpz
    if exclude_los and d2 < h2 and abs(dz) < v:
        return False, 0.0, 0.0, 0.0
    a = dvx * dvx + dvy * dvy + dvz * dvz
    b = dpx * dvx + dpy * dvy + dpz * dvz
    c = d2 - h2
    if a == 0.0:
        if c >= 0.0:
            return False, 0.0, 0.0, 0.0
        t1 = -inf
        t2 = inf
    else:
        if c >= 0.0 and b >= 0.0:  # outside and not closing
            return False, 0.0, 0.0, 0.0
        disc = b * b - a * c
        if disc <= 0.0:
            return False, 0.0, 0.0, 0.0
        sq = np.sqrt(disc)
        qq = -(b + sq) if b >= 0.0 else -(b - sq)  # numerically stable roots qq/a and c/qq
        t1 = qq / a
        t2 = c / qq
        if t1 > t2:
            t1, t2 = t2, t1
    lo = max(t1, s1)
    hi = min(t2, s2)
    if not (lo < hi and lo < T and hi > 0.0):
        return False, 0.0, 0.0, 0.0
    lo = max(lo, 0.0)
    hi = min(hi, T)
    if a == 0.0:
        t = lo
    else:
        t = min(max(-b / a, lo), hi)
    ex = dpx + dvx * t
    ey = dpy + dvy * t
    ez = dpz + dvz * t
    return True, t, ex * ex + ey * ey + ez * ez, abs(dz + dvv * t)


@njit(cache=True)
def _predicted_span(ks, p0, p1, offs, cs, xs, ys, zs, vxs, vys, vzs, alts, vvs, h2, v, T, exclude_los,
                    oa, ob, ot, od2, odv):
    """Predicted conflicts of the aircraft at positions p0:p1 (as :func:`_losses_span`); the runs
    from the table ``cs`` (:func:`_cell_starts`) when it is not empty, the same positions."""
    cap = oa.shape[0]
    cnt = 0
    runs = (p0, p0, p0, p0, p0, p0, p0, p0, p0)
    p = p0
    while p < p1:
        q, runs = _cell_runs(ks, p, offs, cs, runs)
        e0, s1, e1, s2, e2, s3, e3, s4, e4 = runs
        for a in range(p, q):
            for b0, b1 in ((a + 1, e0), (s1, e1), (s2, e2), (s3, e3), (s4, e4)):
                for b in range(b0, b1):
                    hit, t, d2, dv = _conflict(
                        xs[b] - xs[a],
                        ys[b] - ys[a],
                        zs[b] - zs[a],
                        vxs[b] - vxs[a],
                        vys[b] - vys[a],
                        vzs[b] - vzs[a],
                        alts[b] - alts[a],
                        vvs[b] - vvs[a],
                        h2,
                        v,
                        T,
                        exclude_los,
                    )
                    if not hit:
                        continue
                    if cnt < cap:
                        oa[cnt] = a
                        ob[cnt] = b
                        ot[cnt] = t
                        od2[cnt] = d2
                        odv[cnt] = dv
                    cnt += 1
        p = q
    return cnt


@njit(cache=True, parallel=True)
def _predicted_kernel(ks, xs, ys, zs, vxs, vys, vzs, alts, vvs, offs, h2, v, T, exclude_los,
                      n_span, max_table):
    """Predicted conflicts among aircraft sorted by key; returns positions (a, b), t, d_h^2, d_v.
    Parallel over spans of cells, as :func:`_losses_kernel`; the cells' runs from a table of at most
    ``max_table`` entries (:func:`_cell_starts`) where it fits."""
    n = ks.shape[0]
    pb = _spans(ks, n_span)
    cap = 64 + n // n_span
    oa = np.empty((n_span, cap), dtype=np.int64)
    ob = np.empty((n_span, cap), dtype=np.int64)
    ot = np.empty((n_span, cap), dtype=np.float64)
    od2 = np.empty((n_span, cap), dtype=np.float64)
    odv = np.empty((n_span, cap), dtype=np.float64)
    cnt = np.zeros(n_span, dtype=np.int64)
    cs = _cell_starts(ks, offs, max_table)
    for r in prange(n_span):
        cnt[r] = _predicted_span(ks, pb[r], pb[r + 1], offs, cs, xs, ys, zs, vxs, vys, vzs, alts, vvs,
                                 h2, v, T, exclude_los, oa[r], ob[r], ot[r], od2[r], odv[r])
    tot = cnt.sum()
    ra = np.empty(tot, dtype=np.int64)
    rb = np.empty(tot, dtype=np.int64)
    rt = np.empty(tot, dtype=np.float64)
    rd2 = np.empty(tot, dtype=np.float64)
    rdv = np.empty(tot, dtype=np.float64)
    k = 0
    for r in range(n_span):
        m = cnt[r]
        if m <= cap:
            ra[k:k + m], rb[k:k + m], rt[k:k + m] = oa[r, :m], ob[r, :m], ot[r, :m]
            rd2[k:k + m], rdv[k:k + m] = od2[r, :m], odv[r, :m]
        else:  # overflow: this span again, straight into the result
            _predicted_span(ks, pb[r], pb[r + 1], offs, cs, xs, ys, zs, vxs, vys, vzs, alts, vvs, h2,
                            v, T, exclude_los, ra[k:k + m], rb[k:k + m], rt[k:k + m],
                            rd2[k:k + m], rdv[k:k + m])
        k += m
    return ra, rb, rt, rd2, rdv


# ----------------------------------------------------------------------------------------------
# numpy fallback: the same candidate pairs, generated in vectorised chunks
# ----------------------------------------------------------------------------------------------

_CHUNK = 1 << 20  # candidate pairs per chunk of the numpy path


def _candidate_chunks(ks, offs):
    """Yield arrays ``(a, b)`` of sorted positions of all candidate pairs (a < b), in chunks."""
    n = ks.shape[0]
    if n < 2:
        return
    pos = np.arange(n, dtype=np.int64)
    starts = [pos + 1]
    ends = [np.searchsorted(ks, ks + 2, side="left")]
    for lo, hi in offs:
        starts.append(np.searchsorted(ks, ks + lo, side="left"))
        ends.append(np.searchsorted(ks, ks + hi + 1, side="left"))
    s = np.stack(starts, axis=1).ravel()
    length = np.maximum(np.stack(ends, axis=1).ravel() - s, 0)
    owner = np.repeat(pos, len(starts))
    keep = length > 0
    s, length, owner = s[keep], length[keep], owner[keep]
    if s.size == 0:
        return
    csum = np.cumsum(length)
    first = 0
    while first < s.size:
        base = csum[first] - length[first]
        last = int(np.searchsorted(csum, base + _CHUNK, side="right"))
        last = max(last, first + 1)
        ln = length[first:last]
        tot = int(ln.sum())
        a = np.repeat(owner[first:last], ln)
        run0 = np.cumsum(ln) - ln
        b = np.repeat(s[first:last] - run0, ln) + np.arange(tot, dtype=np.int64)
        yield a, b
        first = last


def _losses_numpy(ks, xs, ys, zs, alts, offs, h2, v):
    out = [], [], [], []
    for a, b in _candidate_chunks(ks, offs):
        dv = np.abs(alts[b] - alts[a])
        m = dv < v
        a, b, dv = a[m], b[m], dv[m]
        dx = xs[b] - xs[a]
        dy = ys[b] - ys[a]
        dz = zs[b] - zs[a]
        d2 = dx * dx + dy * dy + dz * dz
        m = d2 < h2
        for lst, arr in zip(out, (a[m], b[m], d2[m], dv[m]), strict=True):
            lst.append(arr)
    return tuple(
        np.concatenate(lst) if lst else np.empty(0, dt)
        for lst, dt in zip(out, (np.int64, np.int64, float, float), strict=True)
    )


def _predicted_numpy(ks, xs, ys, zs, vxs, vys, vzs, alts, vvs, offs, h2, v, T, exclude_los):
    out = [], [], [], [], []
    with np.errstate(divide="ignore", invalid="ignore"):
        for a, b in _candidate_chunks(ks, offs):
            dz = alts[b] - alts[a]
            dvv = vvs[b] - vvs[a]
            s1 = np.where(dvv == 0.0, np.where(np.abs(dz) < v, -np.inf, np.nan), (-v - dz) / dvv)
            s2 = np.where(dvv == 0.0, np.where(np.abs(dz) < v, np.inf, np.nan), (v - dz) / dvv)
            s1, s2 = np.minimum(s1, s2), np.maximum(s1, s2)  # nan propagates: no vertical interval
            m = (s2 > 0.0) & (s1 < T)
            a, b, dz, dvv, s1, s2 = a[m], b[m], dz[m], dvv[m], s1[m], s2[m]
            dp = np.stack((xs[b] - xs[a], ys[b] - ys[a], zs[b] - zs[a]))
            dvel = np.stack((vxs[b] - vxs[a], vys[b] - vys[a], vzs[b] - vzs[a]))
            d2 = dp[0] * dp[0] + dp[1] * dp[1] + dp[2] * dp[2]
            qa = dvel[0] * dvel[0] + dvel[1] * dvel[1] + dvel[2] * dvel[2]
            qb = dp[0] * dvel[0] + dp[1] * dvel[1] + dp[2] * dvel[2]
            c = d2 - h2
            disc = qb * qb - qa * c
            sq = np.sqrt(np.maximum(disc, 0.0))
            qq = np.where(qb >= 0.0, -(qb + sq), -(qb - sq))
            r1, r2 = qq / qa, c / qq
            t1 = np.where(qa == 0.0, np.where(c < 0.0, -np.inf, np.nan), np.minimum(r1, r2))
            t2 = np.where(qa == 0.0, np.where(c < 0.0, np.inf, np.nan), np.maximum(r1, r2))
            bad = (qa != 0.0) & ((disc <= 0.0) | ((c >= 0.0) & (qb >= 0.0)))
            if exclude_los:
                bad |= (d2 < h2) & (np.abs(dz) < v)
            lo = np.maximum(t1, s1)
            hi = np.minimum(t2, s2)
            m = ~bad & (lo < hi) & (lo < T) & (hi > 0.0)
            a, b, dp, dvel, dz, dvv, qa, qb = a[m], b[m], dp[:, m], dvel[:, m], dz[m], dvv[m], qa[m], qb[m]
            lo = np.maximum(lo[m], 0.0)
            hi = np.minimum(hi[m], T)
            t = np.where(qa == 0.0, lo, np.clip(-qb / qa, lo, hi))
            e = dp + dvel * t
            for lst, arr in zip(
                out, (a, b, t, e[0] * e[0] + e[1] * e[1] + e[2] * e[2], np.abs(dz + dvv * t)), strict=True
            ):
                lst.append(arr)
    return tuple(
        np.concatenate(lst) if lst else np.empty(0, dt)
        for lst, dt in zip(out, (np.int64, np.int64, float, float, float), strict=True)
    )


# ----------------------------------------------------------------------------------------------
# Public API
# ----------------------------------------------------------------------------------------------


def _order_pairs(ia, ib, *cols):
    """Pairs of original indices as i < j, rows sorted by (i, j)."""
    i = np.minimum(ia, ib)
    j = np.maximum(ia, ib)
    order = np.lexsort((j, i))
    return (i[order], j[order], *(c[order] for c in cols))


def _use_numba(backend):
    if backend is None or backend == "numba":
        return True
    if backend == "numpy":
        return False
    raise ValueError(f"backend must be None, 'numba' or 'numpy', got {backend!r}")


def losses(x, y, z, alt, rep, active, h_sep_m, v_sep_m, *, backend=None, cache=None):
    """All current losses of separation.

    Parameters
    ----------
    x, y, z : (N,) float arrays, ECEF metres of each aircraft's ground position (h = 0).
    alt : (N,) float array, pressure altitude (m).
    rep : (N,) int array, replication index; only aircraft of the same replication interact.
    active : (N,) bool array; inactive aircraft are ignored.
    h_sep_m, v_sep_m : horizontal and vertical minima (m).
    backend : None or ``"numba"`` (the compiled search) or ``"numpy"`` (the same, vectorised).
    cache : optional dict kept by the caller between calls (one per kind of search), to speed up
        the sort of the compiled spatial hash; it does not change the results (see :func:`_hash_resumed`).

    Returns
    -------
    i, j : (M,) int64 indices into the input arrays, ``i < j``, rows sorted by (i, j). Every pair of
        active aircraft of the same replication with chord distance < ``h_sep_m - TOL_M`` and
        ``|alt_i - alt_j| < v_sep_m - TOL_M`` appears exactly once.
    d_h, d_v : (M,) float64 horizontal (chord) and vertical distances (m).
    """
    i, j, d2, dv = pairs_within(x, y, z, alt, rep, active, h_sep_m, v_sep_m, backend=backend, cache=cache)
    i, j, d2, dv = _order_pairs(i, j, d2, dv)
    return i, j, np.sqrt(d2), dv


def pairs_within(x, y, z, alt, rep, active, h_m, v_m, *, backend=None, cache=None):
    """The pairs of :func:`losses` for minima ``h_m``, ``v_m``, in no particular order and with
    squared horizontal distances: ``(i, j, d_h^2, d_v)``, each pair once (``i`` and ``j`` in either
    order). Cheaper than :func:`losses` when the caller does not need them sorted (a pair list)."""
    h = float(h_m) - TOL_M
    v = float(v_m) - TOL_M
    fast = _use_numba(backend)
    x, y, z, alt = (np.ascontiguousarray(c, dtype=np.float64) for c in (x, y, z, alt))
    act = np.ascontiguousarray(active, dtype=np.bool_)
    if h > 0.0 and v > 0.0:
        hx, hy, hz = (_frame_nb if fast else _frame)(x, y, z, alt, act, float(h_m) / float(v_m))
    else:
        hx, hy, hz = x, y, z
    if fast:  # (the keys in one compiled call, sorted from the last call's order: a pair list's rebuild)
        cell = float(h_m)
        _check_cell(cell)
        prev = _EMPTY_I if cache is None else cache.get("hash order", _EMPTY_I)
        ks, idx, done, nz, nyz = _hash_resumed(hx, hy, hz, np.ascontiguousarray(rep, dtype=np.int64), act, 1.0 / cell,
                                               prev)
        ks, idx = _sorted_keys(ks, idx, done, cache, "hash order")
    else:
        idx, ks, nz, nyz = _hash(hx, hy, hz, rep, active, float(h_m))
    if idx.size < 2 or h <= 0.0 or v <= 0.0:
        return _EMPTY_I, _EMPTY_I, _EMPTY_F, _EMPTY_F
    cols = [np.asarray(c, dtype=np.float64)[idx] for c in (x, y, z, alt)]
    offs = _forward_offsets(nz, nyz)
    if fast:
        a, b, d2, dv = for_cores(_losses_kernel)(ks, *cols, offs, h * h, v, _n_span(idx.size),
                                                 CELL_TABLE_PER_AIRCRAFT * idx.size)
    else:
        a, b, d2, dv = _losses_numpy(ks, *cols, offs, h * h, v)
    return idx[a], idx[b], d2, dv


def predicted(
    x,
    y,
    z,
    vx,
    vy,
    vz,
    alt,
    vv,
    rep,
    active,
    h_sep_m,
    v_sep_m,
    lookahead_s,
    v_max=None,
    *,
    exclude_los=True,
    backend=None,
    cache=None,
):
    """Predicted conflicts: pairs that will violate both minima at once within the look-ahead.

    Each aircraft is extrapolated on a straight line: ground position ``p + vel t`` in ECEF (``vel``
    is the horizontal ground velocity, tangent to the surface) and altitude ``alt + vv t``. For each
    pair, with relative position dp, velocity dv, altitude difference dz and vertical-rate difference
    dvv, the open time intervals where ``|dp + dv t| < h`` (roots of the quadratic) and where
    ``|dz + dvv t| < v`` are intersected with ``[0, lookahead_s]``; a non-empty intersection is a
    predicted conflict. Reported for it: ``t_cpa``, the time of minimum horizontal distance within
    the intersection (``-(dp.dv)/|dv|^2`` clamped to it; its start if dv = 0), and the horizontal
    and vertical distances at ``t_cpa``. (``h``, ``v`` are the minima less :data:`TOL_M`.)

    Parameters
    ----------
    x, y, z, alt, rep, active, h_sep_m, v_sep_m : as for :func:`losses`.
    vx, vy, vz : (N,) float arrays, horizontal ground velocity as ECEF components (m/s).
    vv : (N,) float array, vertical rate (m/s, positive up).
    lookahead_s : look-ahead horizon (s), >= 0.
    v_max : the fleet's maximum ground speed (m/s), which sets the hash cell size
        ``h_sep_m + v_max lookahead_s`` (of the paths' middles, see :func:`_probe`). None -> the
        maximum over the active aircraft. If an active
        aircraft is faster than ``v_max``, its speed is used instead, so no conflict is ever missed.
    exclude_los : if True (default), pairs in loss of separation now (exactly the pairs
        :func:`losses` returns) are left out.
    backend, cache : as for :func:`losses`.

    Returns
    -------
    i, j : (M,) int64 indices, ``i < j``, rows sorted by (i, j).
    t_cpa, d_h_cpa, d_v_cpa : (M,) float64 (s, m, m).
    """
    T = float(lookahead_s)
    if not T >= 0.0:
        raise ValueError(f"lookahead_s must be >= 0, got {lookahead_s}")
    h = float(h_sep_m) - TOL_M
    v = float(v_sep_m) - TOL_M
    vel = [np.ascontiguousarray(c, dtype=np.float64) for c in (vx, vy, vz)]
    x, y, z, alt, vv = (np.ascontiguousarray(c, dtype=np.float64) for c in (x, y, z, alt, vv))
    active = np.ascontiguousarray(active, dtype=np.bool_)
    n_act, vmax_now, vvmax = _speed_bounds(*vel, vv, active)
    vmax = vmax_now if v_max is None else max(float(v_max), vmax_now)
    if not np.isfinite(vmax):
        raise ValueError("non-finite velocity of an active aircraft")
    if not np.isfinite(vvmax):
        raise ValueError("non-finite vertical rate of an active aircraft")
    fast = _use_numba(backend)
    if h <= 0.0 or v <= 0.0 or n_act < 2:
        return _EMPTY_I, _EMPTY_I, _EMPTY_F, _EMPTY_F, _EMPTY_F
    i, j, t, d2, dv = _probe(x, y, z, vel, alt, vv, rep, active, h_sep_m, v_sep_m, T, vmax, vvmax, exclude_los,
                             fast, cache)
    if fast:
        return _ordered_conflicts(i, j, t, d2, dv)
    i, j, t, d2, dv = _order_pairs(i, j, t, d2, dv)
    return i, j, t, np.sqrt(d2), dv


@njit(cache=True)
def _ordered_conflicts(ia, ib, t, d2, dv):
    """:func:`_order_pairs` of the probe's conflicts, and their horizontal distances: in one call.
    (Each pair is found once, so its key (:func:`pair_key_s`) is unique and any sort of the keys
    gives the same rows.)"""
    m = ia.shape[0]
    keys = np.empty(m, np.int64)
    for k in range(m):
        keys[k] = pair_key_s(ia[k], ib[k])
    o = np.argsort(keys)
    i, j = np.empty(m, np.int64), np.empty(m, np.int64)
    for q in range(m):
        k = o[q]
        i[q], j[q] = min(ia[k], ib[k]), max(ia[k], ib[k])
    return i, j, t[o], np.sqrt(d2[o]), dv[o]


@njit(cache=True)
def _speed_bounds(vx, vy, vz, vv, active):
    """(number of active aircraft, their largest ground speed and |vertical rate|); NaN wins."""
    n, vmax2, vvmax = 0, 0.0, 0.0
    for k in range(vx.shape[0]):
        if active[k]:
            n += 1
            s2 = vx[k] * vx[k] + vy[k] * vy[k] + vz[k] * vz[k]
            if s2 > vmax2 or s2 != s2:  # (a NaN, once in, stays: nothing compares above it)
                vmax2 = s2
            a = abs(vv[k])
            if a > vvmax or a != a:
                vvmax = a
    return n, np.sqrt(vmax2), vvmax


@njit(cache=True)
def _midpoints(x, y, z, vx, vy, vz, alt, vv, active, half):
    """Each active aircraft's straight-line path over the look-ahead by its middle: ``p + vel half``,
    ``alt + vv half`` (``half`` = T / 2; the others' entries are left unset, as in :func:`_frame_nb`)."""
    n = x.shape[0]
    mx, my, mz, ma = np.empty(n), np.empty(n), np.empty(n), np.empty(n)
    for k in range(n):
        if not active[k]:
            continue
        mx[k] = x[k] + vx[k] * half
        my[k] = y[k] + vy[k] * half
        mz[k] = z[k] + vz[k] * half
        ma[k] = alt[k] + vv[k] * half
    return mx, my, mz, ma


#: insertion-sort moves per aircraft that :func:`_insertion_sorted` spends on an order before numpy's
#: argsort takes over
SORT_MOVES_PER_AIRCRAFT = 16


@njit(cache=True)
def _resumed(prev, active):
    """The active aircraft, those of ``prev`` (the last key order) first and in its order, then the
    others in index order: a nearly sorted start for :func:`_insertion_sorted` when the aircraft moved a
    little and a few appeared or left since."""
    n = active.shape[0]
    m = 0
    for k in range(n):
        if active[k]:
            m += 1
    out = np.empty(m, np.int64)
    taken = np.zeros(n, np.bool_)
    c = 0
    for q in range(prev.shape[0]):
        k = prev[q]
        if 0 <= k < n and active[k] and not taken[k]:
            out[c] = k
            taken[k] = True
            c += 1
    for k in range(n):
        if active[k] and not taken[k]:
            out[c] = k
            c += 1
    return out


@njit(cache=True)
def _insertion_sorted(keys, seq):
    """``(keys, seq, sorted)``: ``(keys, seq)`` sorted by key by insertion (O(N) for the nearly
    sorted order of :func:`_resumed`), unless that has cost more than
    :data:`SORT_MOVES_PER_AIRCRAFT` moves per aircraft (far from sorted, as on the first probe):
    then ``sorted`` is False and the two are a permutation of what was given, partly sorted."""
    m = keys.shape[0]
    ks = keys.copy()
    sq = seq.copy()
    budget = SORT_MOVES_PER_AIRCRAFT * m + 64
    moves = 0
    for p in range(1, m):
        k, s = ks[p], sq[p]
        q = p
        while q > 0 and ks[q - 1] > k:
            ks[q], sq[q] = ks[q - 1], sq[q - 1]
            q -= 1
        ks[q], sq[q] = k, s
        moves += p - q
        if moves > budget:
            return ks, sq, False
    return ks, sq, True


@njit(cache=True)
def _hash_resumed(hx, hy, hz, rep, active, inv_cell, prev):
    """:func:`_hash` of the active aircraft taken in the last call's key order ``prev``
    (:func:`_resumed`) and sorted from there by insertion (:func:`_insertion_sorted`): returns
    ``(keys, idx, sorted, nz, nyz)``; :func:`_sorted_keys` finishes an order left unsorted. (Which
    order equal keys take changes no pair found, nor its values: a pair's test gives the same bits
    with its two aircraft swapped, every difference negated.)"""
    seq = _resumed(prev, active)
    if seq.size == 0:
        return seq, seq, True, 1, 1
    keys, nz, nyz = _hash_keys(hx, hy, hz, rep, seq, inv_cell)
    ks, idx, done = _insertion_sorted(keys, seq)
    return ks, idx, done, nz, nyz


def _sorted_keys(ks, idx, done, cache, name):
    """The keys and aircraft of :func:`_hash_resumed` sorted (by numpy's argsort where insertion
    gave up: it takes a sixth of the time of numba's on 10,000 keys, 108 against 602 us), and their
    order kept in ``cache[name]`` for the next call."""
    if not done:
        o = np.argsort(ks)
        ks, idx = ks[o], idx[o]
    if cache is not None:
        cache[name] = idx
    return ks, idx


@njit(cache=True)
def _probe_keys(x, y, z, vx, vy, vz, alt, vv, rep, active, half, inv_cell, alt_scale, prev):
    """The probe's hash in one call: the paths' middles (:func:`_midpoints`), their frame
    (:func:`_frame_nb`) and :func:`_hash_resumed` of them."""
    mx, my, mz, ma = _midpoints(x, y, z, vx, vy, vz, alt, vv, active, half)
    hx, hy, hz = _frame_nb(mx, my, mz, ma, active, alt_scale)
    return _hash_resumed(hx, hy, hz, rep, active, inv_cell, prev)


def _probe(x, y, z, vel, alt, vv, rep, active, h_sep_m, v_sep_m, T, vmax, vvmax, exclude_los, fast, cache):
    """Predicted conflicts among ``active``: unsorted original indices and (t, d_h^2, d_v).

    The aircraft are hashed by the middles of their paths over the look-ahead, not by where they are
    now: a pair within ``h`` of each other at some t in [0, T] has middles within
    ``h + |dv| T/2 <= h + vmax T`` (``m_b - m_a = dp + dv t + dv (T/2 - t)``, and ``|T/2 - t| <= T/2``),
    and the same holds for the altitudes with ``v + vvmax T``. So the cells are about half as wide and
    half as tall as a hash of the present positions needs (``h + 2 vmax T``, ``v + 2 vvmax T``), and
    give a quarter of its candidate pairs (65,356 against 248,765 among 10,000 bench aircraft); the
    pair test itself reads the present positions, so the conflicts found are the same."""
    h = float(h_sep_m) - TOL_M
    v = float(v_sep_m) - TOL_M
    half = 0.5 * T
    cell = float(h_sep_m) + vmax * T
    v_reach = float(v_sep_m) + vvmax * T
    if fast:  # (the keys in one compiled call, the columns in a second: it runs every probe_s)
        _check_cell(cell)
        prev = _EMPTY_I if cache is None else cache.get("probe order", _EMPTY_I)
        ks, idx, done, nz, nyz = _probe_keys(x, y, z, *vel, alt, vv, np.ascontiguousarray(rep, dtype=np.int64), active,
                                             half, 1.0 / cell, cell / v_reach, prev)
        ks, idx = _sorted_keys(ks, idx, done, cache, "probe order")
        cols = _gather_probe(idx, x, y, z, *vel, alt, vv)
    else:
        mx, my, mz, malt = (c + d * half for c, d in ((x, vel[0]), (y, vel[1]), (z, vel[2]), (alt, vv)))
        hx, hy, hz = _frame(mx, my, mz, malt, active, cell / v_reach)
        idx, ks, nz, nyz = _hash(hx, hy, hz, rep, active, cell)
        cols = [c[idx] for c in (x, y, z, *vel, alt, vv)]
    if idx.size < 2:
        return _EMPTY_I, _EMPTY_I, _EMPTY_F, _EMPTY_F, _EMPTY_F
    if fast:
        a, b, t, d2, dv = for_cores(_predicted_kernel)(ks, *cols, _forward_offsets(nz, nyz), h * h, v, T,
                                                       bool(exclude_los), _n_span(idx.size),
                                                       CELL_TABLE_PER_AIRCRAFT * idx.size)
    else:
        a, b, t, d2, dv = _predicted_numpy(ks, *cols, _forward_offsets(nz, nyz), h * h, v, T,
                                           bool(exclude_los))
    return idx[a], idx[b], t, d2, dv


# ----------------------------------------------------------------------------------------------
# Events
# ----------------------------------------------------------------------------------------------

EVENT_KINDS = ("los", "predicted", "wake")

#: Record layout of :meth:`EventTracker.events`.
EVENT_DTYPE = np.dtype(
    [
        ("kind", "U9"),
        ("a", np.int64),
        ("b", np.int64),
        ("start_s", np.float64),
        ("end_s", np.float64),
        ("min_h_m", np.float64),
        ("min_v_m", np.float64),
        ("t_min_s", np.float64),
        ("censored", np.bool_),
        ("required_m", np.float64),  # a wake event's wake minimum (viz_sim.separation.wake); NaN otherwise
    ]
)


#: an open event's values in :class:`EventTracker`: the rows of its (5, n) array (beside its keys)
_OPEN_ROWS = ("start", "last", "min_h", "min_v", "t_min")
_START, _LAST, _MIN_H, _MIN_V, _T_MIN = range(len(_OPEN_ROWS))
_N_OPEN_ROWS = len(_OPEN_ROWS)


def _empty_open():
    return _EMPTY_I, np.empty((len(_OPEN_ROWS), 0))


@njit(cache=True, inline="always")
def pair_key_s(a, b):
    """The key of the pair of aircraft ids (a, b) in either order: ``min << 31 | max``."""
    return (min(a, b) << _ID_BITS) | max(a, b)


@njit(cache=True)
def _track(t, i, j, ids, mapped, d_h, d_v, okey, oval):
    """One :meth:`EventTracker.update` on sorted open events, in one call: the pairs (i, j) (indices
    into ``ids`` when ``mapped``, else ids) packed into keys ``min << 31 | max``, merged with the
    open events' keys ``okey`` (their values ``oval``: the rows :data:`_OPEN_ROWS`). Returns the new
    open events' keys and values, sorted by key, then the keys and values of the open events that
    closed (their pair is absent now). Duplicate pairs in the input keep the smallest distances.
    (Two arrays for the open events, not six: a call's arguments and results cost their count.)"""
    m = i.shape[0]
    key = np.empty(m, dtype=np.int64)
    for q in range(m):
        a, b = (ids[i[q]], ids[j[q]]) if mapped else (i[q], j[q])
        if min(a, b) < 0 or max(a, b) >= 1 << _ID_BITS:
            raise ValueError("aircraft ids must lie in [0, 2**31)")
        key[q] = pair_key_s(a, b)
    order = np.argsort(key)
    # unique keys, minimum distances of duplicates
    uk = np.empty(m, dtype=np.int64)
    uh = np.empty(m, dtype=np.float64)
    uv = np.empty(m, dtype=np.float64)
    nu = 0
    for q in range(m):
        k = order[q]
        if nu > 0 and uk[nu - 1] == key[k]:
            uh[nu - 1] = min(uh[nu - 1], d_h[k])
            uv[nu - 1] = min(uv[nu - 1], d_v[k])
        else:
            uk[nu], uh[nu], uv[nu] = key[k], d_h[k], d_v[k]
            nu += 1
    no = okey.shape[0]
    cap = no + nu
    nk = np.empty(cap, dtype=np.int64)
    nval = np.empty((_N_OPEN_ROWS, cap), dtype=np.float64)
    gone = np.empty(no, dtype=np.int64)
    ng = 0
    p = q = c = 0
    while p < no or q < nu:
        if q >= nu or (p < no and okey[p] < uk[q]):  # open, absent now: closes
            gone[ng] = p
            ng += 1
            p += 1
            continue
        if p >= no or uk[q] < okey[p]:  # new event
            nk[c] = uk[q]
            nval[_START, c], nval[_LAST, c], nval[_MIN_H, c], nval[_MIN_V, c], nval[_T_MIN, c] = t, t, uh[q], uv[q], t
        else:  # continues
            nk[c], nval[_START, c], nval[_LAST, c] = okey[p], oval[_START, p], t
            if uh[q] < oval[_MIN_H, p]:
                nval[_MIN_H, c], nval[_T_MIN, c] = uh[q], t
            else:
                nval[_MIN_H, c], nval[_T_MIN, c] = oval[_MIN_H, p], oval[_T_MIN, p]
            nval[_MIN_V, c] = min(oval[_MIN_V, p], uv[q])
            p += 1
        q += 1
        c += 1
    gval = np.empty((_N_OPEN_ROWS, ng), dtype=np.float64)
    for r in range(_N_OPEN_ROWS):
        for g in range(ng):
            gval[r, g] = oval[r, gone[g]]
    return nk[:c], np.ascontiguousarray(nval[:, :c]), okey[gone[:ng]], gval


class EventTracker:
    """Turn the pairs found at each time step into events.

    Call :meth:`update` once per step *for each kind* (``"los"`` and ``"predicted"``), with empty
    arrays when there are no pairs: a pair's event stays open while the pair is reported at every
    call and closes at the first call that does not report it. Then call :meth:`close_all` at the
    end of the run and read :meth:`events`.

    Pairs are identified by the global aircraft ids ``(min(id), max(id))``, packed into one int64
    key (ids must lie in ``[0, 2**31)``). Per event:

    * ``start_s``: time of the first step the pair was present;
    * ``end_s``: time of the *last* step it was present (not the first absent step), so an event
      seen at a single step has ``end_s == start_s``;
    * ``min_h_m``, ``min_v_m``: minima over the event's steps of the reported horizontal and vertical
      distances (each minimised on its own); ``t_min_s``: the step time at which ``min_h_m`` was
      reported (the first, on ties). For ``"predicted"`` events the distances are the predicted
      CPA distances passed in, and ``t_min_s`` is the time of the step, not of the CPA;
    * ``censored``: True if the event was still open at :meth:`close_all` (end of run).

    The bookkeeping is one compiled merge of the step's sorted pair keys with the open events'
    (:func:`_track`); there is no Python loop over pairs.
    """

    def __init__(self):
        self._open = {k: _empty_open() for k in EVENT_KINDS}
        self._last_t = {k: -np.inf for k in EVENT_KINDS}
        self._closed = []

    def n_open(self, kind=None):
        """Number of open events (of one kind, or of all)."""
        kinds = EVENT_KINDS if kind is None else (self._check_kind(kind),)
        return sum(self._open[k][0].size for k in kinds)

    @staticmethod
    def _check_kind(kind):
        if kind not in EVENT_KINDS:
            raise ValueError(f"kind must be one of {EVENT_KINDS}, got {kind!r}")
        return kind

    def update(self, t, i, j, d_h, d_v, kind, ids=None):
        """Consume the pairs of one step.

        Parameters
        ----------
        t : step time (s); must not decrease between calls of the same kind.
        i, j : (M,) int arrays, aircraft ids of the pairs (any order within a pair). With ``ids``
            given, ``i`` and ``j`` are indices into ``ids`` (as returned by :func:`losses`).
        d_h, d_v : (M,) horizontal and vertical distances (m) of the pairs at this step.
        kind : ``"los"``, ``"predicted"`` or ``"wake"``.
        ids : optional (N,) int array mapping aircraft index -> global id.
        """
        kind = self._check_kind(kind)
        t = float(t)
        if t < self._last_t[kind]:
            raise ValueError(f"time went backwards for {kind!r}: {t} < {self._last_t[kind]}")
        self._last_t[kind] = t
        okey, oval = self._open[kind]
        if len(i) == 0 and okey.size == 0:  # (most steps: no pair now, none open; nothing changes)
            return
        c = np.ascontiguousarray  # (no copies of the searches' arrays; one compiled specialisation)
        nk, nval, gk, gval = _track(t, c(i, np.int64), c(j, np.int64), _EMPTY_I if ids is None else c(ids, np.int64),
                                    ids is not None, c(d_h, np.float64), c(d_v, np.float64), okey, oval)
        if gk.size:  # the events whose pair is absent now
            self._emit(kind, gk, gval, censored=False)
        self._open[kind] = nk, nval

    def _emit(self, kind, key, val, censored):
        n = key.size
        if n == 0:
            return
        rec = np.empty(n, dtype=EVENT_DTYPE)
        rec["kind"] = kind
        rec["a"] = key >> _ID_BITS
        rec["b"] = key & ((1 << _ID_BITS) - 1)
        rec["start_s"] = val[_START]
        rec["end_s"] = val[_LAST]
        rec["min_h_m"] = val[_MIN_H]
        rec["min_v_m"] = val[_MIN_V]
        rec["t_min_s"] = val[_T_MIN]
        rec["censored"] = censored
        rec["required_m"] = np.nan
        self._closed.append(rec)

    def emitted_since(self, mark=0):
        """The events closed since ``mark`` (in the order they closed) and the mark to pass next
        time: for a consumer that reports events as the run goes. Valid until :meth:`events`."""
        if mark >= len(self._closed):
            return np.empty(0, dtype=EVENT_DTYPE), len(self._closed)
        return np.concatenate(self._closed[mark:]), len(self._closed)

    def close_all(self, t):
        """End of run at time ``t``: close every open event (``end_s`` = its last step, censored)."""
        t = float(t)
        for kind in EVENT_KINDS:
            if t < self._last_t[kind]:
                raise ValueError(f"close_all time {t} precedes the last {kind!r} update {self._last_t[kind]}")
            self._emit(kind, *self._open[kind], censored=True)
            self._open[kind] = _empty_open()

    def events(self):
        """All closed events as a structured array (:data:`EVENT_DTYPE`), sorted by (start_s, kind, a, b).

        Fields: kind, a, b (ids, a < b), start_s, end_s, min_h_m, min_v_m, t_min_s, censored. Use
        ``ev["a"]`` etc. for the struct-of-arrays view. Events still open are not included.
        """
        if not self._closed:
            return np.empty(0, dtype=EVENT_DTYPE)
        ev = np.concatenate(self._closed)
        order = np.lexsort((ev["b"], ev["a"], ev["kind"], ev["start_s"]))
        ev = ev[order]
        self._closed = [ev]
        return ev.copy()


# ----------------------------------------------------------------------------------------------
# Benchmark
# ----------------------------------------------------------------------------------------------


def _random_fleet(n, region_nm=400.0, n_rep=1, seed=0, lat0=45.0, lon0=5.0):
    """Random aircraft over a square region (for the benchmark): ECEF ground positions, tangent velocities."""
    from viz_sim.units import DEG, FT, KT, NM

    rng = np.random.default_rng(seed)
    a_wgs, f = 6378137.0, 1.0 / 298.257223563
    e2 = f * (2.0 - f)
    half = 0.5 * region_nm * NM
    east = rng.uniform(-half, half, n)
    north = rng.uniform(-half, half, n)
    lat = lat0 * DEG + north / 6371e3
    lon = lon0 * DEG + east / (6371e3 * np.cos(lat0 * DEG))
    nrad = a_wgs / np.sqrt(1.0 - e2 * np.sin(lat) ** 2)
    x = nrad * np.cos(lat) * np.cos(lon)
    y = nrad * np.cos(lat) * np.sin(lon)
    z = nrad * (1.0 - e2) * np.sin(lat)
    e_hat = np.stack((-np.sin(lon), np.cos(lon), np.zeros(n)))
    n_hat = np.stack((-np.sin(lat) * np.cos(lon), -np.sin(lat) * np.sin(lon), np.cos(lat)))
    speed = rng.uniform(150.0, 250.0, n)
    hdg = rng.uniform(0.0, 2.0 * np.pi, n)
    vel = speed * (np.sin(hdg) * e_hat + np.cos(hdg) * n_hat)
    alt = rng.uniform(0.0, 41000.0 * FT, n)
    vv = rng.choice([-10.0, 0.0, 0.0, 10.0], n)
    rep = rng.integers(0, n_rep, n)
    active = rng.random(n) < 0.95
    return x, y, z, vel[0], vel[1], vel[2], alt, vv, rep, active, 480.0 * KT


def _bench():  # pragma: no cover - manual benchmark
    import time

    from viz_sim.units import FT, NM

    def best(f, reps):
        ts = []
        for _ in range(reps):
            t0 = time.perf_counter()
            out = f()
            ts.append(time.perf_counter() - t0)
        return min(ts), out

    print("region 400 NM square, h_sep 5 NM, v_sep 1000 ft, lookahead 120 s")
    for n, n_rep in ((1_000, 1), (5_000, 1), (10_000, 1), (10_000, 10), (100_000, 1), (100_000, 100)):
        x, y, z, vx, vy, vz, alt, vv, rep, act, vmax = _random_fleet(n, n_rep=n_rep)
        args_l = (x, y, z, alt, rep, act, 5 * NM, 1000 * FT)
        args_p = (x, y, z, vx, vy, vz, alt, vv, rep, act, 5 * NM, 1000 * FT, 120.0, vmax)
        losses(*args_l)
        predicted(*args_p)
        reps = 20 if n <= 10_000 else 2
        tl, out_l = best(lambda a=args_l: losses(*a), reps)
        tp, out_p = best(lambda a=args_p: predicted(*a), reps)
        print(
            f"N={n:>7,} in {n_rep:>3} rep(s): losses {tl * 1e3:8.3f} ms ({out_l[0].size} pairs)   "
            f"predicted {tp * 1e3:8.3f} ms ({out_p[0].size} pairs)"
        )


if __name__ == "__main__":  # pragma: no cover
    _bench()
