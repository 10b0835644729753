"""The separation kernels compiled ahead, in a second process, while this one compiles the step.

On a first run (numba's cache empty for this source: after an install or an edit) compiling is
most of the wall time, and numba compiles on one core under one lock. The step and the separation
search are independent sets of kernels, so :func:`start` (called as a simulation is built) launches
``python -m viz_sim.sim.warm``: that process flies the separation monitor over a small synthetic
encounter (losses, their ends, predicted conflicts, wake pairs on final: every kernel a run calls,
with the argument types a run passes) and so writes those kernels to the shared disk cache, while
this process compiles the step. :func:`wait` (called by the run loop before its first separation
check) waits for it, and the monitor then loads what it wrote instead of compiling it again.

Nothing here changes a result: it only decides which process compiles a kernel first. With the
cache warm, or numba's caching or compiling off, :func:`start` does nothing.
"""

from __future__ import annotations

import dataclasses
import os
import subprocess
import sys
from pathlib import Path

import numpy as np

from viz_sim.sim.step import GACTIVE, GH, GROUND_ROWS, GVY, GX, GY, monitor_columns

#: written into numba's cache folder once the encounter has flown there: every kernel it calls is cached
DONE = "warm.done"
#: the longest the run loop waits for the other process (s); then it compiles what is missing itself
WAIT_S = 180.0

_started: list = []  # (this process's one warming process, if any)


def cached(folder: str | None = None) -> bool:
    """Whether the encounter has already flown in numba's cache folder (so it holds the separation kernels)."""
    from numba import config

    folder = folder or config.CACHE_DIR
    return bool(folder) and (Path(folder) / DONE).exists()


def start() -> subprocess.Popen | None:
    """Launch the warming process once per process, if numba compiles and caches and the cache lacks
    the separation kernels; returns it (or None)."""
    from numba import config

    if _started:
        return _started[0]
    proc = None
    if not config.DISABLE_JIT and config.CACHE_DIR and not cached(config.CACHE_DIR) \
            and not os.environ.get("VIZ_SIM_NO_WARM"):
        env = {**os.environ, "NUMBA_CACHE_DIR": config.CACHE_DIR, "VIZ_SIM_NO_WARM": "1"}
        try:
            proc = subprocess.Popen([sys.executable, "-m", "viz_sim.sim.warm"], env=env,
                                    stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                                    stderr=subprocess.DEVNULL)
        except OSError:  # (no second process: this one compiles everything, as without warming)
            proc = None
    _started.append(proc)
    return proc


def wait(timeout_s: float = WAIT_S) -> None:
    """Wait for this process's warming process, if one runs (at most ``timeout_s``)."""
    proc = _started[0] if _started else None
    if proc is not None and proc.poll() is None:
        try:
            proc.wait(timeout_s)
        except subprocess.TimeoutExpired:
            pass


def encounter(monitor, state, steps: int = 60, dt_s: float = 1.0) -> None:
    """Fly ``monitor`` over a synthetic encounter: two head-on pairs at one level on final
    (``state``: its phase and runway), closing at 500 m/s from 12 km apart (a predicted conflict, a
    loss of separation from 6 s to 42 s, wake pairs), and one aircraft that spawns
    half-way. The inputs come in both of the forms the run loop hands over: the step's output rows
    (:func:`~viz_sim.sim.step.monitor_columns`), and the altitudes, Vv and flying flags of the state
    itself (after a command replaced it)."""
    n = len(state.lat)
    g = np.zeros((len(GROUND_ROWS), n))
    g[GX] = 6_371_000.0
    g[GY, :4] = [-6_000.0, 6_000.0, 50_000.0 - 6_000.0, 50_000.0 + 6_000.0]
    g[GVY, :4] = [250.0, -250.0, 250.0, -250.0]
    g[GH], g[GACTIVE, :4] = 10_000.0, 1.0
    for k in range(steps):
        rows = g.copy()
        rows[GY] += rows[GVY] * k * dt_s
        rows[GACTIVE, 4] = 1.0 if k >= steps // 2 else 0.0  # (a spawn: the pair list takes it in)
        cols = monitor_columns(rows)
        own = (*cols[:GH], state.h, state.vv, state.active) if k % 2 else cols
        monitor.observe(dataclasses.replace(state, t=k * dt_s), own)
    monitor.finish()


def main() -> int:
    from viz_sim import units
    from viz_sim.scenario.schema import DEFAULTS, Separation
    from viz_sim.separation.monitor import SeparationMonitor
    from viz_sim.separation.wake import WakeCheck
    from viz_sim.sim.state import APPROACH, STATE_DTYPE, FleetState, records

    n = 5
    rec = records(STATE_DTYPE, n)
    rec["h"], rec["phase"], rec["rwy"], rec["spawned"][:4] = 10_000.0, APPROACH, 0, True
    state = FleetState.from_records(0.0, rec)
    minimum = np.full((1, 6, 6), units.nm_to_m(4.0))
    wake = WakeCheck(np.zeros((n, 2), np.int64), np.zeros(1, np.int64), minimum, np.zeros(1), np.zeros(1),
                     np.full(1, 0.5 * np.pi), APPROACH)
    sep = Separation(DEFAULTS["horizontal_nm"] * units.NM, DEFAULTS["vertical_ft"] * units.FT, DEFAULTS["lookahead_s"])
    encounter(SeparationMonitor(sep, np.zeros(n, np.int64), np.arange(n), 1, wake=wake), state)
    # (the encounter's few pairs take the one-core list test: the parallel one, for large fleets, too)
    from viz_sim.separation import pairlist

    xs = np.zeros(2)
    pairlist._near(np.zeros(1, np.int64), np.ones(1, np.int64), xs, xs, xs, xs, np.ones(2, np.bool_), 1.0, 1.0)
    # (and the per-flight tallies every run keeps: one pass over the records each)
    from viz_sim.sim import flights

    flights._tally_s(0.0, 1.0, rec, np.arange(n), n, np.full(n, np.inf), *(np.full(n, np.nan) for _ in range(2)),
                     np.zeros(n), np.zeros(n))
    flights._gate_s(rec, np.zeros(1), np.full(n, np.nan))
    from numba import config

    if config.CACHE_DIR:
        (Path(config.CACHE_DIR) / DONE).write_text("the separation kernels are cached here\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
