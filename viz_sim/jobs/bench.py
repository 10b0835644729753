"""``viz-sim bench``: aircraft-steps per second and peak memory for synthetic mixed fleets.

Each N runs in its own process (so its peak RSS is its own): a mixed fleet of open-fleet types,
a third each climbing, cruising and descending, spread at a busy en-route density (one aircraft per
250 NM^2, about twice core-Europe's peak), flown for ``sim_s`` at 1 s with separation detection
(losses and predicted conflicts) on every step.
"""

from __future__ import annotations

import json
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from viz_sim import units
from viz_sim.performance.bada3 import load_bada_dir
from viz_sim.scenario.loader import load_scenario_text
from viz_sim.sim.build import build
from viz_sim.sim.loop import run
from viz_sim.sim.state import CLIMB, CRUISE, DESCENT

MIX = {"A320": 0.25, "B738": 0.2, "E190": 0.15, "A321": 0.1, "A332": 0.1, "B772": 0.1, "B744": 0.1}
NM2_PER_AIRCRAFT = 250.0


def synthetic_scenario(n: int, sim_s: float, seed: int = 0) -> str:
    side_nm = (n * NM2_PER_AIRCRAFT) ** 0.5
    dlat = side_nm / 60.0
    dlon = dlat / np.cos(np.radians(50.0))
    mix = ", ".join(f"{k}: {v}" for k, v in MIX.items())
    return f"""name: bench {n}
start: 2026-06-01T12:00:00Z
duration_s: {sim_s}
dt_s: 1
origin: {{lat_deg: 50.0, lon_deg: 8.0}}
seed: {seed}
fleet:
  count: {n}
  mix: {{{mix}}}
  spawn_window_s: [0, 0]
  region: {{lat_min_deg: {50 - dlat / 2:.4f}, lat_max_deg: {50 + dlat / 2:.4f},
           lon_min_deg: {8 - dlon / 2:.4f}, lon_max_deg: {8 + dlon / 2:.4f}}}
  alt_ft: [3000, 39000]
  phase: cruise
  heading: {{heading_mag_deg: [0, 360]}}
  mass_fraction: [0.2, 0.8]
"""


def bench_one(n: int, sim_s: float, backend: str = "numba", record_every: int = 0) -> dict:
    """Build and fly one synthetic fleet; returns the measured figures. ``record_every`` > 0: with
    the Rerun recording (every K-th step) to a temporary .rrd, whose size is reported."""
    bada = load_bada_dir()
    scn = load_scenario_text(synthetic_scenario(n, sim_s), f"<bench {n}>", bada)
    sim = build(scn, bada)
    rng = np.random.default_rng(1)
    phase = rng.choice([CLIMB, CRUISE, DESCENT], size=n).astype(np.int8)
    alt_cmd = np.where(phase == CLIMB, 39000 * units.FT,
                       np.where(phase == DESCENT, 3000 * units.FT, np.nan))
    sim = type(sim)(**{**sim.__dict__, "state": sim.state.replace(phase=phase, alt_cmd=alt_cmd)})
    warm = type(sim)(**{**sim.__dict__, "scenario": _short(scn)})
    run(warm, backend=backend)  # compile / warm the caches outside the timing
    rrd_mb = None
    if record_every:
        from viz_sim.io.rerun_out import RecordTo, run_recorded

        with tempfile.TemporaryDirectory() as tmp:
            path = Path(tmp) / "bench.rrd"
            t0 = time.perf_counter()
            res, recording = run_recorded(sim, RecordTo(save=path, every=record_every), echo=lambda *_: None,
                                          backend=backend)
            recording.close()
            wall = time.perf_counter() - t0
            rrd_mb = round(path.stat().st_size / 1e6, 1)
    else:
        t0 = time.perf_counter()
        res = run(sim, backend=backend)
        wall = time.perf_counter() - t0
    rss_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    return {"n": n, "sim_s": sim_s, "wall_s": round(wall, 3), "record_every": record_every, "rrd_mb": rrd_mb,
            "aircraft_steps": res.aircraft_steps,
            "aircraft_steps_per_s": round(res.aircraft_steps / wall, 1),
            "peak_rss_mb": round(rss_mb, 1), "losses_of_separation": int(
                np.count_nonzero(res.events["kind"] == "los")) if len(res.events) else 0,
            "backend": backend}


def _short(scn):
    from dataclasses import replace

    return replace(scn, duration_s=5.0)


def _measure(n, sim_s, backend, record_every=0) -> dict:
    cmd = [sys.executable, "-m", "viz_sim.jobs.bench", str(n), str(sim_s), backend, str(record_every)]
    out = subprocess.run(cmd, capture_output=True, text=True, check=False)
    if out.returncode != 0:
        raise RuntimeError(f"bench N={n} failed: {out.stderr.strip().splitlines()[-1:]}")
    return json.loads(out.stdout.strip().splitlines()[-1])


def bench(ns, sim_s, backend="numba", echo=print, as_json=False, record_every=0) -> list[dict]:
    """Run each N in a fresh process; print a table (or collect JSON). ``record_every`` > 0: also
    fly each N with the Rerun recording, in its own process, and report what it adds."""
    rows = []
    if not as_json:
        head = f"{'N':>7} {'sim_s':>6} {'wall_s':>8} {'aircraft-steps/s':>17} {'peak RSS MB':>12}"
        if record_every:
            head += f" {'record +s':>10} {'rrd MB':>7} {'RSS rec MB':>11}"
        echo(head)
    for n in ns:
        row = _measure(n, sim_s, backend)
        if record_every:
            rec = _measure(n, sim_s, backend, record_every)
            row.update(record_every=record_every, record_extra_s=round(rec["wall_s"] - row["wall_s"], 3),
                       rrd_mb=rec["rrd_mb"], record_peak_rss_mb=rec["peak_rss_mb"])
        rows.append(row)
        if not as_json:
            line = (f"{n:>7} {sim_s:>6g} {row['wall_s']:>8.2f} {row['aircraft_steps_per_s']:>17,.0f} "
                    f"{row['peak_rss_mb']:>12.0f}")
            if record_every:
                line += f" {row['record_extra_s']:>10.2f} {row['rrd_mb']:>7.1f} {row['record_peak_rss_mb']:>11.0f}"
            echo(line)
    return rows


ARRIVALS = Path(__file__).resolve().parents[1] / "scenarios" / "arrivals.yaml"


def bench_montecarlo(runs: int = 1000, workers=None, echo=print, as_json=False) -> dict:
    """``runs`` replications of the example arrival stream (20 flights, 40 min at 1 s), in-process
    (or on ``workers`` local Dask workers): wall time, runs/s and aircraft-steps/s."""
    from viz_sim.jobs.montecarlo import montecarlo

    montecarlo(ARRIVALS, 2, progress=False, echo=lambda *_: None)  # compile / warm outside the timing
    t0 = time.perf_counter()
    res = montecarlo(ARRIVALS, runs, workers=workers, progress=False, echo=lambda *_: None)
    wall = time.perf_counter() - t0
    sim_s = res["duration_s"]
    rss_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    row = {"runs": runs, "sim_s": sim_s, "flights_per_run": res["flights_per_run"], "workers": workers,
           "wall_s": round(wall, 3), "runs_per_s": round(runs / wall, 1),
           "aircraft_steps": res["timing"]["aircraft_steps"],
           "aircraft_steps_per_s": round(res["timing"]["aircraft_steps"] / wall, 1), "peak_rss_mb": round(rss_mb, 1)}
    if not as_json:
        echo(f"{runs} replications of {ARRIVALS.name} ({row['flights_per_run']} flights, {sim_s:g} s at 1 s)"
             f"{'' if workers is None else f' on {workers} Dask workers'}: {wall:.2f} s, "
             f"{row['runs_per_s']:.0f} runs/s, {row['aircraft_steps_per_s']:,.0f} aircraft-steps/s, "
             f"peak RSS {rss_mb:.0f} MB")
    return row


if __name__ == "__main__":  # one measurement per process: viz_sim.jobs.bench N SIM_S BACKEND [RECORD_EVERY]
    print(json.dumps(bench_one(int(sys.argv[1]), float(sys.argv[2]), sys.argv[3],
                               int(sys.argv[4]) if len(sys.argv) > 4 else 0)))
