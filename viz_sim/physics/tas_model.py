"""The two TAS models and their analytic first and second altitude derivatives.

``tas_model`` selects how TAS follows from a held CAS (or Mach) as the pressure altitude h changes:

* ``"bada"`` (default): BADA 3's exact compressible relation (user manual Eq. 3.1-23, the paper's
  Eq. A-4) at every altitude, with the temperature of :mod:`viz_sim.physics.atmosphere`.
* ``"paper"``: the paper's Eq. 6 below the tropopause (incompressible density-ratio form, derivatives
  Eq. A-3 and A-7) and Eq. 7 / A-4 above it (derivatives Eq. A-5 and A-8..A-10). It reproduces the
  paper's jump in V_TAS (and so in Vv and av) at the tropopause.

A held Mach gives ``V = M a(h)`` in both models. :func:`cas_hold_s` and :func:`mach_hold_s` are the
compiled scalar functions the step calls; :func:`cas_hold`, :func:`mach_hold` and
:func:`tas_per_cas` their array forms. Units: m/s, 1/s and 1/(m s).
"""

from __future__ import annotations

import math

from viz_sim.physics import atmosphere as atm
from viz_sim.physics.airspeed import pow_inv_mu_s
from viz_sim.physics.jit import elementwise, jit

TAS_MODELS = ("bada", "paper")
MU = atm.MU
#: Exponent of Eq. 6: the density ratio rho/rho0 = (1 - B h / T0)^(g/(B R) - 1). The paper prints
#: 4.25864; the same expression with the BADA constants g, R, B above gives 4.25588 (0.06 % apart),
#: and only that value makes the dynamic pressure exactly constant at constant CAS in ISA.
EQ6_EXPONENT = atm.PRESSURE_EXP - 1.0


def check_model(tas_model: str) -> str:
    if tas_model not in TAS_MODELS:
        raise ValueError(f"tas_model must be one of {TAS_MODELS}, got {tas_model!r}")
    return tas_model


@jit
def paper_pressure_ratio_s(h, dti):
    """P_ISA / P = A e^{bh} of the paper's stratosphere, P = P_trop exp(-b (h - h_trop))."""
    h_trop = atm.tropopause_s(dti)
    return atm.P0_ISA / (atm.pressure_s(h_trop) * math.exp(-atm.STRAT_B * (h - h_trop)))


@jit
def cas_hold_s(cas, h, dti, paper, p):
    """TAS at a held CAS and its derivatives: ``(V, dV/dh, d2V/dh2, dV/dCAS)``; ``p`` = pressure(h).

    ``bada``: with c = qc/p0 (constant at constant CAS), P~ = p0/p(h) and u = 1 + c P~, Eq. 3.1-23
    reads W = V^2 = (2R/mu) T(h) (u^mu - 1). On the pressure-altitude scale P~' = P~ g / (R T_std), so
    W' and W'' follow by the product rule (T'' = 0 piecewise); V' = W'/(2V), V'' = (W'' - 2V'^2)/(2V).
    ``paper``: Eq. 6, A-3, A-7 below the tropopause; Eq. 7, A-5, A-8..A-10 above it, with
    b = g/(R T_trop), A e^{bh} from :func:`paper_pressure_ratio_s`, a1 = (2/mu) R T_trop and b1 = qc/p0
    of the held CAS (the running text's exponent mu on b1 is a misprint for 1/mu).
    dV/dCAS at fixed h splits the energy when the aircraft changes speed along its path.
    """
    k = 0.5 * MU * atm.RHO0_ISA / atm.P0_ISA
    base = 1.0 + k * cas * cas
    c = pow_inv_mu_s(base) - 1.0
    dc = (c + 1.0) / base * 2.0 * k * cas / MU  # d(qc/p0)/dCAS = base^(1/mu - 1) 2 k cas / mu
    if paper and h < atm.tropopause_s(dti):  # Eq. 6, A-3, A-7
        n = 0.5 * EQ6_EXPONENT  # 2.129 in Eq. A-3
        bt = atm.B_LAPSE / (atm.T0_ISA + dti)  # B / T0, T0 by Eq. A-2
        x = 1.0 - bt * h
        xn = x ** (-n)
        v = cas * xn
        return v, n * xn / x * bt * cas, n * (n + 1.0) * xn / (x * x) * bt * bt * cas, v / cas
    if paper:  # Eq. 7, A-5, A-8..A-10
        b = atm.STRAT_B
        aeb = paper_pressure_ratio_s(h, dti)
        sa1 = math.sqrt(2.0 / MU * atm.R_AIR * atm.T_TROP)
        w = 1.0 + c * aeb
        wmu = w ** MU
        s = wmu - 1.0
        g1 = MU * wmu / w * c * aeb * b
        e = sa1 * (-0.25) * s ** (-1.5) * g1 * g1  # Eq. A-9
        f = sa1 * 0.5 / math.sqrt(s) * (MU * (MU - 1.0) * wmu / (w * w) * (c * aeb * b) ** 2
                                        + MU * wmu / w * c * aeb * b * b)  # Eq. A-10
        dvdc = sa1 * 0.5 * MU * wmu / w * aeb * dc / math.sqrt(s)
        return sa1 * math.sqrt(s), sa1 * 0.5 * g1 / math.sqrt(s), e + f, dvdc  # Eq. 7, A-5, A-8
    t, dt_ = atm.temperature_s(h, dti), atm.temperature_dh_s(h, dti)
    ts, dts = atm.std_temperature_s(h), atm.std_temperature_dh_s(h)
    pt = atm.P0_ISA / p
    k1 = atm.G0 / (atm.R_AIR * ts)
    dpt = pt * k1
    d2pt = pt * k1 * k1 - pt * k1 * dts / ts
    u = 1.0 + c * pt
    umu = u ** MU
    f = umu - 1.0
    df = MU * umu / u * c * dpt
    d2f = MU * (MU - 1.0) * umu / (u * u) * (c * dpt) ** 2 + MU * umu / u * c * d2pt
    kk = 2.0 * atm.R_AIR / MU
    w = kk * t * f
    dw = kk * (dt_ * f + t * df)
    d2w = kk * (2.0 * dt_ * df + t * d2f)
    v = math.sqrt(w)
    dv = dw / (2.0 * v)
    dvdc = kk * t * MU * umu / u * pt * dc / (2.0 * v)
    return v, dv, (d2w - 2.0 * dv * dv) / (2.0 * v), dvdc


@jit
def mach_hold_s(mach, h, dti):
    """TAS and its altitude derivatives at a held Mach number: V = M sqrt(kappa R T(h))."""
    t, dt_ = atm.temperature_s(h, dti), atm.temperature_dh_s(h, dti)
    v = mach * math.sqrt(atm.KAPPA * atm.R_AIR * t)
    return v, v * dt_ / (2.0 * t), -v * dt_ * dt_ / (4.0 * t * t)


@jit
def tas_hold_s(speed, mach_held, h, dti, paper):
    """``(V, dV/dh, d2V/dh2)`` where ``speed`` is a CAS (m/s) or, where ``mach_held``, a Mach number."""
    if mach_held:
        return mach_hold_s(speed, h, dti)
    v, dv, d2v, _ = cas_hold_s(speed, h, dti, paper, atm.pressure_s(h))
    return v, dv, d2v


@jit
def _cas_hold4(cas, h, dti, paper):
    return cas_hold_s(cas, h, dti, paper, atm.pressure_s(h))


_cas_hold_a = elementwise(_cas_hold4, 4)
mach_hold = elementwise(mach_hold_s, 3, defaults=(0.0,))


def cas_hold(cas, h, dt_isa=0.0, tas_model="bada"):
    """TAS and its altitude derivatives at a held CAS: ``(V, dV/dh, d2V/dh2)`` (arrays)."""
    return _cas_hold_a(cas, h, dt_isa, check_model(tas_model) == "paper")[:3]


def tas_per_cas(cas, h, dt_isa=0.0, tas_model="bada"):
    """dV_TAS/dV_CAS at fixed altitude (arrays)."""
    return _cas_hold_a(cas, h, dt_isa, check_model(tas_model) == "paper")[3]
