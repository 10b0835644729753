#!/usr/bin/env python
"""BlueSky's ASAS test cases (its repository's ``scenario/ASAS/ASAS-01..08.scn``, not committed here)
flown by BlueSky and by viz-sim: the first predicted conflict of each, side by side (issue 23).

    python tools/bluesky_asas.py PATH/TO/bluesky/scenario/ASAS --bluesky-python $W/venv/bin/python [--cap-kt 349]

For each file: the time its ECHO line gives, BlueSky's first detected conflict
(``tools/bluesky_first_conflict.py`` in BlueSky's own Python, its state-based detection at 5 NM /
1,000 ft / 300 s, each second) and viz-sim's (``from-bluesky`` then ``run``: its first ``predicted``
alert, the same definition and settings), first at the file's speeds (each simulator caps them at
its own envelope: BlueSky's OpenAP B744 at about 350 kt, BADA's V_MO 365 kt), then with every CAS
above ``--cap-kt`` written as that speed in the file both read.
"""

from __future__ import annotations

import argparse
import csv
import json
import re
import subprocess
import sys
import tempfile
from pathlib import Path

from viz_sim.jobs.bluesky import from_bluesky
from viz_sim.jobs.run import run_scenario

HERE = Path(__file__).resolve().parent
FIRST = HERE / "bluesky_first_conflict.py"


def _echo_s(path: Path) -> float | None:
    m = re.search(r"ECHO .*?(\d+)\s*min\w*\s*(?:and\s*)?(\d+)\s*sec", path.read_text(errors="replace"), re.I)
    return int(m.group(1)) * 60.0 + int(m.group(2)) if m else None


def _bluesky(py: str, scn: Path) -> dict | None:
    out = subprocess.run([py, str(FIRST), str(scn), "--json", "--max-s", "1500"], capture_output=True, text=True)
    line = [ln for ln in out.stdout.splitlines() if ln.startswith("{")]
    return json.loads(line[-1])["first_conflict"] if line else None


def _viz(scn: Path, work: Path) -> tuple[float | None, float | None]:
    y = work / (scn.stem + ".yaml")
    from_bluesky(scn, y, quiet=True, duration_s=1500)
    run_scenario(y, work / scn.stem, progress=False, echo=lambda _m: None, picture=False, record=None)
    rows = list(csv.DictReader(open(work / scn.stem / "alerts.csv")))
    pred = [float(r["start_s"]) for r in rows if r["kind"] == "predicted"]
    los = [float(r["start_s"]) for r in rows if r["kind"] == "los"]
    return (min(pred) if pred else None), (min(los) if los else None)


def main() -> int:
    p = argparse.ArgumentParser()
    p.add_argument("folder")
    p.add_argument("--bluesky-python", required=True)
    p.add_argument("--cap-kt", type=float, default=349.0)
    a = p.parse_args()
    work = Path(tempfile.mkdtemp())
    print("| case | ECHO | BlueSky, file speeds | viz-sim, file speeds | BlueSky, capped | viz-sim, capped | "
          "capped: viz-sim - BlueSky |")
    print("|---|---:|---:|---:|---:|---:|---:|")
    for k in range(1, 9):
        scn = Path(a.folder) / f"ASAS-0{k}.scn"
        capped = work / "capped" / scn.name
        capped.parent.mkdir(exist_ok=True)
        subprocess.run([sys.executable, str(FIRST), str(scn), "--cap-kt", f"{a.cap_kt:g}", "--write-scn",
                        str(capped)], check=True)
        # (the same normalisation without the cap: the file as both simulators can read it)
        plain = work / "plain" / scn.name
        plain.parent.mkdir(exist_ok=True)
        subprocess.run([sys.executable, str(FIRST), str(scn), "--cap-kt", "1e9", "--write-scn", str(plain)],
                       check=True)
        b_file, b_cap = _bluesky(a.bluesky_python, plain), _bluesky(a.bluesky_python, capped)
        (v_file, _), (v_cap, _) = _viz(plain, work / "vf"), _viz(capped, work / "vc")

        def s(x):
            return "none" if x is None else f"{x:g} s"
        bf, bc = (None if b is None else b["t_s"] for b in (b_file, b_cap))
        diff = "" if v_cap is None or bc is None else f"{v_cap - bc:+g} s"
        print(f"| ASAS-0{k} | {s(_echo_s(scn))} | {s(bf)} | {s(v_file)} | {s(bc)} | {s(v_cap)} | {diff} |",
              flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
