#!/usr/bin/env python
"""Convert a corpus of BlueSky scenarios (its repository's ``scenario/`` folder: not committed here)
with ``viz-sim from-bluesky`` and report how many convert, validate and fly, what stopped the
others (the first line of each error, grouped) and which commands were ignored across the corpus.

    python tools/bluesky_corpus.py PATH/TO/bluesky/scenario [--navdata DIR] [--fly-s 120] [--json OUT]

``convert``: the converter made a scenario text (a VizSimError here is an input it refuses, with
its file, line and field); ``validate``: the loader read it (with the BADA directory); ``fly``:
``viz-sim run`` flew it with separation monitoring, no recording, until ``--fly-s`` after its last
creation. Any other exception is a bug and is printed with its traceback.
"""

from __future__ import annotations

import argparse
import json
import re
import sys
import tempfile
import time
import traceback
from collections import Counter
from pathlib import Path

from viz_sim.errors import VizSimError
from viz_sim.jobs.bluesky import navdata_for
from viz_sim.jobs.run import run_scenario
from viz_sim.performance.bada3 import default_bada_dir, load_bada_dir
from viz_sim.scenario.from_bluesky import convert
from viz_sim.scenario.loader import load_scenario_text
from viz_sim.scenario.scn_file import read_scn


def main() -> int:
    p = argparse.ArgumentParser()
    p.add_argument("folder")
    p.add_argument("--navdata", default=None)
    p.add_argument("--fly-s", type=float, default=120.0)
    p.add_argument("--no-fly", action="store_true")
    p.add_argument("--max-flights", type=int, default=2000, help="do not fly files with more flights")
    p.add_argument("--json", default=None)
    p.add_argument("--keep-going", action="store_true")
    a = p.parse_args()
    bada = load_bada_dir(default_bada_dir())
    nav = navdata_for(a.navdata)
    files = sorted(f for f in Path(a.folder).rglob("*") if f.suffix.lower() == ".scn")
    stage = Counter()
    why = {"convert": Counter(), "validate": Counter(), "fly": Counter()}
    ignored, notes, skipped_types = Counter(), Counter(), Counter()
    bugs, per_file = [], []
    no_flight_cmds = Counter()
    flights = 0
    out = Path(tempfile.mkdtemp())
    t0 = time.perf_counter()
    for k, f in enumerate(files):
        rec = {"file": str(f.relative_to(a.folder)), "stage": "read"}
        per_file.append(rec)
        try:
            read = read_scn(f)
            text, rep = convert(read, bada, navdata=nav, echo=lambda _m: None,
                                keep_going=a.keep_going)
            rec["stage"] = "converted"
            stage["convert"] += 1
            ignored.update(rep["ignored"])
            notes.update(rep["notes"])
            skipped_types.update(rep["skipped_types"])
            rec["flights"] = rep["flights"]
            load_scenario_text(text, str(out / "s.yaml"), bada)
            rec["stage"] = "validated"
            stage["validate"] += 1
            if a.no_fly or rep["flights"] > a.max_flights:
                continue
            dur = rep["t_last_s"] + a.fly_s
            text = re.sub(r"(?m)^duration_s: .*$", f"duration_s: {dur:g}", text, count=1)
            path = out / f"{k}.yaml"
            path.write_text(text)
            run_scenario(path, out / f"r{k}", progress=False, echo=lambda _m: None, picture=False, record=None)
            rec["stage"] = "flown"
            stage["fly"] += 1
            flights += rep["flights"]
        except VizSimError as exc:
            if rec["stage"] == "read" and exc.field == "CRE" and "no flight to convert" in exc.message:
                rec["stage"] = "no flight"
                stage["no_flight"] += 1
                no_flight_cmds.update(_commands(f))
                continue
            nxt = {"read": "convert", "converted": "validate", "validated": "fly"}[rec["stage"]]
            msg = str(exc).splitlines()[0]
            rec["error"] = msg
            why[nxt][re.sub(r"^[^ ]*?:\d+: ", "", msg.replace(str(f), "FILE"))[:110]] += 1
        except Exception:  # noqa: BLE001 (a bug: reported whole)
            bugs.append((str(f), traceback.format_exc()))
            rec["error"] = "BUG"
        print(f"[{k + 1}/{len(files)}] {rec['file']}: {rec['stage']}"
              + (f" ({rec.get('error')})" if rec.get("error") else ""), file=sys.stderr, flush=True)
    n = len(files)
    report = {"files": n, "converted": stage["convert"], "validated": stage["validate"], "flown": stage["fly"],
              "flights_flown": flights, "no_flight": stage["no_flight"],
              "no_flight_commands": dict(no_flight_cmds.most_common()), "bugs": len(bugs),
              "wall_s": round(time.perf_counter() - t0, 1),
              "why_not": {k: dict(v.most_common()) for k, v in why.items()},
              "ignored": dict(ignored.most_common()), "notes": dict(notes.most_common()),
              "skipped_types": dict(skipped_types.most_common()), "per_file": per_file}
    print(f"{n} files: {stage['convert']} convert, {stage['validate']} validate, {stage['fly']} fly "
          f"({flights} flights), {stage['no_flight']} create no flight, {len(bugs)} bugs, in {report['wall_s']} s")
    print("  the files that create no flight use: " + ", ".join(f"{k} x{v}" for k, v in no_flight_cmds.most_common(15)))
    for k, v in why.items():
        for msg, c in v.most_common(12):
            print(f"  not {k}: {c} x {msg}")
    print("ignored: " + ", ".join(f"{k} x{v}" for k, v in ignored.most_common(40)))
    print("skipped types: " + ", ".join(f"{k} x{v}" for k, v in skipped_types.most_common(20)))
    for k, v in notes.most_common():
        print(f"  note: {k} (x{v})")
    for f, tb in bugs[:10]:
        print(f"BUG in {f}:\n{tb}")
    if a.json:
        Path(a.json).write_text(json.dumps(report, indent=1))
    return 1 if bugs else 0


def _commands(f: Path) -> set[str]:
    """The commands a file uses (once each), for the files that create no flight."""
    from viz_sim.scenario.scn_file import split_args

    out = set()
    for ln in read_scn(f).lines:
        w = split_args(ln.text)
        if w:
            out.add(w[0].upper() if not w[0].startswith("%") else f"{w[0]} {w[1].upper() if len(w) > 1 else ''}")
    return out


if __name__ == "__main__":
    sys.exit(main())
