"""Turns from bank angle and roll rate only (the paper's KINEMATIC ASSUMPTIONS).

The bank angle moves toward its command at the roll rate; the heading turns at the coordinated
rate ``g tan(bank) / V_TAS``. The roll-out is anticipated: rolling out from bank phi0 at roll rate p
turns the aircraft through ``(g / (p V)) * (-ln cos phi0)`` (the integral of g tan(phi)/V while phi
falls at p), so the bank command is limited to ``arccos(exp(-e p V / g))`` for the heading error e
left after the current step, and the heading is captured without overshoot. A step that crosses
the commanded heading with the wings (nearly) level snaps onto it.
"""

from __future__ import annotations

import math

from viz_sim.physics.atmosphere import G0
from viz_sim.physics.geodesy import TWO_PI, mod_s, wrap_pi_s
from viz_sim.physics.jit import elementwise, jit

CAPTURE_TOL_RAD = 1e-4  # heading error and bank below which the heading is captured


@jit
def sign_s(x):
    return 1.0 if x > 0 else (-1.0 if x < 0 else 0.0)


@jit
def turn_radius_s(tas, bank):
    """Radius of a coordinated level turn, m: V^2 / (g tan(bank))."""
    return turn_radius_tan_s(tas, math.tan(bank))


@jit(inline="always")
def turn_radius_tan_s(tas, tan_bank):
    """:func:`turn_radius_s` given tan(bank): the step's route guidance takes the tangent of an
    aircraft's nominal bank from its table (:func:`tan_s`, once a run) instead of every step."""
    return tas * tas / (G0 * tan_bank)


@jit
def tan_s(x):
    """tan(x) as the compiled step computes it (for the constants a table holds for it)."""
    return math.tan(x)


tan = elementwise(tan_s)


@jit
def bank_command_s(heading_error, tas, bank_nom, roll_rate, bank, dt):
    """Commanded bank (rad, signed like the heading error) with roll-out anticipation; the heading
    change the current bank makes during this step is taken off the error first."""
    v = max(tas, 1.0)
    sg = sign_s(heading_error)
    left = max(abs(heading_error) - max(sg * G0 * math.tan(bank) / v, 0.0) * dt, 0.0)
    # arccos(exp(-x)), written 2 atan(sqrt(tanh(x/2))) to stay well conditioned near x = 0
    return sg * min(bank_nom, 2.0 * math.atan(math.sqrt(math.tanh(0.5 * left * roll_rate * v / G0))))


@jit
def roll_s(bank, bank_cmd, roll_rate, dt):
    """Bank angle after dt, moving toward the command at no more than the roll rate."""
    step = roll_rate * dt
    return bank + min(max(bank_cmd - bank, -step), step)


@jit
def turn_s(heading, bank_start, bank_end, tas, dt):
    """Heading after dt and the mid-step heading, turning at the mean bank's rate (midpoint)."""
    rate = G0 * math.tan(0.5 * (bank_start + bank_end)) / max(tas, 1.0)
    return mod_s(heading + rate * dt, TWO_PI), mod_s(heading + 0.5 * rate * dt, TWO_PI)


@jit
def capture_s(heading_before, heading, bank, heading_cmd, roll_rate, dt):
    """Snap onto the commanded heading (no limit cycles): once within CAPTURE_TOL_RAD with wings
    level, or when this step crossed the command with a bank the roll rate takes out in one step."""
    e0 = wrap_pi_s(heading_cmd - heading_before)
    e1 = wrap_pi_s(heading_cmd - heading)
    if (abs(e1) < CAPTURE_TOL_RAD and abs(bank) < CAPTURE_TOL_RAD) or (
            e0 * e1 <= 0.0 and abs(e0) < 0.5 * math.pi and abs(bank) <= roll_rate * dt):
        return heading_cmd, 0.0
    return heading, bank


@jit
def lateral_step_s(heading, bank, heading_cmd, tas, bank_nom, roll_rate, dt):
    """One step of the lateral law: ``(bank_cmd, bank_new, heading_new, heading_mid)``."""
    err = wrap_pi_s(heading_cmd - heading)
    if err == 0.0 and bank == 0.0:  # straight and level: every term below is exactly zero
        return 0.0, 0.0, heading_cmd, heading
    bank_cmd = bank_command_s(err, tas, bank_nom, roll_rate, bank, dt)
    bank_new = roll_s(bank, bank_cmd, roll_rate, dt)
    hdg_new, hdg_mid = turn_s(heading, bank, bank_new, tas, dt)
    hdg_new, bank_new = capture_s(heading, hdg_new, bank_new, heading_cmd, roll_rate, dt)
    return bank_cmd, bank_new, hdg_new, hdg_mid
