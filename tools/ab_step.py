"""Interleaved A/B of the step's speed between two checkouts of viz-sim, on the very same fleet.

    python tools/ab_step.py OLD_TREE NEW_TREE [--n 10000] [--sim-s 1800] [--pairs 3]

Each measurement is a fresh process with ``PYTHONPATH`` set to one tree; the trees alternate (old,
new, old, new, ...) so that the machine's load falls on both alike. The fleet is one scenario text
(a mixed fleet in a square region at 250 NM^2 per aircraft, a third each climbing, cruising and
descending, separation detection on), written once and flown by both; compiling is warmed before the
timing. Prints one line per run and the median of each side in aircraft-steps per second.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

MIX = "{A320: 0.25, B738: 0.2, E190: 0.15, A321: 0.1, A332: 0.1, B772: 0.1, B744: 0.1}"

FLY = r"""
import json, sys, time
import numpy as np
try:
    from viz_sim.sim.build import build
    from viz_sim.sim.loop import run
except ImportError:  # the layout before the layers
    from viz_sim.build import build
    from viz_sim.run import run
from viz_sim.performance.bada3 import load_bada_dir
from viz_sim.scenario.loader import load_scenario_text
from dataclasses import replace
text, n = open(sys.argv[1]).read(), int(sys.argv[2])
bada = load_bada_dir(sys.argv[3])
sim = build(load_scenario_text(text, "ab.yaml", bada), bada)
rng = np.random.default_rng(1)
phase = rng.choice([0, 1, 2], size=n).astype(np.int8)  # climb, cruise, descent
alt_cmd = np.where(phase == 0, 39000 * 0.3048, np.where(phase == 2, 3000 * 0.3048, np.nan))
sim = replace(sim, state=sim.state.replace(phase=phase, alt_cmd=alt_cmd))
run(replace(sim, scenario=replace(sim.scenario, duration_s=5.0)))  # compile / warm
t0 = time.perf_counter()
res = run(sim)
wall = time.perf_counter() - t0
print(json.dumps({"wall_s": wall, "aircraft_steps": res.aircraft_steps}))
"""


#: the fleet's square: its centre's latitude and the farthest north a scenario's points may lie (deg)
LAT0_DEG, LAT_MAX_DEG = 50.0, 89.0
#: NM^2 of the square per aircraft
AREA_NM2 = 250.0


def square_deg(n: int) -> float:
    """The side (deg of latitude) of the square that holds n aircraft at AREA_NM2 each."""
    return (n * AREA_NM2) ** 0.5 / 60.0


def most_aircraft() -> int:
    """The largest fleet whose square around LAT0_DEG stays south of LAT_MAX_DEG (square_deg's inverse)."""
    return int((2.0 * (LAT_MAX_DEG - LAT0_DEG) * 60.0) ** 2 / AREA_NM2)


def scenario(n: int, sim_s: float) -> str:
    dlat = square_deg(n)
    dlon = dlat / 0.6427876  # cos LAT0_DEG (to seven digits, as every A/B so far flew it)
    return (f"name: ab {n}\nstart: 2026-06-01T12:00:00Z\nduration_s: {sim_s}\ndt_s: 1\n"
            f"origin: {{lat_deg: {LAT0_DEG}, lon_deg: 8.0}}\nseed: 0\nfleet:\n  count: {n}\n  mix: {MIX}\n"
            f"  spawn_window_s: [0, 0]\n  region: {{lat_min_deg: {LAT0_DEG - dlat / 2:.4f}, "
            f"lat_max_deg: {LAT0_DEG + dlat / 2:.4f},"
            f" lon_min_deg: {8 - dlon / 2:.4f}, lon_max_deg: {8 + dlon / 2:.4f}}}\n"
            f"  alt_ft: [3000, 39000]\n  phase: cruise\n  heading: {{heading_mag_deg: [0, 360]}}\n"
            f"  mass_fraction: [0.2, 0.8]\n")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("old", type=Path)
    ap.add_argument("new", type=Path)
    ap.add_argument("--n", type=int, default=10000)
    ap.add_argument("--sim-s", type=float, default=1800.0)
    ap.add_argument("--pairs", type=int, default=3)
    ap.add_argument("--bada-dir", type=Path, default=None, help="one fleet for both (default: the old tree's bada/)")
    a = ap.parse_args(argv)
    bada = a.bada_dir or a.old / "bada"
    north = LAT0_DEG + square_deg(a.n) / 2.0
    if north > LAT_MAX_DEG:  # (the square would reach the pole: no scenario to fly)
        print(f"ab_step.py: --n {a.n}: its square of {AREA_NM2:g} NM^2 per aircraft around {LAT0_DEG:g} N reaches "
              f"{north:.1f} deg N; at most {most_aircraft():,} aircraft", file=sys.stderr)
        return 2
    with tempfile.TemporaryDirectory() as tmp:
        scn = Path(tmp) / "ab.yaml"
        scn.write_text(scenario(a.n, a.sim_s))
        rates = {"old": [], "new": []}
        for k in range(a.pairs):
            for side, tree in (("old", a.old), ("new", a.new)):
                env = {**os.environ, "PYTHONPATH": str(tree.resolve())}
                out = subprocess.run([sys.executable, "-c", FLY, str(scn), str(a.n), str(bada)], env=env,
                                     capture_output=True, text=True, check=False, cwd=tmp)
                if out.returncode != 0:
                    last = (out.stderr.strip().splitlines() or ["(no output)"])[-1]
                    print(f"ab_step.py: the {side} tree ({tree}) failed: {last}", file=sys.stderr)
                    return 2
                r = json.loads(out.stdout.strip().splitlines()[-1])
                rate = r["aircraft_steps"] / r["wall_s"]
                rates[side].append(rate)
                print(f"pair {k + 1} {side}: {r['wall_s']:.2f} s, {rate / 1e6:.2f} M aircraft-steps/s", flush=True)
    mo, mn = statistics.median(rates["old"]), statistics.median(rates["new"])
    print(f"median old {mo / 1e6:.2f} M/s, new {mn / 1e6:.2f} M/s, new/old {mn / mo:.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
