"""Turns from bank angle and roll rate only (the paper's KINEMATIC ASSUMPTIONS).

The bank angle moves toward its command at the roll rate; the heading turns at the coordinated
rate ``g tan(bank) / V_TAS``. The roll-out is anticipated: rolling out from bank phi0 at roll rate p
turns the aircraft through ``(g / (p V)) * (-ln cos phi0)`` (the integral of g tan(phi)/V while phi
falls at p), so the bank command is limited to ``arccos(exp(-e p V / g))`` for the heading error e
left after the current step, and the heading is captured without overshoot. A step that crosses
the commanded heading with the wings (nearly) level snaps onto it.
"""

from __future__ import annotations

import numpy as np

from viz_sim.physics.atmosphere import G0

TWO_PI = 2.0 * np.pi


def wrap_pi(angle):
    """Angle difference wrapped to [-pi, pi)."""
    return (np.asarray(angle) + np.pi) % TWO_PI - np.pi


def wrap_2pi(angle):
    return np.asarray(angle) % TWO_PI


def turn_radius(tas, bank):
    """Radius of a coordinated level turn, m: V^2 / (g tan(bank))."""
    return tas * tas / (G0 * np.tan(bank))


def bank_command(heading_error, tas, bank_nom, roll_rate, bank=0.0, dt=0.0):
    """Commanded bank (rad, signed like the heading error) with roll-out anticipation.

    ``bank``/``dt``: the current bank and the step; the heading change the current turn makes
    during this step is taken off the error first (the bank can only follow one step later).
    """
    err = np.abs(heading_error)
    v = np.maximum(tas, 1.0)
    toward = np.maximum(np.sign(heading_error) * G0 * np.tan(bank) / v, 0.0)
    left = np.maximum(err - toward * dt, 0.0)
    # arccos(exp(-x)), written 2 atan(sqrt(tanh(x/2))) to stay well conditioned near x = 0
    allow = 2.0 * np.arctan(np.sqrt(np.tanh(0.5 * left * roll_rate * v / G0)))
    return np.sign(heading_error) * np.minimum(bank_nom, allow)


def roll(bank, bank_cmd, roll_rate, dt):
    """Bank angle after dt, moving toward the command at no more than the roll rate."""
    step = roll_rate * dt
    return bank + np.clip(bank_cmd - bank, -step, step)


def turn(heading, bank_start, bank_end, tas, dt):
    """Heading after dt and the mid-step heading, with the turn rate at the mean bank (midpoint)."""
    rate = G0 * np.tan(0.5 * (bank_start + bank_end)) / np.maximum(tas, 1.0)
    return wrap_2pi(heading + rate * dt), wrap_2pi(heading + 0.5 * rate * dt)


def capture(heading_before, heading, bank, heading_cmd, roll_rate, dt, tol=1e-4):
    """Snap onto the commanded heading (no limit cycles): once within ``tol`` with wings level, or
    when this step crossed the command with a bank the roll rate can take out in one step."""
    e0 = wrap_pi(heading_cmd - heading_before)
    e1 = wrap_pi(heading_cmd - heading)
    crossed = (e0 * e1 <= 0.0) & (np.abs(e0) < 0.5 * np.pi) & (np.abs(bank) <= roll_rate * dt)
    done = ((np.abs(e1) < tol) & (np.abs(bank) < tol)) | crossed
    return np.where(done, heading_cmd, heading), np.where(done, 0.0, bank)
