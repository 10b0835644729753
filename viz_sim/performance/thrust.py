"""BADA 3 thrust: maximum climb (paper Eq. 4, BADA 3.7-1..3.7-5) and descent (BADA 3.7-9..3.7-12).

Each function returns the thrust and its total derivative along a climb or descent, d/dh at the
given dV_TAS/dh (turboprop and piston thrust depend on TAS).
"""

from __future__ import annotations

import numpy as np

from viz_sim import units
from viz_sim.performance.coefficients import AP, CR, JET, LD, PISTON, TURBOPROP, Coefficients


def temperature_factor(coef: Coefficients, dt_isa):
    """BADA 3.7-4/3.7-5: ``1 - Ctc5 (dT_ISA - Ctc4)``, the correction limited to [0, 0.4]."""
    ctc5 = np.maximum(coef.ctc5, 0.0)
    return 1.0 - np.clip(ctc5 * (dt_isa - coef.ctc4), 0.0, 0.4)


def max_climb(coef: Coefficients, h, tas, dtas_dh, dt_isa=0.0):
    """Maximum climb thrust and d/dh, N and N/m (paper Eq. 4 for jets; BADA 3.7-1..3.7-3).

    Jet: ``Ctc1 (1 - h/Ctc2 + Ctc3 h^2)``; turboprop: ``Ctc1/V_kt (1 - h/Ctc2) + Ctc3``;
    piston: ``Ctc1 (1 - h/Ctc2) + Ctc3/V_kt``, times :func:`temperature_factor`.
    """
    h = np.asarray(h, dtype=float)
    v_kt = np.asarray(tas, dtype=float) / units.KT
    dv_kt = np.asarray(dtas_dh, dtype=float) / units.KT
    lin = 1.0 - h / coef.ctc2
    jet = coef.ctc1 * (lin + coef.ctc3 * h * h)
    djet = coef.ctc1 * (-1.0 / coef.ctc2 + 2.0 * coef.ctc3 * h)
    tp = coef.ctc1 / v_kt * lin + coef.ctc3
    dtp = -coef.ctc1 / (v_kt * v_kt) * dv_kt * lin - coef.ctc1 / (v_kt * coef.ctc2)
    pi = coef.ctc1 * lin + coef.ctc3 / v_kt
    dpi = -coef.ctc1 / coef.ctc2 - coef.ctc3 / (v_kt * v_kt) * dv_kt
    e = coef.engine
    thr = np.select([e == JET, e == TURBOPROP, e == PISTON], [jet, tp, pi])
    dthr = np.select([e == JET, e == TURBOPROP, e == PISTON], [djet, dtp, dpi])
    k = temperature_factor(coef, dt_isa)
    return thr * k, dthr * k


def descent_ratio(coef: Coefficients, h, config):
    """Descent (idle) thrust as a fraction of max climb thrust (BADA 3.7-9..3.7-12).

    Above Hp_des: Ctdes_high. Below: Ctdes_low in the clean configuration, Ctdes_app in approach,
    Ctdes_ld in landing. These steps make the paper's jumps in Vv and av near 10,000 and 8,000 ft.
    """
    h = np.asarray(h, dtype=float)
    config = np.asarray(config)
    low = np.select(
        [config == AP, config == LD], [coef.ctdes_app, coef.ctdes_ld], default=coef.ctdes_low
    )
    return np.where(h > coef.hp_des, coef.ctdes_high, low)


def reduced_climb_power(coef: Coefficients, h, mass, h_ceiling):
    """BADA 3.8-3: ``1 - C_red (m_max - m)/(m_max - m_min)`` below 0.8 of the maximum altitude."""
    red = 1.0 - coef.c_red * (coef.mass_max - mass) / (coef.mass_max - coef.mass_min)
    return np.where(np.asarray(h) < 0.8 * h_ceiling, red, 1.0)


__all__ = ["CR", "descent_ratio", "max_climb", "reduced_climb_power", "temperature_factor"]
