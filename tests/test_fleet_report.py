"""The open fleet against WRAP's real-flight statistics (`viz-sim fleet-report`): the calibration
holds, and the report's segment rates equal an independent integration of the same profile."""

import json

import numpy as np
import pytest
from scipy.integrate import solve_ivp

pytest.importorskip("openap")

from viz_sim.cli import main  # noqa: E402
from viz_sim.io.wrap import wrap_type  # noqa: E402
from viz_sim.jobs.fleet_report import fleet_report  # noqa: E402
from viz_sim.performance import bada3  # noqa: E402
from viz_sim.performance.codes import CLIMB, DESCENT  # noqa: E402
from viz_sim.performance.coefficients import GlobalValues, gather  # noqa: E402
from viz_sim.performance.energy_share import speed_change_s  # noqa: E402
from viz_sim.performance.schedule import scheduled_cas, scheduled_speed  # noqa: E402
from viz_sim.performance.segments import band_rates, crossing_times, piecewise_time  # noqa: E402
from viz_sim.performance.vertical import vertical  # noqa: E402
from viz_sim.physics.atmosphere import geometric_factor_s  # noqa: E402
from viz_sim.physics.tas_model import tas_per_cas  # noqa: E402
from viz_sim.units import FPM, FT  # noqa: E402

FLEET = bada3.load_bada_dir(bada3._packaged_bada_dir())
#: the calibration's tolerance on each segment's mean rate at m_ref: WRAP's mean within 10 %, except
#: where BADA 3's structure cannot reach it (bada/README.md, "Oddities and limitations"):
#: - climb_initial / climb_pre_cas: 12.5 %. BADA 3 has no take-off rating and its jet max climb thrust
#:   does not depend on speed, so the initial climb (take-off thrust in reality) and the next segment
#:   share one thrust curve; the fit balances them (the worst: B763 +11.8 %, A388 -10.1 %).
#: - descent_final: 15 %, and 50 % for types flying at m_ref / m_min >= HEAVY_MASS_RATIO. A descent
#:   thrust ratio does not scale with mass while drag does, and the ratio must still let the aircraft
#:   descend at m_min (OEW): with m_ref up to 2.1 x OEW (long-haul types at their typical take-off
#:   mass) the final approach at m_ref comes out steeper. Since the landing configuration flies WRAP's
#:   final-approach speed (issue 21: V_stall,LD from fa_va_avg at the landing mass, 5-14 % faster than
#:   the fixed CLmax_LD flew), BADA's descent there is steeper still (the worst: B772 +33 -> +49 %,
#:   A388 +7.7 -> +13.3 %, B748 +8.1 -> +13.8 %). The simulator flies final approaches on the
#:   kinematic glide path, not on this BADA segment.
TOLERANCE_PCT = {"climb_initial": 12.5, "climb_pre_cas": 12.5, "descent_final": 15.0}
HEAVY_MASS_RATIO = 1.7


@pytest.fixture(scope="module")
def reports():
    return fleet_report(FLEET)


def test_every_type_has_wrap_data_and_is_reported(reports):
    assert {r.code for r in reports} == {s.rstrip("_") for s in FLEET.models}


def tolerance_pct(rep, segment):
    heavy = rep.masses_kg["ref"] / rep.masses_kg["min"] >= HEAVY_MASS_RATIO
    if segment == "descent_final" and heavy:
        return 50.0
    return TOLERANCE_PCT.get(segment, 10.0)


def test_calibration_holds_in_every_segment(reports):
    bad = [(r["type"], r["segment"], r["diff_pct"]) for rep in reports for r in rep.rows
           if r["diff_pct"] is None or abs(r["diff_pct"]) > tolerance_pct(rep, r["segment"])]
    assert not bad, bad
    # inside WRAP's 95 % range at m_ref: all but the heaviest types' final approach (see above)
    outside = [(rep, r["segment"]) for rep in reports for r in rep.rows if not r["inside"]]
    assert all(seg == "descent_final" and tolerance_pct(rep, seg) > 10.0 for rep, seg in outside), outside
    assert len(outside) <= 4, outside  # (B744, B772, B773, B77W; 2 before the final flew WRAP's speed)
    # 25 of 35 types: every segment within 10 % (27 before the final flew WRAP's speed: B748 and B789
    # are now +13.8 and +10.5 % in descent_final)
    within = [rep.code for rep in reports if all(abs(r["diff_pct"]) <= 10.0 for r in rep.rows)]
    assert len(within) >= 25, within


def test_climbs_reach_wrap_cruise_altitudes(reports):
    for rep in reports:
        s = rep.summary
        assert s["reaches_cruise"] and s["below_max_cruise"], s


def _ode_rates(model, glob, phase, edges, h0):
    """Segment rates of one profile integrated by scipy (RK45, state h and CAS), not by fly_profiles:
    Vv from ``vertical`` at the held CAS or Mach, the CAS moving to the schedule at the rate the
    energy share allows (the same physics functions, an independent integration)."""
    coef = gather([model], glob)
    m = model.mass_ref_kg
    ph = CLIMB if phase == "climb" else DESCENT
    acc = glob.acc_long_max_ms2

    def speeds(h, cas):
        held_t, target = scheduled_cas(coef, glob, ph, h, m, 0.0)
        held = bool(held_t[0]) and abs(target[0] - cas) < 1e-3
        spd = scheduled_speed(coef, glob, ph, h, m)[0][0] if held else cas
        return held, float(target[0]), spd

    def rhs(_t, y):
        h, cas = y
        held, target, spd = speeds(h, cas)
        v = vertical(coef, glob, ph, h, spd, held, m)
        if held:
            return [v.vv[0], 0.0]
        dtas = float(tas_per_cas(cas, h))
        a, vv = speed_change_s(v.vv[0], v.f_mach[0], geometric_factor_s(h, 0.0), v.tas[0], dtas, target - cas,
                               0.05, acc, True)
        return [vv, a]

    def end(_t, y):
        return y[0] - (edges[-1] if phase == "climb" else 0.0)

    end.terminal = True
    cas0 = speeds(h0, 0.0)[1]
    sol = solve_ivp(rhs, (0.0, 6 * 3600.0), [h0, cas0], events=end, max_step=4.0, rtol=1e-8, atol=1e-6,
                    dense_output=True)
    t = np.linspace(0.0, sol.t[-1], 20001)
    h = sol.sol(t)[0]
    return band_rates(t, h, edges)


@pytest.mark.parametrize("code", ["A320", "B77W"])
def test_report_equals_an_independent_integration(reports, code):
    rep = next(r for r in reports if r.code == code)
    model = FLEET.resolve(code)
    glob = GlobalValues.from_gpf(FLEET.gpf)
    up = _ode_rates(model, glob, "climb", rep.climb_edges, 0.0)
    down = _ode_rates(model, glob, "descent", rep.descent_edges, rep.descent_edges[0])
    ours = np.array([r["viz_fpm"] for r in rep.rows])
    ref = np.concatenate([up, down]) / FPM
    # (measured: 0.16 % A320; B77W 0.38 %, and 1.6 % in the final band since the landing configuration
    # flies WRAP's faster final speed: the band is crossed in fewer 1 s steps, with the change to LD and
    # the deceleration to the final speed inside it)
    np.testing.assert_allclose(ours, ref, rtol=0.02)


def test_segment_rates_of_a_piecewise_linear_climb():
    # 1,000 ft/min to 10,000 ft, then 500 ft/min: closed-form crossing times and band rates
    t = np.arange(0.0, 1800.0 + 1.0)
    h = np.where(t <= 600, t * 1000.0 / 60.0, 10000.0 + (t - 600) * 500.0 / 60.0) * FT
    edges = np.array([0.0, 5000.0, 10000.0, 15000.0]) * FT
    np.testing.assert_allclose(crossing_times(t, h, edges), [0.0, 300.0, 600.0, 1200.0])
    np.testing.assert_allclose(band_rates(t, h, edges) / FPM, [1000.0, 1000.0, 500.0])
    assert piecewise_time(edges, np.array([1000.0, 1000.0, 500.0]) * FPM, 2500.0 * FT, 12500.0 * FT) == \
        pytest.approx(150.0 + 300.0 + 300.0)


def test_wrap_statistics_are_the_fitted_distributions():
    import scipy.stats as sps

    w = wrap_type("A320")
    st = w.rates["climb_cas"]
    dist = sps.norm(8.44, 1.31)  # openap/data/wrap/a320.txt, cl_vs_avg_cas_const
    assert st.mean == pytest.approx(dist.mean()) and st.lo == pytest.approx(dist.ppf(0.025))
    assert wrap_type("A19N").source == "A320" and wrap_type("J2M") is None


def test_cli_json_png_and_bad_types(tmp_path, capsys):
    png = tmp_path / "fleet.png"
    assert main(["fleet-report", "--types", "A320,B738", "--json", "--png", str(png)]) == 0
    out = json.loads(capsys.readouterr().out)
    rows = out["segments"]
    assert len(rows) == 16 and {"type", "segment", "viz_fpm", "wrap_mean_fpm", "wrap_lo_fpm", "wrap_hi_fpm",
                                "diff_pct", "inside"} <= set(rows[0])
    assert png.stat().st_size > 20000 and png.read_bytes()[:4] == b"\x89PNG"
    assert main(["fleet-report", "--types", "A32O"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "A32O" in err[0] and "A320" in err[0]


def test_licensed_style_directory_without_wrap_types(capsys):
    pybada = pytest.importorskip("pyBADA")
    from pathlib import Path

    demo = next(Path(pybada.__file__).parent.rglob("J2M___.OPF"), None)
    if demo is None:
        pytest.skip("pyBADA ships no demo BADA 3 files")
    assert main(["fleet-report", "--bada-dir", str(demo.parent)]) == 2
    assert "WRAP statistics" in capsys.readouterr().err
