"""BADA 3's energy share: how a speed change along the path takes part of the excess power.

Eq. 1 with an explicit speed change reads (T - D) V/(m g) = dz/dt + (V/g) (dV/dh Vv + dV/dCAS dCAS/dt):
the last term is the share of the specific excess power that goes into speed, so BADA's Vv is reduced
by theta_r f (V/g) dV/dCAS a_CAS. BADA 3 (user manual 3.2, the energy share factor ESF) bounds that
share: f = 0.3 (accelerating in climb, decelerating in descent) or f = 1.7 (decelerating in climb,
accelerating in descent) leaves |1 - f| = 0.7 of the energy rate for the speed change either way.
"""

from __future__ import annotations

from viz_sim.physics.atmosphere import G0
from viz_sim.physics.jit import elementwise, jit

SPEED_SHARE = 0.7  # |1 - ESF| for ESF = 0.3 or 1.7


@jit
def speed_change_s(vv, f_mach, theta_r, tas, dtas_dcas, dcas, dt, acc_max, split):
    """The CAS rate flown and BADA's Vv with the energy it leaves: ``(a_cas, vv)``.

    ``vv``/``f_mach``: the constant-speed BADA Vv and Eq. 3's factor; ``dcas``: the CAS still to
    gain; ``acc_max``: the longitudinal acceleration limit (GPF acc_long_max). ``split`` (BADA
    vertical in climb or descent, no Mach held: a Mach hold's own CAS change is in f_mach already):
    the CAS rate is at most SPEED_SHARE of the rate all the excess power would give, and Vv gives up
    what the speed change takes; otherwise the speed changes at up to ``acc_max`` and Vv is kept.
    """
    theta_f = theta_r * f_mach
    upper = acc_max
    if split:
        a_energy = vv / theta_f * G0 / (tas * dtas_dcas)  # all the excess power into speed
        upper = min(SPEED_SHARE * abs(a_energy), acc_max)
    a_cas = min(max(dcas / dt, -upper), upper)
    if split:
        return a_cas, vv - theta_f * tas / G0 * dtas_dcas * a_cas
    return a_cas, vv


# array form: f(*arrays), elementwise (profiles)
speed_change = elementwise(speed_change_s, 2)
