"""Fuel in the step (issue 11): the mass falls by the flow burnt and feeds the physics; the outputs
(trajectories, flights.csv, summary.json, compare, montecarlo) agree with each other; written
flights are compared under fleet mixes.

References: BADA 3's drag polar and fuel coefficients written out here from the OPF (closed form),
the state's own bookkeeping (the mass drop against the sum of the flows), and the fleet
generator's exact allocation counted by hand."""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest

from viz_sim.cli import main
from viz_sim.performance.bada3 import load_bada_dir
from viz_sim.performance.codes import CLIMB
from viz_sim.performance.coefficients import GlobalValues, gather
from viz_sim.performance.vertical import vertical
from viz_sim.scenario.loader import load_scenario_text, load_scenario_with_bada
from viz_sim.scenario.mixes import scenario_with_mix
from viz_sim.sim.build import build
from viz_sim.sim.loop import run
from viz_sim.sim.state import CRUISE

ROOT = Path(__file__).resolve().parents[1]
ARRIVALS = ROOT / "scenarios" / "arrivals.yaml"
FT, KT, G0 = 0.3048, 1852.0 / 3600.0, 9.80665
HOLD_280 = "commands:\n  - {t_s: 0, ias_kt: 280}"  # (not the cruise schedule's speed: held)


@pytest.fixture(scope="module")
def bada():
    return load_bada_dir()


def scenario(duration_s, flights, extra=""):
    return (f"name: fuel test\nstart: 2026-06-01T12:00:00Z\nduration_s: {duration_s}\ndt_s: 1\n"
            f"origin: {{lat_deg: 50, lon_deg: 5}}\n{extra}flights:\n{flights}")


def flight(cs, alt_ft, phase="cruise", ias="250", typ="A320", extra=""):
    lines = [f"  - callsign: {cs}", f"    type: {typ}", f"    phase: {phase}",
             f"    position: {{lat_deg: 50, lon_deg: 5, alt_ft: {alt_ft}}}", "    heading_mag_deg: 90",
             f"    ias_kt: {ias}"] + [f"    {x}" for x in extra.splitlines() if x.strip()]
    return "\n".join(lines) + "\n"


def fly(bada, text, fields=("h", "ias", "tas", "vv", "phase", "mass", "fuel_flow", "fuel_burnt", "config")):
    sim = build(load_scenario_text(text, "fuel.yaml", bada), bada)
    rec = {k: [] for k in fields}

    def keep(state, monitor=None):
        for k in fields:
            rec[k].append(np.array(getattr(state, k), copy=True))

    result = run(sim, observers=[keep], separation=False)
    return sim, result, {k: np.array(v) for k, v in rec.items()}


@pytest.fixture(scope="module")
def arrivals_out(tmp_path_factory):
    d = tmp_path_factory.mktemp("arr")
    assert main(["run", str(ARRIVALS), "--out", str(d), "--no-progress", "--no-png"]) == 0
    return d


# ------------------------------------------------------------------------------- bookkeeping


def test_mass_drop_is_the_integral_of_the_flow_and_the_outputs_agree(arrivals_out):
    """Every flight: m(spawn) - m(end) = sum of fuel_flow x dt over its steps (1e-9 relative) =
    fuel_burnt; summary.json, flights.csv and trajectories.parquet give the same fuel."""
    traj = pq.read_table(arrivals_out / "trajectories.parquet").to_pandas()
    summ = json.loads((arrivals_out / "summary.json").read_text())
    flights = {r["callsign"]: r for r in csv.DictReader((arrivals_out / "flights.csv").open())}
    assert summ["min_mass_events"] == 0 and len(flights) == 20
    dt = summ["dt_s"]
    total = 0.0
    for cs, f in traj.groupby("callsign", observed=True):
        f = f.sort_values("t_s")
        assert np.all(np.diff(f.t_s) == dt)  # (every step written: --every 1)
        drop = f.mass_kg.iloc[0] - f.mass_kg.iloc[-1]
        integral = float(np.sum(f.fuel_flow_kg_s.to_numpy()[1:]) * dt)  # row k: the step ending at k
        assert drop > 50.0
        assert abs(drop - integral) <= 1e-9 * drop, (cs, drop, integral)
        assert abs(f.fuel_burnt_kg.iloc[-1] - drop) <= 1e-9 * drop
        assert f.fuel_burnt_kg.iloc[0] == 0.0 and np.all(np.diff(f.mass_kg) < 0)
        assert abs(float(flights[cs]["fuel_kg"]) - drop) <= 1e-3
        assert abs(float(flights[cs]["co2_kg"]) - 3.16 * drop) <= 1e-3 * 3.16 + 1e-3
        assert abs(summ["fuel"]["per_flight"][cs]["fuel_kg"] - drop) <= 1e-3
        assert flights[cs]["end_state"] == "landed"
        total += drop
    fuel = summ["fuel"]
    assert abs(fuel["total_fuel_kg"] - total) <= 1e-2
    assert abs(sum(v["fuel_kg"] for v in fuel["per_type"].values()) - fuel["total_fuel_kg"]) <= 1e-2
    assert abs(fuel["total_co2_kg"] - 3.16 * fuel["total_fuel_kg"]) <= 1e-2


# ------------------------------------------------------------------------------- the physics


def test_cruise_fuel_is_bada_s_closed_form_at_the_falling_mass(bada):
    """Level cruise at FL300 and 280 kt for 30 min: each step's flow is BADA 3.9's cruise flow,
    Cf1 (1 + V/Cf2) Cfcr D, with the drag polar D = q S (CD0 + CD2 CL^2), CL = 2 m g / (rho V^2 S),
    evaluated here from the OPF's coefficients at the mass of the step's start (1e-6); the mass
    falls and the flow with it (the induced drag)."""
    m = bada.resolve("A320")
    _, _, r = fly(bada, scenario(1800, flight("C1", 30000, ias="280", extra=HOLD_280)))
    assert np.all(r["phase"][:, 0] == CRUISE)
    h = r["h"][0, 0]
    t_isa = 288.15 - 0.0065 * h
    rho = 101325.0 * (t_isa / 288.15) ** (G0 / (287.05287 * 0.0065)) / (287.05287 * t_isa)
    cr = m.configs["CR"]
    mass = r["mass"][:-1, 0]  # the start of each step
    v = r["tas"][1:, 0]  # (level at one CAS: the TAS of every step)
    q = 0.5 * rho * v * v
    cl = mass * G0 / (q * m.wing_area_m2)
    drag = q * m.wing_area_m2 * (cr.cd0 + cr.cd2 * cl * cl)
    ff_ref = m.cf1 * (1.0 + (v / KT) / m.cf2_kt) * (drag / 1000.0) * m.cfcr / 60.0
    ff = r["fuel_flow"][1:, 0]
    assert np.max(np.abs(ff / ff_ref - 1.0)) <= 1e-6
    assert ff[-1] < ff[0] * 0.995 and r["mass"][-1, 0] < r["mass"][0, 0] - 1000.0


def test_the_climb_flies_at_the_current_mass(bada):
    """A 250 kt climb: the state's Vv between 12,000 and 28,000 ft is BADA's (Eq. 2) at the mass
    the aircraft has then (0.3 %), not at its starting mass, at which it would climb more than 1 %
    slower by the time ~2 % of the mass is burnt."""
    sim, _, r = fly(bada, scenario(1500, flight("C1", 5000, phase="climb", extra="commands:\n"
                                                "  - {t_s: 0, ias_kt: 250}")))
    coef = gather([bada.resolve("A320")], GlobalValues.from_gpf(bada.gpf))
    glob = GlobalValues.from_gpf(bada.gpf)
    h, vv, mass, ias = r["h"][:, 0], r["vv"][:, 0], r["mass"][:, 0], r["ias"][:, 0]
    k = (h > 12000 * FT) & (h < 28000 * FT)
    assert k.sum() > 300
    now = vertical(coef, glob, CLIMB, h[k], ias[k], False, mass[k]).vv
    start = vertical(coef, glob, CLIMB, h[k], ias[k], False, mass[0]).vv
    assert np.max(np.abs(vv[k] / now - 1.0)) <= 3e-3
    assert np.max(vv[k] / start - 1.0) > 0.01  # (lighter than at the start: faster)
    assert mass[0] - mass[k][-1] > 0.015 * mass[0]


def test_fuel_false_keeps_the_mass_and_still_reports_the_flow(bada):
    _, _, r = fly(bada, scenario(600, flight("C1", 30000, ias="280", extra=HOLD_280), "fuel: false\n"))
    assert np.all(r["mass"][:, 0] == r["mass"][0, 0])
    ff = r["fuel_flow"][1:, 0]
    assert np.all(ff == ff[0]) and ff[0] > 0.3  # level, one speed, one mass: one flow
    assert abs(r["fuel_burnt"][-1, 0] - ff.sum()) <= 1e-9 * ff.sum()


def test_minimum_mass_is_kept_and_reported(bada, tmp_path):
    m = bada.resolve("A320")
    text = scenario(120, flight("LIGHT", 30000, ias="280", extra=f"mass_kg: {m.mass_min_kg + 20.0}")
                    + flight("HEAVY", 32000, ias="280"))
    path = tmp_path / "light.yaml"
    path.write_text(text)
    assert main(["run", str(path), "--out", str(tmp_path / "o"), "--no-progress", "--no-png"]) == 0
    alerts = list(csv.DictReader((tmp_path / "o" / "alerts.csv").open()))
    light = [a for a in alerts if a["kind"] == "min_mass"]
    assert len(light) == 1 and light[0]["callsign_a"] == "LIGHT" and light[0]["callsign_b"] == ""
    traj = pq.read_table(tmp_path / "o" / "trajectories.parquet").to_pandas()
    f = traj[traj.callsign == "LIGHT"].sort_values("t_s")
    t_event = float(light[0]["start_s"])
    assert 15.0 < t_event < 60.0  # ~20 kg at ~0.7 kg/s
    after = f[f.t_s >= t_event]
    assert np.all(after.mass_kg == m.mass_min_kg) and np.all(f[f.t_s < t_event].mass_kg > m.mass_min_kg)
    assert json.loads((tmp_path / "o" / "summary.json").read_text())["min_mass_events"] == 1


# ------------------------------------------------------------------------------- mixes


def test_compare_on_written_flights_reassigns_types(bada):
    """arrivals.yaml (written flights) under two mixes: the same callsigns, spawn times, routes,
    commands and IAS; the types in the exact allocation (10/10 and 14/6 of 20 flights); each mass
    at its mass fraction of the new type's range."""
    scn, _ = load_scenario_with_bada(ARRIVALS)
    for mix, counts in (((("A320", 0.5), ("B772", 0.5))), {"A320": 10, "B772": 10}), \
                       (((("E190", 0.7), ("B744", 0.3))), {"E190": 14, "B744": 6}):
        s = scenario_with_mix(scn, bada, mix)
        assert [f.callsign for f in s.flights] == [f.callsign for f in scn.flights]
        types = [f.type for f in s.flights]
        assert {t: types.count(t) for t in set(types)} == counts
        for a, b in zip(scn.flights, s.flights, strict=True):
            assert (a.spawn_s, a.route, a.commands, a.ias_ms, a.lat_deg, a.alt_m) == \
                   (b.spawn_s, b.route, b.commands, b.ias_ms, b.lat_deg, b.alt_m)
            new = bada.resolve(b.type)
            assert math.isclose(b.mass_kg, new.mass_min_kg + a.mass_fraction * (new.mass_max_kg - new.mass_min_kg))


def test_compare_cli_on_arrivals_reports_fuel(tmp_path, capsys):
    code = main(["compare", str(ARRIVALS), "--mix", "narrow=A320:0.5,B738:0.5", "--mix", "wide=A332:0.5,B772:0.5",
                 "--no-progress", "--out", str(tmp_path)])
    out = capsys.readouterr()
    assert code == 0, out.err
    rows = list(csv.DictReader((tmp_path / "compare.csv").open()))
    per = list(csv.DictReader((tmp_path / "compare_flights.csv").open()))
    assert [r["mix"] for r in rows] == ["narrow", "wide"] and len(per) == 40
    for r in rows:
        mine = [float(p["fuel_kg"]) for p in per if p["mix"] == r["mix"]]
        assert abs(sum(mine) - float(r["fuel_kg"])) <= 1e-3 * len(mine)
        assert abs(float(r["co2_kg"]) - 3.16 * float(r["fuel_kg"])) <= 1e-3 * float(r["co2_kg"])
    narrow, wide = (float(r["fuel_kg"]) for r in rows)
    assert wide > 1.5 * narrow  # wide bodies burn more on the same arrivals
    assert math.isclose(float(rows[1]["fuel_vs_first_pct"]), 100.0 * (wide - narrow) / narrow, rel_tol=1e-5)
    same = [(a["callsign"], a["spawn_s"]) for a in per if a["mix"] == "narrow"]
    assert same == [(a["callsign"], a["spawn_s"]) for a in per if a["mix"] == "wide"]
    assert (tmp_path / "compare.png").stat().st_size > 10_000


def test_a_type_that_cannot_fly_a_written_flight_is_one_line(tmp_path, capsys):
    path = tmp_path / "high.yaml"
    path.write_text(scenario(60, flight("HIGH1", 39000, ias="250")))
    code = main(["compare", str(path), "--mix", "e145=E145:1", "--no-progress", "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    lines = [x for x in err.splitlines() if x.strip()]
    assert code == 2 and len(lines) == 1, err
    assert "flights[0].position.alt_ft" in lines[0] and "HIGH1" in lines[0] and "37100 ft" in lines[0]
    assert "Traceback" not in err and not (tmp_path / "o" / "compare.csv").exists()


def test_montecarlo_reports_fuel_per_replication(tmp_path):
    res = main(["montecarlo", str(ARRIVALS), "--runs", "6", "--no-progress", "--out", str(tmp_path)])
    assert res == 0
    runs = pq.read_table(tmp_path / "runs.parquet").to_pandas()
    summ = json.loads((tmp_path / "summary.json").read_text())["results"][0]
    assert len(runs) == 6 and np.all(runs.fuel_kg > 1000.0)
    assert math.isclose(summ["fuel_kg"]["mean"], runs.fuel_kg.mean(), rel_tol=1e-12)
    lo, hi = summ["fuel_kg"]["ci95"]
    assert lo < summ["fuel_kg"]["mean"] < hi
    assert np.allclose(runs.co2_kg, 3.16 * runs.fuel_kg, rtol=1e-12)
