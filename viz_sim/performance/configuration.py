"""BADA 3 aerodynamic configuration by altitude and speed (user manual 3.5), and minimum speeds."""

from __future__ import annotations

import numpy as np

from viz_sim import units
from viz_sim.performance.coefficients import AP, CR, IC, LD, TO, Coefficients, GlobalValues

CLIMB, CRUISE, DESCENT = 0, 1, 2


def stall_speed(coef: Coefficients, config, mass):
    """Stall CAS at the actual mass: V_stall,ref sqrt(m / m_ref) (BADA 3.5-2)."""
    rows = np.arange(len(coef))
    config = np.broadcast_to(np.asarray(config, dtype=np.intp), rows.shape)
    return coef.vstall[rows, config] * np.sqrt(mass / coef.mass_ref)


def minimum_speed(coef: Coefficients, glob: GlobalValues, config, mass):
    """BADA 3.5-1: 1.2 V_stall in take-off, 1.3 V_stall otherwise."""
    c = np.where(np.asarray(config) == TO, glob.c_v_min_to, glob.c_v_min)
    return c * stall_speed(coef, config, mass)


def configuration(coef: Coefficients, glob: GlobalValues, phase, h_agl, cas, mass):
    """Configuration code per aircraft (BADA 3 user manual 3.5, "aerodynamic configuration").

    Climb: TO up to H_max_TO (400 ft), IC up to H_max_IC (2,000 ft), then clean. Descent: landing
    below H_max_LD (3,000 ft) when CAS < V_min,AP + 10 kt; approach below H_max_AP (8,000 ft) when
    CAS < V_min,CR + 10 kt; clean otherwise. Cruise is clean.
    """
    phase = np.asarray(phase)
    h_agl = np.asarray(h_agl, dtype=float)
    ten_kt = 10.0 * units.KT
    vmin_cr = glob.c_v_min * stall_speed(coef, CR, mass)
    vmin_ap = glob.c_v_min * stall_speed(coef, AP, mass)
    climb = np.where(h_agl <= glob.h_max_to_m, TO, np.where(h_agl < glob.h_max_ic_m, IC, CR))
    ld = (h_agl < glob.h_max_ld_m) & (cas < vmin_ap + ten_kt)
    ap = (h_agl < glob.h_max_app_m) & (cas < vmin_cr + ten_kt)
    descent = np.where(ld, LD, np.where(ap, AP, CR))
    return np.select([phase == CLIMB, phase == DESCENT], [climb, descent], default=CR)


def max_altitude(coef: Coefficients, mass, dt_isa=0.0):
    """Maximum altitude (BADA 3.5-4): min(h_MO, h_max + G_t (dT - Ctc4) + G_w (m_max - m))."""
    dt_eff = np.maximum(dt_isa - coef.ctc4, 0.0)
    h = coef.hmax + coef.temp_grad * dt_eff + coef.mass_grad * (coef.mass_max - mass)
    return np.where(coef.hmax > 0, np.minimum(coef.hmo, h), coef.hmo)
