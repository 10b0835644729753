"""The per-flight tally (sim.flights.FlightTally) against the states it saw, counted here step by
step with numpy: the first time in cruise, the landing time, the time and ground distance flown.
The tally reads only the aircraft not seen landed yet; this holds that to every aircraft's count."""

from pathlib import Path

import numpy as np
import pytest

from viz_sim.performance.bada3 import load_bada_dir
from viz_sim.scenario.loader import load_scenario_text
from viz_sim.sim.build import build
from viz_sim.sim.flights import FlightTally
from viz_sim.sim.loop import run
from viz_sim.sim.state import CRUISE, LANDED

SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"


@pytest.mark.parametrize("name", ["arrivals.yaml", "departures.yaml"])
def test_the_tally_is_each_aircrafts_own_count_of_the_states(name):
    bada = load_bada_dir()
    text = (SCENARIOS / name).read_text()
    sim = build(load_scenario_text(text, name, bada), bada, n_reps=3)
    tally = FlightTally(sim)
    seen = []

    def keep(state, monitor=None):
        seen.append((state.t, state.phase.copy(), state.spawned.copy(), state.gs.copy()))

    run(sim, observers=[tally, keep], separation=False)
    n, dt = len(sim.setup), sim.config.dt
    leave_t = np.asarray(sim.setup.leave_t, float)
    t_cruise, t_landed = np.full(n, np.nan), np.full(n, np.nan)
    flown, time_flown = np.zeros(n), np.zeros(n)
    for t, phase, spawned, gs in seen:
        first = spawned & (phase == CRUISE) & np.isnan(t_cruise)
        t_cruise[first] = t
        down = (phase == LANDED) & np.isnan(t_landed) & (t < leave_t)
        t_landed[down] = t
        flying = spawned & (phase != LANDED)
        flown[flying] += gs[flying] * dt
        time_flown[flying] += dt
    assert np.isfinite(t_landed).sum() > 0 or np.isfinite(t_cruise).sum() > 0  # (something to count)
    np.testing.assert_array_equal(tally.t_cruise, t_cruise)
    np.testing.assert_array_equal(tally.t_landed, t_landed)
    np.testing.assert_array_equal(tally.flown, flown)
    np.testing.assert_array_equal(tally.time_flown, time_flown)
