"""BADA 3 drag: paper Eq. 5 with the parabolic polar (BADA 3.6-1..3.6-5), and its altitude derivative."""

from __future__ import annotations

import math

from viz_sim.physics.atmosphere import G0
from viz_sim.physics.jit import jit, per_aircraft


@jit(inline="always")  # (small and on every step: inlined into its callers)
def drag_s(co, i, config, mass, rho, tas, drho_dh, dtas_dh, bank):
    """Drag D = C_D rho V^2 S / 2 (paper Eq. 5) and dD/dh along the path, N and N/m.

    With q = rho V^2 / 2, L = m g / cos(bank) and C_L = L / (q S) (BADA 3.6-1), C_D = CD0 + CD2 C_L^2
    (3.6-2) gives D = q S CD0 + CD2 L^2 / (q S), so dD/dh = q' (S CD0 - CD2 L^2 / (q^2 S)) with
    q' = rho' V^2 / 2 + rho V V'. The paper drops this term (q is constant at constant CAS under its
    Eq. 6); it is not zero in general. CD0 and CD2 are the configuration's (BADA 3.6-3..5).
    """
    s = co[i].wing_area
    q = 0.5 * rho * tas * tas
    lift = mass * G0 if bank == 0.0 else mass * G0 / math.cos(bank)
    c0, c2 = co[i].cd0[config], co[i].cd2[config]
    d = q * s * c0 + c2 * lift * lift / (q * s)
    dq = 0.5 * drho_dh * tas * tas + rho * tas * dtas_dh
    return d, dq * (s * c0 - c2 * lift * lift / (q * q * s))


# array form: drag(coef, config, mass, rho, tas, drho_dh, dtas_dh, bank) -> (D, dD/dh)
drag = per_aircraft(drag_s, 2, defaults=(0.0,))
