"""Unit conversions, in one place. Everything inside viz-sim is SI; these are the edges.

Exact definitions: 1 ft = 0.3048 m, 1 NM = 1852 m, 1 kt = 1 NM/h, 1 lb = 0.45359237 kg.
"""

from __future__ import annotations

import numpy as np

FT = 0.3048  # m per ft
NM = 1852.0  # m per NM
KT = NM / 3600.0  # m/s per kt
FPM = FT / 60.0  # m/s per ft/min
FPM_S = FPM  # (m/s^2) per (ft/min/s)
FPS2 = FT  # (m/s^2) per (ft/s^2)
TONNE = 1000.0  # kg per t
LB = 0.45359237  # kg per lb
DEG = np.pi / 180.0  # rad per deg


def m_to_ft(x):
    return np.asarray(x, dtype=float) / FT


def kt_to_ms(x):
    return np.asarray(x, dtype=float) * KT


def ms_to_kt(x):
    return np.asarray(x, dtype=float) / KT


def fpm_to_ms(x):
    return np.asarray(x, dtype=float) * FPM


def ms_to_fpm(x):
    return np.asarray(x, dtype=float) / FPM


def ms2_to_fpm_s(x):
    """Vertical acceleration m/s^2 -> ft/min per second (the paper's Fig. 5 unit)."""
    return np.asarray(x, dtype=float) / FPM_S


def fpm_s_to_ms2(x):
    return np.asarray(x, dtype=float) * FPM_S


def nm_to_m(x):
    return np.asarray(x, dtype=float) * NM


def m_to_nm(x):
    return np.asarray(x, dtype=float) / NM
