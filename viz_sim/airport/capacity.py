"""The error-free arrival capacity of a single runway (arrivals only): the expected time between two
landings over the leader-follower pairs of a mix, with runway occupancy as a floor.

The classic model (Blumstein 1959; Harris, *Models for Runway Capacity Analysis*, MITRE MTR-4102,
1972; de Neufville & Odoni, *Airport Systems*, 2003, ch. 10; Horonjeff et al., *Planning and Design
of Airports*, 5th ed., Eqs. 12-7/12-8). Leader i, follower j, each flying the common approach path
of length gamma at its own constant speed v_i, v_j; the separation minimum s_ij holds everywhere on
the path. The time between their threshold crossings is

    closing case (v_i <= v_j):  T_ij = s_ij / v_j                        (Eq. 1: s_ij at the threshold)
    opening case (v_i >  v_j):  T_ij = (gamma + s_ij) / v_j - gamma / v_i  (Eq. 2: s_ij at the entry)

and at least the leader's runway occupancy time (Eq. 3: T_ij = max(T_ij, ROT_i)). In a headwind the
speeds are ground speeds; with time-based separation the minimum is the time s_ij takes at the
follower's airspeed, held as a distance at its ground speed: s_ij GS_j / TAS_j (``ratio``). With a random
sequence (pair probabilities p_i p_j) the expected inter-arrival time is E[T] = sum_ij p_i p_j T_ij
(Eq. 4) and the capacity 3600 / E[T] landings per hour (Eq. 5).

SI inside: metres, m/s, seconds. Pure functions of numpy arrays.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from viz_sim.errors import VizSimError


def pair_times_s(separation_m, speed_ms, common_path_m: float, rot_s=None, ratio=None) -> np.ndarray:
    """T_ij (s), leader i x follower j: Eq. 1 (closing), Eq. 2 (opening), Eq. 3 (ROT floor).

    ``separation_m``: (n, n) minima, leader x follower; ``speed_ms``: (n,) final approach (ground)
    speeds; ``common_path_m``: gamma; ``rot_s``: (n,) leader runway occupancy times (NaN or None: no
    floor); ``ratio``: (n,) each follower's GS / TAS, by which its minima are scaled (time-based
    separation; None: 1).
    """
    s = np.asarray(separation_m, dtype=float)
    if ratio is not None:
        s = s * np.asarray(ratio, dtype=float)[None, :]
    v = np.asarray(speed_ms, dtype=float)
    n = v.size
    if s.shape != (n, n):
        raise ValueError(f"separation matrix of shape {s.shape} for {n} speeds")
    if np.any(~(v > 0)):
        raise VizSimError("every final approach speed must be > 0", field="--speeds-kt")
    if not common_path_m > 0:
        raise VizSimError("the common approach path must be longer than 0", field="--common-path-nm")
    vi, vj = v[:, None], v[None, :]
    closing = s / vj
    opening = (common_path_m + s) / vj - common_path_m / vi
    return rot_floor_s(np.where(vi <= vj, closing, opening), rot_s)


def rot_floor_s(pair_times, rot_s) -> np.ndarray:
    """Eq. 3: T_ij = max(T_ij, ROT_i), the leader's runway occupancy time (``rot_s``, (n,); NaN or
    None: no floor)."""
    t = np.asarray(pair_times, dtype=float)
    if rot_s is None:
        return t
    rot = np.asarray(rot_s, dtype=float)
    return np.maximum(t, np.where(np.isnan(rot), 0.0, rot)[:, None])


def pair_times_on_profiles_s(separation_m, time_to_go_s, grid_m, common_path_m: float, rot_s=None,
                             ratio=None) -> np.ndarray:
    """T_ij (s) with each category's time-to-go profile in place of a constant speed: the leader at
    distance x on the common path, the follower s_ij behind it, the interval between their crossings is
    t_j(x + s_ij) - t_i(x); the minimum holding everywhere on the path,

        T_ij = max over 0 <= x <= gamma of  t_j(x + s_ij) - t_i(x),  at least ROT_i (Eq. 3).

    With constant speeds (t_c(x) = x / v_c) the maximum is at x = 0 where v_i <= v_j (Eq. 1) and at
    x = gamma where v_i > v_j (Eq. 2): this is the classic model where the speeds vary along the path.
    ``time_to_go_s``: (n, g) each category's mean time from ``grid_m`` (g, increasing from 0) to the
    threshold; the profiles are linear between the grid's points, which must reach gamma + max s_ij.
    ``ratio``: (n, g) each category's GS / TAS on the grid (time-based separation: the follower
    at x_f = x + s_ij ratio_j(x_f), a fixed point; None: 1).
    """
    s = np.asarray(separation_m, dtype=float)
    tt = np.asarray(time_to_go_s, dtype=float)
    grid = np.asarray(grid_m, dtype=float)
    n = tt.shape[0]
    if s.shape != (n, n) or tt.shape != (n, grid.size):
        raise ValueError(f"separation {s.shape}, profiles {tt.shape} on a grid of {grid.size}")
    if not common_path_m > 0:
        raise VizSimError("the common approach path must be longer than 0", field="--common-path-nm")
    if grid[-1] < common_path_m + s.max() - 1e-6:
        raise ValueError(f"the profiles end at {grid[-1]:.0f} m, short of {common_path_m + s.max():.0f} m")
    # (the difference is linear between the breakpoints of both profiles: its maximum is at one of them)
    x = np.union1d(np.r_[0.0, common_path_m, grid[grid <= common_path_m]],
                   np.concatenate([np.clip(grid - v, 0.0, common_path_m) for v in np.unique(s)]))
    t = np.empty((n, n))
    for i in range(n):  # (n categories: a handful)
        lead = np.interp(x, grid, tt[i])
        for j in range(n):
            x_f = x + s[i, j]
            if ratio is not None:  # (the ratio varies slowly along the final: a few iterations)
                for _ in range(4):
                    x_f = x + s[i, j] * np.interp(x_f, grid, ratio[j])
            t[i, j] = float(np.max(np.interp(x_f, grid, tt[j]) - lead))
    return rot_floor_s(t, rot_s)


def landings_per_hour(interarrival_s: float) -> float:
    """Eq. 5: the capacity, landings per hour, of a mean inter-arrival time (s)."""
    return 3600.0 / interarrival_s


def expected_interarrival_s(pair_times, mix) -> float:
    """E[T] = sum_ij p_i p_j T_ij (Eq. 4), ``mix`` the category fractions (summing to 1)."""
    p = np.asarray(mix, dtype=float)
    return float(p @ np.asarray(pair_times, dtype=float) @ p)


@dataclass(frozen=True)
class ArrivalCapacity:
    """The result of :func:`arrival_capacity` (SI)."""

    pair_times_s: np.ndarray  # (n, n) T_ij, leader x follower
    mix: np.ndarray  # (n,) fractions
    expected_interarrival_s: float  # Eq. 4
    landings_per_hour: float  # Eq. 5
    rot_bound: np.ndarray  # (n, n) bool: T_ij set by the leader's ROT (Eq. 3), not the separation


def arrival_capacity(separation_m, speed_ms, mix, common_path_m: float, rot_s=None, ratio=None) -> ArrivalCapacity:
    """Eq. 1-5 for one mix: pair times, the expected inter-arrival time and landings per hour."""
    return _capacity(pair_times_s(separation_m, speed_ms, common_path_m, ratio=ratio), mix, np.size(speed_ms),
                     rot_s)


def arrival_capacity_on_profiles(separation_m, time_to_go_s, grid_m, mix, common_path_m: float,
                                 rot_s=None, ratio=None) -> ArrivalCapacity:
    """:func:`arrival_capacity` with each category's time-to-go profile in place of a constant speed
    (:func:`pair_times_on_profiles_s`), then Eq. 3-5."""
    free = pair_times_on_profiles_s(separation_m, time_to_go_s, grid_m, common_path_m, ratio=ratio)
    return _capacity(free, mix, np.shape(time_to_go_s)[0], rot_s)


def _capacity(free, mix, n: int, rot_s) -> ArrivalCapacity:
    """Eq. 3-5 on the separation's pair times ``free`` (n, n) for the mix of n categories."""
    p = np.asarray(mix, dtype=float)
    if p.shape != (n,) or np.any(p < 0) or not np.isclose(p.sum(), 1.0, atol=1e-6):
        raise VizSimError("the mix's fractions must be >= 0 and sum to 1", field="--mix")
    t = rot_floor_s(free, rot_s)
    e = expected_interarrival_s(t, p)
    return ArrivalCapacity(t, p, e, landings_per_hour(e), t > free)
