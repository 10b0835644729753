"""BADA 3 airline procedure speed schedules (user manual 4.1-4.3) as CAS or Mach per altitude.

:func:`scheduled_speed_s` returns the speed to hold at a pressure altitude and whether it is a Mach
number (above the CAS/Mach crossover). Below 10,000 ft the CAS is limited to 250 kt, and close to
the ground it follows BADA's increments over the take-off or landing minimum speed. Compiled
functions of one aircraft (``co``, ``gv``, row ``i``) and their array forms.
"""

from __future__ import annotations

from viz_sim import units
from viz_sim.performance.codes import CLIMB, DESCENT, JET, LD, PISTON, TO
from viz_sim.performance.configuration import stall_speed_s
from viz_sim.physics.airspeed import mach_to_cas_s
from viz_sim.physics.jit import jit, per_aircraft

FT = units.FT
KT250 = 250.0 * units.KT
KT220 = 220.0 * units.KT
H_FL100 = 10000.0 * FT  # below it the CAS is at most 250 kt
H_DES_220 = 6000.0 * FT  # a jet's descent below it is at most 220 kt
#: altitudes (ft) below which BADA's low-altitude increments apply, in order (4.1, 4.3)
JET_CLIMB_EDGES_FT = (1500.0, 3000.0, 4000.0, 5000.0, 6000.0)
PROP_CLIMB_EDGES_FT = (500.0, 1000.0, 1500.0, 0.0, 0.0)
JET_DESCENT_EDGES_FT = (1000.0, 1500.0, 2000.0, 3000.0, 0.0)
PISTON_DESCENT_EDGES_FT = (500.0, 1000.0, 1500.0, 0.0, 0.0)
#: BADA 4.2 cruise: the altitudes (ft) below which V_cr1 is capped, and the caps (kt): jets, then others
H_CR_JET_FT = (3000.0, 6000.0, 14000.0)
CR_CAP_JET_KT = (170.0, 220.0, 250.0)
H_CR_PROP_FT = (3000.0, 6000.0, 10000.0)
CR_CAP_PROP_KT = (150.0, 180.0, 250.0)


@jit
def capped_increment_s(h, base, increments, first, n_inc, edges_ft, cap):
    """BADA's increments over a minimum speed below the edges: ``base + increments[first + k]`` below
    ``edges_ft[k]``, each no faster than the next one up and the last capped at ``cap``; -1 above the
    last edge."""
    for k in range(n_inc):
        if h < edges_ft[k] * FT:
            s = min(base + increments[first + n_inc - 1], cap)
            for q in range(n_inc - 2, k - 1, -1):
                s = min(base + increments[first + q], s)
            return s
    return -1.0


@jit
def climb_cas_s(co, gv, i, h, mass):
    """Climb CAS below the crossover (BADA 4.1: 250 kt below FL100, V_cl2 above; increments over
    C_v_min V_stall,TO near the ground: V_cl_1..5 for jets, V_cl_6..8 for the others)."""
    base = gv.c_v_min * stall_speed_s(co, i, TO, mass)
    v1 = min(co[i].v_cl1, KT250)
    if co[i].engine == JET:
        s = capped_increment_s(h, base, gv.v_dcl, 0, 5, JET_CLIMB_EDGES_FT, v1)
    else:
        s = capped_increment_s(h, base, gv.v_dcl, 5, 3, PROP_CLIMB_EDGES_FT, v1)
    if s >= 0.0:
        return s
    return v1 if h < H_FL100 else co[i].v_cl2


@jit
def descent_cas_s(co, gv, i, h, mass):
    """Descent CAS below the crossover (BADA 4.3: V_des1 capped at 220 kt below 6,000 ft and 250 kt
    below 10,000 ft; increments over C_v_min V_stall,LD near the ground)."""
    base = gv.c_v_min * stall_speed_s(co, i, LD, mass)
    v1 = min(co[i].v_des1, KT250)
    if co[i].engine == PISTON:
        s = capped_increment_s(h, base, gv.v_ddes, 4, 3, PISTON_DESCENT_EDGES_FT, v1)
        if s >= 0.0:
            return s
        return v1 if h < H_FL100 else co[i].v_des2
    v220 = min(v1, KT220)
    s = capped_increment_s(h, base, gv.v_ddes, 0, 4, JET_DESCENT_EDGES_FT, v220)
    if s >= 0.0:
        return s
    if h < H_DES_220:
        return v220
    return v1 if h < H_FL100 else co[i].v_des2


@jit
def cruise_cas_s(co, i, h):
    """Cruise CAS below the crossover (BADA 4.2): V_cr1 capped at 170/220/250 kt below 3,000/6,000/
    14,000 ft for jets (150/180/250 kt below 3,000/6,000/10,000 ft for turboprops and pistons), V_cr2
    above."""
    jet = co[i].engine == JET
    for k in range(3):
        edge_ft = H_CR_JET_FT[k] if jet else H_CR_PROP_FT[k]
        if h < edge_ft * FT:
            return min(co[i].v_cr1, (CR_CAP_JET_KT[k] if jet else CR_CAP_PROP_KT[k]) * units.KT)
    return co[i].v_cr2


@jit
def scheduled_speed_s(co, gv, i, phase, h, mass):
    """(speed, mach_held): the CAS (m/s) below the phase's crossover altitude, its Mach above."""
    if phase == CLIMB:
        if h >= co[i].h_x_cl:
            return co[i].m_cl, True
        return climb_cas_s(co, gv, i, h, mass), False
    if phase == DESCENT:
        if h >= co[i].h_x_des:
            return co[i].m_des, True
        return descent_cas_s(co, gv, i, h, mass), False
    if h >= co[i].h_x_cr:
        return co[i].m_cr, True
    return cruise_cas_s(co, i, h), False


@jit
def scheduled_cas_s(co, gv, i, phase, h, mass, dti):
    """``(mach_held, cas)``: :func:`scheduled_speed_s` as the CAS it means at h (a Mach's CAS)."""
    speed, held = scheduled_speed_s(co, gv, i, phase, h, mass)
    return held, (mach_to_cas_s(speed, h, dti) if held else speed)


# array forms: f(coef, glob, *arrays), one element per row of coef
scheduled_speed = per_aircraft(scheduled_speed_s, 2, with_glob=True, dtypes=(float, bool))
scheduled_cas = per_aircraft(scheduled_cas_s, 2, with_glob=True, dtypes=(bool, float))
