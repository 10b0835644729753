"""Tasks shared between this process and worker processes (viz_sim.jobs.processes): every task's
result once, whoever flew it; a worker's failure named; one process alone when asked."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

from viz_sim.errors import VizSimError
from viz_sim.jobs.processes import run_shared

# (eval: a builtin, so a worker can unpickle it without this test module on its path)
SLOW_PID = "__import__('time').sleep({s}) or (__import__('os').getpid(), {k} * {k})"


def test_every_task_once_and_some_in_a_worker():
    tasks = [(k, (SLOW_PID.format(s=0.4, k=k),)) for k in range(10)]
    seen = []
    got = run_shared(eval, tasks, 2, done=seen.append)
    assert sorted(got) == list(range(10)) and sorted(seen) == list(range(10))
    assert all(got[k][1] == k * k for k in range(10))
    pids = {pid for pid, _ in got.values()}
    assert os.getpid() in pids and len(pids) == 2  # (this process and one worker shared them)


def test_one_process_flies_all_here():
    got = run_shared(eval, [(k, (SLOW_PID.format(s=0, k=k),)) for k in range(4)], 1)
    assert {pid for pid, _ in got.values()} == {os.getpid()}


def test_a_failure_in_a_worker_is_named():
    me = os.getpid()
    expr = "__import__('time').sleep(0.4) or (1 / 0 if __import__('os').getpid() != {me} else {k})"
    with pytest.raises(VizSimError, match=r"task [0-9] failed in a worker process: ZeroDivisionError"):
        run_shared(eval, [(k, (expr.format(me=me, k=k),)) for k in range(6)], 2)


def test_a_failure_here_raises_as_it_would_alone():
    with pytest.raises(ZeroDivisionError):
        run_shared(eval, [(0, ("1 / 0",)), (1, ("1",))], 1)
    # (shared with a worker: a task this process flies fails as it would alone, and the workers stop)
    me = os.getpid()
    expr = "__import__('time').sleep(0.4) or (1 / 0 if __import__('os').getpid() == {me} else {k})"
    with pytest.raises(ZeroDivisionError):
        run_shared(eval, [(k, (expr.format(me=me, k=k),)) for k in range(6)], 2)


def test_here_flies_this_process_s_tasks_and_fn_the_workers():
    """``here`` replaces ``fn`` in this process only (what it holds already is not pickled)."""
    tasks = [(k, (SLOW_PID.format(s=0.4, k=k),)) for k in range(8)]
    got = run_shared(eval, tasks, 2, here=lambda expr: ("here", eval(expr)))
    mine = [v for v in got.values() if v[0] == "here"]
    theirs = [v for v in got.values() if v[0] != "here"]
    assert mine and theirs and all(pid == os.getpid() for _h, (pid, _sq) in mine)
    assert all(pid != os.getpid() for pid, _sq in theirs)


@pytest.mark.skipif(not hasattr(os, "sched_setaffinity"), reason="no CPU affinity on this OS")
def test_usable_cores_are_the_affinity_not_the_machine():
    """A process pinned to one core counts one, whatever os.cpu_count() says."""
    code = ("import os; os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]}); "
            "from viz_sim.jobs.processes import usable_cores; print(usable_cores())")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "1"


def test_prepare_makes_the_arguments_a_worker_is_sent():
    """``prepare`` runs here for the workers' tasks only; this process flies ``args`` as they are."""
    tasks = [(k, (SLOW_PID.format(s=0.4, k=k),)) for k in range(8)]
    got = run_shared(eval, tasks, 2, prepare=lambda args: (args[0].replace(" * ", " * -"),))
    mine = {k: v for k, v in got.items() if v[0] == os.getpid()}
    theirs = {k: v for k, v in got.items() if v[0] != os.getpid()}
    assert mine and theirs
    assert all(sq == k * k for k, (_p, sq) in mine.items())
    assert all(sq == -k * k for k, (_p, sq) in theirs.items())


def test_a_failing_prepare_is_named():
    def bad(args):
        raise KeyError("no draws")
    with pytest.raises(VizSimError, match=r"task [0-9] failed in a worker process: KeyError: 'no draws'"):
        run_shared(eval, [(k, (SLOW_PID.format(s=0.4, k=k),)) for k in range(6)], 2, prepare=bad)


def test_a_worker_answers_every_task_then_leaves_cleanly():
    """Its replies are all there, and it exits with 0 when its input closes (it leaves by os._exit,
    skipping the interpreter's teardown, see _serve: nothing it wrote may be lost by that)."""
    import pickle

    p = subprocess.Popen([sys.executable, "-m", "viz_sim.jobs.processes"], stdin=subprocess.PIPE,
                         stdout=subprocess.PIPE)
    for k in range(3):
        pickle.dump((eval, (f"{k} * {k}",)), p.stdin)
    p.stdin.close()
    replies = [pickle.load(p.stdout) for _ in range(3)]
    assert replies == [(True, 0), (True, 1), (True, 4)]
    assert p.stdout.read() == b"" and p.wait(timeout=60) == 0
