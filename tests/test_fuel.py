"""BADA 3 fuel flow (user manual 3.9) against pyBADA's own fuel functions and the demo models'
performance tables (PTF fuel columns)."""

import re
from importlib import resources

import numpy as np
import pytest

from viz_sim.performance import bada3
from viz_sim.performance.codes import AP, CLIMB, CONFIGS, CR, CRUISE, DESCENT, LD
from viz_sim.performance.coefficients import GlobalValues, gather
from viz_sim.performance.fuel import fuel_flow
from viz_sim.performance.schedule import scheduled_speed
from viz_sim.performance.vertical import vertical
from viz_sim.physics.airspeed import tas_to_cas
from viz_sim.units import FT, KT

pybada3 = pytest.importorskip("pyBADA.bada3")
DUMMY = resources.files("pyBADA") / "aircraft/BADA3/DUMMY"
STEMS = ("J2M___", "J2H___", "J4H___", "BZJT__", "TP2M__", "GA____")
PHASE_NAME = {CLIMB: "Climb", CRUISE: "Cruise", DESCENT: "Descent"}


@pytest.fixture(scope="module")
def dummy():
    d = bada3.load_bada_dir(str(DUMMY))
    return d, GlobalValues.from_gpf(d.gpf)


def flown(d, glob, stem, phase, h, mass, dt_isa, config=None, tas=None):
    """Thrust, TAS and configuration our model flies at (h, mass): on the APF schedule, or at ``tas``."""
    n = h.size
    c = gather([d.models[stem]], glob).take([0] * n)
    ph = np.full(n, phase)
    if tas is None:
        speed, held = scheduled_speed(c, glob, ph, h, mass)
    else:
        speed, held = tas_to_cas(tas, h, dt_isa), np.zeros(n, bool)
    v = vertical(c, glob, ph, h, speed, held, mass, dt_isa, config=config)
    return c, v


@pytest.mark.parametrize("stem", STEMS)
def test_fuel_flow_matches_pybada(dummy, stem):
    """Climb, cruise, descent (clean), approach and landing, ISA and ISA+15, three masses: our fuel
    flow at the thrust we fly equals pyBADA's ``BADA3.ff`` at the same (h, TAS, thrust, config)."""
    d, glob = dummy
    model = d.models[stem]
    perf = pybada3.BADA3(pybada3.Bada3Aircraft(badaVersion="DUMMY", acName=stem))
    ours, theirs = [], []
    for dt_isa in (0.0, 15.0):
        for mass in (model.mass_min_kg, model.mass_ref_kg, model.mass_max_kg):
            for phase, config, top_ft in ((CLIMB, None, 30000), (CRUISE, None, 30000), (DESCENT, CR, 30000),
                                          (DESCENT, AP, 8000), (DESCENT, LD, 3000)):
                h = np.linspace(0.0, min(top_ft * FT, model.hmo_m), 12)
                m = np.full(h.size, mass)
                c, v = flown(d, glob, stem, phase, h, m, dt_isa, None if config is None else np.full(h.size, config))
                ours.append(fuel_flow(c, np.full(h.size, phase), v.config, h, v.tas, v.thrust))
                # (a model without approach/landing data flies those configurations clean: BADA 3.6)
                eff = [CONFIGS[int(ck)] if c.non_clean[0] > 0 else "CR" for ck in v.config]
                theirs.append([perf.ff(h=float(hk), v=float(vk), T=float(tk), config=ek,
                                       flightPhase=PHASE_NAME[phase])
                               for hk, vk, tk, ek in zip(h, v.tas, v.thrust, eff, strict=True)])
    ours, theirs = np.concatenate(ours), np.concatenate([np.asarray(t, float) for t in theirs])
    assert np.all(theirs > 0)
    print(stem, f"pyBADA worst {100 * np.max(np.abs(ours / theirs - 1)):.2e} %")
    np.testing.assert_allclose(ours, theirs, rtol=5e-3)


def read_ptf_fuel(path):
    """The PTF's masses and per-FL cruise fuel (lo, nom, hi), climb fuel (nom), descent fuel (nom),
    kg/min, with their TAS (kt)."""
    text = path.read_text(encoding="latin-1")
    masses = [float(re.search(rf"{k}\s+-\s+(\d+)", text).group(1)) for k in ("low", "nominal", "high")]
    rows = []
    for line in text.splitlines():
        if re.match(r"^\s*\d+\s*\|", line):
            fl, cruise, climb, descent = (x.split() for x in line.split("|")[:4])
            rows.append((int(fl[0]), cruise, climb, descent))
    return masses, rows


@pytest.mark.parametrize("stem", STEMS)
def test_fuel_flow_matches_the_ptf_tables(dummy, stem):
    """The PTF's fuel columns (ISA) within 1 %, at the PTF's own speeds: climb at nominal mass (the
    PTF's climb is in the clean configuration), cruise at its three masses (thrust = drag), descent at
    nominal mass (BADA's configuration rules)."""
    d, glob = dummy
    masses, rows = read_ptf_fuel(DUMMY / f"{stem}.PTF")
    worst = 0.0
    for phase, column in ((CLIMB, 2), (CRUISE, 1), (DESCENT, 3)):
        cases = []  # (h, mass, TAS kt, kg/min)
        for fl, *cols in rows:
            tok = cols[column - 1]
            if phase == CRUISE and len(tok) == 4:
                cases += [(fl * 100 * FT, m, float(tok[0]), float(f)) for m, f in zip(masses, tok[1:], strict=True)]
            elif phase == CLIMB and len(tok) == 5:
                cases.append((fl * 100 * FT, masses[1], float(tok[0]), float(tok[4])))
            elif phase == DESCENT and len(tok) == 3:
                cases.append((fl * 100 * FT, masses[1], float(tok[0]), float(tok[2])))
        h, m, tas_kt, want = (np.array(x) for x in zip(*cases, strict=True))
        config = np.full(h.size, CR) if phase == CLIMB else None
        c, v = flown(d, glob, stem, phase, h, m, 0.0, config, tas=tas_kt * KT)
        got = fuel_flow(c, np.full(h.size, phase), v.config, h, v.tas, v.thrust) * 60.0
        # the PTF prints one decimal: a flow of 2 kg/min is only known to 2.5 %
        rel = np.abs(got - want) / np.maximum(want, 0.05 / 0.01)
        worst = max(worst, float(rel.max()))
        print(stem, phase, f"PTF fuel worst {100 * rel.max():.2f} %")
        assert rel.max() <= 0.01, (phase, float(h[rel.argmax()] / FT), float(got[rel.argmax()]),
                                   float(want[rel.argmax()]))
    assert worst < 0.01


def test_flows_are_bada_formulas_in_closed_form(dummy):
    """A jet's flows by hand from its OPF values: eta = Cf1 (1 + V/Cf2), f_min = Cf3 (1 - Hp/Cf4)."""
    d, glob = dummy
    m = d.models["J2M___"]
    c = gather([m], glob)
    h, tas, thrust = 20000 * FT, 400 * KT, 50e3
    eta = m.cf1 * (1 + 400 / m.cf2_kt)  # kg/(min kN)
    assert fuel_flow(c, CLIMB, CR, h, tas, thrust)[0] == pytest.approx(eta * 50 / 60)
    assert fuel_flow(c, CRUISE, CR, h, tas, thrust)[0] == pytest.approx(eta * 50 / 60 * m.cfcr)
    f_min = m.cf3_kg_min * (1 - 20000 / m.cf4_ft) / 60
    assert fuel_flow(c, DESCENT, CR, h, tas, 5e3)[0] == pytest.approx(f_min)
    assert fuel_flow(c, DESCENT, LD, h, tas, 5e3)[0] == pytest.approx(max(eta * 5 / 60, f_min))


def test_open_fleet_fuel_flow_against_openap():
    """The open fleet's BADA 3.9 flow against OpenAP's ``FuelFlow`` (fitted to flight-recorder data)
    at the same total thrust, on each type's climb profile (max climb thrust) and in cruise (thrust =
    drag at WRAP's cruise altitude and Mach, at m_ref): within 10 % in climb and cruise for every type
    (the relative RMS per phase is printed with -s)."""
    import warnings

    openap = pytest.importorskip("openap")
    from viz_sim.io.wrap import wrap_type
    from viz_sim.performance.profile import fly_profiles
    from viz_sim.physics.airspeed import mach_to_cas

    warnings.simplefilter("ignore")
    fleet = bada3.load_bada_dir(bada3._packaged_bada_dir())
    glob = GlobalValues.from_gpf(fleet.gpf)
    stems = sorted(fleet.models)
    models = [fleet.models[s] for s in stems]
    climbs = fly_profiles(models, glob, "climb")
    worst = {"climb": 0.0, "cruise": 0.0}
    for model, prof in zip(models, climbs, strict=True):
        code = model.code.rstrip("_")
        ff_openap = openap.FuelFlow(code, use_synonym=True)
        sel = prof.thrust > 0
        ref = np.asarray(ff_openap.at_thrust(prof.thrust[sel]), float)
        worst["climb"] = max(worst["climb"], float(np.max(np.abs(prof.fuel_flow[sel] / ref - 1))))
        w = wrap_type(code)
        h = np.linspace(w.altitudes["cruise_init"].mean, w.altitudes["cruise_max"].mean, 5)
        c = gather([model], glob).take([0] * h.size)
        m = np.full(h.size, model.mass_ref_kg)
        cas = mach_to_cas(w.speeds["cruise_mach"].mean, h)
        v = vertical(c, glob, np.full(h.size, CRUISE), h, cas, np.zeros(h.size, bool), m)
        ours = fuel_flow(c, np.full(h.size, CRUISE), v.config, h, v.tas, v.thrust)
        ref = np.asarray(ff_openap.at_thrust(v.thrust), float)
        worst["cruise"] = max(worst["cruise"], float(np.max(np.abs(ours / ref - 1))))
    print("open fleet vs OpenAP FuelFlow, worst relative error:", worst)
    assert worst["climb"] <= 0.10 and worst["cruise"] <= 0.10, worst


@pytest.mark.parametrize("stem", STEMS)
def test_cruise_schedule_matches_the_ptf_speeds(dummy, stem):
    """BADA 4.2's cruise schedule (V_cr1 capped by altitude band, V_cr2, M_cr): the PTF's cruise TAS at
    every flight level within 0.5 kt (the PTF prints whole knots)."""
    d, glob = dummy
    _, rows = read_ptf_fuel(DUMMY / f"{stem}.PTF")
    pts = [(fl * 100 * FT, float(cr[0])) for fl, cr, _, _ in rows if len(cr) == 4]
    h, want = (np.array(x) for x in zip(*pts, strict=True))
    m = np.full(h.size, d.models[stem].mass_ref_kg)
    _, v = flown(d, glob, stem, CRUISE, h, m, 0.0)
    np.testing.assert_allclose(v.tas / KT, want, atol=0.51)
