"""ISA and airspeeds against published figures and a second implementation (pyBADA)."""

import numpy as np
import pytest

from viz_sim.physics import airspeed
from viz_sim.physics import atmosphere as atm
from viz_sim.units import FT, KT

# ICAO standard atmosphere (Doc 7488 / US Standard Atmosphere 1976), geopotential altitude:
# (h m, T K, p Pa, rho kg/m3, a m/s)
ICAO = [
    (0.0, 288.15, 101325.0, 1.2250, 340.294),
    (5000.0, 255.65, 54019.9, 0.736116, 320.529),
    (11000.0, 216.65, 22632.1, 0.363918, 295.070),
    (15000.0, 216.65, 12044.6, 0.193674, 295.070),
    (20000.0, 216.65, 5474.89, 0.0880349, 295.070),
]


@pytest.mark.parametrize("h, t, p, rho, a", ICAO)
def test_isa_matches_published_table(h, t, p, rho, a):
    assert atm.temperature(h) == pytest.approx(t, rel=1e-6)
    assert atm.pressure(h) == pytest.approx(p, rel=2e-5)
    assert atm.density(h) == pytest.approx(rho, rel=2e-5)
    assert atm.speed_of_sound(h) == pytest.approx(a, rel=1e-5)


def test_tropopause_moves_with_dt_isa_as_the_paper_states():
    assert atm.tropopause(0.0) == 11000.0
    assert atm.tropopause(13.0) == pytest.approx(13000.0)
    h = np.array([atm.tropopause(10.0) - 1.0, atm.tropopause(10.0) + 1.0])
    t = atm.temperature(h, 10.0)
    assert t[1] == atm.T_TROP and t[0] > atm.T_TROP
    # continuity of temperature at the (shifted) tropopause
    assert atm.temperature(atm.tropopause(10.0) - 1e-6, 10.0) == pytest.approx(atm.T_TROP)


def test_pressure_altitude_is_independent_of_temperature_and_invertible():
    h = np.linspace(-500, 20000, 50)
    assert np.allclose(atm.pressure_altitude_of(atm.pressure(h)), h, atol=1e-6)
    assert np.allclose(atm.density(h, 15.0) * atm.temperature(h, 15.0),
                       atm.density(h) * atm.temperature(h))


@pytest.mark.parametrize("dt", [-15.0, 0.0, 20.0])
def test_round_trips_cas_tas_mach(dt):
    h = np.linspace(0, 15000, 31)[:, None]
    cas = np.linspace(60, 180, 7)[None, :]
    tas = airspeed.cas_to_tas(cas, h, dt)
    assert np.allclose(airspeed.tas_to_cas(tas, h, dt), cas, rtol=1e-12)
    mach = airspeed.tas_to_mach(tas, h, dt)
    assert np.allclose(airspeed.mach_to_cas(mach, h, dt), cas, rtol=1e-12)
    if dt >= 0.0:  # air no denser than ISA sea level: TAS >= CAS
        assert np.all(tas >= cas - 1e-9)
    assert airspeed.cas_to_tas(150.0, 0.0, 0.0) == pytest.approx(150.0, rel=1e-12)


def test_crossover_gives_equal_tas():
    cas, mach = 290 * KT, 0.78
    h = airspeed.crossover_altitude(cas, mach)
    assert 28000 * FT < h < 32000 * FT
    for dt in (-10.0, 0.0, 10.0):
        assert airspeed.cas_to_tas(cas, h, dt) == pytest.approx(
            airspeed.mach_to_tas(mach, h, dt), rel=1e-10)


pybada_atm = pytest.importorskip("pyBADA.atmosphere")


@pytest.mark.parametrize("dt", [-10.0, 0.0, 15.0])
def test_against_pybada_below_11km(dt):
    """A second implementation: pyBADA's BADA 3 atmosphere (identical model below 11,000 m).

    pyBADA rounds rho0 to 1.225 (ours is p0 / (R T0) = 1.2250000181): rel 1.5e-8 apart.
    """
    for h in (0.0, 1500.0, 4000.0, 7500.0, 9000.0, 10500.0):
        if h >= atm.tropopause(dt):  # the paper's tropopause moves with dT; pyBADA's stays at 11 km
            continue
        theta, delta, sigma = pybada_atm.atmosphereProperties(h=h, deltaTemp=dt)
        assert atm.temperature(h, dt) == pytest.approx(theta * atm.T0_ISA, rel=1e-9)
        assert atm.pressure(h) == pytest.approx(delta * atm.P0_ISA, rel=1e-9)
        assert atm.density(h, dt) == pytest.approx(sigma * atm.RHO0_ISA, rel=1e-7)
        cas = 140.0
        assert airspeed.cas_to_tas(cas, h, dt) == pytest.approx(
            pybada_atm.cas2Tas(cas=cas, delta=delta, sigma=sigma), rel=1e-7)


def test_against_pybada_isa_stratosphere_and_crossover():
    for h in (11000.0, 12500.0, 14000.0):
        theta, delta, sigma = pybada_atm.atmosphereProperties(h=h, deltaTemp=0.0)
        assert atm.pressure(h) == pytest.approx(delta * atm.P0_ISA, rel=1e-9)
        assert atm.density(h) == pytest.approx(sigma * atm.RHO0_ISA, rel=1e-7)
    assert airspeed.crossover_altitude(300 * KT, 0.8) == pytest.approx(
        pybada_atm.crossOver(cas=300 * KT, Mach=0.8), rel=1e-6)
