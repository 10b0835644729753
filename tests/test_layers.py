"""The package's layers, read from its imports (at module level and inside functions alike): no
import cycle, no job importing another job, click in cli.py only, the recording sink not driving the
run loop."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "viz_sim"
#: modules of viz_sim/jobs/ that are not jobs but what the jobs share
SHARED_JOB_MODULES = {"viz_sim.jobs.common", "viz_sim.jobs.processes", "viz_sim.jobs.study"}


def _modules() -> dict[str, Path]:
    out = {}
    for path in PACKAGE.rglob("*.py"):
        parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        out[name] = path
    return out


def _imports(name: str, path: Path) -> set[str]:
    """Every module named by an import statement anywhere in the file (absolute names)."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            found.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                up = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join(up + ([base] if base else []))
            found.add(base)
            found.update(f"{base}.{a.name}" for a in node.names)
    return found


@pytest.fixture(scope="module")
def graph() -> dict[str, set[str]]:
    mods = _modules()
    return {m: {t for t in _imports(m, p) if t != m} for m, p in mods.items()}


def _internal(graph, m):
    return {t for t in graph[m] if t in graph}


def test_no_import_cycle(graph):
    state: dict[str, int] = {}  # 1: on the current path, 2: done
    stack: list[str] = []

    def visit(m):
        state[m] = 1
        stack.append(m)
        for t in sorted(_internal(graph, m)):
            if state.get(t) == 1:
                cycle = stack[stack.index(t):] + [t]
                pytest.fail("import cycle: " + " -> ".join(cycle))
            if t not in state:
                visit(t)
        stack.pop()
        state[m] = 2

    for m in sorted(graph):
        if m not in state:
            visit(m)


def test_no_job_imports_another_job(graph):
    jobs = {m for m in graph if m.startswith("viz_sim.jobs.") and m not in SHARED_JOB_MODULES}
    assert {"viz_sim.jobs.run", "viz_sim.jobs.compare", "viz_sim.jobs.montecarlo", "viz_sim.jobs.bench"} <= jobs
    for m in sorted(graph):
        if m.startswith("viz_sim.jobs."):
            other = sorted(_internal(graph, m) & (jobs - {m}))
            assert not other, f"{m} imports the job(s) {other}"


def test_click_only_in_cli(graph):
    users = sorted(m for m, targets in graph.items() if any(t == "click" or t.startswith("click.") for t in targets))
    assert users == ["viz_sim.cli"]


def test_lower_layers_do_not_import_upper_ones(graph):
    upper = {"viz_sim.scenario": ("viz_sim.io", "viz_sim.jobs", "viz_sim.cli", "viz_sim.sim", "viz_sim.separation"),
             "viz_sim.separation": ("viz_sim.io", "viz_sim.jobs", "viz_sim.cli", "viz_sim.scenario", "viz_sim.sim"),
             "viz_sim.io": ("viz_sim.jobs", "viz_sim.cli", "viz_sim.sim.loop"),  # (observers do not drive the loop)
             # airport rules as data: their reader is base-level (units, errors), below the simulation
             "viz_sim.airport": ("viz_sim.io", "viz_sim.jobs", "viz_sim.cli", "viz_sim.sim", "viz_sim.scenario",
                                 "viz_sim.separation", "viz_sim.performance", "viz_sim.physics")}
    for layer, banned in upper.items():
        for m in sorted(graph):
            if m == layer or m.startswith(layer + "."):
                bad = sorted(t for t in _internal(graph, m) if any(t == b or t.startswith(b + ".") for b in banned))
                assert not bad, f"{m} imports {bad}"
