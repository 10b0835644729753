"""The compiled step kernel is the numpy reference stepper's twin: from the same state, one step of
each gives the same new state (1e-9 relative), for every scenario, both TAS models, a temperature
deviation, wind and the kinematic-only vertical model."""

from pathlib import Path

import numpy as np
import pytest

from viz_sim.performance.bada3 import load_bada_dir
from viz_sim.scenario.loader import load_scenario_text
from viz_sim.sim import commands
from viz_sim.sim.build import build
from viz_sim.sim.step import STATE_F, STATE_I, CompiledStep
from viz_sim.stepper import step

SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"
ANGLES = {"hdg_mag", "hdg_cmd", "hdg_true", "track_true", "lon"}
SMALL_ANGLES = {"bank", "bank_cmd"}  # compared absolutely (rad): they pass through zero
VARIANTS = {
    "as_written": "",
    "paper_hot_windy": "tas_model: paper\natmosphere: {dt_isa_k: 15}\n"
                       "wind: {direction_deg: 250, speed_kt: 40}\n",
    "cold": "atmosphere: {dt_isa_k: -12}\n",
    "kinematic": "vertical_model: kinematic\n",
}


@pytest.fixture(scope="module")
def bada():
    return load_bada_dir()


def differences(a, b):
    """Largest relative difference per state field (angles: absolute, in rad)."""
    out = {}
    for name in STATE_F + STATE_I:
        x = np.asarray(getattr(a, name), float)
        y = np.asarray(getattr(b, name), float)
        nan = np.isnan(x) & np.isnan(y)
        if name in ANGLES:
            d = np.abs((x - y + np.pi) % (2 * np.pi) - np.pi)
        elif name in SMALL_ANGLES:
            d = np.abs(x - y)
        else:
            d = np.abs(x - y) / (np.abs(x) + 1e-6)
        d = np.where(nan, 0.0, d)
        out[name] = float(np.max(d, initial=0.0)) if np.all(np.isfinite(d)) else np.inf
    return out


@pytest.mark.parametrize("variant", VARIANTS)
@pytest.mark.parametrize("name", ["arrivals", "crossing", "departures"])
def test_kernel_equals_reference_every_step(bada, name, variant):
    text = (SCENARIOS / f"{name}.yaml").read_text()
    text = VARIANTS[variant] + text
    scn = load_scenario_text(text, f"{name}-{variant}.yaml", bada)
    sim = build(scn, bada)
    fast = CompiledStep(sim.setup, sim.config)
    s = commands.apply(sim.state, sim.commands, -np.inf, 0.0)
    stride = 1 if name != "crossing" else 3
    worst = {}
    phases = set()
    for k in range(int(scn.duration_s)):
        ref = step(s, sim.setup, sim.config)
        if k % stride == 0:
            got = fast(s)
            for f, d in differences(ref, got).items():
                worst[f] = max(worst.get(f, 0.0), d)
        phases |= set(np.unique(ref.phase).tolist())
        s = commands.apply(ref, sim.commands, ref.t - sim.config.dt, ref.t)
    # bank_cmd ~ sqrt(heading error left after the step): near a capture that error is the
    # difference of two nearly equal numbers, so 1e-16 of round-off becomes ~1e-8 rad of command
    # (and of the roll rate, where the bank reaches its command within the step)
    tol = {"bank_cmd": 1e-7, "roll_rate": 1e-7}
    bad = {f: d for f, d in worst.items() if d > tol.get(f, 1e-9)}
    assert not bad, bad
    if name == "arrivals" and variant != "kinematic":
        assert {2, 3, 4} <= phases  # descent, approach and landing were all compared
    if name == "departures":
        assert {0, 1} <= phases


@pytest.mark.parametrize("tas_model", ["bada", "paper"])
def test_kernel_equals_reference_with_a_dt_isa_per_aircraft(bada, tas_model):
    """Monte Carlo replications each have their own dT_ISA: one value per aircraft, from -20 K to
    +20 K (the tropopause moves with it), in both steppers alike; and each aircraft flies as it
    would in a run of its own dT_ISA."""
    import dataclasses

    text = f"tas_model: {tas_model}\n" + (SCENARIOS / "departures.yaml").read_text()
    scn = load_scenario_text(text, "departures.yaml", bada)
    sim = build(scn, bada, n_reps=3)
    dti = np.repeat([-20.0, 0.0, 20.0], sim.n_per_rep)
    cfg = dataclasses.replace(sim.config, dt_isa=dti)
    from viz_sim.sim.build import initialise

    s = commands.apply(initialise(sim.state, sim.setup, cfg), sim.commands, -np.inf, 0.0)
    fast = CompiledStep(sim.setup, cfg)
    worst = {}
    for _ in range(900):
        ref = step(s, sim.setup, cfg)
        for f, d in differences(ref, fast(s)).items():
            worst[f] = max(worst.get(f, 0.0), d)
        s = commands.apply(ref, sim.commands, ref.t - cfg.dt, ref.t)
    tol = {"bank_cmd": 1e-7, "roll_rate": 1e-7}
    assert not {f: d for f, d in worst.items() if d > tol.get(f, 1e-9)}
    # replication 2 (+20 K) against a single run at dT_ISA = +20 K
    one = build(load_scenario_text("atmosphere: {dt_isa_k: 20}\n" + text, "d.yaml", bada), bada)
    s1 = commands.apply(one.state, one.commands, -np.inf, 0.0)
    step1 = CompiledStep(one.setup, one.config)
    for _ in range(900):
        s1 = commands.apply(step1(s1), one.commands, s1.t, s1.t + one.config.dt)
    n = sim.n_per_rep
    np.testing.assert_allclose(s.h[2 * n:], s1.h, rtol=1e-9)
    assert not np.allclose(s.h[:n], s1.h, rtol=1e-3)  # -20 K climbs differently
