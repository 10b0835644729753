"""Independent tasks shared between this process and worker processes on this machine, one numba
thread each.

A Monte Carlo chunk of a small fleet steps a few thousand aircraft slots: numba's threads barely
shorten its kernel, and its per-step Python (the separation monitor, the tallies) runs on one core
whatever the thread count. Two processes of one thread each fly two chunks in about the time two
threads fly one. So :func:`run_shared` flies tasks in this process (on one thread meanwhile) and in
``n - 1`` worker processes: this process starts on the first task at once, and whoever is free
takes the next task, so the load evens out. What is cheap here and slow to start there is made
here (``prepare``: a Monte Carlo chunk's draws, which would have a worker import scipy's
distributions first).

A task is ``(key, args)`` for one module-level function ``fn(*args)``; results must not depend on
who flew them (the study's replications draw from their own streams). On Linux, while numba's
OpenMP threads have not started in this process, the workers are forked from it
(:func:`can_fork`, :class:`_Forked`): they start at once with everything it imported and compiled,
and both fly on one core without numba's threads (:func:`viz_sim.physics.jit.one_core`: the
parallel kernels' one-core twins), so the threads never start here. Timed in a 1,000-replication
study, a spawned worker's first chunk came back 0.7-1.7 s after this process's (0.44 s of
imports, then numba's first-use imports and the cached kernels). Elsewhere, or once the threads
have started (numba ends a child forked after that), or with ``VIZ_SIM_WORKERS=spawn``, a worker is
``python -m viz_sim.jobs.processes`` talking pickles over its stdin and stdout, not a
``multiprocessing`` child: those import the caller's main module again, which runs a script without
a ``__main__`` guard twice.
"""

from __future__ import annotations

import contextlib
import os
import pickle
import signal
import subprocess
import sys
import threading
from collections import deque

from viz_sim.errors import VizSimError
from viz_sim.physics.jit import one_core


def usable_cores() -> int:
    """The cores this process may run on (its affinity where the OS tells it)."""
    try:
        return max(len(os.sched_getaffinity(0)), 1)
    except AttributeError:  # (macOS, Windows)
        return max(os.cpu_count() or 1, 1)


class _Worker:
    """One worker process and the thread here that feeds it tasks from the shared queue."""

    def __init__(self, fn, todo: deque, lock, results: dict, failures: list, done, prepare=None, proc=None):
        """``proc``: the worker process (:class:`_Forked`), or None: a new spawned one."""
        if proc is None:
            env = {**os.environ, "NUMBA_NUM_THREADS": "1", "OMP_NUM_THREADS": "1"}
            proc = subprocess.Popen([sys.executable, "-m", "viz_sim.jobs.processes"], env=env,
                                    stdin=subprocess.PIPE, stdout=subprocess.PIPE)
        self.proc = proc
        self.fn, self.todo, self.lock = fn, todo, lock
        self.results, self.failures, self.done = results, failures, done
        self.prepare = prepare
        self.thread = threading.Thread(target=self._feed, daemon=True)
        self.thread.start()

    def _feed(self) -> None:
        try:
            while True:
                with self.lock:
                    if not self.todo or self.failures:
                        break
                    key, args = self.todo.popleft()
                if self.prepare is not None:
                    try:
                        args = self.prepare(args)
                    except Exception as exc:  # noqa: BLE001 (reported as the task's failure)
                        with self.lock:
                            self.failures.append((key, f"{type(exc).__name__}: {exc}"))
                        break
                pickle.dump((self.fn, args), self.proc.stdin, pickle.HIGHEST_PROTOCOL)
                self.proc.stdin.flush()
                ok, out = pickle.load(self.proc.stdout)
                with self.lock:
                    if ok:
                        self.results[key] = out
                        self.done.append(key)
                    else:
                        self.failures.append((key, out))
        except (OSError, EOFError, pickle.UnpicklingError) as exc:  # (the worker died)
            with self.lock:
                self.failures.append((None, f"the worker process ended ({type(exc).__name__}, exit code "
                                            f"{self.proc.poll()})"))
        finally:
            try:
                self.proc.stdin.close()
            except OSError:
                pass

    def stop(self, kill: bool) -> None:
        if kill and self.proc.poll() is None:
            self.proc.kill()
        self.thread.join()
        self.proc.wait()
        self.proc.stdout.close()


def can_fork() -> bool:
    """Whether workers may be forked from this process: on Linux (macOS's fork is unsafe with its
    system libraries), unless ``VIZ_SIM_WORKERS=spawn``, and while numba's OpenMP threads have not
    started here (numba ends a child forked after they have)."""
    if sys.platform != "linux" or os.environ.get("VIZ_SIM_WORKERS", "").lower() == "spawn":
        return False
    from numba.np.ufunc import parallel

    return not getattr(parallel, "_is_initialized", True)  # (unknown to a later numba: spawn)


class _Forked:
    """A worker forked from this process, with the interface :class:`_Worker` uses of a spawned
    one's ``Popen`` (``stdin``, ``stdout``, ``poll``, ``kill``, ``wait``): pipes for its tasks and
    replies. It starts with everything this process has imported and compiled (a spawned worker
    spent 0.9-1.5 s importing viz-sim and loading the compiled kernels: 0.44 s of imports, then
    0.5-1.1 s more in its first chunk), and flies on one core as
    this process does meanwhile (:func:`viz_sim.physics.jit.one_core`). ``inherited``: file
    descriptors of the workers forked before it, which it closes (else a worker would hold another's
    task pipe open and that one would never see the end of its tasks)."""

    def __init__(self, inherited=()):
        task_r, task_w = os.pipe()
        reply_r, reply_w = os.pipe()
        sys.stdout.flush()  # (else the child inherits what is buffered, and could write it again)
        sys.stderr.flush()
        pid = os.fork()
        if pid == 0:  # the worker: serve, then leave without this process's exit handlers
            code = 1
            try:
                for fd in (task_w, reply_r, *inherited):
                    os.close(fd)
                _answer(os.fdopen(task_r, "rb"), os.fdopen(reply_w, "wb"))
                code = 0
            except BaseException:  # noqa: BLE001 (nothing may return into the caller's code from here)
                pass
            finally:
                sys.stdout.flush()
                sys.stderr.flush()
                os._exit(code)
        os.close(task_r)
        os.close(reply_w)
        self.pid = pid
        self.stdin = os.fdopen(task_w, "wb")
        self.stdout = os.fdopen(reply_r, "rb")
        self._code = None

    def fds(self) -> tuple:
        return self.stdin.fileno(), self.stdout.fileno()

    def poll(self):
        if self._code is None:
            pid, status = os.waitpid(self.pid, os.WNOHANG)
            if pid:
                self._code = os.waitstatus_to_exitcode(status)
        return self._code

    def kill(self) -> None:
        try:
            os.kill(self.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass

    def wait(self):
        if self._code is None:
            self._code = os.waitstatus_to_exitcode(os.waitpid(self.pid, 0)[1])
        return self._code


def run_shared(fn, tasks, n: int, done=None, label=None, workers_after_first: bool = False, here=None,
               prepare=None) -> dict:
    """``{key: fn(*args)}`` for the ``(key, args)`` of ``tasks``, flown by this process and up to
    ``n - 1`` worker processes (none when ``n <= 1`` or there is one task: this process alone, with
    all its threads). ``done(key)`` is called in this process as each result arrives (a progress bar;
    a worker's result is counted when this process is between two tasks or waiting). A task that
    fails in a worker stops the run with a :class:`VizSimError` naming it (``label(key)``, default
    ``task KEY``); one that fails here raises as it would alone. ``workers_after_first``: start the
    workers once this process has flown its first task (numba's cache is cold: this process compiles
    and caches the kernels alone, and the workers then load them instead of compiling them too).
    ``here``: what this process calls instead of ``fn`` (the same result from what it holds already,
    e.g. a weather grid read once; never pickled); None: ``fn``. ``prepare(args)``: the arguments a
    worker is sent for a task instead of ``args`` (made in this process as it is sent, by the thread
    that feeds the worker; the same result), e.g. with what is cheap here and slow to start there."""
    here = fn if here is None else here
    tasks = list(tasks)
    n = min(int(n), len(tasks))
    results: dict = {}
    if n <= 1:
        for key, args in tasks:
            results[key] = here(*args)
            if done is not None:
                done(key)
        return results
    import numba

    label = label or (lambda key: f"task {key}")
    todo, lock, failures, arrived = deque(tasks), threading.Lock(), [], []
    workers: list = []

    fork = can_fork()

    def start() -> None:
        procs: list = [None] * (n - 1)
        if fork:  # (all forked before any feeding thread starts: a child must not inherit a held lock)
            for k in range(n - 1):
                procs[k] = _Forked([fd for p in procs[:k] for fd in p.fds()])
        workers.extend(_Worker(fn, todo, lock, results, failures, arrived, prepare, proc) for proc in procs)

    def one_thread() -> None:  # (forking: this process flies on one core without starting numba's threads)
        if not fork:
            numba.set_num_threads(1)

    def report() -> None:
        with lock:
            keys = arrived[:]
            arrived.clear()
        for key in keys:
            if done is not None:
                done(key)
        if failures:
            key, why = failures[0]
            raise VizSimError(f"{label(key)} failed in a worker process: {why}" if key is not None else
                              f"{len(tasks) - len(results)} of {len(tasks)} tasks were not flown: {why}",
                              field="processes")

    finished = False
    # (numba.get_num_threads starts the threads: not asked when forking, whose kernels are one_core's)
    threads = None if fork else numba.get_num_threads()
    cores = contextlib.ExitStack()
    try:
        if fork:
            cores.enter_context(one_core())
        if not workers_after_first:
            start()
            one_thread()
        while True:
            with lock:
                if not todo:
                    break
                key, args = todo.popleft()
            out = here(*args)
            with lock:
                results[key] = out
            if done is not None:
                done(key)
            if not workers and todo:
                start()
                one_thread()
            report()
        for w in workers:  # (this process is done: wait for the workers' last tasks)
            while w.thread.is_alive():
                w.thread.join(0.2)
                report()
        report()
        finished = True
    finally:
        if threads is not None:
            numba.set_num_threads(threads)
        for w in workers:
            w.stop(kill=not finished)
        cores.close()
    return results


def _serve() -> None:
    """A worker: ``(fn, args)`` pickles in on stdin, ``(ok, result or reason)`` pickles out on stdout
    (print output goes to stderr, so it cannot corrupt the stream), until stdin closes. Then it
    leaves at once: the interpreter's teardown (numba's and LLVM's among it) took 0.45-0.53 s,
    which the caller, waiting for its workers, spent idle at the end of every study."""
    inp = sys.stdin.buffer
    out = os.fdopen(os.dup(sys.stdout.fileno()), "wb")
    os.dup2(sys.stderr.fileno(), sys.stdout.fileno())
    if _answer(inp, out):
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(0)  # (every reply is flushed; nothing else is left to write)


def _answer(inp, out) -> bool:
    """A worker's loop: ``(fn, args)`` pickles from ``inp``, ``(ok, result or reason)`` pickles to
    ``out``; True when ``inp`` ends, False on Ctrl-C (it reaches the whole process group: the caller
    stops too)."""
    while True:
        try:
            fn, args = pickle.load(inp)
        except EOFError:
            return True
        try:
            reply = (True, fn(*args))
        except KeyboardInterrupt:
            return False
        except Exception as exc:  # noqa: BLE001 (handed to the caller, which reports it)
            reply = (False, f"{type(exc).__name__}: {exc}")
        pickle.dump(reply, out, pickle.HIGHEST_PROTOCOL)
        out.flush()


if __name__ == "__main__":
    _serve()


__all__ = ["can_fork", "run_shared", "usable_cores"]
