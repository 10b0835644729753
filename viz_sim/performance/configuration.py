"""BADA 3 aerodynamic configuration by altitude and speed (user manual 3.5), stall speeds, and the
maximum altitude. Compiled functions of one aircraft (``co``, ``gv``, row ``i``) and array forms."""

from __future__ import annotations

import math

from viz_sim import units
from viz_sim.performance.codes import AP, CLIMB, CR, DESCENT, IC, LD, TO
from viz_sim.physics.jit import jit, per_aircraft

TEN_KT = 10.0 * units.KT


@jit(inline="always")  # (small and on every step: inlined into its callers)
def stall_speed_s(co, i, config, mass):
    """Stall CAS at the actual mass: V_stall,ref sqrt(m / m_ref) (BADA 3.5-2)."""
    return co[i].vstall[config] * math.sqrt(mass / co[i].mass_ref)


@jit(inline="always")  # (small and on every step: inlined into its callers)
def clean_min_cas_s(co, gv, i, mass):
    """The least CAS that keeps the clean configuration below H_max_AP: V_min,CR + 10 kt, with
    V_min = C_v_min V_stall (BADA 3.5-1, 3.5-2); slower takes the approach configuration."""
    return gv.c_v_min * stall_speed_s(co, i, CR, mass) + TEN_KT


@jit(inline="always")  # (small and on every step: inlined into its callers)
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
        if h_agl < gv.h_max_app and cas < clean_min_cas_s(co, gv, i, mass):
            return AP
    return CR


@jit(inline="always")  # (small and on every step: inlined into its callers)
def max_altitude_s(co, i, mass, dti):
    """Maximum altitude (BADA 3.5-4): min(h_MO, h_max + G_t (dT - Ctc4) + G_w (m_max - m))."""
    if co[i].hmax <= 0.0:
        return co[i].hmo
    h = (co[i].hmax + co[i].temp_grad * max(dti - co[i].ctc4, 0.0)
         + co[i].mass_grad * (co[i].mass_max - mass))
    return min(co[i].hmo, h)


# array form: f(coef, *arrays), one element per row of coef
max_altitude = per_aircraft(max_altitude_s, defaults=(0.0,))
clean_min_cas = per_aircraft(clean_min_cas_s, with_glob=True)
