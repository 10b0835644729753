"""The paper's kinetic half: vertical velocity (Eq. 2-3) and vertical acceleration (Eq. 8-10).

The total-energy balance (Eq. 1), written for geopotential height z, gives
``Vv_z = (T - D) V / (m g) * f_mach`` with ``f_mach = (1 + V/g dV/dz)^-1`` (Eq. 2, 3). Pressure altitude
h changes at ``dh/dt = theta_r dz/dt`` with ``theta_r = T_std(h)/T(h)`` (BADA's ``(T - dT)/T``), so

    Vv = dh/dt = theta_r E f,    E = C_pow (T - D) V / (m g),    f = (1 + theta_r V V' / g)^-1,

where V' = dV_TAS/dh comes analytically from the chosen TAS model (:mod:`viz_sim.physics.tas_model`)
at a held CAS or Mach, and C_pow is BADA's reduced climb power (3.8-3; 1 outside climb). In ISA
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

from viz_sim.performance.codes import CLIMB, CRUISE
from viz_sim.performance.configuration import configuration_s, max_altitude_s
from viz_sim.performance.drag import drag_s
from viz_sim.performance.thrust import phase_thrust_s, reduced_climb_power_s
from viz_sim.physics import atmosphere as atm
from viz_sim.physics.airspeed import tas_to_cas_s, tas_to_mach_s
from viz_sim.physics.jit import broadcast_rows, elementwise, jit
from viz_sim.physics.tas_model import check_model, tas_hold_s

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


@jit
def energy_rate_s(thrust, dthrust, drag_, ddrag, tas, dtas, d2tas, mass, theta_r, dtheta_r, c_pow):
    """Vv, dVv/dh and f_mach from the energy balance (Eq. 2, 3 and the derivative of Eq. 8-10; see
    the module docstring)."""
    mg = mass * G
    e = c_pow * (thrust - drag_) * tas / mg
    de = c_pow * (dthrust * tas + (thrust - drag_) * dtas - ddrag * tas) / mg
    f = 1.0 / (1.0 + theta_r * tas * dtas / G)
    df = -f * f * (dtheta_r * tas * dtas + theta_r * (dtas * dtas + tas * d2tas)) / G
    vv = theta_r * e * f
    return vv, dtheta_r * e * f + theta_r * de * f + theta_r * e * df, f


energy_rate = elementwise(energy_rate_s, 3, defaults=(1.0,))


@jit
def vertical_s(co, gv, i, phase, h, tas, dtas, d2tas, cas, p, bank, h_ground, mass, dti, config):
    """BADA Vv and av (Eq. 2-10) of aircraft i holding its speed (TAS and its altitude derivatives
    given; ``cas`` the CAS it flies, ``p`` the pressure at h): max climb thrust in climb, BADA
    descent thrust in descent, thrust = drag in cruise (then Vv = av = 0). ``config`` < 0: BADA's
    rules by height above ``h_ground`` and CAS decide it (:func:`configuration_s`).
    Returns ``(vv, av, thrust, drag, config, f_mach)``."""
    if config < 0:
        config = configuration_s(co, gv, i, phase, h - h_ground, cas, mass)
    rho = atm.density_p_s(p, h, dti)
    d, dd = drag_s(co, i, config, mass, rho, tas, atm.density_dh_p_s(rho, h, dti), dtas, bank)
    if phase == CRUISE:
        return 0.0, 0.0, d, d, config, 1.0 / (1.0 + atm.geometric_factor_s(h, dti) * tas * dtas / G)
    thr, dthr = phase_thrust_s(co, i, phase, h, tas, dtas, dti, config)
    c_pow = reduced_climb_power_s(co, i, h, mass, max_altitude_s(co, i, mass, dti)) if phase == CLIMB else 1.0
    vv, dvv, f = energy_rate_s(thr, dthr, d, dd, tas, dtas, d2tas, mass, atm.geometric_factor_s(h, dti),
                               atm.geometric_factor_dh_s(h, dti), c_pow)
    return vv, vv * dvv, thr, d, config, f


@jit
def _vertical_loop(co, gv, phase, h, speed, held, mass, dti, paper, bank, h_ground, config, out):
    for i in range(h.size):
        p = atm.pressure_s(h[i])
        tas, dtas, d2tas = tas_hold_s(speed[i], held[i], h[i], dti[i], paper)
        cas = tas_to_cas_s(tas, h[i], dti[i]) if held[i] else speed[i]
        r = vertical_s(co, gv, i, phase[i], h[i], tas, dtas, d2tas, cas, p, bank[i], h_ground[i],
                       mass[i], dti[i], config[i])
        out[0, i], out[1, i], out[5, i], out[6, i], out[7, i], out[8, i] = r[0], r[1], r[2], r[3], r[4], r[5]
        out[2, i], out[3, i], out[4, i] = tas, cas, tas_to_mach_s(tas, h[i], dti[i])


def vertical(coef, glob, phase, h, speed, mach_held, mass, dt_isa=0.0, tas_model="bada", bank=0.0,
             h_ground=0.0, config=None) -> Vertical:
    """:func:`vertical_s` for every aircraft (arrays, one element per row of ``coef``), holding
    ``speed`` (CAS, or Mach where ``mach_held``). ``config`` forces the configuration (codes of
    CONFIGS); by default BADA's rules decide it."""
    coef, n = broadcast_rows(coef, phase, h, speed, mach_held, mass, dt_isa, bank, h_ground)
    paper = check_model(tas_model) == "paper"

    def col(a, dtype=float):
        return np.array(np.broadcast_to(np.asarray(a, dtype=dtype), (n,)))

    out = np.empty((9, n))
    _vertical_loop(coef.table(), glob.table()[0], col(phase, np.int64), col(h), col(speed), col(mach_held, bool),
                   col(mass), col(dt_isa), paper, col(bank), col(h_ground),
                   col(-1 if config is None else config, np.int64), out)
    return Vertical(*out[:7], out[7].astype(np.int64), out[8])
