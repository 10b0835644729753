"""Turns from bank angle and roll rate only (the paper's KINEMATIC ASSUMPTIONS).

The bank angle moves toward its command at the roll rate; the heading turns at the coordinated
rate ``g tan(bank) / V_TAS``. The roll-out is anticipated: rolling out from bank phi at roll rate p
turns the aircraft through about ``V phi^2 / (2 g p)`` (small-angle integral of the turn rate over
the roll-out), so the bank command is limited to ``sqrt(2 g p |error| / V)`` and the heading is
captured without overshoot. (Heading change during a roll-out: the integral of g phi(t) / V
with phi falling at p from phi0.)
"""

from __future__ import annotations

import numpy as np

from ..atmosphere import G0

TWO_PI = 2.0 * np.pi


def wrap_pi(angle):
    """Angle difference wrapped to [-pi, pi)."""
    return (np.asarray(angle) + np.pi) % TWO_PI - np.pi


def wrap_2pi(angle):
    return np.asarray(angle) % TWO_PI


def turn_radius(tas, bank):
    """Radius of a coordinated level turn, m: V^2 / (g tan(bank))."""
    return tas * tas / (G0 * np.tan(bank))


def bank_command(heading_error, tas, bank_nom, roll_rate):
    """Commanded bank (rad, signed like the heading error) with roll-out anticipation."""
    err = np.abs(heading_error)
    allow = np.sqrt(2.0 * roll_rate * np.maximum(tas, 1.0) * err / G0)
    return np.sign(heading_error) * np.minimum(bank_nom, allow)


def roll(bank, bank_cmd, roll_rate, dt):
    """Bank angle after dt, moving toward the command at no more than the roll rate."""
    step = roll_rate * dt
    return bank + np.clip(bank_cmd - bank, -step, step)


def turn(heading, bank_start, bank_end, tas, dt):
    """Heading after dt and the mid-step heading, with the turn rate at the mean bank (midpoint)."""
    rate = G0 * np.tan(0.5 * (bank_start + bank_end)) / np.maximum(tas, 1.0)
    return wrap_2pi(heading + rate * dt), wrap_2pi(heading + 0.5 * rate * dt)


def capture(heading, bank, heading_cmd, tol=1e-4):
    """Snap onto the commanded heading once within ``tol`` and wings level (no limit cycles)."""
    done = (np.abs(wrap_pi(heading_cmd - heading)) < tol) & (np.abs(bank) < tol)
    return np.where(done, heading_cmd, heading), np.where(done, 0.0, bank)
