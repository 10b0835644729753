"""The two TAS models and their analytic first and second altitude derivatives.

``tas_model`` selects how TAS follows from a held CAS (or Mach) as the pressure altitude h changes:

* ``"bada"`` (default): BADA 3's exact compressible relation (user manual Eq. 3.1-23, the paper's
  Eq. A-4) at every altitude, with the temperature of :mod:`viz_sim.physics.atmosphere`. Its derivatives are
  derived here (see :func:`_cas_hold_bada`).
* ``"paper"``: the paper's Eq. 6 below the tropopause (incompressible density-ratio form, derivatives
  Eq. A-3 and A-7) and Eq. 7 / A-4 above it (derivatives Eq. A-5 and A-8..A-10). It reproduces the
  paper's jump in V_TAS (and so in Vv and av) at the tropopause.

A held Mach gives ``V = M a(h)`` in both models. All functions are vectorised over numpy arrays and
return ``(V, dV/dh, d2V/dh2)`` in m/s, 1/s and 1/(m s).
"""

from __future__ import annotations

import numpy as np

from viz_sim.physics import airspeed
from viz_sim.physics import atmosphere as atm

TAS_MODELS = ("bada", "paper")

#: Exponent of Eq. 6: the density ratio rho/rho0 = (1 - B h / T0)^(g/(B R) - 1). The paper prints
#: 4.25864; the same expression with the BADA constants g, R, B above gives 4.25588 (0.06 % apart),
#: and only that value makes the dynamic pressure exactly constant at constant CAS in ISA.
EQ6_EXPONENT = atm.PRESSURE_EXP - 1.0


def check_model(tas_model: str) -> str:
    if tas_model not in TAS_MODELS:
        raise ValueError(f"tas_model must be one of {TAS_MODELS}, got {tas_model!r}")
    return tas_model


def _cas_hold_bada(cas, h, dt_isa):
    """Exact compressible TAS at held CAS and its derivatives.

    With c = qc/p0 (constant at constant CAS), P~ = p0/p(h) and u = 1 + c P~, Eq. 3.1-23 reads
    W = V^2 = (2R/mu) T(h) (u^mu - 1). On the pressure-altitude scale P~' = P~ g / (R T_std), so W' and
    W'' follow by the product rule (T'' = 0 piecewise); then V' = W'/(2V), V'' = (W'' - 2V'^2)/(2V).
    """
    c = airspeed.impact_pressure_ratio(cas)
    t = atm.temperature(h, dt_isa)
    dt = atm.temperature_dh(h, dt_isa)
    ts = atm.std_temperature(h)
    dts = atm.std_temperature_dh(h)
    pt = atm.P0_ISA / atm.pressure(h)
    k1 = atm.G0 / (atm.R_AIR * ts)
    dpt = pt * k1
    d2pt = pt * k1 * k1 - pt * k1 * dts / ts
    u = 1.0 + c * pt
    mu = atm.MU
    f = np.power(u, mu) - 1.0
    df = mu * np.power(u, mu - 1.0) * c * dpt
    d2f = mu * (mu - 1.0) * np.power(u, mu - 2.0) * (c * dpt) ** 2 + mu * np.power(u, mu - 1.0) * c * d2pt
    k = 2.0 * atm.R_AIR / mu
    w = k * t * f
    dw = k * (dt * f + t * df)
    d2w = k * (2.0 * dt * df + t * d2f)
    v = np.sqrt(w)
    dv = dw / (2.0 * v)
    d2v = (d2w - 2.0 * dv * dv) / (2.0 * v)
    return v, dv, d2v


def _cas_hold_paper_troposphere(cas, h, dt_isa):
    """Eq. 6 with its derivatives Eq. A-3 and A-7 (exact exponents, see EQ6_EXPONENT)."""
    n = 0.5 * EQ6_EXPONENT  # 2.129 in Eq. A-3
    t0 = atm.T0_ISA + dt_isa  # ground temperature, Eq. A-2
    bt = atm.B_LAPSE / t0
    x = 1.0 - bt * h
    v = cas * np.power(x, -n)
    dv = n * np.power(x, -n - 1.0) * bt * cas  # Eq. A-3
    d2v = n * (n + 1.0) * np.power(x, -n - 2.0) * bt * bt * cas  # Eq. A-7 (6.662 = n (n + 1))
    return v, dv, d2v


def _cas_hold_paper_stratosphere(cas, h, dt_isa):
    """Eq. 7 with its derivatives Eq. A-5 and A-8..A-10, written as in the paper.

    P = P_trop exp(-b (h - h_trop)), b = g/(R T_trop), so P_ISA/P = A e^{bh}; a1 = (2/mu) R T_trop;
    b1 = qc/p0 of the held CAS (Eq. A-4's inner bracket; the running text's exponent mu on b1 is a
    misprint for 1/mu).
    """
    mu = atm.MU
    b = atm.G0 / (atm.R_AIR * atm.T_TROP)
    a_ebh = _paper_pressure_ratio(h, dt_isa)
    a1 = 2.0 / mu * atm.R_AIR * atm.T_TROP
    b1 = airspeed.impact_pressure_ratio(cas)
    w = 1.0 + b1 * a_ebh
    s = np.power(w, mu) - 1.0
    sa1 = np.sqrt(a1)
    g1 = mu * np.power(w, mu - 1.0) * b1 * a_ebh * b
    v = sa1 * np.sqrt(s)  # Eq. 7
    dv = sa1 * 0.5 * g1 / np.sqrt(s)  # Eq. A-5
    e = sa1 * (-0.25) * np.power(s, -1.5) * g1 * g1  # Eq. A-9
    f = sa1 * 0.5 * np.power(s, -0.5) * (  # Eq. A-10
        mu * (mu - 1.0) * np.power(w, mu - 2.0) * (b1 * a_ebh * b) ** 2
        + mu * np.power(w, mu - 1.0) * b1 * a_ebh * b * b
    )
    return v, dv, e + f  # Eq. A-8


def _paper_pressure_ratio(h, dt_isa):
    """P_ISA / P = A e^{bh} of the paper's stratosphere, P = P_trop exp(-b (h - h_trop))."""
    h_trop = atm.tropopause(dt_isa)
    b = atm.G0 / (atm.R_AIR * atm.T_TROP)
    return atm.P0_ISA / (atm.pressure(h_trop) * np.exp(-b * (h - h_trop)))


def cas_hold(cas, h, dt_isa=0.0, tas_model="bada"):
    """TAS and its altitude derivatives at a held CAS: ``(V, dV/dh, d2V/dh2)``."""
    check_model(tas_model)
    cas = np.asarray(cas, dtype=float)
    h = np.asarray(h, dtype=float)
    if tas_model == "bada":
        return _cas_hold_bada(cas, h, dt_isa)
    below = h < atm.tropopause(dt_isa)
    lo = _cas_hold_paper_troposphere(cas, np.minimum(h, atm.tropopause(dt_isa)), dt_isa)
    hi = _cas_hold_paper_stratosphere(cas, h, dt_isa)
    return tuple(np.where(below, a, b) for a, b in zip(lo, hi, strict=True))


def mach_hold(mach, h, dt_isa=0.0):
    """TAS and its altitude derivatives at a held Mach number: V = M sqrt(kappa R T(h))."""
    t = atm.temperature(h, dt_isa)
    dt = atm.temperature_dh(h, dt_isa)
    v = np.asarray(mach, dtype=float) * np.sqrt(atm.KAPPA * atm.R_AIR * t)
    dv = v * dt / (2.0 * t)
    d2v = -v * dt * dt / (4.0 * t * t)
    return v, dv, d2v


def tas_hold(speed, mach_held, h, dt_isa=0.0, tas_model="bada"):
    """TAS and derivatives where ``speed`` is a CAS (m/s) or, where ``mach_held``, a Mach number."""
    mach_held = np.asarray(mach_held, dtype=bool)
    speed = np.asarray(speed, dtype=float)
    c = cas_hold(np.where(mach_held, 100.0, speed), h, dt_isa, tas_model)
    m = mach_hold(np.where(mach_held, speed, 0.0), h, dt_isa)
    return tuple(np.where(mach_held, b, a) for a, b in zip(c, m, strict=True))


def tas_per_cas(cas, h, dt_isa=0.0, tas_model="bada"):
    """dV_TAS/dV_CAS at fixed altitude: how a change of the held CAS changes TAS.

    Used to split the energy when the aircraft accelerates along its path. ``bada``: the derivative
    of BADA 3.1-23 (c = qc/p0 and u = 1 + c p0/p as in :func:`_cas_hold_bada`); ``paper``: V/V_CAS
    below the tropopause (Eq. 6 is linear in V_CAS), the exact derivative above (Eq. 7 = Eq. A-4).
    """
    check_model(tas_model)
    cas = np.asarray(cas, dtype=float)
    mu = atm.MU
    k = 0.5 * mu * atm.RHO0_ISA / atm.P0_ISA
    base = 1.0 + k * cas * cas
    c = np.power(base, 1.0 / mu) - 1.0
    dc = np.power(base, 1.0 / mu - 1.0) * 2.0 * k * cas / mu
    pt = atm.P0_ISA / atm.pressure(h)
    u = 1.0 + c * pt
    w = 2.0 * atm.R_AIR / mu * atm.temperature(h, dt_isa) * (np.power(u, mu) - 1.0)
    dw = 2.0 * atm.R_AIR / mu * atm.temperature(h, dt_isa) * mu * np.power(u, mu - 1.0) * pt * dc
    exact = dw / (2.0 * np.sqrt(w))
    if tas_model == "bada":
        return exact
    # paper: Eq. 6 is linear in V_CAS; Eq. 7 with b1 = c and A e^{bh} from its own pressure law
    v = cas_hold(cas, h, dt_isa, "paper")[0]
    w = 1.0 + c * _paper_pressure_ratio(h, dt_isa)
    a1 = 2.0 / mu * atm.R_AIR * atm.T_TROP
    strat = np.sqrt(a1) * 0.5 * mu * np.power(w, mu - 1.0) * _paper_pressure_ratio(h, dt_isa) * dc \
        / np.sqrt(np.power(w, mu) - 1.0)
    return np.where(np.asarray(h) < atm.tropopause(dt_isa), v / cas, strat)
