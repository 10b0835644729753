"""The scalar physics is compiled without numba's reference counting (``viz_sim.physics.jit``:
``nrt=False`` unless a function makes an array): counted, every call of a function that is handed
arrays adds one to each array's count and takes it off again, atomic operations that cost a
declination more than its arithmetic (77-93 ns a call counted, 37 ns uncounted). Checked in the
compiled code itself (LLVM IR of a fresh compile in a subprocess, with an empty cache, since code
loaded from the cache has no IR)."""

import json
import os
import subprocess
import sys

from viz_sim.sim import step

# (BADA's vertical model of one aircraft, which reads the coefficient table, an array: counted, its
# compiled body held 12 counting calls and its array loop 43)
PROBE = r"""
import json, re
import numpy as np
from viz_sim.performance import bada3, vertical as v
from viz_sim.performance.codes import CLIMB
from viz_sim.performance.coefficients import GlobalValues, gather
fleet = bada3.load_bada_dir(bada3._packaged_bada_dir())
coef = gather([fleet.models[sorted(fleet.models)[0]]], GlobalValues.from_gpf(fleet.gpf))
v.vertical(coef, GlobalValues.from_gpf(fleet.gpf), CLIMB, 3000.0, 130.0, False, coef.mass_ref)
out = {}
for fn in (v.vertical_s, v._vertical_loop):
    ir = "".join(fn.inspect_llvm().values())
    # the calls in the function's own body (not in its Python and C wrappers)
    body = [m for m in re.split(r"\ndefine ", ir)
            if re.match(r"[^\n]*?@_ZN[\w$]*" + fn.__name__ + r"[\w$]*\(", m)]
    out[fn.__name__] = sum(len(re.findall(r"call void @NRT_(?:incref|decref)", b)) for b in body) if body else -1
print(json.dumps(out))
"""


def test_compiled_physics_counts_no_references(tmp_path):
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    env["VIZ_SIM_CACHE_DIR"] = str(tmp_path)  # (a fresh compile: cached code has no IR to read)
    p = subprocess.run([sys.executable, "-c", PROBE], env=env, capture_output=True, text=True, check=False)
    assert p.returncode == 0, p.stderr[-2000:]
    counts = json.loads(p.stdout.strip().splitlines()[-1])
    assert counts == {"vertical_s": 0, "_vertical_loop": 0}


def test_the_step_is_compiled_without_reference_counting():
    # (the per-aircraft functions; the parallel kernel over chunks keeps numba's runtime, which its
    # threads need, and counts once a chunk)
    for fn in (step.step_range, step.step_aircraft, step.vertical_s, step.scheduled_cas_s, step.route_track_s):
        assert fn.targetoptions["_nrt"] is False, fn.__name__
    assert step.initial_aircraft.targetoptions["_nrt"] is True  # (it makes the weather's node buffer)
