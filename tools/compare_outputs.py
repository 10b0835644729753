"""Record the outputs of every example scenario (and of the pyBADA demo models), or compare two such
records: the behaviour check around a refactoring.

    python tools/compare_outputs.py record DIR [--dt 1,5,20] [--bada-dir D] [--approach-mode direct] [--nudge-deg X]
    python tools/compare_outputs.py diff BEFORE AFTER [--rtol 1e-9]

``record`` uses only the command line (``viz-sim run --out``), so a record made before a change of the
package's layout compares with one made after it. ``diff`` joins the trajectories on (run, t_s,
callsign) and reports, per scenario and column, the largest difference relative to
``max(|a|, |b|, scale)`` where ``scale`` is the column's largest magnitude (so a Vv passing through zero
is judged against the Vv of the flight, not against zero); angles are compared on the circle. Columns
the trajectory file stores as float32 cannot show differences below their own rounding, so there the
tolerance is one float32 unit (2^-23 relative). Alerts and summaries are compared field by field
(timings left out), a number within ``--rtol`` relative or 1e-6 absolute (ft, NM, s: minimum vertical
distances are differences of altitudes). Exit code 1 when anything differs by more.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from importlib import resources
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
ANGLES = {"hdg_mag_deg", "hdg_true_deg", "lon_deg"}
F32_EPS = 2.0 ** -23
ATOL = 1e-6
TIMINGS = {"wall_s", "build_s", "first_step_s", "aircraft_steps_per_s", "file"}


def scenarios(bada_dir: Path | None = None) -> list[tuple[str, Path, list[str]]]:
    """(name, file, extra CLI args) of every example scenario (with ``bada_dir``: flown with that
    fleet, e.g. an older open fleet, to tell a change of the code from one of the data) and the
    pyBADA demo scenario."""
    fleet = ["--bada-dir", str(bada_dir)] if bada_dir else []
    out = [(p.stem, p, fleet) for p in sorted((ROOT / "scenarios").glob("*.yaml"))]
    demo = resources.files("pyBADA") / "aircraft/BADA3/DUMMY"
    out.append(("pybada_demo", ROOT / "tools/baseline/pybada_demo.yaml", ["--bada-dir", str(demo)]))
    return out


def record(dest: Path, dts: list[float], bada_dir: Path | None = None, nudge_deg: float = 0.0,
           approach_mode: str | None = None) -> None:
    """Fly every scenario at each step of ``dts``; ``nudge_deg`` moves every flight's start position
    (where given as lat_deg/lon_deg) that far north and east: a record of the same code with a nudge
    of ~1e-12 deg (0.1 mm) shows how much the scenario itself amplifies rounding-level differences;
    ``approach_mode`` sets every runway's (e.g. ``direct``, the paper's glide, to compare with a
    record made before runways had the choice)."""
    dest.mkdir(parents=True, exist_ok=True)
    for name, path, extra in scenarios(bada_dir):
        for dt in dts:
            tag = name if dt == 1 else f"{name}@dt{dt:g}"
            src = path
            if dt != 1 or nudge_deg or approach_mode:  # a copy: dt_s replaced, positions nudged, runways set
                import yaml

                doc = yaml.safe_load(path.read_text())
                doc["dt_s"] = dt
                for f in doc.get("flights", []):
                    pos = f.get("position", {})
                    if "lat_deg" in pos:
                        pos["lat_deg"] += nudge_deg
                        pos["lon_deg"] += nudge_deg
                for rw in (doc.get("runways") or {}).values():
                    if approach_mode:
                        rw["approach_mode"] = approach_mode
                src = dest / f"{tag}.yaml"
                src.write_text(yaml.safe_dump(doc, sort_keys=False))
            cmd = ["viz-sim", "run", str(src), "--out", str(dest / tag), "--no-record", "--no-png",
                   *extra]
            print("+", " ".join(cmd), flush=True)
            subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)


def _rel(a, b, scale, angle=False):
    d = np.abs(a - b)
    if angle:
        d = np.minimum(d, 360.0 - d)
    den = np.maximum(np.maximum(np.abs(a), np.abs(b)), scale)
    with np.errstate(invalid="ignore", divide="ignore"):
        r = np.where(den > 0, d / den, 0.0)
    both_nan = np.isnan(a) & np.isnan(b)
    r = np.where(both_nan, 0.0, np.where(np.isnan(a) ^ np.isnan(b), np.inf, r))
    return r


def diff_one(a: Path, b: Path, rtol: float) -> list[str]:
    import pandas as pd

    bad = []
    ta = pd.read_parquet(a / "trajectories.parquet")
    tb = pd.read_parquet(b / "trajectories.parquet")
    key = ["run", "t_s", "callsign"]
    m = ta.merge(tb, on=key, how="outer", suffixes=("_a", "_b"), indicator=True)
    only = m["_merge"] != "both"
    if only.any():
        bad.append(f"trajectories: {int(only.sum())} rows in one record only "
                   f"(before {len(ta)}, after {len(tb)})")
    m = m[~only]
    for col in ta.columns:
        if col in key:
            continue
        ca, cb = m[f"{col}_a"], m[f"{col}_b"]
        if ca.dtype.kind in "fi":
            x, y = ca.to_numpy(float), cb.to_numpy(float)
            scale = float(np.nanmax(np.abs(np.concatenate([x, y])))) if len(x) else 0.0
            r = _rel(x, y, scale, col in ANGLES)
            worst = float(np.max(r)) if len(r) else 0.0
            tol = max(rtol, F32_EPS) if ta[col].dtype == np.float32 else rtol
            if worst > tol:
                i = int(np.argmax(r))
                row = m.iloc[i]
                bad.append(f"trajectories.{col}: max rel diff {worst:.3g} (at {row['callsign']} "
                           f"t={row['t_s']:.0f} s: {x[i]:.9g} vs {y[i]:.9g})")
        else:
            n = int((ca.astype(str) != cb.astype(str)).sum())
            if n:
                i = int(np.argmax((ca.astype(str) != cb.astype(str)).to_numpy()))
                row = m.iloc[i]
                bad.append(f"trajectories.{col}: {n} rows differ (first {row['callsign']} "
                           f"t={row['t_s']:.0f} s: {ca.iloc[i]} vs {cb.iloc[i]})")
    aa, ab = pd.read_csv(a / "alerts.csv"), pd.read_csv(b / "alerts.csv")
    if len(aa) != len(ab):
        bad.append(f"alerts: {len(aa)} events before, {len(ab)} after")
    else:
        for col in aa.columns:
            x, y = aa[col], ab[col]
            if x.dtype.kind in "fi" and y.dtype.kind in "fi":
                xa, ya = x.to_numpy(float), y.to_numpy(float)
                r = np.where(np.abs(xa - ya) <= ATOL, 0.0, _rel(xa, ya, 0.0))
                if len(r) and r.max() > rtol:
                    bad.append(f"alerts.{col}: max rel diff {r.max():.3g}")
            elif (x.astype(str) != y.astype(str)).any():
                bad.append(f"alerts.{col}: values differ")
    sa = json.loads((a / "summary.json").read_text())
    sb = json.loads((b / "summary.json").read_text())
    bad += _diff_json(sa, sb, "summary", rtol)
    return bad


def _diff_json(x, y, where, rtol):
    if isinstance(x, dict) and isinstance(y, dict):
        out = []
        for k in sorted(set(x) | set(y)):
            if k in TIMINGS:
                continue
            if k not in x or k not in y:
                out.append(f"{where}.{k}: only in {'after' if k in y else 'before'}")
            else:
                out += _diff_json(x[k], y[k], f"{where}.{k}", rtol)
        return out
    if isinstance(x, int | float) and isinstance(y, int | float) and not isinstance(x, bool):
        den = max(abs(x), abs(y))
        if den and abs(x - y) > ATOL and abs(x - y) / den > rtol:
            return [f"{where}: {x} vs {y}"]
        return []
    return [] if x == y else [f"{where}: {x!r} vs {y!r}"]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("record")
    r.add_argument("dir", type=Path)
    r.add_argument("--dt", default="1", help="comma-separated steps, s (default 1)")
    r.add_argument("--bada-dir", type=Path, help="fly the example scenarios with this fleet")
    r.add_argument("--nudge-deg", type=float, default=0.0, help="move the start positions by this much")
    r.add_argument("--approach-mode", choices=("glide_path", "direct"), help="set every runway's approach mode")
    d = sub.add_parser("diff")
    d.add_argument("before", type=Path)
    d.add_argument("after", type=Path)
    d.add_argument("--rtol", type=float, default=1e-9)
    args = ap.parse_args(argv)
    if args.cmd == "record":
        record(args.dir, [float(x) for x in args.dt.split(",")], args.bada_dir, args.nudge_deg, args.approach_mode)
        return 0
    status = 0
    for tag in sorted(p.name for p in args.before.iterdir() if p.is_dir()):
        if not (args.after / tag).is_dir():
            print(f"{tag}: missing in {args.after}")
            status = 1
            continue
        bad = diff_one(args.before / tag, args.after / tag, args.rtol)
        print(f"{tag}: {'DIFFERS' if bad else f'equal within {args.rtol:g}'}")
        for line in bad:
            print("   ", line)
        status |= bool(bad)
    return status


if __name__ == "__main__":
    sys.exit(main())
