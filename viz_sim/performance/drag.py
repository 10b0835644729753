"""BADA 3 drag: paper Eq. 5 with the parabolic polar (BADA 3.6-1..3.6-5), and its altitude derivative."""

from __future__ import annotations

import numpy as np

from viz_sim.performance.coefficients import Coefficients
from viz_sim.physics.atmosphere import G0


def polar(coef: Coefficients, config):
    """CD0 and CD2 of each aircraft's configuration (integer codes of CONFIGS)."""
    rows = np.arange(len(coef))
    config = np.broadcast_to(np.asarray(config, dtype=np.intp), rows.shape)
    return coef.cd0[rows, config], coef.cd2[rows, config]


def lift_coefficient(mass, rho, tas, wing_area, bank=0.0):
    """C_L = 2 m g / (rho V^2 S cos(bank)) (BADA 3.6-1)."""
    return 2.0 * mass * G0 / (rho * tas * tas * wing_area * np.cos(bank))


def drag(coef: Coefficients, config, mass, rho, tas, drho_dh, dtas_dh, bank=0.0):
    """Drag D = C_D rho V^2 S / 2 (paper Eq. 5) and dD/dh along the path, N and N/m.

    With q = rho V^2 / 2 and L = m g / cos(bank): D = q S CD0 + CD2 L^2 / (q S), so
    dD/dh = q' (S CD0 - CD2 L^2 / (q^2 S)) with q' = rho' V^2 / 2 + rho V V'. The paper drops this
    term (q is constant at constant CAS under its Eq. 6); it is not zero in general.
    """
    cd0, cd2 = polar(coef, config)
    s = coef.wing_area
    q = 0.5 * rho * tas * tas
    lift = mass * G0 / np.cos(bank)
    d = q * s * cd0 + cd2 * lift * lift / (q * s)
    dq = 0.5 * drho_dh * tas * tas + rho * tas * dtas_dh
    dd = dq * (s * cd0 - cd2 * lift * lift / (q * q * s))
    return d, dd
