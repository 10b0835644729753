"""The separation kernels compiled ahead in a second process (:mod:`viz_sim.sim.warm`): they must be
the very specialisations a run calls, or the run compiles them again and nothing was gained."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from viz_sim.sim import warm

ROOT = Path(__file__).resolve().parents[1]
MODULES = ("viz_sim.separation.search", "viz_sim.separation.pairlist", "viz_sim.separation.monitor",
           "viz_sim.separation.wake")
SIGNATURES = ("import importlib, sys; from numba.core.registry import CPUDispatcher; {fly}; "
              "mods = [importlib.import_module(m) for m in sys.argv[1:]]; "
              "print(sorted(f'{m.__name__}.{k}{s}' for m in mods for k, d in vars(m).items() "
              "if isinstance(d, CPUDispatcher) and d.__module__ == m.__name__ for s in d.signatures))")


def _signatures(fly: str, cache: Path | None = None) -> set[str]:
    """The separation kernels' specialisations that ``fly`` called, in a process of its own, with the
    tests' shared cache or ``cache`` (a kernel loaded from a cache lists its own, not those of the
    kernels it calls: so the warming process compiles afresh, and lists them all)."""
    env = {**os.environ, "VIZ_SIM_NO_WARM": "1", **({"NUMBA_CACHE_DIR": str(cache)} if cache else {})}
    out = subprocess.run([sys.executable, "-c", SIGNATURES.replace("{fly}", fly), *MODULES], env=env, cwd=ROOT,
                         capture_output=True, text=True, check=False)
    assert out.returncode == 0, out.stderr[-2000:]
    return set(eval(out.stdout.strip().splitlines()[-1]))  # noqa: S307 - our own printed list


@pytest.mark.skipif(os.environ.get("NUMBA_DISABLE_JIT") == "1", reason="nothing is compiled")
def test_the_warming_process_compiles_what_a_run_calls(tmp_path):
    # a real run with wake on final (arrivals.yaml: the arrival manager, wake infringements, commands
    # that replace the state), in a process of its own, then the synthetic encounter in another
    run = ("from viz_sim.scenario.loader import load_scenario_with_bada; from viz_sim.sim.build import build; "
           "from viz_sim.sim.loop import run; scn, bada = load_scenario_with_bada('scenarios/arrivals.yaml'); "
           "run(build(scn, bada))")
    flown = _signatures(run)
    warmed = _signatures("from viz_sim.sim.warm import main; main()", tmp_path / "fresh")
    assert any("_predicted_kernel" in s for s in flown) and any("_wake_of_state" in s for s in flown)
    assert flown <= warmed, sorted(flown - warmed)
    assert warm.cached(str(tmp_path / "fresh")) and not warm.cached(str(tmp_path / "none"))
