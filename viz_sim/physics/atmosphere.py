"""The BADA 3 ISA atmosphere with a temperature deviation, as functions of pressure altitude.

Conventions (BADA 3 user manual section 3.1, and the paper's VERTICAL VELOCITY section):

* ``h`` is the geopotential *pressure* altitude in metres: by definition the pressure at ``h`` is the
  ICAO standard pressure, whatever the temperature (so altimeters and separation use it).
* Temperature follows the paper: ``T = T0_ISA + dT_ISA - B h`` up to the tropopause
  ``h_trop = 11,000 m + dT_ISA / B`` (where it reaches 216.65 K), isothermal at 216.65 K above.
* Density is the gas law ``p / (R T)``; speed of sound ``sqrt(kappa R T)``.

With ``dT_ISA = 0`` all of this is the ICAO standard atmosphere (Doc 7488). Every function takes
and returns numpy arrays (broadcasting), never loops.
"""

from __future__ import annotations

import numpy as np

# ICAO / BADA 3 physical constants (BADA 3 user manual 3.1-1..3.1-3)
KAPPA = 1.4  # isentropic exponent of air
R_AIR = 287.05287  # J/(kg K)
G0 = 9.80665  # m/s^2
B_LAPSE = 0.0065  # K/m, tropospheric lapse rate (-beta_T)
T0_ISA = 288.15  # K
P0_ISA = 101325.0  # Pa
RHO0_ISA = P0_ISA / (R_AIR * T0_ISA)  # 1.225 kg/m^3
A0_ISA = float(np.sqrt(KAPPA * R_AIR * T0_ISA))  # 340.294 m/s
T_TROP = 216.65  # K, temperature of the (isothermal) lower stratosphere
H_TROP_ISA = 11000.0  # m
MU = (KAPPA - 1.0) / KAPPA  # the paper's mu = (gamma - 1)/gamma
PRESSURE_EXP = G0 / (B_LAPSE * R_AIR)  # 5.25588: p/p0 = (T/T0)^this in the ISA troposphere
P_TROP_ISA = P0_ISA * (T_TROP / T0_ISA) ** PRESSURE_EXP  # 22632 Pa


def tropopause(dt_isa=0.0):
    """Tropopause pressure altitude, m: ``11,000 + dT_ISA / 0.0065`` (the paper, after Eq. 5)."""
    return H_TROP_ISA + np.asarray(dt_isa, dtype=float) / B_LAPSE


def std_temperature(h):
    """ICAO standard temperature at pressure altitude h (defines the pressure-altitude scale), K."""
    h = np.asarray(h, dtype=float)
    return np.where(h < H_TROP_ISA, T0_ISA - B_LAPSE * h, T_TROP)


def std_temperature_dh(h):
    """d(std_temperature)/dh, K/m."""
    h = np.asarray(h, dtype=float)
    return np.where(h < H_TROP_ISA, -B_LAPSE, 0.0)


def temperature(h, dt_isa=0.0):
    """Static air temperature at pressure altitude h with deviation dT_ISA, K (Eq. A-2 ground)."""
    h = np.asarray(h, dtype=float)
    return np.maximum(T0_ISA + dt_isa - B_LAPSE * h, T_TROP)


def temperature_dh(h, dt_isa=0.0):
    """dT/dh, K/m: -B below the tropopause, 0 above."""
    h = np.asarray(h, dtype=float)
    return np.where(h < tropopause(dt_isa), -B_LAPSE, 0.0)


def pressure(h):
    """Static pressure at pressure altitude h, Pa (BADA 3.1-18 / 3.1-20). Independent of dT_ISA."""
    h = np.asarray(h, dtype=float)
    tropo = P0_ISA * np.power(np.maximum(1.0 - B_LAPSE * h / T0_ISA, 1e-9), PRESSURE_EXP)
    strato = P_TROP_ISA * np.exp(-G0 / (R_AIR * T_TROP) * (h - H_TROP_ISA))
    return np.where(h < H_TROP_ISA, tropo, strato)


def pressure_dh(h):
    """dp/dh, Pa/m: the hydrostatic law on the pressure-altitude scale, -p g / (R T_std)."""
    return -pressure(h) * G0 / (R_AIR * std_temperature(h))


def density(h, dt_isa=0.0):
    """Air density, kg/m^3: the gas law p / (R T) (BADA 3.1-21)."""
    return pressure(h) / (R_AIR * temperature(h, dt_isa))


def density_dh(h, dt_isa=0.0):
    """d(rho)/dh, kg/m^4, analytic: rho * (p'/p - T'/T)."""
    t = temperature(h, dt_isa)
    rho = pressure(h) / (R_AIR * t)
    return rho * (-G0 / (R_AIR * std_temperature(h)) - temperature_dh(h, dt_isa) / t)


def speed_of_sound(h, dt_isa=0.0):
    """Speed of sound, m/s (BADA 3.1-22)."""
    return np.sqrt(KAPPA * R_AIR * temperature(h, dt_isa))


def geometric_factor(h, dt_isa=0.0):
    """``(T - dT_ISA)/T`` generalised: T_std(h)/T(h) = dh_pressure/dz_geopotential.

    This is BADA 3's factor (user manual Eq. 3.2-1a/3.8-1) that turns the energy balance, written for
    geopotential height, into the rate of pressure altitude.
    """
    return std_temperature(h) / temperature(h, dt_isa)


def geometric_factor_dh(h, dt_isa=0.0):
    """d/dh of :func:`geometric_factor`, 1/m (analytic quotient rule)."""
    t = temperature(h, dt_isa)
    ts = std_temperature(h)
    return (std_temperature_dh(h) * t - ts * temperature_dh(h, dt_isa)) / (t * t)


def pressure_altitude_of(p):
    """Inverse of :func:`pressure`: the pressure altitude at which the static pressure is p, m."""
    p = np.asarray(p, dtype=float)
    tropo = T0_ISA / B_LAPSE * (1.0 - np.power(p / P0_ISA, 1.0 / PRESSURE_EXP))
    strato = H_TROP_ISA - R_AIR * T_TROP / G0 * np.log(p / P_TROP_ISA)
    return np.where(p > P_TROP_ISA, tropo, strato)
