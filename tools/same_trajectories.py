"""Do two checkouts of viz-sim fly the example scenarios the same? Every column the OLD tree's
``trajectories.parquet`` has, compared bit for bit with the NEW tree's.

    python tools/same_trajectories.py OLD_TREE NEW_TREE [--prepend "fuel: false"] [--scenarios DIR]

``--prepend``: a line put before each scenario for the NEW tree only (e.g. ``fuel: false``, to show
that the constant-mass model of the paper flies as it did before fuel was added). Each run is a
fresh process with ``PYTHONPATH`` set to its tree; prints one line per scenario.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
from pathlib import Path

RUN = ("import sys; from viz_sim.cli import main; "
       "sys.exit(main(['run', sys.argv[1], '--out', sys.argv[2], '--no-progress', '--no-png']))")


def fly(tree: Path, scenario: Path, out: Path):
    import pyarrow.parquet as pq

    env = {**os.environ, "PYTHONPATH": str(tree)}
    p = subprocess.run([sys.executable, "-c", RUN, str(scenario), str(out)], env=env, capture_output=True,
                       text=True, check=False, cwd=str(out.parent))
    if p.returncode != 0:
        raise SystemExit(f"{tree}: {scenario.name}: exit {p.returncode}: {p.stderr.strip()[-300:]}")
    return pq.read_table(out / "trajectories.parquet")


def _diff(old, new, col) -> str:
    """``col`` and, for numbers in tables of equal length, the largest difference."""
    import numpy as np

    if col not in new.column_names or old.num_rows != new.num_rows:
        return col
    a, b = old[col].to_numpy(), new[col].to_numpy()
    if a.dtype.kind != "f":
        return f"{col} ({np.count_nonzero(a != b)} rows)"
    return f"{col} (max {np.nanmax(np.abs(a.astype(float) - b.astype(float))):.3g})"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("old", type=Path)
    ap.add_argument("new", type=Path)
    ap.add_argument("--prepend", default="", help="a YAML line put before each scenario for NEW only")
    ap.add_argument("--scenarios", type=Path, default=None, help="default: NEW/scenarios")
    a = ap.parse_args()
    folder = a.scenarios or a.new / "scenarios"
    differ = 0
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        for sub in folder.iterdir():  # (the scenarios' relative paths: weather files, tracks)
            if sub.is_dir():
                (tmp / sub.name).symlink_to(sub.resolve())
        for scn in sorted(folder.glob("*.yaml")):
            text = scn.read_text()
            (tmp / "old.yaml").write_text(text)
            (tmp / "new.yaml").write_text((a.prepend + "\n" if a.prepend else "") + text)
            old = fly(a.old, tmp / "old.yaml", tmp / f"old_{scn.stem}")
            new = fly(a.new, tmp / "new.yaml", tmp / f"new_{scn.stem}")
            cols = old.column_names
            bad = [c for c in cols if c not in new.column_names or not old[c].equals(new[c])]
            differ += bool(bad)
            print(f"{scn.name}: {old.num_rows} rows, {len(cols)} columns of OLD: "
                  + ("identical" if not bad else "DIFFERENT in " + ", ".join(_diff(old, new, c) for c in bad)))
    return 1 if differ else 0


if __name__ == "__main__":
    sys.exit(main())
