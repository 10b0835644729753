"""BADA 3 aerodynamic configuration by altitude and speed (user manual 3.5), stall speeds, and the
maximum altitude. Compiled functions of one aircraft (``co``, ``gv``, row ``i``) and array forms."""

from __future__ import annotations

import math

from viz_sim import units
from viz_sim.performance.codes import AP, CLIMB, CR, DESCENT, IC, LD, TO
from viz_sim.physics.jit import jit, per_aircraft

TEN_KT = 10.0 * units.KT


@jit
def stall_speed_s(co, i, config, mass):
    """Stall CAS at the actual mass: V_stall,ref sqrt(m / m_ref) (BADA 3.5-2)."""
    return co.vstall[i, config] * math.sqrt(mass / co.mass_ref[i])


@jit
def configuration_s(co, gv, i, phase, h_agl, cas, mass):
    """Configuration code (BADA 3 user manual 3.5, "aerodynamic configuration").

    Climb: TO up to H_max_TO (400 ft), IC up to H_max_IC (2,000 ft), then clean. Descent: landing
    below H_max_LD (3,000 ft) when CAS < V_min,AP + 10 kt; approach below H_max_AP (8,000 ft) when
    CAS < V_min,CR + 10 kt (V_min = C_v_min V_stall, BADA 3.5-1); clean otherwise. Cruise is clean.
    """
    if phase == CLIMB:
        if h_agl <= gv.h_max_to:
            return TO
        return IC if h_agl < gv.h_max_ic else CR
    if phase == DESCENT:
        if h_agl < gv.h_max_ld and cas < gv.c_v_min * stall_speed_s(co, i, AP, mass) + TEN_KT:
            return LD
        if h_agl < gv.h_max_app and cas < gv.c_v_min * stall_speed_s(co, i, CR, mass) + TEN_KT:
            return AP
    return CR


@jit
def max_altitude_s(co, i, mass, dti):
    """Maximum altitude (BADA 3.5-4): min(h_MO, h_max + G_t (dT - Ctc4) + G_w (m_max - m))."""
    if co.hmax[i] <= 0.0:
        return co.hmo[i]
    h = (co.hmax[i] + co.temp_grad[i] * max(dti - co.ctc4[i], 0.0)
         + co.mass_grad[i] * (co.mass_max[i] - mass))
    return min(co.hmo[i], h)


# array forms: f(coef, [glob,] *arrays), one element per row of coef
stall_speed = per_aircraft(stall_speed_s)
configuration = per_aircraft(configuration_s, with_glob=True, dtypes=(int,))
max_altitude = per_aircraft(max_altitude_s, defaults=(0.0,))
