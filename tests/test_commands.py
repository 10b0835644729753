"""Commands applied to a state (sim.commands.apply): each kind changes what its definition says and
nothing else, in table order, only when due, never on a landed aircraft, and never in the state
it was applied to. The expectations are written out per kind (the module's docstring and the
controller's meaning), not computed by the code under test."""

import math
from pathlib import Path

import numpy as np
import pytest

from viz_sim.performance.bada3 import load_bada_dir
from viz_sim.scenario.loader import load_scenario_text
from viz_sim.sim import commands
from viz_sim.sim.build import build
from viz_sim.sim.commands import ALTITUDE, APPROACH_CMD, DIRECT_TO, HEADING, HEADING_TRUE, IAS, MACH, VV, CommandTable
from viz_sim.sim.state import APPROACH, BADA, CLIMB, CRUISE, DESCENT, HDG, KINEMATIC, LANDED, LOC, ROUTE, STATE_DTYPE
from viz_sim.sim.step import Stepper, initialise

SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"


@pytest.fixture(scope="module")
def state():
    """A stepped state of the arrival stream (its records the step's), 20 aircraft, with phases,
    sources, modes and headings set for the cases below."""
    bada = load_bada_dir()
    sim = build(load_scenario_text((SCENARIOS / "arrivals.yaml").read_text(), "arrivals.yaml", bada), bada)
    s = Stepper(sim.setup, sim.config)(initialise(sim.state, sim.setup, sim.config))
    n = s.lat.size
    phase = np.full(n, CRUISE, np.int8)
    phase[[3, 5]] = CLIMB
    phase[4] = APPROACH
    phase[9] = LANDED
    hdg_true = np.asarray(s.hdg_mag) + 0.05  # (a declination of 0.05 rad east)
    return s.replace(phase=phase, vsrc=np.full(n, BADA, np.int8), lat_mode=np.full(n, ROUTE, np.int8),
                     hdg_true=hdg_true, h=np.full(n, 3000.0), vv_cmd_set=np.zeros(n, bool),
                     spd_cmd_mach=np.zeros(n, bool), rwy=np.full(n, -1, np.int64))


def _table(rows):
    t, ac, kind, value, value2 = zip(*rows, strict=True)
    return CommandTable.build(t, ac, kind, value, value2)


def test_each_kind_changes_its_fields_and_nothing_else(state):
    s = state
    rows = [(10.0, 0, HEADING, 1.0, 0.0), (10.0, 1, HEADING_TRUE, 0.02, 0.0), (10.0, 2, IAS, 120.0, 0.0),
            (10.0, 3, MACH, 0.78, 0.0), (10.0, 5, ALTITUDE, 1500.0, 0.0), (10.0, 6, ALTITUDE, 5000.0, 0.0),
            (10.0, 4, ALTITUDE, 5000.0, 0.0), (10.0, 7, VV, -5.0, 0.0), (10.0, 8, DIRECT_TO, 3.0, 5.0),
            (10.0, 9, HEADING, 1.0, 0.0), (10.0, 10, APPROACH_CMD, 0.0, 0.0),
            (10.0, 11, ALTITUDE, 6000.0, 0.0), (10.0, 11, VV, -4.0, 0.0),  # (in table order: VV last)
            (5.0, 12, HEADING, 2.0, 0.0), (11.0, 13, HEADING, 2.0, 0.0)]  # (not due in (5, 10])
    before = {k: s.records()[k].copy() for k in STATE_DTYPE.names}
    new = commands.apply(s, _table(rows), 5.0, 10.0)
    got, old = new.records(), s.records()
    assert new.packed_from() is old
    for k in STATE_DTYPE.names:  # (the state applied to is unchanged)
        np.testing.assert_array_equal(old[k], before[k], err_msg=k)
    want = {k: old[k].copy() for k in STATE_DTYPE.names}

    def put(i, **kv):
        for k, v in kv.items():
            want[k][i] = v

    put(0, hdg_cmd=1.0, lat_mode=HDG)
    # a true heading made magnetic with the declination flown (hdg_true - hdg_mag), in [0, 2 pi):
    # 0.02 rad true is 0.02 - 0.05 rad magnetic, wrapped to just below 2 pi
    put(1, hdg_cmd=(0.02 - (old["hdg_true"][1] - old["hdg_mag"][1])) % (2 * math.pi), lat_mode=HDG)
    put(2, spd_cmd=120.0, spd_cmd_mach=False)
    put(3, spd_cmd=0.78, spd_cmd_mach=True)
    put(5, alt_cmd=1500.0, vv_cmd_set=False, phase=DESCENT)  # (cleared below, in climb)
    put(6, alt_cmd=5000.0, vv_cmd_set=False, phase=CLIMB)  # (cleared above, in cruise)
    put(4, alt_cmd=5000.0, vv_cmd_set=False)  # (on approach: the phase stays)
    put(7, vv_cmd=-5.0, vv_cmd_set=True, vsrc=KINEMATIC, phase=DESCENT)
    put(8, wp_next=3, wp_end=5, lat_mode=ROUTE, leg_lat=np.nan, leg_lon=np.nan)
    put(10, rwy=0, lat_mode=LOC, phase=APPROACH, vsrc=KINEMATIC, vv_cmd_set=False)
    put(11, alt_cmd=6000.0, vv_cmd=-4.0, vv_cmd_set=True, vsrc=KINEMATIC, phase=DESCENT)
    for k in STATE_DTYPE.names:
        np.testing.assert_array_equal(got[k], want[k], err_msg=k)
    assert 0.0 <= got["hdg_cmd"][1] < 2 * math.pi and got["hdg_cmd"][1] > 6.0  # (wrapped, not negative)
    # the landed aircraft and those without a due command: their records as they were, field for field
    same = [9, 12, 13, *range(14, s.lat.size)]
    for k in STATE_DTYPE.names:
        np.testing.assert_array_equal(got[k][same], old[k][same], err_msg=k)


def test_nothing_due_is_the_same_state(state):
    table = _table([(10.0, 0, HEADING, 1.0, 0.0)])
    assert commands.apply(state, table, 10.0, 20.0) is state
    assert commands.apply(state, table, 0.0, 9.0) is state


def test_the_copy_holds_the_fields_no_command_changes(state):
    """FleetState.holds, which the monitor's input asks (the ECEF positions the step computed stay
    good while no command changed lat, lon, gs or the track): true of the fields no command
    changes, false of those a command may change, of another state's, and after a replace."""
    new = commands.apply(state, _table([(10.0, 0, IAS, 120.0, 0.0)]), 5.0, 10.0)
    assert new.holds(state, ("lat", "lon", "gs", "track_true", "h", "vv", "spawned"))
    assert not new.holds(state, ("phase",)) and not new.holds(state, ("lat", "spd_cmd"))
    moved = new.replace(lat=np.asarray(new.lat) + 1e-6)
    assert not moved.holds(new, ("lat",)) and moved.holds(new, ("lon", "gs"))
    other = commands.apply(state, _table([(10.0, 0, IAS, 120.0, 0.0)]), 5.0, 10.0)
    assert not new.holds(other, ("lat",))
