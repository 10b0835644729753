"""CAS <-> TAS <-> Mach by BADA 3's exact compressible formulas, and the crossover altitude.

BADA 3 user manual Eq. 3.1-23 (CAS -> TAS), 3.1-24 (TAS -> CAS), 3.1-26 (Mach) and 3.1-27..29
(crossover). IAS is taken equal to CAS, as the paper does. Altitudes are pressure altitudes (m).
Compiled scalar functions (``*_s``) and their array forms (same names without ``_s``).
"""

from __future__ import annotations

import math

from viz_sim.physics import atmosphere as atm
from viz_sim.physics.jit import elementwise, jit

MU = atm.MU
assert abs(1.0 / MU - 3.5) < 1e-15  # pow_inv_mu_s below is x ** 3.5, i.e. kappa = 1.4


@jit
def pow_inv_mu_s(x):
    """x ** (1/mu) = x ** 3.5 for kappa = 1.4, without a general pow."""
    return x * x * x * math.sqrt(x)


@jit
def impact_pressure_ratio_s(cas):
    """qc/p0 for a calibrated airspeed (constant along a constant-CAS climb; BADA 3.1-23's bracket)."""
    return pow_inv_mu_s(1.0 + 0.5 * MU * atm.RHO0_ISA / atm.P0_ISA * cas * cas) - 1.0


@jit
def cas_to_tas_s(cas, h, dti):
    """TAS from CAS, m/s (BADA 3.1-23 / the paper's Eq. A-4 at any altitude): with p/rho = R T,
    V^2 = (2/mu) R T ((1 + p0/p qc/p0)^mu - 1)."""
    u = 1.0 + atm.P0_ISA / atm.pressure_s(h) * impact_pressure_ratio_s(cas)
    return math.sqrt(2.0 / MU * atm.R_AIR * atm.temperature_s(h, dti) * (u ** MU - 1.0))


@jit
def tas_to_cas_s(tas, h, dti):
    """CAS from TAS, m/s (BADA 3.1-24)."""
    p = atm.pressure_s(h)
    rho = atm.density_p_s(p, h, dti)
    qcp = pow_inv_mu_s(1.0 + 0.5 * MU * rho / p * tas * tas) - 1.0
    return math.sqrt(2.0 / MU * atm.P0_ISA / atm.RHO0_ISA * ((1.0 + p / atm.P0_ISA * qcp) ** MU - 1.0))


@jit
def tas_to_mach_s(tas, h, dti):
    """Mach number of a TAS (BADA 3.1-26)."""
    return tas / atm.speed_of_sound_s(h, dti)


@jit
def mach_to_tas_s(mach, h, dti):
    return mach * atm.speed_of_sound_s(h, dti)


@jit
def cas_to_mach_s(cas, h, dti):
    return tas_to_mach_s(cas_to_tas_s(cas, h, dti), h, dti)


@jit
def mach_to_cas_s(mach, h, dti):
    return tas_to_cas_s(mach_to_tas_s(mach, h, dti), h, dti)


@jit
def crossover_altitude_s(cas, mach):
    """Pressure altitude (m) at which a CAS and a Mach number give the same TAS (BADA 3.1-27).

    At constant CAS and Mach the ratio p/p0 there is fixed, so on the pressure-altitude scale the
    crossover does not depend on dT_ISA.
    """
    qc_mach = pow_inv_mu_s(1.0 + 0.5 * (atm.KAPPA - 1.0) * mach * mach) - 1.0
    return atm.pressure_altitude_of_s(atm.P0_ISA * impact_pressure_ratio_s(cas) / qc_mach)


# array forms (dT_ISA defaults to 0)
cas_to_tas = elementwise(cas_to_tas_s, defaults=(0.0,))
tas_to_cas = elementwise(tas_to_cas_s, defaults=(0.0,))
tas_to_mach = elementwise(tas_to_mach_s, defaults=(0.0,))
mach_to_tas = elementwise(mach_to_tas_s, defaults=(0.0,))
cas_to_mach = elementwise(cas_to_mach_s, defaults=(0.0,))
mach_to_cas = elementwise(mach_to_cas_s, defaults=(0.0,))
crossover_altitude = elementwise(crossover_altitude_s)
