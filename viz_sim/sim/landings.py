"""What a run's landings on one runway measure: the landing rate over the saturated period, the
delay, and the spacing at the threshold per leader-follower pair of wake categories. Read from the
run itself (:class:`viz_sim.sim.arrival_manager.FinalObserver`'s landings and distances to go),
never from the plan. SI in, SI out (the job converts at its edge).

The saturated period: the longest run of consecutive landings in which every follower was held to
its slot by the one before it (its slot is the leader's plus the required interval, not its own
estimate: the queue never emptied). Landings per hour over it: (n - 1) x 3600 / (its last landing -
its first), the rate the runway gives while there is always someone waiting.
"""

from __future__ import annotations

import math

import numpy as np

#: a follower is held by its leader when its slot exceeds its estimate by more than this (s)
HELD_TOL_S = 0.5


def saturated_period(slot_s, eta_s, landed_s) -> tuple[int, int]:
    """(first, last) indices (landing order) of the longest run of held followers and their leader;
    (0, -1) when no follower was held."""
    held = (np.asarray(slot_s) - np.asarray(eta_s) > HELD_TOL_S) & np.isfinite(landed_s)
    best, run_start = (0, -1), None
    for k in range(1, held.size):  # (a scan over the landing order; a run needs its leader at k-1)
        if held[k]:
            if run_start is None:
                run_start = k - 1
            if best[1] - best[0] < k - run_start:
                best = (run_start, k)
        else:
            run_start = None
    return best


def landing_rate_per_h(landed_s, first: int, last: int) -> float:
    """(n - 1) x 3600 / (last landing - first) over landings first..last (NaN: under two)."""
    if last <= first:
        return math.nan
    span = float(landed_s[last] - landed_s[first])
    return (last - first) * 3600.0 / span if span > 0 else math.nan


def threshold_spacing(t, to_go, landed, order) -> np.ndarray:
    """Per landing after the first (landing order ``order``, flight indices): the follower's distance
    to go (m) when its leader crossed the threshold (``landed``: the crossing times; the follower's
    distance interpolated between the steps; NaN if it was not on the final then).

    ``t``, ``to_go``: the observer's step times and (steps, flights) distances (NaN off the final)."""
    out = np.full(len(order), np.nan)
    for k in range(1, len(order)):
        lead, fol = order[k - 1], order[k]
        if not np.isfinite(landed[lead]):
            continue
        s = int(np.searchsorted(t, landed[lead]))
        if 0 < s < t.size:
            w = (landed[lead] - t[s - 1]) / (t[s] - t[s - 1])
            out[k] = (1.0 - w) * to_go[s - 1, fol] + w * to_go[s, fol]
    return out


def pair_spacing(categories, spacing_m, interval_s, required_m=None) -> dict[str, dict]:
    """``"LEADER-FOLLOWER"`` -> n, mean and minimum spacing (m) and interval (s), and the least
    required (m) where given; ``categories`` in landing order, the others per landing (NaN first)."""
    out: dict[str, dict] = {}
    for k in range(1, len(categories)):
        key = f"{categories[k - 1]}-{categories[k]}"
        out.setdefault(key, {"s": [], "dt": [], "req": []})
        out[key]["s"].append(spacing_m[k])
        out[key]["dt"].append(interval_s[k])
        if required_m is not None:
            out[key]["req"].append(required_m[k])
    res = {}
    for key in sorted(out):
        s = np.asarray(out[key]["s"], dtype=float)
        dt = np.asarray(out[key]["dt"], dtype=float)
        fin = s[np.isfinite(s)]
        res[key] = {"n": int(s.size), "mean_m": float(fin.mean()) if fin.size else math.nan,
                    "min_m": float(fin.min()) if fin.size else math.nan,
                    "mean_interval_s": float(np.nanmean(dt)) if np.isfinite(dt).any() else math.nan,
                    "min_interval_s": float(np.nanmin(dt)) if np.isfinite(dt).any() else math.nan}
        if out[key]["req"]:
            res[key]["required_m"] = float(np.nanmin(out[key]["req"]))
    return res


def final_time_s(t, to_go, crossed, distance_m) -> np.ndarray:
    """Per flight the time (s) it took over its last ``distance_m`` to the threshold: its crossing
    ``crossed`` less the time its distance to go was ``distance_m`` (interpolated between the steps
    on its final, from the last step at or beyond it); NaN where it did not land or was not on the
    final that far out. ``distance_m``: one distance (returns (flights,)) or a 1-D array of them
    (returns (flights, distances)).

    ``t``, ``to_go``: the observer's step times and (steps, flights) distances (NaN off the final)."""
    d = np.atleast_1d(np.asarray(distance_m, dtype=float))
    out = np.full((np.size(crossed), d.size), np.nan)
    for k in np.flatnonzero(np.isfinite(crossed)):  # (once per landing, after the run)
        on = np.flatnonzero(np.isfinite(to_go[:, k]) & (t <= crossed[k]))
        x, tk = to_go[on, k], t[on]
        beyond = x[None, :] >= d[:, None]  # (distances, steps on the final)
        j = x.size - 1 - np.argmax(beyond[:, ::-1], axis=1)  # (the last step at or beyond each)
        ok = beyond.any(axis=1) & (j + 1 < x.size)
        j = j[ok]
        w = (x[j] - d[ok]) / (x[j] - x[j + 1])
        out[k, ok] = crossed[k] - (tk[j] + w * (tk[j + 1] - tk[j]))
    return out[:, 0] if np.ndim(distance_m) == 0 else out


#: the time-to-go profiles' grid step (m) and the share of a category's flights that must reach a
#: grid point for it to be part of the category's profile (beyond, its last speed: see below)
PROFILE_STEP_M = 100.0
PROFILE_COVER = 0.8


def category_profiles(t, to_go, crossed, cats, present, reach_m: float) -> tuple[np.ndarray, np.ndarray]:
    """Each category's mean time-to-go profile (s) on a grid from 0 to ``reach_m``: per flight
    :func:`final_time_s` at each distance; per category the mean over the flights that were on the
    final as far out as PROFILE_COVER of them were; beyond that distance (the flights were not yet on
    the final, where the observer does not follow them) the profile goes on at its last kilometre's
    speed. ``cats``: per flight (columns of ``to_go``) its category index; ``present``: the indices
    wanted, in order. Returns (grid, profiles (len(present), grid))."""
    grid = np.arange(0.0, reach_m + PROFILE_STEP_M, PROFILE_STEP_M)
    per = final_time_s(t, to_go, crossed, grid)  # (flights, grid)
    per[:, 0] = 0.0
    out = np.empty((len(present), grid.size))
    for r, c in enumerate(present):
        rows = per[(np.asarray(cats) == c) & np.isfinite(crossed)]
        far = np.array([grid[np.flatnonzero(np.isfinite(p))[-1]] for p in rows])
        cover = float(np.quantile(far, 1.0 - PROFILE_COVER))
        keep = rows[far >= cover]
        n = int(np.searchsorted(grid, cover, side="right"))
        mean = keep[:, :n].mean(axis=0)
        back = max(n - 1 - int(1000.0 / PROFILE_STEP_M), 0)
        pace = (mean[n - 1] - mean[back]) / max(grid[n - 1] - grid[back], 1.0)  # (s per m)
        out[r, :n] = mean
        out[r, n:] = mean[n - 1] + (grid[n:] - grid[n - 1]) * pace
    return grid, out


def category_ratio(to_go, ratio, cats, present, grid) -> np.ndarray:
    """Each category's mean GS / TAS (len(present), grid) at the distances to go ``grid``, from the
    flights' flown ``ratio`` and ``to_go`` (steps, flights; NaN off the final); beyond where a
    flight was on the final, its nearest value there; 1 for a category never seen on it."""
    out = np.ones((len(present), np.size(grid)))
    for r, c in enumerate(present):
        rows = []
        for k in np.flatnonzero(np.asarray(cats) == c):
            ok = np.isfinite(to_go[:, k]) & np.isfinite(ratio[:, k])
            if ok.sum() < 2:
                continue
            x, q = to_go[ok, k], ratio[ok, k]
            order = np.argsort(x)
            rows.append(np.interp(grid, x[order], q[order]))
        if rows:
            out[r] = np.mean(rows, axis=0)
    return out


def capacity_as_flown(categories, names, separation_m, rot_s, final_s, sep_ref_m: float, common_path_m: float,
                      first: int, last: int, profiles=None, schedule=None) -> dict | None:
    """The analytic capacity (:mod:`viz_sim.airport.capacity`, Eq. 1-5) of the run's own saturated
    period: its landings ``first .. last`` (landing order) give the mix (each category's share) and
    each category's final approach speed, ``sep_ref_m`` over the mean time its flights took over their
    last ``sep_ref_m`` (``final_s``: :func:`final_time_s`, in landing order): the speed that sets the
    closing case at the radar minimum, as flown. ``names``: the table's categories, ``separation_m``
    and ``rot_s`` its matrix and occupancy times; ``categories``: per landing its name. Also the same
    pair times over the sequence as flown (the mean T of its consecutive pairs, not sum p_i p_j T_ij:
    a sequence of 60 is not a random one). ``profiles``: (t, to_go, crossed[, ratio]), the
    observer's, in landing order (``ratio``: GS / TAS on the final, a runway spaced by time: every
    figure's minima then scaled by each category's flown ratio, at the threshold's last
    ``sep_ref_m`` for the constant speeds, along the final for the profiles): then also the pair
    times on each category's time-to-go profile as flown
    (:func:`viz_sim.airport.capacity.pair_times_on_profiles_s`, :func:`category_profiles`), the
    speeds as they vary along the final, not one per category. ``schedule``: (grid, time to go (n,
    grid)), each landing's modelled profile (:mod:`viz_sim.performance.approach_speeds`, in landing
    order, the grid reaching the common path plus the largest minimum; and on a runway spaced by
    time their GS / TAS (n, grid), the minima scaled by it): then also the pair times on each
    category's mean of them, the prediction from the approach's speed law alone. None without a
    saturated period or a speed."""
    from viz_sim.airport.capacity import (
        arrival_capacity,
        expected_interarrival_s,
        landings_per_hour,
        pair_times_on_profiles_s,
    )

    if last <= first:
        return None
    cats = list(categories[first:last + 1])
    idx = np.array([names.index(c) for c in cats])
    times = np.asarray(final_s, dtype=float)[first:last + 1]
    present = sorted(set(idx.tolist()))
    speeds = []
    for c in present:
        tc = times[(idx == c) & np.isfinite(times)]
        if tc.size == 0:
            return None
        speeds.append(sep_ref_m / float(tc.mean()))
    share = np.array([np.count_nonzero(idx == c) for c in present], dtype=float) / idx.size
    sep = np.asarray(separation_m, dtype=float)[np.ix_(present, present)]
    rot = np.asarray(rot_s, dtype=float)[present]
    sl = slice(first, last + 1)
    ratio = None if profiles is None or len(profiles) < 4 else np.asarray(profiles[3], dtype=float)[:, sl]
    r_end = None
    if ratio is not None:  # (the ratio over each category's last sep_ref_m)
        near = np.linspace(0.0, sep_ref_m, 16)
        r_end = category_ratio(np.asarray(profiles[1])[:, sl], ratio, idx, present, near).mean(axis=1)
    cap = arrival_capacity(sep, speeds, share, common_path_m, rot, ratio=r_end)
    where = np.searchsorted(present, idx)  # (each landing's row in the pair times)

    def over_sequence(pair_times):  # (landings per hour over the period's consecutive pairs)
        return landings_per_hour(float(np.mean(pair_times[where[:-1], where[1:]])))

    out = {"categories": [names[c] for c in present], "mix": share, "speeds_ms": np.asarray(speeds),
           "pair_times_s": cap.pair_times_s, "landings_per_hour": cap.landings_per_hour,
           "sequence_landings_per_hour": over_sequence(cap.pair_times_s)}
    if profiles is not None:
        t, to_go, crossed = profiles[:3]
        grid, prof = category_profiles(t, to_go[:, sl], np.asarray(crossed)[sl], idx, present,
                                       common_path_m + float(sep.max()))
        r_prof = None if ratio is None else category_ratio(to_go[:, sl], ratio, idx, present, grid)
        tp = pair_times_on_profiles_s(sep, prof, grid, common_path_m, rot, ratio=r_prof)
        out.update(profile_pair_times_s=tp,
                   profile_landings_per_hour=landings_per_hour(expected_interarrival_s(tp, share)),
                   profile_sequence_landings_per_hour=over_sequence(tp))
    if schedule is not None:
        grid, model = schedule[:2]
        model = np.asarray(model, dtype=float)[first:last + 1]
        prof = np.stack([model[idx == c].mean(axis=0) for c in present])
        r_sched = None  # (a runway spaced by time: each category's mean GS / TAS along the final)
        if len(schedule) > 2:
            r = np.asarray(schedule[2], dtype=float)[first:last + 1]
            r_sched = np.stack([r[idx == c].mean(axis=0) for c in present])
        ts = pair_times_on_profiles_s(sep, prof, grid, common_path_m, rot, ratio=r_sched)
        out.update(schedule_pair_times_s=ts,
                   schedule_landings_per_hour=landings_per_hour(expected_interarrival_s(ts, share)))
    return out


def delay_stats(delay_s) -> dict[str, float]:
    """Mean and 95th percentile of the delays (s), over all the managed flights."""
    d = np.asarray(delay_s, dtype=float)
    d = d[np.isfinite(d)]
    if d.size == 0:
        return {"mean_s": math.nan, "p95_s": math.nan, "max_s": math.nan}
    return {"mean_s": float(d.mean()), "p95_s": float(np.percentile(d, 95)), "max_s": float(d.max())}


def stream_metrics(slot_s, eta_s, landed_s) -> dict[str, float]:
    """One run's (or replication's) stream figures from its landings in the plan's order (SI):
    landings per hour over its saturated period (:func:`saturated_period`, on the plan's slots and
    estimates, this run's landings), and the delay's mean and 95th percentile (landing - estimate)."""
    landed = np.asarray(landed_s, dtype=float)
    first, last = saturated_period(slot_s, eta_s, landed)
    d = delay_stats(landed - np.asarray(eta_s, dtype=float))
    return {"landings_per_hour": landing_rate_per_h(landed, first, last), "mean_delay_s": d["mean_s"],
            "p95_delay_s": d["p95_s"]}


__all__ = ["capacity_as_flown", "category_profiles", "delay_stats", "final_time_s", "landing_rate_per_h",
           "pair_spacing", "saturated_period", "stream_metrics", "threshold_spacing"]
