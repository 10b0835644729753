"""BADA 3 thrust: maximum climb (paper Eq. 4, BADA 3.7-1..3.7-5) and descent (BADA 3.7-9..3.7-12).

Compiled functions of one aircraft (``co``: a coefficient table, ``i``: its row) and their array
forms. Thrust comes with its total derivative along a climb or descent, d/dh at the given
dV_TAS/dh (turboprop and piston thrust depend on TAS).
"""

from __future__ import annotations

from viz_sim import units
from viz_sim.performance.codes import AP, DESCENT, JET, LD, TURBOPROP
from viz_sim.physics.jit import jit, per_aircraft


@jit(inline="always")  # (small and on every step: inlined into its callers)
def temperature_factor_s(co, i, dti):
    """BADA 3.7-4/3.7-5: ``1 - Ctc5 (dT_ISA - Ctc4)``, the correction limited to [0, 0.4]."""
    return 1.0 - min(max(max(co[i].ctc5, 0.0) * (dti - co[i].ctc4), 0.0), 0.4)


@jit(inline="always")  # (small and on every step: inlined into its callers)
def max_climb_s(co, i, h, tas, dtas, dti):
    """Maximum climb thrust and d/dh, N and N/m (paper Eq. 4 for jets; BADA 3.7-1..3.7-3).

    Jet: ``Ctc1 (1 - h/Ctc2 + Ctc3 h^2)``; turboprop: ``Ctc1/V_kt (1 - h/Ctc2) + Ctc3``;
    piston: ``Ctc1 (1 - h/Ctc2) + Ctc3/V_kt``, times :func:`temperature_factor_s`.
    """
    c1, c2, c3 = co[i].ctc1, co[i].ctc2, co[i].ctc3
    v_kt, dv_kt = tas / units.KT, dtas / units.KT
    lin = 1.0 - h / c2
    engine = co[i].engine
    if engine == JET:
        thr, dthr = c1 * (lin + c3 * h * h), c1 * (-1.0 / c2 + 2.0 * c3 * h)
    elif engine == TURBOPROP:
        thr = c1 / v_kt * lin + c3
        dthr = -c1 / (v_kt * v_kt) * dv_kt * lin - c1 / (v_kt * c2)
    else:
        thr = c1 * lin + c3 / v_kt
        dthr = -c1 / c2 - c3 / (v_kt * v_kt) * dv_kt
    k = temperature_factor_s(co, i, dti)
    return thr * k, dthr * k


@jit(inline="always")  # (small and on every step: inlined into its callers)
def descent_ratio_s(co, i, h, config):
    """Descent (idle) thrust as a fraction of max climb thrust (BADA 3.7-9..3.7-12).

    Above Hp_des: Ctdes_high. Below: Ctdes_low in the clean configuration, Ctdes_app in approach,
    Ctdes_ld in landing. These steps make the paper's jumps in Vv and av near 10,000 and 8,000 ft.
    """
    if h > co[i].hp_des:
        return co[i].ctdes_high
    if config == AP:
        return co[i].ctdes_app
    if config == LD:
        return co[i].ctdes_ld
    return co[i].ctdes_low


@jit(inline="always")  # (small and on every step: inlined into its callers)
def phase_thrust_s(co, i, phase, h, tas, dtas, dti, config):
    """Thrust of the climb or descent phase and d/dh: max climb thrust, times the descent ratio in
    descent (cruise thrust equals drag: see :func:`viz_sim.performance.vertical.vertical_s`)."""
    tmax, dtmax = max_climb_s(co, i, h, tas, dtas, dti)
    ratio = descent_ratio_s(co, i, h, config) if phase == DESCENT else 1.0
    return ratio * tmax, ratio * dtmax


@jit(inline="always")  # (small and on every step: inlined into its callers)
def reduced_climb_power_s(co, i, h, mass, h_ceiling):
    """BADA 3.8-3: ``1 - C_red (m_max - m)/(m_max - m_min)`` below 0.8 of the maximum altitude."""
    if h < 0.8 * h_ceiling:
        return 1.0 - co[i].c_red * (co[i].mass_max - mass) / (co[i].mass_max - co[i].mass_min)
    return 1.0


# array forms: f(coef, *arrays), one element per row of coef
max_climb = per_aircraft(max_climb_s, 2, defaults=(0.0,))
