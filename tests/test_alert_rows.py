"""Events as the rows of ``alerts.csv`` (``viz_sim.io.tables.alert_columns``, converted as arrays),
held to the plain definition written here one event at a time: replication and callsigns from the
aircraft indices, NM and ft, no second callsign for a ``min_mass`` event, sorted by run, start time,
kind and pair, stably."""

import math
from types import SimpleNamespace

import numpy as np

from viz_sim.io.tables import ALERT_COLUMNS, alert_columns, alert_rows
from viz_sim.separation.search import EVENT_DTYPE

NM, FT = 1852.0, 0.3048


def reference(events, sim):
    n = sim.n_per_rep
    rows = []
    for e in events:
        a, b = int(e["a"]), int(e["b"])
        rows.append((a // n, str(e["kind"]), sim.callsigns[a % n], sim.callsigns[b % n] if b >= 0 else "",
                     float(e["start_s"]), float(e["end_s"]), float(e["min_h_m"]) / NM, float(e["min_v_m"]) / FT,
                     float(e["t_min_s"]), float(e["required_m"]) / NM))
    return sorted(rows, key=lambda r: (r[0], r[4], r[1], r[2], r[3]))  # (run, start, kind, pair)


def events_of(rng, m, n_per_rep, reps):
    ev = np.zeros(m, EVENT_DTYPE)
    ev["kind"] = rng.choice(["los", "predicted", "wake", "min_mass"], m)
    ev["a"] = rng.integers(0, n_per_rep * reps, m)
    ev["b"] = np.where(ev["kind"] == "min_mass", -1, rng.integers(0, n_per_rep * reps, m))
    ev["start_s"] = rng.integers(0, 30, m).astype(float)  # (few distinct times: many ties to break)
    ev["end_s"] = ev["start_s"] + rng.integers(0, 9, m)
    ev["min_h_m"] = np.where(ev["kind"] == "min_mass", np.nan, rng.uniform(0, 20_000, m))
    ev["min_v_m"] = np.where(ev["kind"] == "min_mass", np.nan, rng.uniform(0, 600, m))
    ev["t_min_s"] = ev["start_s"]
    ev["required_m"] = np.where(ev["kind"] == "wake", rng.uniform(5000, 12000, m), np.nan)
    return ev


def same(a, b):
    return a == b or (isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b))


def test_alert_columns_are_the_events_one_at_a_time():
    rng = np.random.default_rng(3)
    sim = SimpleNamespace(n_per_rep=7, callsigns=["BAW1", "AFR22", "DLH7", "KLM1", "BAW12", "EZY9", "A"])
    for m in (0, 1, 40, 3000):
        ev = events_of(rng, m, sim.n_per_rep, 5)
        want = reference(ev, sim)
        cols = alert_columns(ev, sim)
        assert tuple(cols) == ALERT_COLUMNS and all(len(c) == m for c in cols.values())
        got = list(zip(*cols.values(), strict=True))
        assert len(got) == len(want)
        for g, w in zip(got, want, strict=True):
            assert all(same(x, y) and type(x) is type(y) for x, y in zip(g, w, strict=True)), (g, w)
        rows = alert_rows(ev, sim)
        assert len(rows) == m
        assert all(same(x, y) for r, w in zip(rows, want, strict=True) for x, y in zip(r, w, strict=True))


def test_equal_keys_keep_the_events_order():
    sim = SimpleNamespace(n_per_rep=2, callsigns=["X", "Y"])
    ev = np.zeros(3, EVENT_DTYPE)
    ev["kind"], ev["a"], ev["b"] = "los", 0, 1
    ev["min_h_m"] = [300.0, 100.0, 200.0]  # (not a sort key)
    ev["required_m"] = np.nan
    assert alert_columns(ev, sim)["min_h_nm"] == [300.0 / NM, 100.0 / NM, 200.0 / NM]
