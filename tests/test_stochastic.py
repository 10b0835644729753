"""Stochastic inputs: Johnson SB (Eq. A-1, Table 1) and the other families, truncation, reading
(through the scenario loader, the one YAML reader), streams."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
import yaml
from scipy import stats

from viz_sim.errors import VizSimError
from viz_sim.scenario.loader import load_scenario_text
from viz_sim.scenario.stochastic import (
    FAMILIES,
    PRESETS,
    TABLE1_DATA_RANGE,
    UNITS,
    Dist,
    StochasticSpec,
    spawn_streams,
    stream,
)

FILE = "mc.yaml"
SCENARIO = """\
name: t
start: 2026-06-01T12:00:00Z
duration_s: 60
origin: {lat_deg: 50.0, lon_deg: 8.0}
flights:
  - {callsign: A1, type: A320, phase: cruise, position: {lat_deg: 50, lon_deg: 8, alt_ft: 30000},
     heading_mag_deg: 90, ias_kt: 250}
"""
BLOCK_LINE = SCENARIO.count("\n") + 1  # the line of the one-line stochastic block below


def quantity_for(node, unit: str | None) -> str:
    """A quantity of the block written in ``unit`` (None: a preset's own unit, else no unit)."""
    if unit is None:
        preset = node.get("preset") if isinstance(node, dict) else None
        unit = PRESETS[preset].unit if preset in PRESETS else ""
    return next(q for q, u in UNITS.items() if u == unit and q != "dt_isa_k")


def block_text(node, quantity: str) -> str:
    """The scenario with ``stochastic: {quantity: node}`` on its last line (``node`` as YAML would hold it)."""
    flow = yaml.safe_dump({quantity: node}, default_flow_style=True, width=10**9).strip()
    return SCENARIO + f"stochastic: {flow}\n"


def parse_dist(node, where: str = "t", unit: str | None = None) -> Dist:
    """The distribution the scenario loader reads from ``node`` written as a quantity of the
    ``stochastic`` block in ``unit`` (``where``: only for the caller's reading)."""
    q = quantity_for(node, unit)
    return load_scenario_text(block_text(node, q), FILE).stochastic.base[q]

N = 200_000
Z = 4.5  # tolerance in standard errors (false-failure odds ~1e-5 per check; and the seeds are fixed anyway)

# Table 1 of the paper: (gamma, delta, lambda, epsilon)
TABLE1 = {
    "paper_climb_vv": (2.592, 2.185, 4526.482, 1400.0),
    "paper_takeoff_av": (0.225, 0.927, 394.848, 88.072),
}


def eq_a1(x, gamma, delta, lam, eps):
    """The paper's Eq. A-1, written out independently of scipy (0 outside eps < x < eps + lambda)."""
    x = np.asarray(x, dtype=float)
    inside = (x > eps) & (x < eps + lam)
    xi = np.where(inside, x, eps + lam / 2)
    f = (
        delta
        * lam
        / ((xi - eps) * (lam - xi + eps) * math.sqrt(2 * math.pi))
        * np.exp(-0.5 * (gamma + delta * np.log((xi - eps) / (lam - xi + eps))) ** 2)
    )
    return np.where(inside, f, 0.0)


def truncated_moments_by_integration(pdf, lo, hi, n=400_001):
    """Mean and variance of ``pdf`` restricted to [lo, hi], by the trapezoidal rule on a fine grid."""
    x = np.linspace(lo, hi, n)
    f = pdf(x)
    m0 = np.trapezoid(f, x)
    m = np.trapezoid(x * f, x) / m0
    return m, np.trapezoid((x - m) ** 2 * f, x) / m0


def assert_sample_moments(x, mean, var, kurt_excess=None):
    """Sample mean and variance within Z standard errors of the stated moments."""
    n = x.size
    assert abs(x.mean() - mean) < Z * math.sqrt(var / n), (x.mean(), mean)
    if kurt_excess is not None:  # SE of the sample variance: sqrt((mu4 - sigma^4) / n)
        se_var = math.sqrt((kurt_excess + 2.0) * var * var / n)
        assert abs(x.var(ddof=1) - var) < Z * se_var, (x.var(ddof=1), var)


# ---------------------------------------------------------------- Johnson SB (Eq. A-1, Table 1)


@pytest.mark.parametrize("name", sorted(TABLE1))
def test_johnson_sb_draws_match_scipy_moments(name):
    g, d, lam, eps = TABLE1[name]
    ref = stats.johnsonsb(a=g, b=d, loc=eps, scale=lam)
    m, v, k = (float(s) for s in ref.stats(moments="mvk"))
    dist = parse_dist({"dist": "johnson_sb", "gamma": g, "delta": d, "lambda": lam, "epsilon": eps}, "t")
    assert dist == dataclasses.replace(PRESETS[name], unit="")
    assert dist.mean() == pytest.approx(m, rel=1e-12) and dist.var() == pytest.approx(v, rel=1e-12)
    x = dist.sample(np.random.default_rng(20080101), N)
    assert x.shape == (N,) and x.dtype == np.float64
    assert np.all((x > eps) & (x < eps + lam))
    assert_sample_moments(x, m, v, k)


def test_climb_vv_preset_mean_is_2501_ft_per_min():
    vv = parse_dist({"preset": "paper_climb_vv"}, "vv")
    assert vv.unit == "ft/min" and not vv.bounded
    assert vv.mean() == pytest.approx(2501.5, abs=0.05)
    x = vv.sample(stream(66430, 0), N)
    se = math.sqrt(vv.var() / N)  # 0.83 ft/min
    assert abs(x.mean() - 2501.0) < 0.5 + Z * se


@pytest.mark.parametrize("name", sorted(TABLE1))
def test_preset_pdf_is_eq_a1(name):
    g, d, lam, eps = TABLE1[name]
    f = PRESETS[name].frozen()
    xs = np.array([eps + 0.01 * lam, eps + 0.2 * lam, eps + 0.37 * lam, eps + 0.5 * lam, eps + 0.8 * lam])
    xs = np.concatenate([xs, TABLE1_DATA_RANGE[name]])
    np.testing.assert_allclose(f.pdf(xs), eq_a1(xs, g, d, lam, eps), rtol=1e-12)
    assert f.pdf(eps - 1.0) == 0.0 and f.pdf(eps + lam + 1.0) == 0.0


def test_presets_are_table_1():
    for name, (g, d, lam, eps) in TABLE1.items():
        assert dict(PRESETS[name].params) == {"gamma": g, "delta": d, "lambda": lam, "epsilon": eps}
        assert PRESETS[name].family == "johnson_sb" and not PRESETS[name].bounded
    assert PRESETS["paper_takeoff_av"].unit == "ft/min/s"
    assert PRESETS["paper_takeoff_av"].mean() == pytest.approx(266.2, abs=0.05)


@pytest.mark.parametrize(
    "name, lo, hi",
    [
        ("paper_climb_vv", *TABLE1_DATA_RANGE["paper_climb_vv"]),  # truncated to Table 1's data range
        ("paper_takeoff_av", *TABLE1_DATA_RANGE["paper_takeoff_av"]),
        ("paper_climb_vv", None, 2000.0),  # one-sided
        ("paper_climb_vv", 4500.0, None),  # upper tail: the survival-function path (F(lo) = 0.99999)
        ("paper_climb_vv", 1000.0, 9000.0),  # bounds beyond the support: nothing cut
    ],
)
def test_truncated_johnson_sb_draws_lie_within_bounds_and_match_integrated_mean(name, lo, hi):
    g, d, lam, eps = TABLE1[name]
    node = {"preset": name} | ({} if lo is None else {"min": lo}) | ({} if hi is None else {"max": hi})
    dist = parse_dist(node, "t")
    assert (dist.lo, dist.hi) == (lo, hi)
    a, b = max(eps, -math.inf if lo is None else lo), min(eps + lam, math.inf if hi is None else hi)
    m, v = truncated_moments_by_integration(lambda x: eq_a1(x, g, d, lam, eps), a, b)
    assert dist.mean() == pytest.approx(m, rel=1e-7)
    assert dist.var() == pytest.approx(v, rel=1e-5)
    x = dist.sample(np.random.default_rng(7), N)
    assert x.min() >= a and x.max() <= b
    assert_sample_moments(x, m, v)


def test_truncated_vv_to_table_1_data_range_is_lower_than_untruncated():
    # 6.7% of the fitted PDF's mass lies above the data maximum 3108.9 ft/min: truncating moves the mean
    full = PRESETS["paper_climb_vv"]
    cut = parse_dist({"preset": "paper_climb_vv", "min": 1442.8, "max": 3108.9}, "vv")
    assert full.frozen().sf(3108.9) == pytest.approx(0.0669, abs=1e-4)
    assert cut.mean() == pytest.approx(2442.19, abs=0.01)


def test_sampling_is_the_inverse_cdf_of_one_uniform_per_sample():
    dist = parse_dist({"preset": "paper_climb_vv", "min": 1442.8, "max": 3108.9}, "t")
    f = dist.frozen()
    u = np.random.default_rng(3).random(1000)
    u = (np.floor(u * 2.0**52) + 0.5) / 2.0**52
    expected = f.ppf(f.cdf(1442.8) + u * (f.cdf(3108.9) - f.cdf(1442.8)))
    np.testing.assert_allclose(dist.sample(np.random.default_rng(3), 1000), expected, rtol=1e-13)


# ---------------------------------------------------------------- normal, uniform, constant


@pytest.mark.parametrize("lo, hi", [(-10.0, 10.0), (-2.0, 7.0), (None, -3.0), (8.0, None), (14.0, 15.0)])
def test_truncated_normal_matches_truncnorm(lo, hi):
    mu, sd = 0.0, 5.0
    node = {"dist": "normal", "mean": mu, "sd": sd}
    node |= ({} if lo is None else {"min": lo}) | ({} if hi is None else {"max": hi})
    dist = parse_dist(node, "t")
    a = -math.inf if lo is None else (lo - mu) / sd
    b = math.inf if hi is None else (hi - mu) / sd
    m, v, k = (float(s) for s in stats.truncnorm(a, b, loc=mu, scale=sd).stats(moments="mvk"))
    assert dist.mean() == pytest.approx(m, rel=1e-12) and dist.var() == pytest.approx(v, rel=1e-12)
    x = dist.sample(np.random.default_rng(11), N)
    assert x.min() >= (-math.inf if lo is None else lo) and x.max() <= (math.inf if hi is None else hi)
    assert_sample_moments(x, m, v, k)


def test_normal_untruncated():
    dist = parse_dist({"dist": "normal", "mean": -3, "sd": 2.5}, "t")
    assert (dist.mean(), dist.var()) == (-3.0, 6.25)
    assert_sample_moments(dist.sample(np.random.default_rng(5), N), -3.0, 6.25, 0.0)


def test_uniform_and_its_truncation():
    dist = parse_dist({"dist": "uniform", "low": 0, "high": 10}, "t")
    assert dist.mean() == pytest.approx(5.0) and dist.var() == pytest.approx(100 / 12)
    x = dist.sample(np.random.default_rng(1), N)
    assert x.min() >= 0 and x.max() < 10
    assert_sample_moments(x, 5.0, 100 / 12, -1.2)
    cut = parse_dist({"dist": "uniform", "low": 0, "high": 10, "min": -5, "max": 4}, "t")  # = U(0, 4)
    assert cut.mean() == pytest.approx(2.0) and cut.var() == pytest.approx(16 / 12)
    x = cut.sample(np.random.default_rng(1), N)
    assert x.min() >= 0 and x.max() <= 4
    assert_sample_moments(x, 2.0, 16 / 12, -1.2)


@pytest.mark.parametrize("node", [3, 3.0, {"dist": "constant", "value": 3}, {"dist": "constant", "value": 3, "max": 3}])
def test_constant(node):
    dist = parse_dist(node, "t", unit="kt")
    assert dist.family == "constant" and dist.params["value"] == 3.0 and dist.unit == "kt"
    assert (dist.mean(), dist.var()) == (3.0, 0.0)
    x = dist.sample(np.random.default_rng(0), (4, 5))
    assert x.shape == (4, 5) and np.all(x == 3.0)
    assert dist.frozen().mean() == 3.0


@pytest.mark.parametrize(
    "node",
    [
        3.0,
        {"dist": "uniform", "low": 0, "high": 1},
        {"dist": "normal", "mean": 0, "sd": 1},
        {"dist": "normal", "mean": 0, "sd": 1, "min": 30},
        {"preset": "paper_climb_vv"},
        {"preset": "paper_takeoff_av", "min": 123.6, "max": 462.6},
    ],
)
def test_every_family_consumes_exactly_one_uniform_per_sample(node):
    dist = parse_dist(node, "t")
    rng, twin = np.random.default_rng(42), np.random.default_rng(42)
    dist.sample(rng, 37)
    twin.random(37)
    assert rng.random() == twin.random()
    assert np.isfinite(dist.sample(rng, 1000)).all()
    assert np.shape(dist.sample(rng)) == ()


# ---------------------------------------------------------------- determinism and streams


def test_same_generator_seed_gives_same_draws():
    for node in ({"preset": "paper_climb_vv"}, {"dist": "normal", "mean": 0, "sd": 5, "min": -10, "max": 10}):
        dist = parse_dist(node, "t")
        a = dist.sample(np.random.default_rng(123), 1000)
        b = dist.sample(np.random.default_rng(123), 1000)
        assert np.array_equal(a, b)
        assert not np.array_equal(a, dist.sample(np.random.default_rng(124), 1000))


def test_stream_k_does_not_depend_on_the_number_of_replications():
    seed = 66430
    vv = PRESETS["paper_climb_vv"]
    for k in (0, 1, 4, 9):
        ref = vv.sample(stream(seed, k), 50)
        for n in (k + 1, 10, 17, 250):
            streams = spawn_streams(seed, n)
            assert len(streams) == n
            assert isinstance(streams[k].bit_generator, np.random.PCG64)
            assert np.array_equal(vv.sample(streams[k], 50), ref), (k, n)


def test_streams_are_distinct_and_seed_dependent():
    first = [g.random(4) for g in spawn_streams(1, 8)]
    assert len({tuple(v) for v in first}) == 8
    assert not np.array_equal(stream(1, 0).random(4), stream(2, 0).random(4))
    assert spawn_streams(5, 0) == []


@pytest.mark.parametrize("args", [(-1, 3), (1.5, 3), (True, 3), (1, -2), (1, 2.0), ("1", 3)])
def test_spawn_streams_rejects_bad_arguments(args):
    with pytest.raises(ValueError, match="non-negative integer"):
        spawn_streams(*args)
    with pytest.raises(ValueError, match="non-negative integer"):
        stream(*args)


# ---------------------------------------------------------------- parse_dist


def test_parse_dist_examples():
    assert parse_dist({"dist": "normal", "mean": 0, "sd": 5, "min": -10, "max": 10}, "t") == Dist(
        "normal", {"mean": 0.0, "sd": 5.0}, -10.0, 10.0
    )
    assert parse_dist({"dist": "uniform", "low": 0, "high": 10}, "t") == Dist("uniform", {"low": 0, "high": 10})
    bounded = parse_dist({"preset": "paper_climb_vv", "min": 1442.8, "max": 3108.9}, "t", unit="ft/min")
    assert bounded == dataclasses.replace(PRESETS["paper_climb_vv"], lo=1442.8, hi=3108.9)
    assert "truncated to [1442.8, 3108.9]" in str(bounded) and "lambda=4526.482" in str(bounded)
    assert parse_dist({"dist": "normal", "mean": 0, "sd": 1, "max": 0}, "t").hi == 0.0  # one bound only
    assert parse_dist(2.5, "t").params["value"] == 2.5
    assert len({PRESETS["paper_climb_vv"], dataclasses.replace(PRESETS["paper_climb_vv"])}) == 1  # hashable


def test_frozen_is_the_untruncated_scipy_distribution():
    f = parse_dist({"preset": "paper_climb_vv", "min": 2000}, "t").frozen()
    assert f.dist.name == "johnsonsb"
    assert f.kwds == {"a": 2.592, "b": 2.185, "loc": 1400.0, "scale": 4526.482}
    assert f.mean() == pytest.approx(2501.4989, abs=1e-3)


KNOWN = ", ".join(FAMILIES)
# (id, node, the field below stochastic.<quantity>, words the message must hold)
BAD = [
    ("not a number or mapping", "fast", "", "expected a number or a distribution ({dist: FAMILY, ...} or {preset"),
    ("list", [1, 2], "", "expected a number or a distribution"),
    ("None", None, "", "got null"),
    ("bool", True, "", "got true"),
    ("nan", float("nan"), "", "got .nan"),
    ("inf", math.inf, "", "got .inf"),
    ("neither", {"mean": 0, "sd": 1}, "", "expected exactly one of dist: FAMILY and preset: NAME, got neither"),
    ("both", {"dist": "normal", "preset": "paper_climb_vv"}, "", "got both"),
    ("unknown family", {"dist": "lognormal", "mu": 0}, ".dist", f"expected one of {KNOWN}, got 'lognormal'"),
    ("family not a string", {"dist": 3}, ".dist", f"expected one of {KNOWN}, got 3"),
    ("unknown preset", {"preset": "paper_vv"}, ".preset",
     "expected one of paper_climb_vv, paper_takeoff_av, got 'paper_vv'"),
    ("missing key", {"dist": "johnson_sb", "gamma": 1, "delta": 1, "epsilon": 0}, ".lambda",
     "missing required key 'lambda'"),
    ("missing two keys", {"dist": "normal"}, ".mean", "missing required key 'mean'"),
    ("extra key", {"dist": "normal", "mean": 0, "sd": 1, "sigma": 1}, ".sigma",
     "unknown key 'sigma'; expected one of dist, mean, sd, min, max"),
    ("key of another family", {"dist": "normal", "mean": 0, "sd": 1, "low": 1}, ".low", "unknown key 'low'"),
    ("extra key on preset", {"preset": "paper_climb_vv", "gamma": 2}, ".gamma",
     "unknown key 'gamma'; expected one of preset, min, max"),
    ("non-string key", {"dist": "normal", "mean": 0, "sd": 1, 3: 4}, "", "expected a name, got 3"),
    ("string value", {"dist": "normal", "mean": "0", "sd": 1}, ".mean", "expected a number, got '0'"),
    ("number YAML reads as text", {"dist": "normal", "mean": "1e3", "sd": 1}, ".mean",
     "expected a number, got '1e3' (YAML reads 1e3 as text; write 1000.0)"),
    ("bool value", {"dist": "uniform", "low": False, "high": 1}, ".low", "expected a number, got false"),
    ("null value", {"dist": "constant", "value": None}, ".value", "expected a number, got null"),
    ("nan value", {"dist": "normal", "mean": float("nan"), "sd": 1}, ".mean", "got .nan"),
    ("non-numeric bound", {"dist": "normal", "mean": 0, "sd": 1, "min": "low"}, ".min", "expected a number, got 'low'"),
    ("infinite bound", {"dist": "normal", "mean": 0, "sd": 1, "max": math.inf}, ".max", "got .inf"),
    ("sd zero", {"dist": "normal", "mean": 0, "sd": 0}, "", "normal needs sd > 0, got sd 0"),
    ("sd negative", {"dist": "normal", "mean": 0, "sd": -1}, "", "sd > 0"),
    ("delta zero", {"dist": "johnson_sb", "gamma": 1, "delta": 0, "lambda": 1, "epsilon": 0}, "", "delta > 0"),
    ("lambda negative", {"dist": "johnson_sb", "gamma": 1, "delta": 1, "lambda": -1, "epsilon": 0}, "", "lambda > 0"),
    ("low == high", {"dist": "uniform", "low": 1, "high": 1}, "", "uniform needs low < high"),
    ("low > high", {"dist": "uniform", "low": 2, "high": 1}, "", "uniform needs low < high"),
    ("min == max", {"dist": "normal", "mean": 0, "sd": 1, "min": 1, "max": 1}, "", "needs min < max"),
    ("min > max", {"preset": "paper_climb_vv", "min": 3000, "max": 2000}, "", "min 3000 ft/min and max 2000 ft/min"),
    ("bounds off the support", {"preset": "paper_climb_vv", "min": 6000, "max": 7000}, "", "zero probability"),
    ("below the support", {"preset": "paper_takeoff_av", "max": 80}, "", "zero probability"),
    ("uniform bounds outside", {"dist": "uniform", "low": 0, "high": 10, "min": 20}, "", "zero probability"),
    ("constant outside bounds", {"dist": "constant", "value": 3, "min": 4}, "", "zero probability"),
    ("normal mass underflows", {"dist": "normal", "mean": 0, "sd": 1, "min": 40, "max": 50}, "", "zero probability"),
]


@pytest.mark.parametrize("node, suffix, fragment", [b[1:] for b in BAD], ids=[b[0] for b in BAD])
def test_bad_distributions_are_one_line_errors_naming_file_line_and_field_once(node, suffix, fragment):
    q = quantity_for(node, None)
    with pytest.raises(VizSimError) as err:
        load_scenario_text(block_text(node, q), FILE)
    field = f"stochastic.{q}{suffix}"
    msg = str(err.value)
    assert (err.value.file, err.value.line, err.value.field) == (FILE, BLOCK_LINE, field), msg
    assert msg.startswith(f"{FILE}:{BLOCK_LINE}: {field}: ") and "\n" not in msg
    assert msg.count(f"stochastic.{q}") == 1, msg  # the field named once
    assert fragment in msg, msg


def test_a_preset_in_another_unit_is_refused():
    with pytest.raises(VizSimError) as err:
        parse_dist({"preset": "paper_climb_vv"}, "vv", unit="kt")
    assert str(err.value) == (f"{FILE}:{BLOCK_LINE}: stochastic.ias_offset_kt.preset: preset paper_climb_vv is in "
                              "ft/min, but this value is in kt")
    with pytest.raises(VizSimError, match="preset paper_takeoff_av is in ft/min/s, but this value is in no unit"):
        parse_dist({"preset": "paper_takeoff_av"}, "mass", unit="")
    assert parse_dist({"preset": "paper_climb_vv"}, "vv", unit="ft/min").unit == "ft/min"


def test_one_line_even_for_a_long_hostile_value():
    with pytest.raises(VizSimError) as err:
        parse_dist({"dist": "normal", "mean": "x\n" * 500, "sd": 1}, "w")
    assert "\n" not in str(err.value) and len(str(err.value)) < 200


def test_the_block_is_read_into_the_scenario():
    text = SCENARIO + """stochastic:
  spawn_offset_s: {dist: normal, mean: 0, sd: 10, min: -20, max: 20}
  dt_isa_k: 3
  per_type:
    a320: {ias_offset_kt: {dist: uniform, low: -5, high: 5}}
  per_flight:
    A1: {ias_offset_kt: 2, mass_fraction: {dist: uniform, low: 0.2, high: 0.8}}
"""
    spec = load_scenario_text(text, FILE).stochastic
    assert set(spec.base) == {"spawn_offset_s", "dt_isa_k"} and len(spec) == 5
    assert spec.dist_for("ias_offset_kt", "A1", "A320").params["value"] == 2.0  # flight over type
    assert spec.dist_for("ias_offset_kt", "B2", "A320").family == "uniform"  # per_type, upper-cased
    assert spec.dist_for("ias_offset_kt", "B2", "B738") is None
    assert spec.dist_for("spawn_offset_s", "A1", "A320") == Dist("normal", {"mean": 0, "sd": 10}, -20, 20, unit="s")
    assert load_scenario_text(SCENARIO, FILE).stochastic == StochasticSpec() and len(StochasticSpec()) == 0


@pytest.mark.parametrize(
    "args",
    [
        ("gamma", {"mean": 0, "sd": 1}),
        ("normal", {"mean": 0}),
        ("normal", {"mean": 0, "sd": -1}),
        ("normal", {"mean": 0, "sd": 1}, 2.0, 1.0),
        ("uniform", {"low": 0, "high": "1"}),
    ],
)
def test_dist_validates_when_built_directly(args):
    with pytest.raises(ValueError, match=r"^\w+ distribution: "):
        Dist(*args)
    with pytest.raises(ValueError, match="zero probability"):
        dataclasses.replace(PRESETS["paper_climb_vv"], lo=7000.0)


def test_bounds_that_plainly_hold_probability_hold_some_by_scipy_too():
    # (the shortcut that spares the scipy import when loading a scenario must never pass bounds the
    # full check, scipy's cdf, would refuse)
    from viz_sim.scenario import stochastic as st

    cases = []
    for sd in (1e-3, 1.0, 1e6):
        for lo_z, hi_z in ((-2, 2), (0, 1e-6), (-1e-6, 0), (0, 40), (-40, 0), (1e-6, 2), (-3, -1e-9), (0, 5e-7)):
            cases.append(("normal", {"mean": 7.0, "sd": sd}, 7.0 + lo_z * sd, 7.0 + hi_z * sd))
    for lo, hi in ((0, 1), (0.999999, 5), (0.9999995, 2), (-3, 1e-6), (-3, 5e-7), (0.5, 0.5 + 1e-6), (-5, 5)):
        cases.append(("uniform", {"low": 0.0, "high": 1.0}, lo, hi))
    clear = [c for c in cases if st._clearly_held(*c)]
    assert 10 < len(clear) < len(cases)  # (both answers occur)
    for family, p, a, b in clear:
        assert st._mass(st._scipy(family, p), a, b) > 0, (family, p, a, b)
