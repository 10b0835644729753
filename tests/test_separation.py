"""Loss-of-separation and conflict-prediction search, against independent computations.

* brute force O(N^2) over random batches of several replications (same pair sets, both backends);
* a head-on encounter on a great circle: LoS and the 120 s predicted conflict start when the geometry
  says;
* vertical separation: flight levels exactly 1,000 ft apart are not a loss (strict <);
* the event tracker over a synthetic sequence;
* N = 100,000 runs (no N x N allocation).
"""

import itertools

import numpy as np
import pytest

from viz_sim.separation import search as sep
from viz_sim.units import FT, NM

R_EARTH = 6371e3
H_SEP = 5 * NM
V_SEP = 1000 * FT

BACKENDS = ["numpy", "numba"]


def _sphere_fleet(n, n_rep, region_m, seed, alt_max=3000.0, lat0=50.0, lon0=8.0):
    """Random aircraft on a sphere (ground positions, tangent velocities) over a small square region."""
    rng = np.random.default_rng(seed)
    lat = np.radians(lat0) + rng.uniform(-0.5, 0.5, n) * region_m / R_EARTH
    lon = np.radians(lon0) + rng.uniform(-0.5, 0.5, n) * region_m / (R_EARTH * np.cos(np.radians(lat0)))
    up = np.stack((np.cos(lat) * np.cos(lon), np.cos(lat) * np.sin(lon), np.sin(lat)))
    east = np.stack((-np.sin(lon), np.cos(lon), np.zeros(n)))
    north = np.cross(up.T, east.T).T
    pos = R_EARTH * up
    speed = rng.uniform(120.0, 250.0, n)
    hdg = rng.uniform(0, 2 * np.pi, n)
    vel = speed * (np.sin(hdg) * east + np.cos(hdg) * north)
    alt = rng.uniform(0.0, alt_max, n)
    vv = rng.choice([-15.0, -5.0, 0.0, 0.0, 0.0, 5.0, 15.0], n)
    rep = rng.integers(0, n_rep, n)
    active = rng.random(n) < 0.9
    return pos, vel, alt, vv, rep, active, float(speed.max())


def _brute_losses(pos, alt, rep, active, h, v):
    h -= sep.TOL_M
    v -= sep.TOL_M
    d = pos[:, :, None] - pos[:, None, :]
    dh = np.sqrt((d * d).sum(axis=0))
    dv = np.abs(alt[:, None] - alt[None, :])
    ok = (rep[:, None] == rep[None, :]) & active[:, None] & active[None, :]
    ok &= np.triu(np.ones_like(ok), k=1).astype(bool)
    i, j = np.nonzero(ok & (dh < h) & (dv < v))
    return {(int(a), int(b)): (dh[a, b], dv[a, b]) for a, b in zip(i, j, strict=True)}


def _brute_predicted(pos, vel, alt, vv, rep, active, h, v, T, exclude_los=True):
    """Pair-by-pair interval intersection with the textbook quadratic formula."""
    h -= sep.TOL_M
    v -= sep.TOL_M
    out = {}
    for a, b in itertools.combinations(np.flatnonzero(active), 2):
        if rep[a] != rep[b]:
            continue
        dp = pos[:, b] - pos[:, a]
        dvel = vel[:, b] - vel[:, a]
        dz = alt[b] - alt[a]
        dvv = vv[b] - vv[a]
        if exclude_los and dp @ dp < h * h and abs(dz) < v:
            continue
        A, B, C = dvel @ dvel, 2 * (dp @ dvel), dp @ dp - h * h
        if A == 0:
            hor = (-np.inf, np.inf) if C < 0 else None
        else:
            disc = B * B - 4 * A * C
            hor = ((-B - np.sqrt(disc)) / (2 * A), (-B + np.sqrt(disc)) / (2 * A)) if disc > 0 else None
        if dvv == 0:
            ver = (-np.inf, np.inf) if abs(dz) < v else None
        else:
            ver = tuple(sorted(((-v - dz) / dvv, (v - dz) / dvv)))
        if hor is None or ver is None:
            continue
        lo, hi = max(hor[0], ver[0]), min(hor[1], ver[1])
        if not (lo < hi and lo < T and hi > 0):
            continue
        lo, hi = max(lo, 0.0), min(hi, T)
        t = lo if A == 0 else min(max(-(dp @ dvel) / A, lo), hi)
        out[(int(a), int(b))] = (t, np.linalg.norm(dp + dvel * t), abs(dz + dvv * t))
    return out


def _as_dict(res):
    i, j, *cols = res
    return {(int(a), int(b)): tuple(c[k] for c in cols) for k, (a, b) in enumerate(zip(i, j, strict=True))}


# ---------------------------------------------------------------------------------------------
# (a) brute force
# ---------------------------------------------------------------------------------------------


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_losses_match_brute_force(seed, backend):
    pos, vel, alt, vv, rep, active, vmax = _sphere_fleet(400, n_rep=3, region_m=50 * NM, seed=seed)
    got = sep.losses(*pos, alt, rep, active, H_SEP, V_SEP, backend=backend)
    i, j = got[0], got[1]
    assert np.all(i < j)
    assert np.all(np.diff(i * 10_000 + j) > 0)  # sorted by (i, j), no duplicates
    got = _as_dict(got)
    ref = _brute_losses(pos, alt, rep, active, H_SEP, V_SEP)
    assert len(ref) > 50  # the configuration does exercise the search
    assert set(got) == set(ref)
    for k, (dh, dv) in ref.items():
        assert got[k][0] == pytest.approx(dh, rel=1e-12)
        assert got[k][1] == pytest.approx(dv, rel=1e-12, abs=1e-9)


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_predicted_match_brute_force(seed, backend):
    pos, vel, alt, vv, rep, active, vmax = _sphere_fleet(400, n_rep=3, region_m=100 * NM, seed=seed)
    T = 120.0
    got = _as_dict(sep.predicted(*pos, *vel, alt, vv, rep, active, H_SEP, V_SEP, T, vmax, backend=backend))
    ref = _brute_predicted(pos, vel, alt, vv, rep, active, H_SEP, V_SEP, T)
    assert len(ref) > 50
    assert set(got) == set(ref)
    for k, (t, dh, dv) in ref.items():
        np.testing.assert_allclose(got[k], (t, dh, dv), rtol=1e-9, atol=1e-6)
        assert 0.0 <= got[k][0] <= T

    # semantics by dense sampling: a pair that violates both minima at a sampled time is reported,
    # and every reported pair violates both (to rounding) at its t_cpa
    ts = np.arange(0.0, T + 1e-9, 0.25)
    for a, b in itertools.combinations(np.flatnonzero(active), 2):
        if rep[a] != rep[b]:
            continue
        dp = (pos[:, b] - pos[:, a])[:, None] + (vel[:, b] - vel[:, a])[:, None] * ts
        dh = np.sqrt((dp * dp).sum(axis=0))
        dv = np.abs(alt[b] - alt[a] + (vv[b] - vv[a]) * ts)
        in_los_now = dh[0] < H_SEP - sep.TOL_M and dv[0] < V_SEP - sep.TOL_M
        if np.any((dh < H_SEP - 1.0) & (dv < V_SEP - 1.0)) and not in_los_now:
            assert (a, b) in got
    for _t, dh, dv in got.values():
        assert dh <= H_SEP * (1 + 1e-9) and dv <= V_SEP * (1 + 1e-9)


@pytest.mark.parametrize("backend", BACKENDS)
def test_predicted_finds_pairs_that_meet_at_the_end_of_the_look_ahead(backend):
    """The probe hashes the middles of the paths (cells of h + v_max T, not h + 2 v_max T): pairs set
    up to come within the minima only in the last seconds of the look-ahead, closing head-on at up to
    twice the fleet's top speed and, vertically, climbing into descending traffic, are all found, and
    no more than the brute force finds."""
    rng = np.random.default_rng(11)
    T, n = 120.0, 300
    lat0, lon0 = np.radians(48.0), np.radians(2.0)
    up0 = np.array([np.cos(lat0) * np.cos(lon0), np.cos(lat0) * np.sin(lon0), np.sin(lat0)])
    east0 = np.array([-np.sin(lon0), np.cos(lon0), 0.0])
    north0 = np.cross(up0, east0)
    pos, vel, alt, vv = np.zeros((3, 2 * n)), np.zeros((3, 2 * n)), np.zeros(2 * n), np.zeros(2 * n)
    for k in range(n):
        brg = rng.uniform(0, 2 * np.pi)
        u = np.sin(brg) * east0 + np.cos(brg) * north0
        # (every other pair at the fleet's top speeds, where the middles are farthest apart)
        s1, s2 = (250.0, 250.0) if k % 2 else rng.uniform(120.0, 250.0, 2)
        vv1, vv2 = (15.0, -15.0) if k % 2 else (rng.uniform(5.0, 15.0), -rng.uniform(5.0, 15.0))
        # apart by what they close in T (plus the minimum), within +-1 %: half meet just before T
        d = (H_SEP + (s1 + s2) * T) * rng.uniform(0.99, 1.01)
        a = R_EARTH * up0 + rng.uniform(-50e3, 50e3) * east0
        pos[:, 2 * k], pos[:, 2 * k + 1] = a, a + d * u
        vel[:, 2 * k], vel[:, 2 * k + 1] = s1 * u, -s2 * u
        # and vertically: the climber below the descender by what they close by then (up to 3,600 m)
        dz = (vv1 - vv2) * (d - H_SEP) / (s1 + s2) * rng.uniform(0.99, 1.01)
        alt[2 * k], alt[2 * k + 1] = 3000.0, 3000.0 + dz
        vv[2 * k], vv[2 * k + 1] = vv1, vv2
    rep = np.repeat(np.arange(n), 2)
    active = np.ones(2 * n, bool)
    got = _as_dict(sep.predicted(*pos, *vel, alt, vv, rep, active, H_SEP, V_SEP, T, backend=backend))
    ref = _brute_predicted(pos, vel, alt, vv, rep, active, H_SEP, V_SEP, T)
    assert 0.3 * n < len(ref) < 0.7 * n  # about half the pairs meet inside the look-ahead
    assert set(got) == set(ref)
    late = [t for t, _dh, _dv in ref.values() if t > 0.97 * T]
    assert len(late) > 0.1 * n  # and many of them only in its last seconds
    for k, (t, dh, dv) in ref.items():
        np.testing.assert_allclose(got[k], (t, dh, dv), rtol=1e-9, atol=1e-6)


@pytest.mark.parametrize("backend", BACKENDS)
def test_predicted_with_los_is_union(backend):
    """exclude_los=False adds exactly the current losses to the predicted conflicts."""
    pos, vel, alt, vv, rep, active, vmax = _sphere_fleet(400, n_rep=2, region_m=60 * NM, seed=7)
    args = (*pos, *vel, alt, vv, rep, active, H_SEP, V_SEP, 60.0, vmax)
    pred = set(_as_dict(sep.predicted(*args, backend=backend)))
    both = set(_as_dict(sep.predicted(*args, exclude_los=False, backend=backend)))
    los = set(_as_dict(sep.losses(*pos, alt, rep, active, H_SEP, V_SEP, backend=backend)))
    assert los and pred
    assert not (pred & los)
    assert both == pred | los


def test_numpy_chunks(monkeypatch):
    """The numpy path gives the same answer when its candidates are split into many small chunks."""
    pos, vel, alt, vv, rep, active, vmax = _sphere_fleet(400, n_rep=2, region_m=60 * NM, seed=11)
    full_l = sep.losses(*pos, alt, rep, active, H_SEP, V_SEP, backend="numpy")
    full_p = sep.predicted(*pos, *vel, alt, vv, rep, active, H_SEP, V_SEP, 90.0, vmax, backend="numpy")
    monkeypatch.setattr(sep, "_CHUNK", 37)
    for a, b in zip(full_l, sep.losses(*pos, alt, rep, active, H_SEP, V_SEP, backend="numpy"), strict=True):
        np.testing.assert_array_equal(a, b)
    chunked_p = sep.predicted(*pos, *vel, alt, vv, rep, active, H_SEP, V_SEP, 90.0, vmax, backend="numpy")
    for a, b in zip(full_p, chunked_p, strict=True):
        np.testing.assert_array_equal(a, b)


def test_probe_from_its_last_order_finds_what_a_fresh_probe_finds():
    """A probe kept between calls (``cache``) starts its sort from the last call's key order. Over a
    run of probes in which the aircraft fly on, some appear and some leave, it must give, bit for
    bit, the rows of a probe without a cache, and the pairs of the brute force."""
    pos, vel, alt, vv, rep, active, vmax = _sphere_fleet(400, n_rep=2, region_m=80 * NM, seed=13)
    rng = np.random.default_rng(3)
    cache = {}
    T = 120.0
    for _call in range(12):
        args = (*pos, *vel, alt, vv, rep, active, H_SEP, V_SEP, T, vmax)
        kept = sep.predicted(*args, cache=cache)
        fresh = sep.predicted(*args)
        for a, b in zip(kept, fresh, strict=True):
            np.testing.assert_array_equal(a, b)
        ref = _brute_predicted(pos, vel, alt, vv, rep, active, H_SEP, V_SEP, T)
        assert set(_as_dict(kept)) == set(ref)
        order = cache["probe order"]
        assert np.array_equal(np.sort(order), np.flatnonzero(active))  # the active aircraft, each once
        pos = pos + vel * 20.0  # (20 s on: a few cross a cell)
        flip = rng.random(active.size) < 0.03  # a few appear, a few leave
        active = active ^ flip


def test_losses_from_the_last_order_find_what_a_fresh_search_finds():
    """The losses' search kept between calls (``cache``, as a pair list's rebuilds keep it) sorts
    from the last call's order: over calls in which the aircraft fly on, appear and leave, the
    same rows, bit for bit, as a search without a cache, and the brute force's pairs."""
    pos, vel, alt, vv, rep, active, vmax = _sphere_fleet(400, n_rep=3, region_m=50 * NM, seed=17)
    rng = np.random.default_rng(5)
    cache = {}
    for _call in range(10):
        kept = sep.losses(*pos, alt, rep, active, H_SEP, V_SEP, cache=cache)
        fresh = sep.losses(*pos, alt, rep, active, H_SEP, V_SEP)
        for a, b in zip(kept, fresh, strict=True):
            np.testing.assert_array_equal(a, b)
        assert set(_as_dict(kept)) == set(_brute_losses(pos, alt, rep, active, H_SEP, V_SEP))
        assert np.array_equal(np.sort(cache["hash order"]), np.flatnonzero(active))
        pos = pos + vel * 15.0
        active = active ^ (rng.random(active.size) < 0.03)


@pytest.mark.parametrize("n_rep", [1, 3, 40])
def test_probe_by_the_cells_table_and_by_the_walk_are_the_same(monkeypatch, n_rep):
    """The probe takes its cells' neighbour runs from a table (:func:`_cell_starts`) where it fits,
    else by walking the sorted keys: the two give the same rows, bit for bit, and the brute
    force's pairs (with many replications the table does not fit: then both are the walk)."""
    pos, vel, alt, vv, rep, active, vmax = _sphere_fleet(400, n_rep=n_rep, region_m=100 * NM, seed=19)
    args = (*pos, *vel, alt, vv, rep, active, H_SEP, V_SEP, 120.0, vmax)
    with_table = sep.predicted(*args)
    monkeypatch.setattr(sep, "CELL_TABLE_PER_AIRCRAFT", 0)
    walked = sep.predicted(*args)
    for a, b in zip(with_table, walked, strict=True):
        np.testing.assert_array_equal(a, b)
    assert set(_as_dict(walked)) == set(_brute_predicted(pos, vel, alt, vv, rep, active, H_SEP, V_SEP, 120.0))


@pytest.mark.parametrize("n_rep", [1, 40])
def test_losses_by_the_cells_table_and_by_the_walk_are_the_same(monkeypatch, n_rep):
    """The losses' search (a pair list's rebuild) as the probe: table and walk give the same rows."""
    pos, vel, alt, vv, rep, active, vmax = _sphere_fleet(400, n_rep=n_rep, region_m=50 * NM, seed=23)
    with_table = sep.losses(*pos, alt, rep, active, H_SEP, V_SEP)
    monkeypatch.setattr(sep, "CELL_TABLE_PER_AIRCRAFT", 0)
    walked = sep.losses(*pos, alt, rep, active, H_SEP, V_SEP)
    for a, b in zip(with_table, walked, strict=True):
        np.testing.assert_array_equal(a, b)
    assert set(_as_dict(walked)) == set(_brute_losses(pos, alt, rep, active, H_SEP, V_SEP))


def test_cells_table_holds_each_keys_first_position():
    """:func:`_cell_starts` against numpy's searchsorted: entry e is the first position whose key is
    at least ks[0] + e, up to the last key a neighbour run names; empty past its size limit."""
    rng = np.random.default_rng(2)
    ks = np.sort(rng.integers(100, 900, 500)).astype(np.int64)
    offs = sep._forward_offsets(7, 70)
    cs = sep._cell_starts(ks, offs, 10_000)
    e = np.arange(cs.size)
    assert cs.size == ks[-1] - ks[0] + offs[3, 1] + 3
    np.testing.assert_array_equal(cs, np.searchsorted(ks, ks[0] + e, side="left"))
    assert sep._cell_starts(ks, offs, cs.size - 1).size == 0


def test_insertion_sort_of_nearly_sorted_keys_and_its_budget():
    """:func:`_insertion_sorted` sorts nearly sorted orders, each key kept with its aircraft, and
    gives up on a reversed one (past its budget of moves) with a permutation of what it was given."""
    rng = np.random.default_rng(0)
    keys = rng.integers(0, 50, 3000) * 10_000 + rng.permutation(3000)  # (unique: the lowest must come first)
    seq = np.arange(3000) * 7
    nearly = np.argsort(keys + rng.random(3000) * 300)
    late = np.concatenate((nearly[5:], nearly[:5]))  # (as new aircraft come: at the end, keys the lowest)
    for order in (nearly, late):
        ks, sq, done = sep._insertion_sorted(keys[order], seq[order])
        assert done
        assert np.all(np.diff(ks) > 0)
        np.testing.assert_array_equal(ks, keys[sq // 7])
    ks, sq, done = sep._insertion_sorted(keys[::-1], seq[::-1])
    assert not done
    np.testing.assert_array_equal(ks, keys[sq // 7])
    np.testing.assert_array_equal(np.sort(sq), seq)


def test_v_max_too_small_is_safe():
    """An understated v_max does not lose conflicts (the actual maximum speed is used)."""
    pos, vel, alt, vv, rep, active, vmax = _sphere_fleet(300, n_rep=1, region_m=150 * NM, seed=5)
    args = (*pos, *vel, alt, vv, rep, active, H_SEP, V_SEP, 120.0)
    ref = set(_as_dict(sep.predicted(*args, vmax)))
    assert set(_as_dict(sep.predicted(*args, 1.0))) == ref
    assert set(_as_dict(sep.predicted(*args, None))) == ref


def test_empty_and_inactive():
    z = np.zeros(3)
    out = sep.losses(z, z, z, z, np.zeros(3, int), np.zeros(3, bool), H_SEP, V_SEP)
    assert all(a.size == 0 for a in out)
    out = sep.predicted(z, z, z, z, z, z, z, z, np.zeros(3, int), np.array([True, False, False]), H_SEP, V_SEP, 60.0)
    assert all(a.size == 0 for a in out)
    # identical aircraft in different replications never interact
    one = np.full(2, R_EARTH)
    out = sep.losses(one, z[:2], z[:2], z[:2], np.array([0, 1]), np.ones(2, bool), H_SEP, V_SEP)
    assert out[0].size == 0


# ---------------------------------------------------------------------------------------------
# (b) head-on encounter
# ---------------------------------------------------------------------------------------------


def test_head_on_encounter():
    """Two aircraft on one great circle, same level, closing at 2 x 230 m/s from 40 NM."""
    lat, lon, hdg = np.radians(50.0), np.radians(8.0), np.radians(70.0)
    u = np.array([np.cos(lat) * np.cos(lon), np.cos(lat) * np.sin(lon), np.sin(lat)])
    east = np.array([-np.sin(lon), np.cos(lon), 0.0])
    north = np.cross(u, east)
    w = np.sin(hdg) * east + np.cos(hdg) * north  # the great circle through u in direction w
    speed, d0, dt, T = 230.0, 40 * NM, 1.0, 120.0

    def state(t):
        s = np.array([-d0 / 2 + speed * t, d0 / 2 - speed * t])  # arc positions
        sgn = np.array([1.0, -1.0])
        th = s / R_EARTH
        pos = R_EARTH * (np.cos(th)[None] * u[:, None] + np.sin(th)[None] * w[:, None])
        vel = speed * sgn * (-np.sin(th)[None] * u[:, None] + np.cos(th)[None] * w[:, None])
        return pos, vel

    alt = np.full(2, 35000 * FT)
    vv = np.zeros(2)
    rep = np.zeros(2, dtype=int)
    act = np.ones(2, dtype=bool)
    ids = np.array([17, 4])
    tr = sep.EventTracker()
    first_pred = None
    for t in np.arange(0.0, 260.0, dt):
        pos, vel = state(t)
        i, j, dh, dv = sep.losses(*pos, alt, rep, act, H_SEP, V_SEP)
        tr.update(t, i, j, dh, dv, "los", ids=ids)
        i, j, tc, dh, dv = sep.predicted(*pos, *vel, alt, vv, rep, act, H_SEP, V_SEP, T, speed)
        if i.size and first_pred is None:
            first_pred = (t, tc[0], dh[0])
        tr.update(t, i, j, dh, dv, "predicted", ids=ids)
    tr.close_all(t)
    ev = tr.events()
    los = ev[ev["kind"] == "los"]
    pred = ev[ev["kind"] == "predicted"]
    assert len(los) == 1 and len(pred) == 1
    assert (los["a"][0], los["b"][0]) == (4, 17)

    # geometry: chord < 5 NM once the arc separation is below 2 R asin(h / 2R)
    arc_h = 2 * R_EARTH * np.arcsin(H_SEP / (2 * R_EARTH))
    t_los = (d0 - arc_h) / (2 * speed)  # 140.9 s
    t_meet = d0 / (2 * speed)
    assert abs(los["start_s"][0] - np.ceil(t_los)) <= 1
    assert abs(los["end_s"][0] - np.floor(2 * t_meet - t_los)) <= 1
    assert los["min_h_m"][0] < 2 * speed * dt
    assert abs(los["t_min_s"][0] - t_meet) <= 1
    assert los["min_v_m"][0] == 0.0
    assert not los["censored"][0]

    # predicted ~120 s before, and handed over to the LoS event (LoS pairs excluded from predicted)
    assert abs((los["start_s"][0] - pred["start_s"][0]) - T) <= 1
    assert pred["end_s"][0] == los["start_s"][0] - dt
    t0, tc, dh = first_pred
    assert t0 == pred["start_s"][0]
    assert tc == pytest.approx(T, abs=1.5) and dh < H_SEP


# ---------------------------------------------------------------------------------------------
# (c) vertical separation
# ---------------------------------------------------------------------------------------------


@pytest.mark.parametrize("backend", BACKENDS)
def test_vertical_separation_strict(backend):
    """Same ground position, flight levels exactly 1,000 ft apart: no loss, no predicted conflict."""
    fl = np.arange(10, 450, 10)
    n = fl.size
    x = np.full(2 * n, R_EARTH)
    zero = np.zeros(2 * n)
    rep = np.repeat(np.arange(n), 2)  # one pair per replication
    act = np.ones(2 * n, dtype=bool)
    alt = np.stack((fl * 100 * FT, (fl + 10) * 100 * FT), axis=1).ravel()
    assert np.any(np.diff(alt)[::2] < V_SEP)  # rounding does put some pairs below 304.8 m
    assert sep.losses(x, zero, zero, alt, rep, act, H_SEP, V_SEP, backend=backend)[0].size == 0
    vel = (zero, np.full(2 * n, 200.0), zero)
    res = sep.predicted(x, zero, zero, *vel, alt, zero, rep, act, H_SEP, V_SEP, 120.0, backend=backend)
    assert res[0].size == 0

    alt_999 = np.stack((fl * 100 * FT, fl * 100 * FT + 999 * FT), axis=1).ravel()
    i, j, dh, dv = sep.losses(x, zero, zero, alt_999, rep, act, H_SEP, V_SEP, backend=backend)
    np.testing.assert_array_equal(i, np.arange(0, 2 * n, 2))
    np.testing.assert_array_equal(j, i + 1)
    np.testing.assert_allclose(dv, 999 * FT)
    np.testing.assert_array_equal(dh, 0.0)

    # the lower one climbing at 1,000 ft/min: predicted, entering the 1,000 ft band at once
    vv = np.tile([1000 * FT / 60, 0.0], n)
    i, j, tc, dh, dv = sep.predicted(x, zero, zero, *vel, alt, vv, rep, act, H_SEP, V_SEP, 120.0, backend=backend)
    assert i.size == n
    np.testing.assert_allclose(tc, 0.0, atol=1e-6)
    np.testing.assert_allclose(dh, 0.0)


# ---------------------------------------------------------------------------------------------
# (d) event tracker
# ---------------------------------------------------------------------------------------------


def _ev(ev, kind, a, b):
    sel = ev[(ev["kind"] == kind) & (ev["a"] == a) & (ev["b"] == b)]
    return sel


def test_event_tracker_sequence():
    tr = sep.EventTracker()
    E = np.empty(0)
    # t = 0: (1,2) and (3,5)
    tr.update(0.0, [1, 5], [2, 3], [100.0, 50.0], [10.0, 20.0], "los")
    tr.update(0.0, [1], [2], [400.0], [0.0], "predicted")
    assert tr.n_open() == 3 and tr.n_open("los") == 2
    # t = 1: (2,1) reversed order, closer; (3,5) farther; (7,8) new
    tr.update(1.0, [2, 3, 7], [1, 5, 8], [80.0, 60.0, 10.0], [15.0, 5.0, 1.0], "los")
    tr.update(1.0, E, E, E, E, "predicted")  # predicted (1,2) closes
    # t = 2: only (1,2), slightly farther
    tr.update(2.0, [1], [2], [90.0], [2.0], "los")
    tr.update(2.0, E, E, E, E, "predicted")
    # t = 3: (3,5) comes back -> a new event; (1,2) gone
    tr.update(3.0, [3], [5], [70.0], [30.0], "los")
    tr.update(3.0, E, E, E, E, "predicted")
    assert tr.n_open() == 1
    tr.close_all(4.0)
    assert tr.n_open() == 0
    ev = tr.events()
    assert ev.dtype == sep.EVENT_DTYPE
    assert len(ev) == 5
    assert list(ev["start_s"]) == sorted(ev["start_s"])

    (e,) = _ev(ev, "los", 1, 2)
    assert (e["start_s"], e["end_s"], e["min_h_m"], e["min_v_m"], e["t_min_s"]) == (0.0, 2.0, 80.0, 2.0, 1.0)
    assert not e["censored"]
    e1, e2 = _ev(ev, "los", 3, 5)
    assert (e1["start_s"], e1["end_s"], e1["min_h_m"], e1["min_v_m"], e1["t_min_s"]) == (0.0, 1.0, 50.0, 5.0, 0.0)
    assert not e1["censored"]
    assert (e2["start_s"], e2["end_s"], e2["min_h_m"], e2["min_v_m"], e2["t_min_s"]) == (3.0, 3.0, 70.0, 30.0, 3.0)
    assert e2["censored"]
    (e,) = _ev(ev, "los", 7, 8)
    assert (e["start_s"], e["end_s"], e["min_h_m"]) == (1.0, 1.0, 10.0)
    (e,) = _ev(ev, "predicted", 1, 2)
    assert (e["start_s"], e["end_s"], e["min_h_m"], e["min_v_m"]) == (0.0, 0.0, 400.0, 0.0)


def test_event_tracker_ids_duplicates_and_errors():
    tr = sep.EventTracker()
    ids = np.array([1000, 2**31 - 1, 5])
    # index pairs (0,1) twice (keep the smaller distances) and (2,0)
    tr.update(10.0, [0, 1, 2], [1, 0, 0], [30.0, 20.0, 5.0], [1.0, 3.0, 2.0], "los", ids=ids)
    tr.close_all(10.0)
    ev = tr.events()
    assert len(ev) == 2
    (e,) = _ev(ev, "los", 1000, 2**31 - 1)
    assert (e["min_h_m"], e["min_v_m"]) == (20.0, 1.0)
    (e,) = _ev(ev, "los", 5, 1000)
    assert e["min_h_m"] == 5.0
    with pytest.raises(ValueError):
        tr.update(11.0, [0], [2**31], [1.0], [1.0], "los")
    with pytest.raises(ValueError):
        tr.update(11.0, [0], [1], [1.0], [1.0], "near-miss")
    tr.update(12.0, [0], [1], [1.0], [1.0], "los")
    with pytest.raises(ValueError):
        tr.update(11.0, [0], [1], [1.0], [1.0], "los")


def test_event_tracker_many_pairs_vectorised():
    """Random pair sets over many steps: every event matches a direct per-pair reconstruction."""
    rng = np.random.default_rng(3)
    universe = np.array([(a, b) for a in range(30) for b in range(a + 1, 30)])
    steps = []
    tr = sep.EventTracker()
    for t in range(60):
        pick = universe[rng.random(len(universe)) < 0.15]
        dh = rng.uniform(0, 100, len(pick))
        dv = rng.uniform(0, 100, len(pick))
        flip = rng.random(len(pick)) < 0.5  # order within a pair does not matter
        i = np.where(flip, pick[:, 1], pick[:, 0])
        j = np.where(flip, pick[:, 0], pick[:, 1])
        tr.update(float(t), i, j, dh, dv, "los")
        steps.append({(int(a), int(b)): (h, v) for (a, b), h, v in zip(pick, dh, dv, strict=True)})
    tr.close_all(59.0)
    ev = tr.events()
    ref = []
    for a, b in map(tuple, universe):
        cur = None
        for t, st in enumerate(steps + [{}]):
            if (a, b) in st:
                h, v = st[(a, b)]
                if cur is None:
                    cur = [t, t, h, v, t]
                else:
                    cur[1] = t
                    if h < cur[2]:
                        cur[2], cur[4] = h, t
                    cur[3] = min(cur[3], v)
            elif cur is not None:
                ref.append((a, b, *cur))
                cur = None
    got = sorted(
        (int(e["a"]), int(e["b"]), e["start_s"], e["end_s"], e["min_h_m"], e["min_v_m"], e["t_min_s"]) for e in ev
    )
    assert got == sorted(tuple(float(x) if k >= 2 else x for k, x in enumerate(r)) for r in ref)
    assert np.all(ev["censored"] == (ev["end_s"] == 59.0))


# ---------------------------------------------------------------------------------------------
# (e) large N
# ---------------------------------------------------------------------------------------------


def test_large_n_runs():
    """N = 100,000 aircraft (400 NM square, 10 replications) without any N x N allocation."""
    n = 100_000
    pos, vel, alt, vv, rep, active, vmax = _sphere_fleet(n, n_rep=10, region_m=400 * NM, seed=1, alt_max=12500.0)
    i, j, dh, dv = sep.losses(*pos, alt, rep, active, H_SEP, V_SEP)
    assert i.size > 0 and np.all(rep[i] == rep[j]) and np.all(dh < H_SEP) and np.all(dv < V_SEP)
    i, j, tc, dh, dv = sep.predicted(*pos, *vel, alt, vv, rep, active, H_SEP, V_SEP, 120.0, vmax)
    assert i.size > 0 and np.all(rep[i] == rep[j]) and np.all((tc >= 0) & (tc <= 120.0))


@pytest.mark.parametrize("field", ["vx", "vv"])
@pytest.mark.parametrize("pos", [0, 199])
def test_predicted_rejects_a_non_finite_active_velocity(field, pos):
    x, y, z, vx, vy, vz, alt, vv, rep, active, _vmax = sep._random_fleet(200, seed=3)
    active[:] = True
    (vx if field == "vx" else vv)[pos] = np.nan  # first or last: a NaN must not be overwritten
    with pytest.raises(ValueError, match="non-finite"):
        sep.predicted(x, y, z, vx, vy, vz, alt, vv, rep, active, H_SEP, V_SEP, 120.0)
    active[pos] = False  # an inactive aircraft's state is not looked at
    sep.predicted(x, y, z, vx, vy, vz, alt, vv, rep, active, H_SEP, V_SEP, 120.0)
