"""Throughput of recorded tracks in: N synthetic flights over one day (straight legs at cruise
levels, a report every 5 s; GENERATED, like no real traffic) written as a track table, then read,
made a scenario and replayed without twins, each timed in its own process with its peak RSS.

    python tools/bench_tracks.py [--n 10000] [--dt 5] [--out DIR]
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

TYPES = np.array(["A320", "B738", "A321", "E190", "A332", "B77W"])


def write_tracks(n: int, target: Path, seed: int = 1) -> int:
    """N flights of 40-120 min in a day, over Europe, straight, level: the table's rows."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    rng = np.random.default_rng(seed)
    dur = rng.uniform(2400, 7200, n)
    start = rng.uniform(0, 86400 - dur)
    k = (dur // 5).astype(int) + 1
    idx = np.repeat(np.arange(n), k)
    step = np.arange(int(k.sum())) - np.repeat(np.cumsum(k) - k, k)
    t = 1780300800.0 + start[idx] + 5.0 * step
    lat0, lon0, crs = rng.uniform(40, 60, n), rng.uniform(-10, 25, n), rng.uniform(0, 2 * np.pi, n)
    gs = rng.uniform(420, 480, n)
    d = gs[idx] * 1852 / 3600 * 5.0 * step
    lat = lat0[idx] + np.degrees(d * np.cos(crs[idx]) / 6371e3)
    lon = lon0[idx] + np.degrees(d * np.sin(crs[idx]) / (6371e3 * np.cos(np.radians(lat0[idx]))))
    alt = rng.choice(np.arange(300, 400, 10), n) * 100.0
    pq.write_table(pa.table({
        "timestamp": pa.array((t * 1e9).astype("int64"), type=pa.timestamp("ns", tz="UTC")),
        "icao24": pa.array([f"{0x400000 + i:06x}" for i in range(n)]).take(pa.array(idx)),
        "callsign": pa.array([f"BIG{i:05d}" for i in range(n)]).take(pa.array(idx)),
        "latitude": lat, "longitude": lon, "altitude": alt[idx], "groundspeed": gs[idx],
        "track": np.degrees(crs[idx]), "vertical_rate": np.zeros(idx.size),
        "typecode": pa.array(TYPES).take(pa.array(idx % TYPES.size))}), target)
    return int(idx.size)


def timed(args) -> tuple[float, float]:
    """(wall s, peak RSS MB) of one command in a fresh process."""
    argv = ["viz-sim", *args]
    code = (f"import resource, sys, time; t = time.perf_counter(); sys.argv = {argv!r}; "
            "from viz_sim.cli import main; rc = main(sys.argv[1:]); "
            "print('BENCH', time.perf_counter() - t, resource.getrusage(resource.RUSAGE_SELF).ru_maxrss); "
            "sys.exit(rc)")
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=False)
    line = [x for x in p.stdout.splitlines() if x.startswith("BENCH")]
    if p.returncode != 0 or not line:
        raise SystemExit(f"viz-sim {' '.join(args)}: exit {p.returncode}: {p.stderr.strip()[-400:]}")
    _, wall, rss_kb = line[0].split()
    return float(wall), float(rss_kb) / 1024.0


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=10000)
    ap.add_argument("--dt", type=float, default=5.0, help="the replay's clock, s")
    ap.add_argument("--out", type=Path, default=None, help="keep the files here (default: a temporary folder)")
    a = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        d = a.out or Path(tmp)
        d.mkdir(parents=True, exist_ok=True)
        t = time.perf_counter()
        rows = write_tracks(a.n, d / "tracks.parquet")
        print(f"{a.n} flights, {rows:,} reports written in {time.perf_counter() - t:.1f} s")
        for what, args in (("tracks-to-scenario", ["tracks-to-scenario", str(d / "tracks.parquet"), "--out",
                                                   str(d / "scenario.yaml")]),
                           (f"replay (real only, --dt {a.dt:g}, recorded)",
                            ["replay", str(d / "tracks.parquet"), "--dt", str(a.dt), "--save", str(d / "replay.rrd"),
                             "--no-progress"])):
            wall, rss = timed(args)
            print(f"{what}: {wall:.1f} s, peak RSS {rss:,.0f} MB")
    return 0


if __name__ == "__main__":
    sys.exit(main())
