"""A stepped state's fields are views of the records the step wrote, made when first read
(:meth:`FleetState.from_records`): each must be the record's field, whatever reads it (attribute
access, ``dataclasses`` helpers, pickling, ``replace``), and names that are not fields must still fail."""

import dataclasses
import pickle

import numpy as np
import pytest

from viz_sim.sim.state import LANDED, STATE_DTYPE, FleetState, records


def filled(n=5, seed=3):
    rec = records(STATE_DTYPE, n)
    rng = np.random.default_rng(seed)
    for k in STATE_DTYPE.names:  # every field its own values, so a view of the wrong field shows
        rec[k] = rng.integers(0, 3, n) if rec[k].dtype != np.float64 else rng.normal(size=n)
    return rec


def test_fields_are_the_records_fields_made_when_read():
    rec = filled()
    state = FleetState.from_records(12.0, rec)
    assert "lat" not in state.__dict__  # (not made until read)
    assert state.t == 12.0
    for k in STATE_DTYPE.names:
        v = getattr(state, k)
        np.testing.assert_array_equal(v, rec[k])
        assert np.shares_memory(v, rec)  # a view, not a copy
        assert getattr(state, k) is v  # kept once made
    assert state.records() is rec
    rec["h"][2] = 1234.5  # (the records are the state: a view sees them)
    assert state.h[2] == 1234.5


def test_dataclass_helpers_pickle_and_replace_see_every_field():
    rec = filled()
    state = FleetState.from_records(3.0, rec)
    as_dict = dataclasses.asdict(state)
    for k in STATE_DTYPE.names:
        np.testing.assert_array_equal(as_dict[k], rec[k])
    back = pickle.loads(pickle.dumps(state))
    for k in STATE_DTYPE.names:
        np.testing.assert_array_equal(getattr(back, k), rec[k])
    new = state.replace(h=np.zeros(5))
    np.testing.assert_array_equal(new.h, 0.0)
    np.testing.assert_array_equal(new.lat, rec["lat"])
    np.testing.assert_array_equal(new.records()["lat"], rec["lat"])
    np.testing.assert_array_equal(new.records()["h"], 0.0)
    expected = rec["spawned"] & (rec["phase"] != LANDED)
    np.testing.assert_array_equal(state.active, expected)


def test_other_names_still_fail():
    state = FleetState.from_records(0.0, filled())
    with pytest.raises(AttributeError, match="no attribute 'altitude'"):
        _ = state.altitude
    assert not hasattr(state, "_source")
    with pytest.raises(dataclasses.FrozenInstanceError):
        state.h = np.zeros(5)
