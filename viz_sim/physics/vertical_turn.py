"""The paper's vertical-velocity turning code (Eq. 11-12) and the altitude update.

A commanded Vv is reached by commanding a vertical acceleration of the right sign and magnitude
``av_cmd`` (Eq. 11: V(t) = a_v t + V_v); when the remaining difference can be absorbed within one
step the acceleration is reduced so the target is met exactly (the paper's "rollout"). The altitude
changes by Eq. 12: dh = a_v dt^2 / 2 + V_v dt.
"""

from __future__ import annotations

import math

from viz_sim.physics.jit import jit
from viz_sim.physics.lateral import sign_s


@jit
def vertical_turn_s(vv, vv_cmd, av_mag, dt):
    """Vertical acceleration that moves Vv toward its command without overshoot (Eq. 11)."""
    return min(max((vv_cmd - vv) / dt, -av_mag), av_mag)


@jit
def altitude_step_s(h, vv, av, dt):
    """Eq. 12: the altitude after dt at constant vertical acceleration, and Vv(dt) by Eq. 11."""
    return h + vv * dt + 0.5 * av * dt * dt, vv + av * dt


@jit
def level_off_vv_s(h, h_target, vv, av_mag, vv_now, dt):
    """Commanded Vv for capturing a cleared altitude, never reversing.

    The command is the Vv wanted at the end of this step. From there a vertical roll-out at av_mag
    (Eq. 11-12) still needs vv_end^2 / (2 av); this step covers (|vv_now| + |vv_end|) dt / 2, so
    vv_end^2/(2 av) + vv_end dt/2 <= |dh| - |vv_now| dt/2, solved for vv_end. With dt = 0 this is
    the continuous sqrt(2 av |dh|).
    """
    dh = h_target - h
    half = 0.5 * av_mag * dt
    left = max(abs(dh) - 0.5 * abs(vv_now) * dt, 0.0)
    return sign_s(dh) * min(abs(vv), math.sqrt(half * half + 2.0 * av_mag * left) - half)
