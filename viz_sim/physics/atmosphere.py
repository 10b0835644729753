"""The BADA 3 ISA atmosphere with a temperature deviation, as functions of pressure altitude.

Conventions (BADA 3 user manual section 3.1, and the paper's VERTICAL VELOCITY section):

* ``h`` is the geopotential *pressure* altitude in metres: by definition the pressure at ``h`` is the
  ICAO standard pressure, whatever the temperature (so altimeters and separation use it).
* Temperature follows the paper: ``T = T0_ISA + dT_ISA - B h`` up to the tropopause
  ``h_trop = 11,000 m + dT_ISA / B`` (where it reaches 216.65 K), isothermal at 216.65 K above.
* Density is the gas law ``p / (R T)``; speed of sound ``sqrt(kappa R T)``.

With ``dT_ISA = 0`` all of this is the ICAO standard atmosphere (Doc 7488). Each formula is a
compiled scalar function (``*_s``, called by the step); the names without ``_s`` are their array
forms (:func:`viz_sim.physics.jit.elementwise`).
"""

from __future__ import annotations

import math

from viz_sim.physics.jit import elementwise, jit

# ICAO / BADA 3 physical constants (BADA 3 user manual 3.1-1..3.1-3)
KAPPA = 1.4  # isentropic exponent of air
R_AIR = 287.05287  # J/(kg K)
G0 = 9.80665  # m/s^2
B_LAPSE = 0.0065  # K/m, tropospheric lapse rate (-beta_T)
T0_ISA = 288.15  # K
P0_ISA = 101325.0  # Pa
RHO0_ISA = P0_ISA / (R_AIR * T0_ISA)  # 1.225 kg/m^3
A0_ISA = math.sqrt(KAPPA * R_AIR * T0_ISA)  # 340.294 m/s
T_TROP = 216.65  # K, temperature of the (isothermal) lower stratosphere
H_TROP_ISA = 11000.0  # m
MU = (KAPPA - 1.0) / KAPPA  # the paper's mu = (gamma - 1)/gamma
PRESSURE_EXP = G0 / (B_LAPSE * R_AIR)  # 5.25588: p/p0 = (T/T0)^this in the ISA troposphere
P_TROP_ISA = P0_ISA * (T_TROP / T0_ISA) ** PRESSURE_EXP  # 22632 Pa
STRAT_B = G0 / (R_AIR * T_TROP)  # 1/m, the stratosphere's pressure decay (the paper's b)


@jit
def tropopause_s(dti):
    """Tropopause pressure altitude, m: ``11,000 + dT_ISA / 0.0065`` (the paper, after Eq. 5)."""
    return H_TROP_ISA + dti / B_LAPSE


@jit
def std_temperature_s(h):
    """ICAO standard temperature at pressure altitude h (defines the pressure-altitude scale), K."""
    return T0_ISA - B_LAPSE * h if h < H_TROP_ISA else T_TROP


@jit
def std_temperature_dh_s(h):
    """d(std_temperature)/dh, K/m."""
    return -B_LAPSE if h < H_TROP_ISA else 0.0


@jit
def temperature_s(h, dti):
    """Static air temperature at pressure altitude h with deviation dT_ISA, K (Eq. A-2 at ground)."""
    return max(T0_ISA + dti - B_LAPSE * h, T_TROP)


@jit
def temperature_dh_s(h, dti):
    """dT/dh, K/m: -B below the tropopause, 0 above."""
    return -B_LAPSE if h < tropopause_s(dti) else 0.0


@jit
def pressure_s(h):
    """Static pressure at pressure altitude h, Pa (BADA 3.1-18 / 3.1-20). Independent of dT_ISA."""
    if h < H_TROP_ISA:
        return P0_ISA * max(1.0 - B_LAPSE * h / T0_ISA, 1e-9) ** PRESSURE_EXP
    return P_TROP_ISA * math.exp(-STRAT_B * (h - H_TROP_ISA))


@jit
def density_p_s(p, h, dti):
    """Air density, kg/m^3, from the static pressure p at h: the gas law p / (R T) (BADA 3.1-21)."""
    return p / (R_AIR * temperature_s(h, dti))


@jit
def density_s(h, dti):
    """Air density at pressure altitude h, kg/m^3."""
    return density_p_s(pressure_s(h), h, dti)


@jit
def density_dh_p_s(rho, h, dti):
    """d(rho)/dh, kg/m^4, for density rho at h: rho (p'/p - T'/T), p'/p = -g / (R T_std)."""
    return rho * (-G0 / (R_AIR * std_temperature_s(h)) - temperature_dh_s(h, dti) / temperature_s(h, dti))


@jit
def density_dh_s(h, dti):
    return density_dh_p_s(density_s(h, dti), h, dti)


@jit
def speed_of_sound_s(h, dti):
    """Speed of sound, m/s (BADA 3.1-22)."""
    return math.sqrt(KAPPA * R_AIR * temperature_s(h, dti))


@jit
def geometric_factor_s(h, dti):
    """``(T - dT_ISA)/T`` generalised: T_std(h)/T(h) = dh_pressure/dz_geopotential.

    BADA 3's factor (user manual Eq. 3.2-1a/3.8-1) that turns the energy balance, written for
    geopotential height, into the rate of pressure altitude.
    """
    return std_temperature_s(h) / temperature_s(h, dti)


@jit
def geometric_factor_dh_s(h, dti):
    """d/dh of :func:`geometric_factor_s`, 1/m (quotient rule)."""
    t = temperature_s(h, dti)
    return (std_temperature_dh_s(h) * t - std_temperature_s(h) * temperature_dh_s(h, dti)) / (t * t)


@jit
def pressure_altitude_of_s(p):
    """Inverse of :func:`pressure_s`: the pressure altitude at which the static pressure is p, m."""
    if p > P_TROP_ISA:
        return T0_ISA / B_LAPSE * (1.0 - (p / P0_ISA) ** (1.0 / PRESSURE_EXP))
    return H_TROP_ISA - R_AIR * T_TROP / G0 * math.log(p / P_TROP_ISA)


# array forms (the same functions over numpy arrays; dT_ISA defaults to 0)
tropopause = elementwise(tropopause_s, defaults=(0.0,))
temperature = elementwise(temperature_s, defaults=(0.0,))
density = elementwise(density_s, defaults=(0.0,))
density_dh = elementwise(density_dh_s, defaults=(0.0,))
speed_of_sound = elementwise(speed_of_sound_s, defaults=(0.0,))
geometric_factor = elementwise(geometric_factor_s, defaults=(0.0,))
pressure = elementwise(pressure_s)
pressure_altitude_of = elementwise(pressure_altitude_of_s)
