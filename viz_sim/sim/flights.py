"""Per-flight tallies of a run: an observer of the states (first time in cruise, landing time,
time and ground distance flown) and, at the end, one record per flight (the rows of ``flights.csv``
and of the comparisons), SI units."""

from __future__ import annotations

import numpy as np

from viz_sim.performance.fuel import co2_kg
from viz_sim.sim.state import CLIMB, CRUISE, LANDED, PHASE_NAMES


class FlightTally:
    """A run observer: per aircraft the first time seen in cruise, the landing time, and the time
    and ground distance flown since spawn (each step's ground speed over the step that follows)."""

    def __init__(self, sim):
        n = len(sim.setup)
        self.dt = float(sim.config.dt)
        self.spawn_t = np.asarray(sim.setup.spawn_t, dtype=float)
        self.leave_t = np.asarray(sim.setup.leave_t, dtype=float)
        self.started_climb = np.asarray(sim.state.phase) == CLIMB
        self.t_cruise = np.full(n, np.nan)
        self.t_landed = np.full(n, np.nan)
        self.flown = np.zeros(n)  # m
        self.time_flown = np.zeros(n)  # s
        self.last = sim.state

    def __call__(self, state, monitor=None) -> None:
        cruise_now = state.spawned & (state.phase == CRUISE) & np.isnan(self.t_cruise)
        self.t_cruise[cruise_now] = state.t
        # (frozen at its leave_s is no landing: end_state "left")
        landed_now = (state.phase == LANDED) & np.isnan(self.t_landed) & (state.t < self.leave_t)
        self.t_landed[landed_now] = state.t
        act = state.active
        self.flown += np.where(act, state.gs, 0.0) * self.dt
        self.time_flown += act * self.dt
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


__all__ = ["FlightTally"]
