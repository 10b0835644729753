"""BADA 3 airline procedure speed schedules (user manual 4.1-4.3) as CAS or Mach per altitude.

:func:`scheduled_speed` returns the speed to hold at each pressure altitude and whether it is a
Mach number (above the CAS/Mach crossover). Below 10,000 ft the CAS is limited to 250 kt, and close
to the ground it follows BADA's increments over the take-off or landing minimum speed.
"""

from __future__ import annotations

import numpy as np

from viz_sim import units
from viz_sim.performance.coefficients import JET, LD, PISTON, TO, Coefficients, GlobalValues
from viz_sim.performance.configuration import CLIMB, CRUISE, DESCENT, stall_speed
from viz_sim.physics.airspeed import crossover_altitude

_FT = units.FT
KT250 = 250.0 * units.KT


def _steps(h, edges_ft, speeds, above):
    """Piecewise-constant speed: speeds[i] below edges_ft[i], ``above`` past the last edge."""
    out = above
    for edge, v in zip(reversed(edges_ft), reversed(speeds), strict=True):
        out = np.where(h < edge * _FT, v, out)
    return out


def _capped(base, increments, cap):
    """BADA's increments over a minimum speed, each no faster than the one above it."""
    speeds = [base + dv for dv in increments]
    out = [np.minimum(speeds[-1], cap)]
    for v in reversed(speeds[:-1]):
        out.insert(0, np.minimum(v, out[0]))
    return out


def climb_cas(coef: Coefficients, glob: GlobalValues, h, mass):
    """Climb CAS below the crossover (BADA 4.1: 250 kt below FL100, V_cl2 above)."""
    base = glob.c_v_min * stall_speed(coef, TO, mass)
    v1 = np.minimum(coef.v_cl1, KT250)
    jet = _steps(h, (1500, 3000, 4000, 5000, 6000, 10000),
                 _capped(base, glob.v_dcl_ms[0:5], v1) + [v1], coef.v_cl2)
    prop = _steps(h, (500, 1000, 1500, 10000),
                  _capped(base, glob.v_dcl_ms[5:8], v1) + [v1], coef.v_cl2)
    return np.where(coef.engine == JET, jet, prop)


def descent_cas(coef: Coefficients, glob: GlobalValues, h, mass):
    """Descent CAS below the crossover (BADA 4.3: V_des1 capped at 220 kt below 6,000 ft and 250 kt
    below 10,000 ft; increments over 1.3 V_stall,LD near the ground)."""
    base = glob.c_v_min * stall_speed(coef, LD, mass)
    v1 = np.minimum(coef.v_des1, KT250)
    v220 = np.minimum(v1, 220.0 * units.KT)
    jet = _steps(h, (1000, 1500, 2000, 3000, 6000, 10000),
                 _capped(base, glob.v_ddes_ms[0:4], v220) + [v220, v1], coef.v_des2)
    piston = _steps(h, (500, 1000, 1500, 10000),
                    _capped(base, glob.v_ddes_ms[4:7], v1) + [v1], coef.v_des2)
    return np.where(coef.engine == PISTON, piston, jet)


def cruise_cas(coef: Coefficients, h):
    """Cruise CAS below the crossover (BADA 4.2, simplified: V_cr1 below FL100 capped at 250 kt)."""
    return np.where(np.asarray(h) < 10000 * _FT, np.minimum(coef.v_cr1, KT250), coef.v_cr2)


def scheduled_speed(coef: Coefficients, glob: GlobalValues, phase, h, mass):
    """(speed, mach_held): CAS in m/s below the crossover, the Mach number above it."""
    phase = np.asarray(phase)
    h = np.asarray(h, dtype=float)
    cas = np.select(
        [phase == CLIMB, phase == DESCENT],
        [climb_cas(coef, glob, h, mass), descent_cas(coef, glob, h, mass)],
        default=cruise_cas(coef, h),
    )
    cas_hi = np.select([phase == CLIMB, phase == DESCENT], [coef.v_cl2, coef.v_des2], coef.v_cr2)
    mach = np.select([phase == CLIMB, phase == DESCENT], [coef.m_cl, coef.m_des], coef.m_cr)
    mach_held = h >= crossover_altitude(cas_hi, mach)
    return np.where(mach_held, mach, cas), mach_held


__all__ = ["CLIMB", "CRUISE", "DESCENT", "climb_cas", "cruise_cas", "descent_cas", "scheduled_speed"]
