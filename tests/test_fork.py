"""Workers forked from the caller (viz_sim.jobs.processes, where numba's threads have not started)
and the kernels' one-core twins they fly (viz_sim.physics.jit.one_core): a forked worker holds what
the caller had loaded; numba's threads stay unstarted; a study flies the same on forked or spawned
workers as on one process; a forked worker's death is reported; the twins compute what the parallel
kernels do. Each study runs in a fresh interpreter: this one may have started numba's threads."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np
import pytest

from viz_sim.jobs.processes import can_fork
from viz_sim.physics.jit import on_one_core, one_core
from viz_sim.separation import search

pytestmark = pytest.mark.skipif(sys.platform != "linux", reason="workers are forked on Linux only")

# a worker's answer: whether it holds the study module (the caller imported it), its parent, itself
PROBE = ("__import__('time').sleep(0.3) or ('viz_sim.jobs.study' in __import__('sys').modules, "
         "__import__('os').getppid(), __import__('os').getpid())")

SHARE = f"""
import json, os, sys
import viz_sim.jobs.study  # (a forked worker holds it; a spawned one, running a builtin, does not)
from numba.np.ufunc import parallel
from viz_sim.jobs.processes import can_fork, run_shared
fork = can_fork()
got = run_shared(eval, [(k, ({PROBE!r},)) for k in range(6)], 2)
print(json.dumps({{"fork": fork, "me": os.getpid(), "got": list(got.values()),
                  "threads_started": parallel._is_initialized}}))
"""


def fresh(code: str, **env) -> str:
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=600,
                       env={**os.environ, **env})
    assert p.returncode == 0, p.stderr[-2000:]
    return p.stdout.strip().splitlines()[-1]


@pytest.mark.parametrize("how", ["fork", "spawn"])
def test_forked_workers_hold_what_the_caller_loaded(how):
    out = json.loads(fresh(SHARE, VIZ_SIM_WORKERS=how))
    assert out["fork"] is (how == "fork")
    theirs = [v for v in out["got"] if v[2] != out["me"]]
    assert theirs and all(ppid == out["me"] for _held, ppid, _pid in theirs)
    assert all(held is (how == "fork") for held, _ppid, _pid in theirs)
    assert out["threads_started"] is (how == "spawn")  # (forking: this process never started them)


STUDY = """
import json, sys
import pandas as pd
from viz_sim.jobs.bench import ARRIVALS
from viz_sim.jobs.study import run_study
s = run_study(ARRIVALS, 6, progress=False, processes=int(sys.argv[1]))
runs = pd.DataFrame(s.rows).drop(columns=["mix"], errors="ignore").sort_values("replication")
print(json.dumps({"runs": runs.to_json(), "events": pd.DataFrame(s.events).to_json()}))
"""


def test_a_study_flies_the_same_forked_spawned_and_alone():
    def study(processes, how):
        p = subprocess.run([sys.executable, "-c", STUDY, str(processes)], capture_output=True, text=True,
                           timeout=900, env={**os.environ, "VIZ_SIM_WORKERS": how})
        assert p.returncode == 0, p.stderr[-2000:]
        return p.stdout.strip().splitlines()[-1]

    alone = study(1, "fork")
    assert study(2, "fork") == alone
    assert study(2, "spawn") == alone


def test_a_forked_worker_that_dies_is_reported():
    code = """
import os
from viz_sim.errors import VizSimError
from viz_sim.jobs.processes import can_fork, run_shared
assert can_fork()
me = os.getpid()
expr = "__import__('time').sleep(0.3) or (__import__('os')._exit(3) if __import__('os').getpid() != {me} else {k})"
try:
    run_shared(eval, [(k, (expr.format(me=me, k=k),)) for k in range(6)], 2)
except VizSimError as exc:
    print(exc.message)
"""
    line = fresh(code)
    assert "tasks were not flown: the worker process ended (EOFError, exit code" in line


def test_one_core_twins_find_what_the_parallel_kernels_find():
    rng = np.random.default_rng(7)
    n = 3000  # (enough for several spans)
    x, y, z = (rng.uniform(0, 2e5, n) for _ in range(3))
    vx, vy, vz = (rng.normal(0, 200, n) for _ in range(3))
    h, vv = rng.uniform(0, 3000, n), rng.normal(0, 10, n)
    rep, active = np.zeros(n, np.int64), np.ones(n, bool)
    ref_l = search.losses(x, y, z, h, rep, active, 9260.0, 300.0)
    ref_p = search.predicted(x, y, z, vx, vy, vz, h, vv, rep, active, 9260.0, 300.0, 120.0)
    assert ref_l[0].size > 100 and ref_p[0].size > 100  # (both searches find pairs to compare)
    assert not on_one_core()
    with one_core():
        assert on_one_core()
        one_l = search.losses(x, y, z, h, rep, active, 9260.0, 300.0)
        one_p = search.predicted(x, y, z, vx, vy, vz, h, vv, rep, active, 9260.0, 300.0, 120.0)
    assert not on_one_core()
    for a, b in zip(ref_l + ref_p, one_l + one_p, strict=True):
        np.testing.assert_array_equal(a, b)


def test_can_fork_is_refused_when_asked_to_spawn(monkeypatch):
    monkeypatch.setenv("VIZ_SIM_WORKERS", "spawn")
    assert not can_fork()
