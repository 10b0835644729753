"""The paper's kinetic half: vertical velocity (Eq. 2-3) and vertical acceleration (Eq. 8-10).

The total-energy balance (Eq. 1), written for geopotential height z, gives
``Vv_z = (T - D) V / (m g) * f_mach`` with ``f_mach = (1 + V/g dV/dz)^-1`` (Eq. 2, 3). Pressure altitude
h changes at ``dh/dt = theta_r dz/dt`` with ``theta_r = T_std(h)/T(h)`` (BADA's ``(T - dT)/T``), so

    Vv = dh/dt = theta_r E f,    E = C_pow (T - D) V / (m g),    f = (1 + theta_r V V' / g)^-1,

where V' = dV_TAS/dh comes analytically from the chosen TAS model (:mod:`viz_sim.physics.tas_model`) at a
held CAS or Mach, and C_pow is BADA's reduced climb power (3.8-3; 1 outside climb). In ISA
theta_r = 1 and this is exactly the paper's Eq. 2. The time derivative (chain rule d/dt = Vv d/dh) is

    a_v = Vv dVv/dh = Vv [theta_r' E f + theta_r E' f + theta_r E f'],
    E' = C_pow (T' V + (T - D) V' - D' V) / (m g),
    f' = -f^2 (theta_r' V V' + theta_r (V'^2 + V V'')) / g,

which in ISA is the paper's Eq. 8-10 (``I = Vv E' f``, ``J = Vv E f^2 (V'^2 + V V'')/g``), generalised
with the drag term ``-D' V`` (zero under the paper's tropospheric model, not in general).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from viz_sim.performance.coefficients import Coefficients, GlobalValues
from viz_sim.performance.configuration import CLIMB, CRUISE, DESCENT, configuration, max_altitude
from viz_sim.performance.drag import drag
from viz_sim.performance.thrust import descent_ratio, max_climb, reduced_climb_power
from viz_sim.physics import atmosphere as atm
from viz_sim.physics import tas_model as tm
from viz_sim.physics.airspeed import tas_to_cas, tas_to_mach

G = atm.G0


class Vertical(NamedTuple):
    """Vertical model outputs, SI, one element per aircraft."""

    vv: np.ndarray  # rate of pressure altitude, m/s
    av: np.ndarray  # its time derivative, m/s^2
    tas: np.ndarray
    cas: np.ndarray
    mach: np.ndarray
    thrust: np.ndarray
    drag: np.ndarray
    config: np.ndarray
    f_mach: np.ndarray


def energy_rate(thrust, dthrust, drag_, ddrag, tas, dtas, d2tas, mass, theta_r, dtheta_r, c_pow=1.0):
    """Vv and dVv/dh from the energy balance (Eq. 2, 3 and the derivative of Eq. 8-10).

    Pure algebra on arrays; see the module docstring for the formulas.
    """
    mg = mass * G
    e = c_pow * (thrust - drag_) * tas / mg
    de = c_pow * (dthrust * tas + (thrust - drag_) * dtas - ddrag * tas) / mg
    f = 1.0 / (1.0 + theta_r * tas * dtas / G)
    df = -f * f * (dtheta_r * tas * dtas + theta_r * (dtas * dtas + tas * d2tas)) / G
    vv = theta_r * e * f
    dvv = dtheta_r * e * f + theta_r * de * f + theta_r * e * df
    return vv, dvv, f


def vertical(
    coef: Coefficients,
    glob: GlobalValues,
    phase,
    h,
    speed,
    mach_held,
    mass,
    dt_isa=0.0,
    tas_model="bada",
    bank=0.0,
    h_ground=0.0,
    config=None,
) -> Vertical:
    """BADA Vv and av for every aircraft at pressure altitude h, holding ``speed`` (CAS, or Mach where
    ``mach_held``): max climb thrust in climb, BADA descent thrust in descent, thrust = drag in cruise.

    ``config`` forces the aerodynamic configuration (codes of CONFIGS); by default BADA's rules by
    altitude above ``h_ground`` and speed decide it (:func:`configuration`).
    """
    h = np.asarray(h, dtype=float)
    phase = np.broadcast_to(np.asarray(phase), h.shape)
    tas, dtas, d2tas = tm.tas_hold(speed, mach_held, h, dt_isa, tas_model)
    rho = atm.density(h, dt_isa)
    cas = np.where(mach_held, tas_to_cas(tas, h, dt_isa), speed)
    if config is None:
        config = configuration(coef, glob, phase, h - h_ground, cas, mass)
    config = np.broadcast_to(np.asarray(config), h.shape)
    d, dd = drag(coef, config, mass, rho, tas, atm.density_dh(h, dt_isa), dtas, bank)
    tmax, dtmax = max_climb(coef, h, tas, dtas, dt_isa)
    ratio = np.where(phase == DESCENT, descent_ratio(coef, h, config), 1.0)
    thrust = np.where(phase == CRUISE, d, ratio * tmax)
    dthrust = np.where(phase == CRUISE, dd, ratio * dtmax)
    c_pow = np.where(
        phase == CLIMB, reduced_climb_power(coef, h, mass, max_altitude(coef, mass, dt_isa)), 1.0
    )
    vv, dvv, f = energy_rate(
        thrust, dthrust, d, dd, tas, dtas, d2tas, mass,
        atm.geometric_factor(h, dt_isa), atm.geometric_factor_dh(h, dt_isa), c_pow,
    )
    cruise = phase == CRUISE
    vv = np.where(cruise, 0.0, vv)
    av = np.where(cruise, 0.0, vv * dvv)
    return Vertical(vv, av, tas, cas, tas_to_mach(tas, h, dt_isa), thrust, d, config, f)

