"""The step's structure: one compiled loop over aircraft that also runs as plain Python
(``NUMBA_DISABLE_JIT=1``), a dT_ISA per aircraft, and replications that do not see each other.

The physics the step composes is held to independent references elsewhere (test_vertical: PTF
tables, finite differences; test_stepper: pyproj, closed-form turns, the threshold; test_geodesy,
test_magnetic, test_atmosphere). Here: the same code path gives the same numbers compiled and as
Python, and the batching is invisible to the results."""

import dataclasses
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from viz_sim.performance.bada3 import load_bada_dir
from viz_sim.scenario.loader import load_scenario_text
from viz_sim.sim import commands
from viz_sim.sim.build import build
from viz_sim.sim.step import Stepper, initialise

SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"

PLAIN = r"""
import json, sys
import numpy as np
from viz_sim.performance.bada3 import load_bada_dir
from viz_sim.scenario.loader import load_scenario_text
from viz_sim.sim import commands
from viz_sim.sim.build import build
from viz_sim.sim.step import Stepper
bada = load_bada_dir()
text = open(sys.argv[1]).read()
sim = build(load_scenario_text(text, "s.yaml", bada), bada)
s = commands.apply(sim.state, sim.commands, -np.inf, 0.0)
step = Stepper(sim.setup, sim.config)
for _ in range(int(sys.argv[2])):
    s = commands.apply(step(s), sim.commands, s.t, s.t + sim.config.dt)
print(json.dumps({k: np.asarray(getattr(s, k), float).tolist() for k in ("lat", "lon", "h", "ias", "vv", "av",
                  "hdg_mag", "bank", "phase", "wp_next")}))
"""


@pytest.fixture(scope="module")
def bada():
    return load_bada_dir()


def _fly_in_subprocess(tmp_path, text, steps, disable_jit):
    scn = tmp_path / "s.yaml"
    scn.write_text(text)
    env = {**os.environ, "NUMBA_DISABLE_JIT": "1" if disable_jit else "0"}
    out = subprocess.run([sys.executable, "-c", PLAIN, str(scn), str(steps)], env=env, capture_output=True,
                         text=True, check=True)
    return json.loads(out.stdout)


def test_plain_python_runs_the_same_step(tmp_path):
    """NUMBA_DISABLE_JIT=1 (the debugger's way in) flies the very same code: the arrival stream's
    first 300 s (descent, routes, speed changes) agree with the compiled run to rounding."""
    text = (SCENARIOS / "arrivals.yaml").read_text()
    a = _fly_in_subprocess(tmp_path, text, 300, disable_jit=False)
    b = _fly_in_subprocess(tmp_path, text, 300, disable_jit=True)
    for k in a:
        np.testing.assert_allclose(a[k], b[k], rtol=1e-9, atol=1e-9, err_msg=k)
    assert len(set(a["phase"])) >= 1 and max(a["wp_next"]) > 0


@pytest.mark.parametrize("tas_model", ["bada", "paper"])
def test_dt_isa_per_aircraft_equals_runs_of_their_own(bada, tas_model):
    """Monte Carlo replications each have their own dT_ISA: replications at -20, 0 and +20 K in one
    batch each fly as a run of its own at that dT_ISA (the tropopause moves with it)."""
    text = f"tas_model: {tas_model}\n" + (SCENARIOS / "departures.yaml").read_text()
    sim = build(load_scenario_text(text, "departures.yaml", bada), bada, n_reps=3)
    dti = np.repeat([-20.0, 0.0, 20.0], sim.n_per_rep)
    cfg = dataclasses.replace(sim.config, dt_isa=dti)
    s = commands.apply(initialise(sim.state, sim.setup, cfg), sim.commands, -np.inf, 0.0)
    step = Stepper(sim.setup, cfg)
    for _ in range(900):
        s = commands.apply(step(s), sim.commands, s.t, s.t + cfg.dt)
    n = sim.n_per_rep
    for k, d in enumerate((-20, 0, 20)):
        one = build(load_scenario_text(f"atmosphere: {{dt_isa_k: {d}}}\n" + text, "d.yaml", bada), bada)
        s1 = commands.apply(one.state, one.commands, -np.inf, 0.0)
        step1 = Stepper(one.setup, one.config)
        for _ in range(900):
            s1 = commands.apply(step1(s1), one.commands, s1.t, s1.t + one.config.dt)
        np.testing.assert_allclose(s.h[k * n:(k + 1) * n], s1.h, rtol=1e-12)
        np.testing.assert_allclose(s.ias[k * n:(k + 1) * n], s1.ias, rtol=1e-12)
    assert not np.allclose(s.h[:n], s.h[2 * n:], rtol=1e-3)  # -20 K climbs differently from +20 K


def test_a_replaced_state_packs_the_records_a_field_by_field_packing_gives(bada):
    """FleetState.replace lets the new state pack itself as a byte copy of the old one's records with
    the changed fields written over it; held here to the plain packing of every field (a state built
    from the same fields by dataclasses.replace, which knows no records), after the step, after a
    command, through a chain of replaces, and with ``t`` among the changes."""
    from viz_sim.sim.state import STATE_DTYPE

    sim = build(load_scenario_text((SCENARIOS / "arrivals.yaml").read_text(), "arrivals.yaml", bada), bada)
    step = Stepper(sim.setup, sim.config)
    s = step(initialise(commands.apply(sim.state, sim.commands, -np.inf, 0.0), sim.setup, sim.config))
    rng = np.random.default_rng(3)
    bank = rng.uniform(-0.3, 0.3, s.bank.size)
    chained = s.replace(bank=bank).replace(phase=np.full(s.phase.size, 2, np.int8), t=s.t + 1.0)
    cases = [(chained, {"bank": bank, "phase": np.full(s.phase.size, 2, np.int8), "t": s.t + 1.0})]
    flown = commands.apply(s, sim.commands, 0.0, 300.0)  # (the approach clearances of the first flights)
    assert flown is not s
    cases.append((flown, {k: getattr(flown, k) for k in STATE_DTYPE.names}))
    for new, changes in cases:
        plain = dataclasses.replace(s, **changes)
        assert "_source" not in plain.__dict__
        want, got = plain.records(), new.records()
        for k in STATE_DTYPE.names:
            np.testing.assert_array_equal(got[k], want[k], err_msg=k)
        assert not np.array_equal(got["bank"], s.records()["bank"]) or new is flown


def test_the_step_reads_one_coefficient_row_per_distinct_type(bada):
    """The step's coefficient table holds each distinct record once (state.distinct_rows): rows[index]
    is the per-aircraft table field for field, and 30 replications of the arrival stream's 20
    flights need as many rows as the stream has types."""
    from viz_sim.sim.state import distinct_rows

    scn = load_scenario_text((SCENARIOS / "arrivals.yaml").read_text(), "arrivals.yaml", bada)
    sim = build(scn, bada, n_reps=30)
    full = sim.setup.coef.table()
    rows, index = distinct_rows(full)
    assert rows.size == len({f.type for f in scn.flights}) and index.size == full.size
    for k in full.dtype.names:
        np.testing.assert_array_equal(np.asarray(rows[k])[index], np.asarray(full[k]), err_msg=k)
    step = Stepper(sim.setup, sim.config)
    assert step.co.size == rows.size and np.array_equal(np.asarray(step.ac["co_row"]), index)


def test_the_aircraft_table_holds_the_tangents_of_the_nominal_banks(bada):
    """The route guidance's turn radius takes tan(bank_nom) from the aircraft table (once a run, not
    every step): it is the tangent CPython's libm gives, to the bit, for a flight's own bank too."""
    import math

    text = (SCENARIOS / "arrivals.yaml").read_text()
    text = text.replace("    ias_kt: 250\n", "    ias_kt: 250\n    bank_nom_deg: 22\n", 1)  # (the first flight's own)
    scn = load_scenario_text(text, "arrivals.yaml", bada)
    sim = build(scn, bada)
    ac = Stepper(sim.setup, sim.config).ac
    for col, bank in (("tan_bank_nom", sim.setup.bank_nom), ("tan_bank_nom_low", sim.setup.bank_nom_low)):
        assert [float(v) for v in ac[col]] == [math.tan(b) for b in bank], col
    banks_deg = np.degrees(sorted(set(np.asarray(sim.setup.bank_nom).tolist())))
    assert banks_deg.round(9).tolist() == [22.0, 30.0]  # (the flight's and BADA's)
