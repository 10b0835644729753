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


def final_time_s(t, to_go, crossed, distance_m: float) -> np.ndarray:
    """Per flight the time (s) it took over its last ``distance_m`` to the threshold: its crossing
    ``crossed`` less the time its distance to go was ``distance_m`` (interpolated between the steps
    on its final); NaN where it did not land or was not on the final that far out.

    ``t``, ``to_go``: the observer's step times and (steps, flights) distances (NaN off the final)."""
    out = np.full(np.shape(crossed), np.nan)
    for k in np.flatnonzero(np.isfinite(crossed)):  # (once per landing, after the run)
        on = np.flatnonzero(np.isfinite(to_go[:, k]) & (t <= crossed[k]))
        x, tk = to_go[on, k], t[on]
        out_there = np.flatnonzero(x >= distance_m)
        if out_there.size == 0 or out_there[-1] + 1 >= x.size:
            continue
        j = out_there[-1]
        w = (x[j] - distance_m) / (x[j] - x[j + 1])
        out[k] = crossed[k] - (tk[j] + w * (tk[j + 1] - tk[j]))
    return out


def capacity_as_flown(categories, names, separation_m, rot_s, final_s, sep_ref_m: float, common_path_m: float,
                      first: int, last: int) -> dict | None:
    """The analytic capacity (:mod:`viz_sim.airport.capacity`, Eq. 1-5) of the run's own saturated
    period: its landings ``first .. last`` (landing order) give the mix (each category's share) and
    each category's final approach speed, ``sep_ref_m`` over the mean time its flights took over their
    last ``sep_ref_m`` (``final_s``: :func:`final_time_s`, in landing order): the speed that sets the
    closing case at the radar minimum, as flown. ``names``: the table's categories, ``separation_m``
    and ``rot_s`` its matrix and occupancy times; ``categories``: per landing its name. Also the same
    pair times over the sequence as flown (the mean T of its consecutive pairs, not sum p_i p_j T_ij:
    a sequence of 60 is not a random one). None without a saturated period or a speed."""
    from viz_sim.airport.capacity import arrival_capacity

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
    cap = arrival_capacity(sep, speeds, share, common_path_m, rot)
    where = {c: j for j, c in enumerate(present)}
    pair = [cap.pair_times_s[where[a], where[b]] for a, b in zip(idx[:-1], idx[1:], strict=True)]
    return {"categories": [names[c] for c in present], "mix": share, "speeds_ms": np.asarray(speeds),
            "pair_times_s": cap.pair_times_s, "landings_per_hour": cap.landings_per_hour,
            "sequence_landings_per_hour": 3600.0 / float(np.mean(pair))}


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


__all__ = ["capacity_as_flown", "delay_stats", "final_time_s", "landing_rate_per_h", "pair_spacing",
           "saturated_period", "stream_metrics", "threshold_spacing"]
