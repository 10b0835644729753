"""CAS <-> TAS <-> Mach by BADA 3's exact compressible formulas, and the crossover altitude.

BADA 3 user manual Eq. 3.1-23 (CAS -> TAS), 3.1-24 (TAS -> CAS), 3.1-26 (Mach) and 3.1-27..29
(crossover). IAS is taken equal to CAS, as the paper does. Altitudes are pressure altitudes (m).
"""

from __future__ import annotations

import numpy as np

from viz_sim.physics import atmosphere as atm

_MU = atm.MU


def impact_pressure_ratio(cas):
    """qc/p0 for a calibrated airspeed (constant along a constant-CAS climb)."""
    cas = np.asarray(cas, dtype=float)
    return np.power(1.0 + 0.5 * _MU * atm.RHO0_ISA / atm.P0_ISA * cas * cas, 1.0 / _MU) - 1.0


def cas_to_tas(cas, h, dt_isa=0.0):
    """TAS from CAS, m/s (BADA 3.1-23 / the paper's Eq. A-4 at any altitude)."""
    p = atm.pressure(h)
    rho = atm.density(h, dt_isa)
    inner = np.power(1.0 + atm.P0_ISA / p * impact_pressure_ratio(cas), _MU) - 1.0
    return np.sqrt(2.0 / _MU * p / rho * inner)


def tas_to_cas(tas, h, dt_isa=0.0):
    """CAS from TAS, m/s (BADA 3.1-24)."""
    tas = np.asarray(tas, dtype=float)
    p = atm.pressure(h)
    rho = atm.density(h, dt_isa)
    qc_over_p = np.power(1.0 + 0.5 * _MU * rho / p * tas * tas, 1.0 / _MU) - 1.0
    inner = np.power(1.0 + p / atm.P0_ISA * qc_over_p, _MU) - 1.0
    return np.sqrt(2.0 / _MU * atm.P0_ISA / atm.RHO0_ISA * inner)


def tas_to_mach(tas, h, dt_isa=0.0):
    return np.asarray(tas, dtype=float) / atm.speed_of_sound(h, dt_isa)


def mach_to_tas(mach, h, dt_isa=0.0):
    return np.asarray(mach, dtype=float) * atm.speed_of_sound(h, dt_isa)


def cas_to_mach(cas, h, dt_isa=0.0):
    return tas_to_mach(cas_to_tas(cas, h, dt_isa), h, dt_isa)


def mach_to_cas(mach, h, dt_isa=0.0):
    return tas_to_cas(mach_to_tas(mach, h, dt_isa), h, dt_isa)


def crossover_altitude(cas, mach):
    """Pressure altitude (m) at which a CAS and a Mach number give the same TAS (BADA 3.1-27).

    At constant CAS and Mach the ratio p/p0 there is fixed, so on the pressure-altitude scale the
    crossover does not depend on dT_ISA.
    """
    mach = np.asarray(mach, dtype=float)
    qc_cas = impact_pressure_ratio(cas)
    qc_mach = np.power(1.0 + 0.5 * (atm.KAPPA - 1.0) * mach * mach, 1.0 / _MU) - 1.0
    return atm.pressure_altitude_of(atm.P0_ISA * qc_cas / qc_mach)
