"""The compiled-code cache is keyed by the whole package source, so an edit to one physics function
can never leave a stale copy of it inside a cached caller."""

import os
import shutil
import subprocess
import sys
from pathlib import Path

from viz_sim import numba_cache


def test_any_source_edit_changes_the_key(tmp_path):
    root = tmp_path / "pkg"
    shutil.copytree(numba_cache.PACKAGE, root, ignore=shutil.ignore_patterns("__pycache__", "*.nb?"))
    k0 = numba_cache.source_key(root)
    assert k0 == numba_cache.source_key(root)  # deterministic
    drag = root / "performance" / "drag.py"
    drag.write_text(drag.read_text().replace("c0, c2 = co[i].cd0[config], co[i].cd2[config]",
                                             "c0, c2 = 1.1 * co[i].cd0[config], co[i].cd2[config]"))
    k1 = numba_cache.source_key(root)
    assert k1 != k0
    (root / "performance" / "drag.py").unlink()
    assert numba_cache.source_key(root) not in (k0, k1)


def _cache_dir_seen(env):
    code = "import os, viz_sim, numba; print(os.environ.get('NUMBA_CACHE_DIR')); print(numba.config.CACHE_DIR)"
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    return out.stdout.split()


def test_import_points_numba_at_the_source_folder(tmp_path):
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    env["VIZ_SIM_CACHE_DIR"] = str(tmp_path)
    seen_env, seen_numba = _cache_dir_seen(env)
    expected = str(tmp_path / "numba" / numba_cache.source_key())
    assert seen_env == expected and Path(seen_numba) == Path(expected)


def test_a_users_numba_cache_dir_is_left_alone(tmp_path):
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "mine")}
    assert _cache_dir_seen(env) == [str(tmp_path / "mine")] * 2


def test_an_array_wrappers_loop_compiles_once_not_once_a_process(tmp_path):
    # (the generated elementwise loops were compiled in every process: ~0.3 s each on every run)
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    env["VIZ_SIM_CACHE_DIR"] = str(tmp_path)
    code = ("import numpy as np; from viz_sim.physics import atmosphere as atm, jit; "
            "p = atm.pressure(np.array([0.0, 11000.0])); loop = jit._LOOPS[(atm.pressure_s, 1, 1)]; "
            "print(loop.stats.cache_hits.get(loop.signatures[0], 0), round(p[0]))")
    runs = [subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
            .stdout.split() for _ in range(2)]
    assert runs == [["0", "101325"], ["1", "101325"]]
    assert len(list((tmp_path / "numba" / numba_cache.source_key() / "loops").glob("loop_*.py"))) == 1


RACE = r"""
import threading
from viz_sim.physics import atmosphere as atm, jit
errors = []
for r in range(6):  # (each round a new loop module: a new text)
    barrier = threading.Barrier(8)
    def go():
        barrier.wait()
        try:
            jit._compiled_loop(atm.pressure_s, f"def loop(a0, o0):  # round {r}\n    for i in range(a0.size):\n"
                                               "        o0[i] = fn(a0[i])\n")
        except Exception as exc:
            errors.append(repr(exc))
    threads = [threading.Thread(target=go) for _ in range(8)]
    [t.start() for t in threads]
    [t.join() for t in threads]
print(len(errors), errors[:1])
"""


def test_threads_writing_one_generated_loop_at_once_all_get_it(tmp_path):
    """A Monte Carlo study builds a worker's draws in a thread while this process builds its own
    chunk: both may write the same generated loop module (each through its own temporary file)."""
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    env["VIZ_SIM_CACHE_DIR"] = str(tmp_path)
    out = subprocess.run([sys.executable, "-c", RACE], env=env, capture_output=True, text=True, check=True)
    assert out.stdout.split()[0] == "0", out.stdout
