"""Analytic dV/dh and d2V/dh2 of both TAS models against central finite differences."""

import numpy as np
import pytest

from viz_sim.physics import airspeed
from viz_sim.physics import atmosphere as atm
from viz_sim.physics import tas_model as tm
from viz_sim.units import KT


def fd(fun, h, step):
    """Central differences of order 4 (Richardson) for the first and second derivative."""
    f = {k: fun(h + k * step) for k in (-2, -1, 1, 2)}
    f0 = fun(h)
    d1 = (f[-2] - 8 * f[-1] + 8 * f[1] - f[2]) / (12 * step)
    d2 = (-f[-2] + 16 * f[-1] - 30 * f0 + 16 * f[1] - f[2]) / (12 * step * step)
    return d1, d2


def heights(dt_isa):
    """Points well inside the troposphere and the stratosphere (away from the kinks)."""
    trop = atm.tropopause(dt_isa)
    return np.array([300.0, 4000.0, 8000.0, trop - 400.0, trop + 400.0, trop + 3000.0, 14500.0])


@pytest.mark.parametrize("model", tm.TAS_MODELS)
@pytest.mark.parametrize("dt_isa", [-10.0, 0.0, 15.0])
@pytest.mark.parametrize("cas_kt", [200.0, 300.0])
def test_cas_hold_derivatives_match_finite_differences(model, dt_isa, cas_kt):
    cas = cas_kt * KT
    h = heights(dt_isa)
    # away from both kinks: the shifted tropopause (temperature) and 11 km (pressure scale)
    h = h[(abs(h - 11000.0) >= 300.0) & (abs(h - atm.tropopause(dt_isa)) >= 300.0)]
    assert (h > atm.tropopause(dt_isa)).sum() >= 2 and (h < atm.tropopause(dt_isa)).sum() >= 3
    v, dv, d2v = tm.cas_hold(cas, h, dt_isa, model)
    d1, d2 = fd(lambda x: tm.cas_hold(cas, x, dt_isa, model)[0], h, 2.0)
    assert np.all(np.abs(dv / d1 - 1.0) <= 1e-6)
    assert np.all(np.abs(d2v / d2 - 1.0) <= 1e-6)


@pytest.mark.parametrize("dt_isa", [-10.0, 0.0, 15.0])
def test_mach_hold_derivatives(dt_isa):
    h = np.array([1000.0, 6000.0, atm.tropopause(dt_isa) - 300.0])
    v, dv, d2v = tm.mach_hold(0.78, h, dt_isa)
    d1, d2 = fd(lambda x: tm.mach_hold(0.78, x, dt_isa)[0], h, 2.0)
    assert np.allclose(dv, d1, rtol=1e-6)
    assert np.allclose(d2v, d2, rtol=1e-6)
    above = tm.mach_hold(0.78, atm.tropopause(dt_isa) + 500.0, dt_isa)
    assert above[1] == 0.0 and above[2] == 0.0  # isothermal: constant TAS at constant Mach


@pytest.mark.parametrize("dt_isa", [-10.0, 0.0, 15.0])
def test_bada_model_is_the_exact_compressible_formula(dt_isa):
    h = np.linspace(0, 15000, 61)
    v = tm.cas_hold(250 * KT, h, dt_isa, "bada")[0]
    assert np.allclose(v, airspeed.cas_to_tas(250 * KT, h, dt_isa), rtol=1e-12)


def test_paper_model_equals_exact_in_the_isa_stratosphere_and_jumps_at_the_tropopause():
    h = np.array([11500.0, 13000.0])
    assert np.allclose(tm.cas_hold(200 * KT, h, 0.0, "paper")[0],
                       airspeed.cas_to_tas(200 * KT, h, 0.0), rtol=1e-12)
    below = tm.cas_hold(200 * KT, 11000.0 - 1e-6, 0.0, "paper")[0]
    above = tm.cas_hold(200 * KT, 11000.0 + 1e-6, 0.0, "paper")[0]
    assert (below - above) / KT > 5.0  # Eq. 6 overestimates TAS up high: the paper's jump
    exact = tm.cas_hold(200 * KT, np.array([11000.0 - 1e-6, 11000.0 + 1e-6]), 0.0, "bada")[0]
    assert abs(exact[0] - exact[1]) < 1e-6


def test_paper_constants():
    """Eq. A-3's 2.129 and Eq. A-7's 6.662 follow from the exponent of Eq. 6."""
    n = tm.EQ6_EXPONENT / 2
    assert n == pytest.approx(2.129, abs=2e-3)
    assert n * (n + 1) == pytest.approx(6.662, rel=1e-3)
    assert tm.EQ6_EXPONENT == pytest.approx(4.25864, rel=1e-3)


@pytest.mark.parametrize("model", tm.TAS_MODELS)
@pytest.mark.parametrize("dt_isa", [-10.0, 0.0, 15.0])
def test_tas_per_cas_matches_finite_difference(model, dt_isa):
    h = heights(dt_isa)
    cas = 140.0
    got = tm.tas_per_cas(cas, h, dt_isa, model)
    step = 1e-3
    want = (tm.cas_hold(cas + step, h, dt_isa, model)[0]
            - tm.cas_hold(cas - step, h, dt_isa, model)[0]) / (2 * step)
    assert np.allclose(got, want, rtol=1e-7)
