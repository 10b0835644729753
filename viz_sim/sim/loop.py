"""The run loop: apply due commands, show the state to the observers, step; repeat.

Observers (callables ``obs(state, monitor)``: trajectory writers, recorders) only read the states
and the separation monitor (None when separation is off), after the monitor has seen the state.
"""

from __future__ import annotations

import signal
import threading
import time
from dataclasses import dataclass

import numpy as np

from viz_sim.separation.monitor import SeparationMonitor
from viz_sim.separation.search import EVENT_DTYPE
from viz_sim.separation.wake import SCHEME_COLUMN, WakeCheck
from viz_sim.sim import commands, warm
from viz_sim.sim.build import Simulation
from viz_sim.sim.state import APPROACH
from viz_sim.sim.step import GACTIVE


@dataclass
class RunResult:
    state: object
    events: np.ndarray  # separation and min_mass events (see separation.EVENT_DTYPE)
    min_h_m: np.ndarray  # per replication
    min_v_m: np.ndarray
    steps: int
    aircraft_steps: int  # active aircraft advanced, summed over steps
    wall_s: float
    sim_s: float
    interrupted: bool = False
    #: the first step's wall time (s) and active aircraft: on a first run it holds numba's
    #: compiling of the kernels, so speeds are quoted over the steps after it
    first_step_s: float = 0.0
    first_aircraft_steps: int = 0
    #: aircraft-steps flown outside the weather grid (on its edge values)
    weather_outside: int = 0

    @property
    def aircraft_steps_per_s(self) -> float:
        """Active aircraft advanced per wall second, after the first step (compiling)."""
        n = self.aircraft_steps - self.first_aircraft_steps
        w = self.wall_s - self.first_step_s
        return n / w if n > 0 and w > 0 else self.aircraft_steps / max(self.wall_s, 1e-9)


def n_steps(sim: Simulation) -> int:
    return int(round(sim.scenario.duration_s / sim.config.dt))


def stepper_for(sim: Simulation, profile: bool = False, reuse: bool = False):
    """The step of this simulation (:class:`viz_sim.sim.step.Stepper`; ``profile``: counting its
    stages' cycles; ``reuse``: its states written into two buffers in turn)."""
    from viz_sim.sim.step import Stepper

    return Stepper(sim.setup, sim.config, profile, reuse)


#: the run loop's parts that ``timings`` (see :func:`run`) holds, wall seconds summed over the steps
LOOP_PARTS = ("monitor", "observers", "step", "commands", "loop")


def min_mass_events(before, after, mass_min) -> np.ndarray:
    """``min_mass`` events (:data:`EVENT_DTYPE`, ``b`` = -1, no distances) of the aircraft whose
    mass reached ``mass_min`` between the states ``before`` and ``after`` (of time ``after.t``)."""
    idx = np.flatnonzero((after.mass <= mass_min) & (before.mass > mass_min))
    ev = np.zeros(idx.size, dtype=EVENT_DTYPE)
    ev["kind"], ev["a"], ev["b"] = "min_mass", idx, -1
    ev["start_s"] = ev["end_s"] = ev["t_min_s"] = after.t
    ev["min_h_m"] = ev["min_v_m"] = ev["required_m"] = np.nan
    return ev


def merged_events(*parts) -> np.ndarray:
    """Events of several sources as one array, sorted by (start_s, kind, a, b) as the monitor's are."""
    ev = np.concatenate([np.asarray(p, dtype=EVENT_DTYPE) for p in parts if len(p)] or [np.zeros(0, EVENT_DTYPE)])
    return ev[np.lexsort((ev["b"], ev["a"], ev["kind"], ev["start_s"]))]


def wake_check(sim: Simulation) -> WakeCheck | None:
    """The wake infringement check of ``sim`` (its runways' ``wake`` schemes and matrices, its
    aircraft's categories), or None when no runway has one."""
    from viz_sim import units
    from viz_sim.airport.separation import runway_wake_table, scheme_minimum_nm

    runways = list(sim.scenario.runways.values())
    if sim.wake_cat is None or not runways or all(rw.wake == "none" for rw in runways):
        return None
    k = 6  # (the largest scheme, RECAT-EU's A .. F; ICAO's four fill its corner)
    minimum = np.zeros((len(runways), k, k))
    scheme = np.full(len(runways), -1, np.int64)
    for r, rw in enumerate(runways):
        table = runway_wake_table(rw.wake, rw.wake_table)
        if table is None:
            continue
        m = units.nm_to_m(scheme_minimum_nm(table, rw.wake))
        minimum[r, :m.shape[0], :m.shape[1]] = m
        scheme[r] = SCHEME_COLUMN[rw.wake]
    cat = np.tile(np.asarray(sim.wake_cat, np.int64), (sim.n_reps, 1))
    su = sim.setup
    return WakeCheck(cat, scheme, minimum, su.rwy_lat, su.rwy_lon, su.rwy_course_true, APPROACH,
                     time_based=[rw.spacing == "time" for rw in runways])


def monitor_input(ground, state):
    """The monitor's input for ``state`` from the stepper's last output ``ground`` = (its state,
    (x, y, z, vx, vy, vz, h, vv, active)): each part as long as no command has replaced the state
    fields it comes from (the same values whatever else the batch holds: a replication's result must
    not depend on its neighbours' commands); None where the monitor must compute it from the state."""
    if not ground:
        return None
    last, cols = ground
    if not state.holds(last, ("lat", "lon", "gs", "track_true")):
        return None
    if state.holds(last, ("h", "vv", "spawned", "phase")):
        return cols
    return (*cols[:6], state.h, state.vv, state.active)


class _DeferredInterrupt:
    """SIGINT sets a flag the loop reads between steps (main thread only; elsewhere a
    KeyboardInterrupt stops the loop as before); a second SIGINT raises at once."""

    def __init__(self):
        self.requested = False
        self._old = None
        if threading.current_thread() is threading.main_thread():
            self._old = signal.signal(signal.SIGINT, self._handle)

    def _handle(self, signum, frame):
        if self.requested:
            raise KeyboardInterrupt
        self.requested = True

    def restore(self):
        if self._old is not None:
            signal.signal(signal.SIGINT, self._old)
            self._old = None


def run(sim: Simulation, observers=(), progress=None, separation=True, predict=True, until=None,
        timings: dict | None = None, reuse: bool = False) -> RunResult:
    """Fly the scenario to its end. ``progress`` is a tqdm-like object (``update(n)``) or None;
    ``until(state)``: True ends the run there, after the observers saw that state (None: never).
    ``timings`` (a dict, or None): filled with the wall seconds of each of LOOP_PARTS (the separation
    monitor with its search, the observers, the step with its Python wrapper, the commands, the rest
    of the loop: counting, progress), ``stepper``: the step, counting its stages' cycles
    (:class:`viz_sim.sim.step.Stepper`: ``cycles``, ``kernel_s``), and ``separation``: the monitor's
    parts (:attr:`SeparationMonitor.timings`).

    ``reuse``: the step writes its states into two buffers in turn and leaves the quiet aircraft
    (not spawned yet, landed) unwritten (:class:`viz_sim.sim.step.Stepper`), so a state is valid
    only until two steps later: for observers that keep nothing of a state but its last one (the
    result's ``state`` is the last, whole).

    Ctrl-C (SIGINT) stops the loop cleanly between two steps, so the monitor and every observer
    hold whole steps: the result holds what was simulated, marked ``interrupted`` so the caller can
    finish its outputs and report it. A second Ctrl-C, or a KeyboardInterrupt raised by an observer,
    stops at once.
    """
    monitor = SeparationMonitor(sim.scenario.separation, sim.setup.rep, sim.setup.ac_id,
                                sim.n_reps, predict, wake=wake_check(sim)) if separation else None
    state, table, dt = sim.state, sim.commands, sim.config.dt
    advance = stepper_for(sim, profile=timings is not None, reuse=reuse)
    if monitor is not None and timings is not None:
        monitor.timings = {}
    clock = time.perf_counter
    spent = dict.fromkeys(LOOP_PARTS, 0.0)
    total = n_steps(sim)
    t0 = time.perf_counter()
    ac_steps = 0
    k = 0
    first_s, first_ac = 0.0, 0
    interrupted = False
    stop = _DeferredInterrupt()
    mass_min = np.asarray(sim.setup.coef.mass_min)
    mass_events = []
    if monitor is not None:  # (a first run: the step compiles here while the separation compiles aside)
        advance.compile(state)
        warm.wait()
    try:
        state = commands.apply(state, table, -np.inf, 0.0)
        for k in range(total + 1):
            if stop.requested:
                interrupted = True
                break
            c0 = clock()
            inputs = monitor_input(getattr(advance, "ground_ecef", None), state)
            if monitor is not None:
                monitor.observe(state, inputs)
            c1 = clock()
            for obs in observers:
                obs(state, monitor)
            c2 = clock()
            if k == total or (until is not None and until(state)):
                break
            ac_steps += int(np.count_nonzero(inputs[GACTIVE] if inputs else state.active))
            c3 = clock()
            before, state = state, advance(state)
            c4 = clock()
            if getattr(advance, "min_mass_hits", 0):
                mass_events.append(min_mass_events(before, state, mass_min))
            stepped, state = state, commands.apply(state, table, state.t - dt, state.t)
            if reuse and state is not stepped:  # (the step may still leave the others unwritten)
                advance.touched(table.ac[table.due(state.t - dt, state.t)])
            c5 = clock()
            if k == 0:
                first_s, first_ac = time.perf_counter() - t0, ac_steps
            if progress is not None:
                progress.update(1)
            if timings is not None:  # (a first run's first step holds the compiling: warm up before)
                spent["monitor"] += c1 - c0
                spent["observers"] += c2 - c1
                spent["step"] += c4 - c3
                spent["commands"] += c5 - c4
                spent["loop"] += (c3 - c2) + (clock() - c5)
    except KeyboardInterrupt:
        interrupted = True
    finally:
        stop.restore()
    wall = time.perf_counter() - t0
    if timings is not None:
        timings.update(spent, stepper=advance, separation=monitor.timings if monitor is not None else {})
    events = merged_events(monitor.finish() if monitor is not None else np.zeros(0, EVENT_DTYPE), *mass_events)
    return RunResult(state, events, monitor.min_h if monitor else np.full(sim.n_reps, np.inf),
                     monitor.min_v if monitor else np.full(sim.n_reps, np.inf), k, ac_steps, wall,
                     state.t, interrupted, first_s, first_ac, int(getattr(advance, "weather_outside", 0)))
