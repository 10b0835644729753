#!/usr/bin/env python
"""BlueSky's own first detected conflict of a ``.scn`` file, to hold ``viz-sim from-bluesky``'s
conversion against (issue 23: ``scenario/ASAS/ASAS-01..08``).

Run with a BlueSky installation (``bluesky-simulator`` 1.1.1; not a viz-sim dependency), one process
per file (BlueSky keeps global singletons), e.g.::

    $W/venv/bin/python tools/bluesky_first_conflict.py ASAS-01.scn --cap-kt 365 --json

The file's commands are stacked as BlueSky reads them (``IC``), resolution is switched off (so the
geometry is the file's), and the simulation steps at its DT until the state-based detection first
reports a conflict pair: its time, the pair, and the aircraft's CAS and TAS then are printed.
Numbers written with a bare trailing point (``0.``) are written ``0.0`` first: BlueSky 1.1.1 reads
``0.`` as no heading and does not create the aircraft. ``--cap-kt V`` replaces every CAS above V kt
in CRE and SPD lines by V (BlueSky flown at the speed viz-sim flies); ``--write-scn PATH`` writes the
file so changed and stops, the same input for ``viz-sim from-bluesky``. Settings:
``../shared/bluesky/settings_pygeo.cfg`` (BlueSky 1.1.1's compiled pair geometry returns
qdr[j,i] = qdr[i,j]; the pure-numpy one is right).
"""

import argparse
import json
import os
import re
import sys
import tempfile
from pathlib import Path

p = argparse.ArgumentParser()
p.add_argument("scn")
p.add_argument("--cap-kt", type=float, default=None)
p.add_argument("--max-s", type=float, default=3600.0)
p.add_argument("--dt", type=float, default=None, help="BlueSky's time step (default: the file's DT, else 0.05 s)")
p.add_argument("--json", action="store_true")
p.add_argument("--write-scn", default=None, metavar="PATH",
               help="Write the file as flown (speeds capped, numbers normalised) here and stop")
a = p.parse_args()

work = Path(os.environ.get("BLUESKY_WORK", tempfile.mkdtemp())) / "work"
work.mkdir(parents=True, exist_ok=True)
cfg = Path(__file__).resolve().parents[2] / "shared" / "bluesky" / "settings_pygeo.cfg"
if cfg.is_file() and not (work / "settings_pygeo.cfg").exists():
    (work / "settings_pygeo.cfg").write_text(cfg.read_text())

text = Path(a.scn).read_text(errors="replace")
if a.cap_kt is not None:
    lines = []
    for line in text.splitlines():
        body = line.split(">", 1)
        if len(body) == 2 and re.match(r"\s*(CRE|SPD)\b", body[1], re.I):
            words = re.split(r"[\s,]+", body[1].strip())
            k = 7 if words[0].upper() == "CRE" else 2  # (CRE acid,type,lat,lon,hdg,alt,SPD; SPD acid,SPD)
            try:
                if float(words[k]) > a.cap_kt:
                    words[k] = f"{a.cap_kt:g}"
            except (ValueError, IndexError):
                pass
            line = body[0] + ">" + " ".join(words)
        lines.append(line)
    text = "\n".join(lines) + "\n"
# BlueSky 1.1.1 cannot read a number written with a bare trailing point as a heading ("0." -> "."
# after its leading-zero strip: ASAS-01's CX520 is never created); written "0.0" it can
text = re.sub(r"(?<![\w.])(\d+)\.(?![\w.])", r"\1.0", text)
tmp = Path(tempfile.mkdtemp()) / Path(a.scn).name
tmp.write_text(text)
if a.write_scn:
    Path(a.write_scn).write_text(text)
    sys.exit(0)

import bluesky as bs  # noqa: E402
from bluesky.tools.aero import kts  # noqa: E402

bs.init(mode="sim", detached=True, workdir=str(work),
        configfile=str(work / "settings_pygeo.cfg") if (work / "settings_pygeo.cfg").exists() else None)
bs.stack.stack(f"IC {tmp}")
bs.sim.step()
bs.stack.stack("RESO OFF")
if a.dt is not None:
    bs.stack.stack(f"DT {a.dt}")
bs.sim.step()
cd = bs.traf.cd
first = None
while bs.sim.simt < a.max_s:
    bs.sim.step()
    if cd.confpairs_unique and first is None:
        pair = sorted(next(iter(cd.confpairs_unique)))
        first = {"t_s": round(float(bs.sim.simt), 3), "pair": pair,
                 "cas_kt": [round(float(bs.traf.cas[bs.traf.id2idx(c)] / kts), 2) for c in pair],
                 "tas_kt": [round(float(bs.traf.tas[bs.traf.id2idx(c)] / kts), 2) for c in pair],
                 "alt_ft": [round(float(bs.traf.alt[bs.traf.id2idx(c)] / 0.3048), 1) for c in pair],
                 "vs_fpm": [round(float(bs.traf.vs[bs.traf.id2idx(c)] / 0.3048 * 60.0), 1) for c in pair],
                 "dt_s": float(bs.sim.simdt)}
        break
res = {"file": Path(a.scn).name, "cap_kt": a.cap_kt, "first_conflict": first}
print(json.dumps(res) if a.json else res)
sys.exit(0 if first else 1)
