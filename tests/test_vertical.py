"""The BADA vertical model (paper Eq. 2-10) against independent computations.

* Eq. 1 itself (the energy balance) rebuilt from the outputs;
* av against finite differences of Vv, in altitude (exact algebra check) and in time along an
  integrated profile (the paper's Eq. 12 integration);
* dD/dh: zero under the paper's tropospheric model in ISA, a finite difference otherwise;
* rate of climb/descent against the ROCD columns of the pyBADA demo models' PTF files.
"""

import re
from importlib import resources

import numpy as np
import pytest

from viz_sim.performance import bada3
from viz_sim.performance.codes import CLIMB, CRUISE, DESCENT
from viz_sim.performance.coefficients import CR, GlobalValues, gather
from viz_sim.performance.drag import drag
from viz_sim.performance.profile import fly_profile
from viz_sim.performance.schedule import scheduled_speed
from viz_sim.performance.thrust import max_climb
from viz_sim.performance.vertical import vertical
from viz_sim.physics import atmosphere as atm
from viz_sim.physics import tas_model as tm
from viz_sim.units import FPM, FT, KT

pytest.importorskip("pyBADA")
DUMMY = resources.files("pyBADA") / "aircraft/BADA3/DUMMY"
STEMS = ("J2M___", "J2H___", "J4H___", "BZJT__", "TP2M__", "GA____")


@pytest.fixture(scope="module")
def dummy():
    d = bada3.load_bada_dir(str(DUMMY))
    return d, GlobalValues.from_gpf(d.gpf)


def one(d, glob, stem):
    return gather([d.models[stem]], glob)


@pytest.mark.parametrize("tas_model", tm.TAS_MODELS)
@pytest.mark.parametrize("dt_isa", [0.0, 12.0])
@pytest.mark.parametrize("phase", [CLIMB, DESCENT])
def test_energy_balance_eq1_holds(dummy, tas_model, dt_isa, phase):
    """(T - D) V = m g dz/dt + m V dV/dt with dz/dt = Vv / theta_r and dV/dt = V' Vv."""
    d, glob = dummy
    coef = one(d, glob, "J2M___")
    h = np.array([1000.0, 5000.0, 9000.0, 12000.0])
    m = np.full(4, 60000.0)
    speed = np.full(4, 200 * KT)
    v = vertical(coef.take([0] * 4), glob, phase, h, speed, np.zeros(4, bool), m, dt_isa,
                 tas_model)
    dv = tm.cas_hold(speed, h, dt_isa, tas_model)[1]
    c_pow = 1.0 - glob.c_red[0] * (coef.mass_max - m) / (coef.mass_max - coef.mass_min)
    c_pow = np.where((phase == CLIMB) & (h < 0.8 * coef.hmax), c_pow, 1.0)
    lhs = c_pow * (v.thrust - v.drag) * v.tas
    dz_dt = v.vv / atm.geometric_factor(h, dt_isa)
    rhs = m * atm.G0 * dz_dt + m * v.tas * dv * v.vv
    assert np.allclose(lhs, rhs, rtol=1e-10)


@pytest.mark.parametrize("tas_model", tm.TAS_MODELS)
@pytest.mark.parametrize("dt_isa", [-8.0, 0.0, 12.0])
@pytest.mark.parametrize("stem", ["J2M___", "TP2M__", "GA____"])
@pytest.mark.parametrize("phase", [CLIMB, DESCENT])
def test_av_is_vv_times_dvv_dh(dummy, tas_model, dt_isa, stem, phase):
    """Eq. 8: a_v = Vv dVv/dh, with dVv/dh by a central difference of the model's own Vv(h)."""
    d, glob = dummy
    coef = one(d, glob, stem)
    trop = atm.tropopause(dt_isa)
    h = np.array([4000.0, 7000.0, trop - 600.0, trop + 800.0])
    h = h[(np.abs(h - 11000.0) > 300) & (h < coef.hmo[0] - 200)]
    n = len(h)
    c = coef.take([0] * n)
    m = np.full(n, float(coef.mass_ref[0]))
    speed = np.full(n, 150 * KT)
    held = np.zeros(n, bool)
    cfg = np.full(n, CR)

    def vv_at(x):
        return vertical(c, glob, phase, x, speed, held, m, dt_isa, tas_model, config=cfg).vv

    step = 0.5
    dvv = (vv_at(h + step) - vv_at(h - step)) / (2 * step)
    v = vertical(c, glob, phase, h, speed, held, m, dt_isa, tas_model, config=cfg)
    assert np.allclose(v.av, v.vv * dvv, rtol=1e-6, atol=1e-9)


def test_mach_hold_av_matches_difference(dummy):
    d, glob = dummy
    c = one(d, glob, "J2H___").take([0, 0])
    h = np.array([9000.0, 12000.0])
    m = np.full(2, 150000.0)
    held = np.ones(2, bool)
    def vv(x):
        return vertical(c, glob, CLIMB, x, np.full(2, 0.8), held, m).vv
    v = vertical(c, glob, CLIMB, h, np.full(2, 0.8), held, m)
    assert np.allclose(v.av, v.vv * (vv(h + 0.5) - vv(h - 0.5)), rtol=1e-6)


def test_drag_derivative_zero_under_paper_troposphere_not_in_general(dummy):
    d, glob = dummy
    coef = one(d, glob, "J2M___")
    m, bank = 60000.0, 0.2
    h = np.array([2000.0, 6000.0, 10000.0])

    def dd(x, model, dt_isa):
        tas, dtas, _ = tm.cas_hold(200 * KT, x, dt_isa, model)
        return drag(coef, CR, m, atm.density(x, dt_isa), tas, atm.density_dh(x, dt_isa), dtas,
                    bank)

    d_paper, dd_paper = dd(h, "paper", 0.0)
    assert np.all(np.abs(dd_paper) <= 1e-12 * d_paper)  # constant dynamic pressure
    for model, dt_isa in (("bada", 0.0), ("paper", 10.0), ("bada", 10.0)):
        d0, dd0 = dd(h, model, dt_isa)
        fdiff = (dd(h + 0.5, model, dt_isa)[0] - dd(h - 0.5, model, dt_isa)[0]) / 1.0
        assert np.allclose(dd0, fdiff, rtol=1e-6)
        assert np.all(np.abs(dd0) > 1e-4)


@pytest.mark.parametrize("stem", ["J2M___", "TP2M__", "GA____"])
def test_thrust_derivative(dummy, stem):
    d, glob = dummy
    coef = one(d, glob, stem)
    h = np.array([500.0, 3000.0, 6000.0])
    speed = 120 * KT

    def thr(x):
        tas, dtas, _ = tm.cas_hold(speed, x, 5.0)
        return max_climb(coef, x, tas, dtas, 5.0)

    t0, dt0 = thr(h)
    assert np.allclose(dt0, (thr(h + 0.5)[0] - thr(h - 0.5)[0]) / 1.0, rtol=1e-6)


@pytest.mark.parametrize("tas_model", tm.TAS_MODELS)
@pytest.mark.parametrize("phase", ["climb", "descent"])
def test_av_matches_time_difference_of_integrated_profile(dummy, tas_model, phase):
    """Along a profile integrated by Eq. 12, av equals dVv/dt within 1 % away from switches."""
    d, glob = dummy
    p = fly_profile(d.models["J2M___"], glob, phase, ias=200 * KT, tas_model=tas_model)
    dvv_dt = (p.vv[2:] - p.vv[:-2]) / (p.t[2:] - p.t[:-2])
    av = p.av[1:-1]
    # exclude steps within 5 s of a regime switch (configuration, thrust, tropopause, power)
    jump = np.abs(np.diff(p.vv)) > 5 * np.median(np.abs(np.diff(p.vv)))
    near = np.convolve(jump.astype(float), np.ones(11), mode="same")[:-1] > 0
    smooth = ~near & (np.abs(av) > 1e-4)
    smooth[-1] = False  # the last step is clamped onto the ceiling / the ground
    assert smooth.sum() > 0.8 * len(av)
    rel = np.abs(dvv_dt[smooth] - av[smooth]) / np.abs(av[smooth])
    assert rel.max() <= 0.01


def test_profile_reaches_ceiling_and_ground(dummy):
    d, glob = dummy
    model = d.models["J2M___"]
    up = fly_profile(model, glob, "climb")
    assert up.h[0] == 0.0 and up.h[-1] == pytest.approx(up.ceiling)
    assert np.all(np.diff(up.h) > 0)
    down = fly_profile(model, glob, "descent")
    assert down.h[0] == pytest.approx(down.ceiling) and down.h[-1] == 0.0
    assert np.all(down.vv < 0)


def test_cruise_has_zero_vv_and_thrust_equals_drag(dummy):
    d, glob = dummy
    c = one(d, glob, "J2M___")
    v = vertical(c, glob, CRUISE, np.array([10000.0]), np.array([0.78]), np.array([True]),
                 np.array([60000.0]))
    assert v.vv[0] == 0.0 and v.av[0] == 0.0 and v.thrust[0] == v.drag[0]


# ----------------------------------------------------------------------------- PTF agreement


def read_ptf(path):
    """The PTF's mass levels and per-FL climb (TAS, ROCD lo/nom/hi) and descent (TAS, ROCD)."""
    text = path.read_text(encoding="latin-1")
    masses = [float(re.search(rf"{k}\s+-\s+(\d+)", text).group(1))
              for k in ("low", "nominal", "high")]
    rows = []
    for line in text.splitlines():
        if re.match(r"^\s*\d+\s*\|", line):
            fl, _cruise, climb, descent = line.split("|")[:4]
            rows.append((int(fl), climb.split(), descent.split()))
    return masses, rows


def ptf_cases():
    for stem in STEMS:
        masses, rows = read_ptf(DUMMY / f"{stem}.PTF")
        for fl, climb, descent in rows:
            if len(climb) >= 4:
                for mass, rocd in zip(masses, climb[1:4], strict=True):
                    if float(rocd) > 0:  # PTF prints 0 where the aircraft cannot climb
                        yield stem, "climb", fl, mass, float(climb[0]), float(rocd)
            if len(descent) >= 2:
                yield stem, "descent", fl, masses[1], float(descent[0]), float(descent[1])


CASES = list(ptf_cases())


def test_ptf_case_count():
    assert len(CASES) > 400


@pytest.mark.parametrize("stem", STEMS)
def test_rocd_matches_pybada_demo_ptf(dummy, stem):
    """ROCD at the PTF's flight levels, speeds and masses within 1 % (ISA).

    The PTF's climb columns assume the clean configuration (we checked: with BADA's take-off and
    initial-climb polars the low-altitude rows are 2-10 % off); descent uses the BADA rules.
    """
    d, glob = dummy
    cases = [c for c in CASES if c[0] == stem]
    coef = one(d, glob, stem)
    n = len(cases)
    c = coef.take([0] * n)
    phase = np.array([CLIMB if k[1] == "climb" else DESCENT for k in cases])
    h = np.array([k[2] * 100 * FT for k in cases])
    m = np.array([k[3] for k in cases])
    speed, held = scheduled_speed(c, glob, phase, h, m)
    v = vertical(c, glob, phase, h, speed, held, m)
    v_cr = vertical(c, glob, phase, h, speed, held, m, config=np.full(n, CR))
    vv = np.where(phase == CLIMB, v_cr.vv, -v.vv) / FPM
    want = np.array([k[5] for k in cases])
    rel = np.abs(vv - want) / want
    assert rel.max() <= 0.01, cases[int(rel.argmax())]
    # speeds: the PTF's TAS column is for the nominal mass
    nominal = m == coef.mass_ref[0]
    tas_kt = np.where(phase == CLIMB, v_cr.tas, v.tas) / KT
    assert np.allclose(tas_kt[nominal], np.array([k[4] for k in cases])[nominal], atol=0.51)
