"""The speeds flown down a final approach, and the time to go to the threshold that they give.

On the approach the simulator flies BADA's descent schedule by the height above the threshold
(user manual 4.3: the low-altitude increments over C_v_min V_stall,LD below 3,000, 2,000, 1,500 and
1,000 ft; ``schedule.py:descent_cas_s``), where the glide path has it, never faster than it already
flies (``sim/guidance.py:speed_target_s``); each new, lower speed is reached at up to the longitudinal
acceleration limit (GPF acc_long_max; ``energy_share.py:speed_change_s`` outside BADA's vertical
model). Here the same laws march inbound over a grid of distances to go, in ISA and a headwind
along the final (ground speed = TAS less it; 0: calm), for the analytic arrival capacity's speed
profiles (``airport/capacity.py:pair_times_on_profiles_s``): a heavy that flies faster than a
medium all the way down the final opens less on it than at its threshold speed held over the whole
common path.

Arrays: ``grid_m`` (g,) distances to go, increasing from 0; results (n, g), one row per aircraft.
"""

from __future__ import annotations

import numpy as np

from viz_sim.performance.codes import DESCENT
from viz_sim.performance.energy_share import speed_change
from viz_sim.performance.schedule import scheduled_speed
from viz_sim.physics.airspeed import cas_to_tas

#: the distance step (m) of the profiles' grid (a 30 kt speed change at acc_long_max takes ~1,200 m)
PROFILE_STEP_M = 20.0


def profile_grid_m(reach_m: float) -> np.ndarray:
    """Distances to go (m) from 0 past ``reach_m``, PROFILE_STEP_M apart."""
    return np.arange(0.0, reach_m + 2.0 * PROFILE_STEP_M, PROFILE_STEP_M)


def final_approach_cas(coef, glob, mass, grid_m, height_m, elev_m: float = 0.0, dt_isa: float = 0.0,
                       headwind_ms: float = 0.0) -> np.ndarray:
    """The CAS (m/s), (n, g), each aircraft flies at each distance to go ``grid_m`` down a path of
    ``height_m`` (g,) above the threshold (at pressure altitude ``elev_m``): the descent schedule's
    CAS at that height, reached from the one flown farther out at up to acc_long_max and never
    rising (see the module docstring); the farthest point flies its schedule's speed. A headwind
    (m/s, along the final) slows the ground speed, so a speed change takes less distance."""
    grid = np.asarray(grid_m, dtype=float)
    height = np.asarray(height_m, dtype=float)
    if grid.ndim != 1 or grid.shape != height.shape or grid[0] != 0.0 or np.any(np.diff(grid) <= 0.0):
        raise ValueError("the grid must start at 0 and increase, with one height per point")
    mass = np.asarray(mass, dtype=float)
    n, g = mass.size, grid.size
    cas = np.empty((n, g))
    for k in range(g - 1, -1, -1):  # (inbound: the speed at k follows from the one at k + 1)
        target, mach = scheduled_speed(coef, glob, DESCENT, height[k], mass)
        if np.any(mach):  # (the crossover is far above any final approach)
            raise ValueError(f"a Mach number in the schedule at {height[k]:.0f} m above the threshold")
        if k == g - 1:
            cas[:, k] = target
            continue
        prev = cas[:, k + 1]
        tas = cas_to_tas(prev, elev_m + height[k + 1], dt_isa)
        dt = (grid[k + 1] - grid[k]) / (tas - headwind_ms)
        a_cas, _ = speed_change(0.0, 1.0, 1.0, tas, 1.0, np.minimum(target - prev, 0.0), dt,
                                glob.acc_long_max_ms2, False)
        cas[:, k] = prev + a_cas * dt
    return cas


def time_to_go_s(grid_m, height_m, cas, elev_m: float = 0.0, dt_isa: float = 0.0,
                 headwind_ms: float = 0.0) -> np.ndarray:
    """The time (s), (n, g), from each distance to go to the threshold at the CAS ``cas`` (n, g):
    the ground speed is the TAS at the path's pressure altitude less ``headwind_ms`` along the final
    (0: calm), the speed linear in distance between the grid's points (the trapezoidal rule in 1/GS)."""
    return _time_to_go_at_tas_s(grid_m, _tas(cas, height_m, elev_m, dt_isa), headwind_ms)


def _tas(cas, height_m, elev_m, dt_isa):
    return cas_to_tas(np.asarray(cas, dtype=float), elev_m + np.asarray(height_m, dtype=float)[None, :], dt_isa)


def _time_to_go_at_tas_s(grid_m, tas, headwind_ms):
    """:func:`time_to_go_s` of the TAS (n, g) on the grid."""
    if np.any(tas <= headwind_ms):
        raise ValueError("a headwind as strong as the airspeed on the final")
    inv = 1.0 / (tas - headwind_ms)
    steps = 0.5 * (inv[:, 1:] + inv[:, :-1]) * np.diff(np.asarray(grid_m, dtype=float))[None, :]
    return np.concatenate([np.zeros((inv.shape[0], 1)), np.cumsum(steps, axis=1)], axis=1)


def ground_speed_ratio(tas_ms, headwind_ms: float):
    """GS / TAS along a final in a headwind (m/s; negative: a tailwind): the scale of a time-based
    minimum held as a distance (:func:`viz_sim.airport.capacity.pair_times_s`)."""
    tas = np.asarray(tas_ms, dtype=float)
    return (tas - headwind_ms) / tas


def path_time_to_go_s(coef, glob, mass, grid_m, height_m, elev_m: float = 0.0, headwind_ms: float = 0.0,
                      ratio: bool = False):
    """:func:`time_to_go_s` at :func:`final_approach_cas`: each aircraft's time (s), (n, g), from
    each distance to go down the path ``height_m`` to the threshold, ISA, in a headwind
    ``headwind_ms`` along the final (0: calm); with ``ratio`` also GS / TAS there (n, g)."""
    cas = final_approach_cas(coef, glob, mass, grid_m, height_m, elev_m, headwind_ms=headwind_ms)
    tas = _tas(cas, height_m, elev_m, 0.0)
    to_go = _time_to_go_at_tas_s(grid_m, tas, headwind_ms)
    return (to_go, ground_speed_ratio(tas, headwind_ms)) if ratio else to_go
