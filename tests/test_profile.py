"""``viz-sim bench --profile``: profiling does not change a run, it counts every stage the fleet goes
through, and the table splits the step's wall time by the stages' cycle counts."""

from pathlib import Path

import numpy as np
import pytest

from viz_sim.jobs.bench import PROFILE_ROWS, profile_rows
from viz_sim.performance.bada3 import load_bada_dir
from viz_sim.scenario.loader import load_scenario_text
from viz_sim.sim.build import build
from viz_sim.sim.loop import LOOP_PARTS, run
from viz_sim.sim.step import STAGES

SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"


@pytest.fixture(scope="module")
def runs():
    """scenarios/arrivals.yaml (spawns, descents, approaches, landings): flown plain and profiled."""
    bada = load_bada_dir()
    path = SCENARIOS / "arrivals.yaml"
    sim = build(load_scenario_text(path.read_text(), str(path), bada), bada)
    plain = run(sim)
    timings: dict = {}
    profiled = run(sim, timings=timings)
    return plain, profiled, timings


def test_a_profiled_run_flies_the_same(runs):
    plain, profiled, _ = runs
    a, b = plain.state.records(), profiled.state.records()
    for name in a.dtype.names:  # (values, NaN where NaN: a NaN's payload bits are not a result)
        np.testing.assert_array_equal(a[name], b[name], err_msg=name)
    assert plain.events.tobytes() == profiled.events.tobytes()
    assert plain.steps == profiled.steps and plain.aircraft_steps == profiled.aircraft_steps


def test_every_stage_of_a_landing_stream_is_counted(runs):
    _, profiled, timings = runs
    stepper = timings["stepper"]
    per_stage = dict(zip(STAGES, stepper.cycles.sum(axis=0), strict=True))
    # (arrivals spawn over time and land: every stage, the idle one too, has cycles)
    assert all(c > 0 for c in per_stage.values()), per_stage
    assert set(LOOP_PARTS) <= set(timings)
    assert timings["monitor"] > 0 and timings["step"] >= stepper.kernel_s > 0
    assert timings["monitor"] >= sum(timings["separation"].values()) > 0
    assert sum(timings[k] for k in LOOP_PARTS) <= profiled.wall_s


def test_the_table_splits_the_kernel_by_cycles():
    cycles = {**dict.fromkeys(STAGES, 0), "air": 1, "guidance": 1, "speed": 2}
    m = {"wall_s": 10.0, "kernel_s": 4.0, "stage_cycles": cycles,
         "loop_s": {"monitor": 3.0, "observers": 0.5, "step": 4.5, "commands": 0.25, "loop": 0.25},
         "separation_s": {"losses": 1.0, "events": 0.5, "wake": 0.25, "predicted": 1.0}}
    rows = {name: (s, share) for name, s, share in profile_rows(m)}
    assert [r[0] for r in PROFILE_ROWS] + ["unaccounted"] == list(rows)
    assert rows["step: air"] == pytest.approx((1.0, 0.1))
    assert rows["step: speed"] == pytest.approx((2.0, 0.2))
    assert rows["step: Python"] == pytest.approx((0.5, 0.05))
    assert rows["sep: losses"] == pytest.approx((1.0, 0.1))
    assert rows["sep: other"] == pytest.approx((0.25, 0.025))
    assert rows["unaccounted"] == pytest.approx((1.5, 0.15))
    assert sum(s for s, _ in rows.values()) == pytest.approx(10.0)


def test_each_stage_of_the_step_has_its_own_row():
    """The kernel's stages and the table's step rows pair by position: every stage, with a count of
    its own, lands in the row named for it."""
    row_of = {"copy": "step: record copy", "air": "step: air", "reads": "step: reads",
              "declination": "step: declination", "guidance": "step: guidance", "speed": "step: speed",
              "vertical": "step: vertical", "fuel": "step: fuel", "turn": "step: roll, turn",
              "position": "step: position", "not_flying": "step: not flying"}
    assert set(row_of) == set(STAGES)
    cycles = {k: 2.0 ** q for q, k in enumerate(STAGES)}
    total = sum(cycles.values())
    m = {"wall_s": 2.0 * total, "kernel_s": total, "stage_cycles": cycles,
         "loop_s": {"monitor": 0.0, "observers": 0.0, "step": total, "commands": 0.0, "loop": 0.0},
         "separation_s": {}}
    rows = {name: s for name, s, _share in profile_rows(m)}
    for stage, c in cycles.items():
        assert rows[row_of[stage]] == pytest.approx(c), stage
