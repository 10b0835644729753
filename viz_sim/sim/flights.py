"""Per-flight tallies of a run: an observer of the states (first time in cruise, landing time,
time and ground distance flown) and, at the end, one record per flight (the rows of ``flights.csv``
and of the comparisons), SI units; and the stabilised-approach gate (:class:`ApproachGate`)."""

from __future__ import annotations

import math

import numpy as np

from viz_sim import units
from viz_sim.performance.fuel import co2_kg
from viz_sim.physics.jit import jit
from viz_sim.sim.state import APPROACH, CLIMB, CRUISE, LANDED, PHASE_NAMES


@jit
def _tally_s(t, dt, rec, live, n_live, leave_t, t_cruise, t_landed, flown, time_flown):
    """One state's tally (:meth:`FlightTally.__call__`) from its records ``rec``, in place: one pass
    over the records instead of a dozen numpy passes over strided fields, which a Monte Carlo chunk's
    few thousand aircraft paid every step (250 replications of arrivals.yaml: 45 -> 36 us a step).
    Only the first ``n_live`` aircraft of ``live`` are read, those not seen landed yet (nothing of a
    landed aircraft changes any more); they are kept at its front, in order, and their number
    returned."""
    m = 0
    for q in range(n_live):
        k = live[q]
        phase, spawned = rec[k].phase, rec[k].spawned
        if spawned and phase == CRUISE and math.isnan(t_cruise[k]):
            t_cruise[k] = t
        # (frozen at its leave_t is no landing: end_state "left")
        if phase == LANDED and math.isnan(t_landed[k]) and t < leave_t[k]:
            t_landed[k] = t
        if spawned and phase != LANDED:
            flown[k] += rec[k].gs * dt
            time_flown[k] += dt
        if phase != LANDED:  # (landing is for good: a landed aircraft is read no more)
            live[m] = k
            m += 1
    return m


class FlightTally:
    """A run observer: per aircraft the first time seen in cruise, the landing time, and the time
    and ground distance flown since spawn (each step's ground speed over the step that follows)."""

    def __init__(self, sim):
        n = len(sim.setup)
        self.dt = float(sim.config.dt)
        self.spawn_t = np.asarray(sim.setup.spawn_t, dtype=float)
        self.leave_t = np.ascontiguousarray(sim.setup.leave_t, dtype=float)
        self.started_climb = np.asarray(sim.state.phase) == CLIMB
        self.t_cruise = np.full(n, np.nan)
        self.t_landed = np.full(n, np.nan)
        self.flown = np.zeros(n)  # m
        self.time_flown = np.zeros(n)  # s
        self.last = sim.state
        self._live, self._n_live = np.arange(n), n  # (the aircraft not seen landed: _tally_s)

    def __call__(self, state, monitor=None) -> None:
        self._n_live = _tally_s(float(state.t), self.dt, state.records(), self._live, self._n_live, self.leave_t,
                                self.t_cruise, self.t_landed, self.flown, self.time_flown)
        self.last = state

    def records(self, sim) -> dict[str, np.ndarray]:
        """One element per aircraft: the state at the end (``end_state``: its phase, ``not spawned``,
        or ``left`` for one out of the traffic at its ``leave_s``), time and distance flown, fuel
        burnt and its CO2 (kg), the time from spawn to cruise (flights that started in climb) and to
        landing (NaN where none). The time and distance of the last state (the run's end) are not
        counted: no step follows it."""
        st = self.last
        end = np.where(st.spawned, np.asarray(PHASE_NAMES, dtype=object)[st.phase], "not spawned")
        end = np.where((st.phase == LANDED) & np.isnan(self.t_landed), "left", end)
        last_active = st.active
        fuel = np.asarray(st.fuel_burnt, dtype=float)
        to_cruise = np.where(self.started_climb, self.t_cruise - self.spawn_t, np.nan)
        return {"callsign": np.asarray(sim.callsigns * sim.n_reps, dtype=object),
                "type": np.asarray(sim.types * sim.n_reps, dtype=object),
                "spawn_s": self.spawn_t, "end_state": end,
                "time_flown_s": self.time_flown - last_active * self.dt,
                "distance_flown_m": self.flown - np.where(last_active, st.gs, 0.0) * self.dt,
                "fuel_kg": fuel, "co2_kg": co2_kg(fuel), "time_to_cruise_s": to_cruise,
                "time_to_land_s": self.t_landed - self.spawn_t}


#: the stabilised-approach gate (Flight Safety Foundation, ALAR Briefing Note 7.1, "Stabilized
#: Approach", 2000): by 1,000 ft above the airport elevation (in IMC) an approach is stabilised, its
#: "sink rate is no greater than 1,000 feet per minute" (greater only with a special briefing); the
#: height is taken above the runway's threshold
GATE_HEIGHT_M = 1000.0 * units.FT
GATE_SINK_MS = 1000.0 * units.FPM


@jit
def _gate_s(rec, elev, max_sink):
    """One state's gate (:meth:`ApproachGate.__call__`) from its records, in place: the greatest sink
    rate of each aircraft on an approach below the gate (NaN until there, as numpy's fmax keeps it)."""
    for k in range(rec.shape[0]):
        r = rec[k].rwy
        if rec[k].phase == APPROACH and rec[k].spawned and r >= 0 and rec[k].h - elev[r] < GATE_HEIGHT_M:
            sink = -rec[k].vv
            if math.isnan(max_sink[k]) or sink > max_sink[k]:
                max_sink[k] = sink


class ApproachGate:
    """A run observer: per aircraft the greatest sink rate (m/s, positive down) it flew on an
    approach below :data:`GATE_HEIGHT_M` above its runway's threshold (NaN: never there). An
    approach sinking faster than :data:`GATE_SINK_MS` there is unstable (a real crew would go
    around; the model's glide lands it, and this says so)."""

    def __init__(self, sim):
        self.elev = np.ascontiguousarray(sim.setup.rwy_elev, dtype=float)
        self.max_sink = np.full(len(sim.setup), np.nan)

    def __call__(self, state, monitor=None) -> None:
        if not self.elev.size:
            return
        _gate_s(state.records(), self.elev, self.max_sink)

    def unstable(self) -> np.ndarray:
        """Per aircraft: whether it sank faster than the gate's limit below it."""
        return self.max_sink > GATE_SINK_MS + 1e-9


__all__ = ["GATE_HEIGHT_M", "GATE_SINK_MS", "ApproachGate", "FlightTally"]
