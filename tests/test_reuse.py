"""The step writing into two buffers in turn and leaving quiet aircraft unwritten (``reuse``): every
state and every monitor input field for field those of the step that writes every aircraft into a
new array, through spawns, a leave and commands (before and after a spawn), a command on a quiet
aircraft, and a Monte Carlo chunk with its landings. (Records are compared field by field: the
bytes that align them are never written nor read.)"""

import hashlib

import numpy as np
import pytest

from tests.test_stepper import flight, header
from viz_sim.jobs import study
from viz_sim.jobs.bench import ARRIVALS
from viz_sim.performance.bada3 import load_bada_dir
from viz_sim.scenario.loader import load_scenario_text
from viz_sim.sim.build import build
from viz_sim.sim.loop import run
from viz_sim.sim.state import STATE_DTYPE


def _bytes(rec) -> bytes:
    return b"".join(np.ascontiguousarray(rec[k]).tobytes() for k in STATE_DTYPE.names)


# (through the stepper tests' scenario helpers: three flights; one leaves, one spawns late with a
# command due before its spawn, one spawns early with a command while it flies)
TEXT = (header(90)
        + flight("LEAVES", 50.0, 5.0, 30000, 90, extra="leave_s: 20")
        + flight("LATE", 50.1, 5.0, 31000, 270, ias=260, extra="spawn_s: 45",
                 commands=("{t_s: 10, heading_mag_deg: 300}", "{t_s: 60, alt_ft: 29000}"))
        + flight("EARLY", 50.05, 5.1, 30000, 180, ias=240, extra="spawn_s: 3", commands=("{t_s: 30, ias_kt: 230}",)))


def _flown(sim, reuse, monkeypatch):
    """Each observed state's records and monitor input as digests, the result and the stepper."""
    import viz_sim.sim.loop as loop

    steppers, seen = [], []
    make = loop.stepper_for
    monkeypatch.setattr(loop, "stepper_for", lambda *a, **k: steppers.append(make(*a, **k)) or steppers[-1])

    def obs(state, monitor):
        ground = getattr(steppers[0], "ground_ecef", None)
        cols = b"".join(np.ascontiguousarray(c).tobytes() for c in ground[1]) if ground else b""
        seen.append(hashlib.sha1(_bytes(state.records()) + cols).hexdigest())

    res = run(sim, observers=[obs], reuse=reuse)
    return seen, res, steppers[0]


@pytest.fixture(scope="module")
def bada():
    return load_bada_dir()


def test_reuse_gives_the_same_states_and_monitor_inputs(bada, monkeypatch):
    scn = load_scenario_text(TEXT, "reuse.yaml", bada)
    off = _flown(build(scn, bada), False, monkeypatch)
    on = _flown(build(scn, bada), True, monkeypatch)
    assert len(off[0]) == len(on[0]) == 91
    assert [k for k, (a, b) in enumerate(zip(off[0], on[0], strict=True)) if a != b] == []
    assert _bytes(off[1].state.records()) == _bytes(on[1].state.records())
    assert off[1].events.tobytes() == on[1].events.tobytes()
    # it did leave aircraft unwritten: LATE before its spawn, LEAVES after it left
    assert off[2].skipped == 0
    assert on[2].skipped > 40 + 60


def test_reuse_in_a_monte_carlo_chunk():
    src = study.Source.read(ARRIVALS)
    scn, bada = src.load(None)
    scn, _plan = study.planned_with_plan(scn, bada)
    got = {}
    for reuse in (False, True):
        sim = study.perturbed(build(scn, bada, n_reps=6), scn.stochastic, 3, range(6))
        seen = []
        res = run(sim, observers=[lambda s, m, seen=seen: seen.append(hashlib.sha1(_bytes(s.records())).digest())],
                  reuse=reuse)
        got[reuse] = (seen, res.events.tobytes(), res.min_h_m.tobytes(), _bytes(res.state.records()))
    assert got[False] == got[True]


def test_a_command_on_a_quiet_aircraft_is_written(bada):
    """A command that changes an aircraft not flying (here LATE's cleared altitude before its spawn,
    by hand: the loader defers such commands to the spawn) is in the next states, though the
    stepper leaves the other quiet aircraft unwritten (told by ``touched``); as the stepper that
    writes every aircraft has it."""
    from viz_sim.sim.step import Stepper

    scn = load_scenario_text(TEXT, "reuse.yaml", bada)
    sim = build(scn, bada)
    late = sim.callsigns.index("LATE")
    out = {}
    for reuse in (False, True):
        step = Stepper(sim.setup, sim.config, reuse=reuse)
        state = sim.state
        seen = [_bytes(state.records())]  # (as they come: a state of the reusing stepper lasts two steps)
        for _ in range(3):
            state = step(state)
            seen.append(_bytes(state.records()))
        alt = state.alt_cmd.copy()
        alt[late] = 9000.0  # (it had no clearance: NaN)
        state = state.replace(alt_cmd=alt)
        step.touched([late])
        for _ in range(4):
            state = step(state)
            seen.append(_bytes(state.records()))
            assert state.alt_cmd[late] == 9000.0
        out[reuse] = seen
        skipped = step.skipped
    assert out[False] == out[True]
    assert skipped > 0
