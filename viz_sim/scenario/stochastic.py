"""The stochastic inputs of Monte Carlo studies: the ``stochastic`` block, distributions, the paper's
presets, streams.

The paper (Fairley & McGovern, IMECE2008-66430) models the climb vertical velocity and the take-off
vertical acceleration of a passenger jet with a Johnson SB PDF, its Eq. A-1::

    f(x) = delta lambda / ((x - eps)(lambda - x + eps) sqrt(2 pi))
           * exp(-1/2 [gamma + delta ln((x - eps) / (lambda - x + eps))]^2),   eps < x < eps + lambda

with the parameters of its Table 1 (see ``PRESETS``). That is ``scipy.stats.johnsonsb(a=gamma,
b=delta, loc=epsilon, scale=lambda)``, which this module uses; it hand-writes nothing scipy has.

Families and their YAML keys (``FAMILIES``), each optionally truncated to ``min``/``max``:

* ``johnson_sb``: ``gamma``, ``delta`` (> 0), ``lambda`` (> 0), ``epsilon`` (Eq. A-1).
* ``normal``: ``mean``, ``sd`` (> 0).
* ``uniform``: ``low``, ``high`` (low < high).
* ``constant``: ``value`` (also written as a bare number).
* ``preset: NAME`` (one of ``PRESETS``), optionally with ``min``/``max``.

The block is read, with the rest of the scenario, by :mod:`viz_sim.scenario.loader` into a
:class:`StochasticSpec` (``Scenario.stochastic``); this module holds what it is made of.

Sampling is by inverse CDF and consumes exactly one uniform per sample whatever the family or
truncation (even for ``constant``), so the number of draws per replication is fixed and adding,
removing or changing one stochastic input never shifts the draws of the others. Each replication has
its own generator (``stream``/``spawn_streams``), independent of how many replications run together.
scipy is imported when a distribution first needs it (loading a scenario without bounded
distributions does not pay its import).
"""

from __future__ import annotations

import math
import numbers
import reprlib
from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np

#: the quantities of the ``stochastic`` block, in draw order (fixed: streams stay aligned)
QUANTITIES = ("spawn_offset_s", "position_offset_nm", "position_bearing_deg", "ias_offset_kt",
              "climb_vv_fpm", "av_cmd_fpm_s", "mass_fraction", "pilot_delay_s", "dt_isa_k")
#: drawn once per replication (its first uniform), for every flight of it: top level of the block only
PER_REPLICATION = ("dt_isa_k",)
#: the unit each quantity is written in (a preset in another unit is refused)
UNITS: Mapping[str, str] = MappingProxyType({
    "spawn_offset_s": "s", "position_offset_nm": "NM", "position_bearing_deg": "deg", "ias_offset_kt": "kt",
    "climb_vv_fpm": "ft/min", "av_cmd_fpm_s": "ft/min/s", "mass_fraction": "", "pilot_delay_s": "s",
    "dt_isa_k": "K"})
#: the overriding tables of the block: ``per_type: {TYPE: {...}}`` and ``per_flight: {CALLSIGN: {...}}``
OVERRIDES = ("per_type", "per_flight")

# family -> its parameter names, in the order they are written (Eq. A-1's symbols for johnson_sb)
FAMILIES: Mapping[str, tuple[str, ...]] = MappingProxyType(
    {
        "constant": ("value",),
        "johnson_sb": ("gamma", "delta", "lambda", "epsilon"),
        "normal": ("mean", "sd"),
        "uniform": ("low", "high"),
    }
)
BOUND_KEYS = ("min", "max")

_U_GRID = 2.0**52  # uniforms are the midpoints of a 2^52 grid: never exactly 0 or 1
_short = reprlib.Repr()
_short.maxstring = 40
_short.maxother = 40


def _fmt(x: float, unit: str = "") -> str:
    return f"{x:.12g}" + (f" {unit}" if unit else "")


def _is_number(x) -> bool:
    return isinstance(x, numbers.Real) and not isinstance(x, bool)


def _scipy(family: str, p: Mapping[str, float]):
    """The untruncated scipy frozen distribution of a family (validated parameters)."""
    from scipy import stats

    if family == "johnson_sb":  # Eq. A-1
        return stats.johnsonsb(a=p["gamma"], b=p["delta"], loc=p["epsilon"], scale=p["lambda"])
    if family == "normal":
        return stats.norm(loc=p["mean"], scale=p["sd"])
    if family == "uniform":
        return stats.uniform(loc=p["low"], scale=p["high"] - p["low"])
    # constant: a one-point discrete distribution (scipy has no degenerate continuous one)
    return stats.rv_discrete(values=([p["value"]], [1.0])).freeze()


def _mass(frozen, lo: float, hi: float) -> float:
    """P(lo <= X <= hi), taken from whichever of cdf / sf is accurate there."""
    return float(max(frozen.cdf(hi) - frozen.cdf(lo), frozen.sf(lo) - frozen.sf(hi)))


#: bounds this wide (relative to the spread) around the centre hold a probability scipy computes > 0
_CLEAR_WIDTH = 1e-6


def _clearly_held(family: str, p: Mapping[str, float], a: float, b: float) -> bool:
    """Whether [a, b] plainly holds some probability: a normal's bounds around its mean, a uniform's
    overlapping its range, each over at least a millionth of its spread (there the mass is at
    least ~4e-7: the full check gives the same answer)."""
    if family == "normal":
        return a <= p["mean"] <= b and b - a >= _CLEAR_WIDTH * p["sd"]
    if family == "uniform":
        return min(b, p["high"]) - max(a, p["low"]) >= _CLEAR_WIDTH * (p["high"] - p["low"])
    return False


def problem(family: str, p: Mapping[str, float], lo: float | None, hi: float | None, unit: str = "") -> str | None:
    """What is wrong with a (family, params, bounds), or None. Keys and types are already right
    (the reader checked them): ``sd`` > 0, ``low`` < ``high``, ``min`` < ``max``, bounds that hold
    some probability, ..."""
    if family == "normal" and not p["sd"] > 0:
        return f"normal needs sd > 0, got sd {_fmt(p['sd'])}"
    if family == "johnson_sb":
        for k in ("delta", "lambda"):
            if not p[k] > 0:
                return f"johnson_sb needs {k} > 0, got {k} {_fmt(p[k])}"
    if family == "uniform" and not p["low"] < p["high"]:
        return f"uniform needs low < high, got low {_fmt(p['low'], unit)} and high {_fmt(p['high'], unit)}"
    if lo is not None and hi is not None and not lo < hi:
        return f"needs min < max, got min {_fmt(lo, unit)} and max {_fmt(hi, unit)}"
    if lo is None and hi is None:
        return None
    a = -math.inf if lo is None else lo
    b = math.inf if hi is None else hi
    if family == "constant":
        mass = 1.0 if a <= p["value"] <= b else 0.0
    elif _clearly_held(family, p, a, b):
        mass = 1.0  # (some of it, surely: scipy, a second's import, need not say how much)
    else:
        mass = _mass(_scipy(family, p), a, b)
    if not mass > 0:
        return (
            f"bounds [{_fmt(a, unit)}, {_fmt(b, unit)}] hold zero probability for {_describe(family, p, unit)}"
            " (expected bounds holding some of its probability)"
        )
    return None


def _describe(family: str, p: Mapping[str, float], unit: str = "") -> str:
    args = ", ".join(f"{k}={p[k]:.12g}" for k in FAMILIES[family])
    return f"{family}({args})" + (f" {unit}" if unit else "")


@dataclass(frozen=True)
class Dist:
    """One stochastic input: a family (``FAMILIES``), its parameters, optional bounds and a unit.

    ``params`` maps the family's parameter names to numbers (stored read-only, as floats). ``lo`` /
    ``hi`` (``None`` = unbounded) truncate the distribution to ``[lo, hi]``: the truncated law is the
    original one conditioned on ``lo <= X <= hi``. ``unit`` is only used in messages.
    Invalid parameters raise ``ValueError``; ``dataclasses.replace(PRESETS[name], lo=..., hi=...)``
    bounds a preset in code (re-validated).
    """

    family: str
    params: Mapping[str, float]
    lo: float | None = None
    hi: float | None = None
    unit: str = ""

    def __post_init__(self) -> None:
        where = f"{self.family} distribution"
        if self.family not in FAMILIES:
            raise ValueError(f"{where}: unknown family (known: {', '.join(FAMILIES)})")
        names = FAMILIES[self.family]
        if set(self.params) != set(names):
            raise ValueError(f"{where}: needs exactly the parameters {', '.join(names)}, got {sorted(self.params)}")
        values = {}
        for k in names:
            v = self.params[k]
            if not (_is_number(v) and math.isfinite(v)):
                raise ValueError(f"{where}: {k} must be a finite number, got {_short.repr(v)}")
            values[k] = float(v)
        object.__setattr__(self, "params", MappingProxyType(values))
        for k in ("lo", "hi"):
            v = getattr(self, k)
            if v is not None:
                if not (_is_number(v) and math.isfinite(v)):
                    raise ValueError(f"{where}: bound {k} must be a finite number or None, got {_short.repr(v)}")
                object.__setattr__(self, k, float(v))
        why = problem(self.family, self.params, self.lo, self.hi, self.unit)
        if why:
            raise ValueError(f"{where}: {why}")

    def __hash__(self) -> int:
        return hash((self.family, tuple(self.params.items()), self.lo, self.hi))

    def __str__(self) -> str:
        s = _describe(self.family, self.params, self.unit)
        if self.bounded:
            s += f" truncated to [{_fmt(self._a)}, {_fmt(self._b)}]"
        return s

    @property
    def bounded(self) -> bool:
        return self.lo is not None or self.hi is not None

    @property
    def _a(self) -> float:
        return -math.inf if self.lo is None else self.lo

    @property
    def _b(self) -> float:
        return math.inf if self.hi is None else self.hi

    def frozen(self):
        """The scipy frozen distribution, untruncated (``johnsonsb(a=gamma, b=delta, loc=epsilon,
        scale=lambda)`` for Eq. A-1; a one-point ``rv_discrete`` for ``constant``)."""
        return _scipy(self.family, self.params)

    def sample(self, rng: np.random.Generator, size=None) -> np.ndarray:
        """``size`` draws (an int or a shape; ``None`` = one, as a 0-d array) using ``rng`` only.

        Inverse CDF, truncated or not: ``u ~ U(F(lo), F(hi))`` then ``x = F^-1(u)`` (``F(-inf) = 0``,
        ``F(inf) = 1``), exact and without rejection. When the whole interval lies in the upper
        tail (``F(lo) > 1/2``) the same construction runs on the survival function (``isf``) for
        accuracy. Exactly one uniform (``rng.random``) is consumed per sample, for every family
        including ``constant``, so the number of draws per sample is fixed and streams stay aligned:
        the k-th sample of an input always uses the k-th uniform, and the result is deterministic
        for a given generator state and monotone increasing in that uniform.
        """
        return self.from_uniform(rng.random(size))

    def from_uniform(self, u) -> np.ndarray:
        """The draws of :meth:`sample` for given uniforms ``u`` in [0, 1) (the same map): for a
        caller that draws the uniforms itself, e.g. one per flight whatever its distribution."""
        # midpoints of a 2^52 grid: one uniform each, never exactly 0 or 1 (so no infinite quantile)
        u = (np.floor(np.asarray(u, dtype=float) * _U_GRID) + 0.5) / _U_GRID
        if self.family == "constant":
            return np.full(np.shape(u), self.params["value"])
        f = self.frozen()
        if not self.bounded:
            return np.asarray(f.ppf(u), dtype=float)
        a, b = self._a, self._b
        f_lo = float(f.cdf(a))
        if f_lo <= 0.5:
            x = f.ppf(f_lo + u * (float(f.cdf(b)) - f_lo))
        else:  # upper tail: 1 - F loses digits there, the survival function does not
            s_lo, s_hi = float(f.sf(a)), float(f.sf(b))
            x = f.isf(s_lo - u * (s_lo - s_hi))
        return np.clip(np.asarray(x, dtype=float), a, b)  # rounding only

    def _moments(self) -> tuple[float, float]:
        from scipy import integrate, stats

        p = self.params
        if self.family == "constant":
            return p["value"], 0.0
        f = self.frozen()
        if not self.bounded:
            m, v = f.stats(moments="mv")
            return float(m), float(v)
        a, b = self._a, self._b
        if self.family == "normal":
            t = stats.truncnorm((a - p["mean"]) / p["sd"], (b - p["mean"]) / p["sd"], loc=p["mean"], scale=p["sd"])
            m, v = t.stats(moments="mv")
            return float(m), float(v)
        # johnson_sb / uniform: integrate the pdf numerically on [lo, hi] within the support
        s_lo, s_hi = (float(x) for x in f.support())
        a, b = max(a, s_lo), min(b, s_hi)
        if self.family == "uniform":
            m, v = stats.uniform(loc=a, scale=b - a).stats(moments="mv")
            return float(m), float(v)

        def quad(g):  # relative tolerance only, so a small truncated mass is integrated as well
            return integrate.quad(g, a, b, epsabs=0.0, epsrel=1e-10, limit=200)[0]

        m0 = quad(f.pdf)
        m = quad(lambda x: x * f.pdf(x)) / m0
        v = quad(lambda x: (x - m) ** 2 * f.pdf(x)) / m0
        return m, v

    def mean(self) -> float:
        """Mean, of the truncated distribution when bounded (truncnorm for the normal, numeric
        integration of the pdf on ``[lo, hi]`` for Johnson SB)."""
        return self._moments()[0]

    def var(self) -> float:
        """Variance, of the truncated distribution when bounded (as ``mean``)."""
        return self._moments()[1]


# Table 1 of the paper (Johnson SB fits), plus the minimum and maximum of the fitted data.
TABLE1_DATA_RANGE: Mapping[str, tuple[float, float]] = MappingProxyType(
    {"paper_climb_vv": (1442.8, 3108.9), "paper_takeoff_av": (123.6, 462.6)}
)

PRESETS: Mapping[str, Dist] = MappingProxyType(
    {
        # Table 1, vertical velocity (climb), ft/min; Eq. A-1. Untruncated mean 2,501.5 ft/min.
        "paper_climb_vv": Dist(
            "johnson_sb", {"gamma": 2.592, "delta": 2.185, "lambda": 4526.482, "epsilon": 1400.0}, unit="ft/min"
        ),
        # Table 1, vertical acceleration (take-off), ft/min/s; Eq. A-1. Untruncated mean 266.2 ft/min/s.
        "paper_takeoff_av": Dist(
            "johnson_sb", {"gamma": 0.225, "delta": 0.927, "lambda": 394.848, "epsilon": 88.072}, unit="ft/min/s"
        ),
    }
)
"""The paper's named distributions (Table 1, untruncated). Give bounds in the spec to truncate them,
e.g. to the data range in ``TABLE1_DATA_RANGE``: ``{preset: paper_climb_vv, min: 1442.8, max: 3108.9}``."""


def _index(x, what: str) -> int:
    if not (isinstance(x, numbers.Integral) and not isinstance(x, bool)) or x < 0:
        raise ValueError(f"{what} must be a non-negative integer, got {_short.repr(x)}")
    return int(x)


def spawn_streams(seed: int, n: int) -> list[np.random.Generator]:
    """One independent PCG64 ``Generator`` per replication, from ``SeedSequence(seed).spawn(n)``.

    Replication k's generator is ``SeedSequence(seed, spawn_key=(k,))`` whatever ``n`` is, so its
    draws do not depend on how many replications are run together (see ``stream``).
    """
    seed, n = _index(seed, "seed"), _index(n, "number of replications")
    return [np.random.Generator(np.random.PCG64(s)) for s in np.random.SeedSequence(seed).spawn(n)]


def stream(seed: int, k: int) -> np.random.Generator:
    """Replication k's generator directly: the same as ``spawn_streams(seed, n)[k]`` for any n > k."""
    seed, k = _index(seed, "seed"), _index(k, "replication index")
    return np.random.Generator(np.random.PCG64(np.random.SeedSequence(seed, spawn_key=(k,))))


@dataclass(frozen=True)
class StochasticSpec:
    """The ``stochastic`` block: a :class:`Dist` per quantity (``QUANTITIES``), for all flights
    (``base``), per type (``per_type[TYPE]``) and per flight (``per_flight[CALLSIGN]``)."""

    base: dict[str, Dist] = field(default_factory=dict)
    per_type: dict[str, dict[str, Dist]] = field(default_factory=dict)
    per_flight: dict[str, dict[str, Dist]] = field(default_factory=dict)

    def dist_for(self, quantity: str, callsign: str, typ: str) -> Dist | None:
        """The distribution of ``quantity`` for one flight: its own, else its type's, else the
        block's; None when the quantity is not perturbed."""
        for table, key in ((self.per_flight, callsign), (self.per_type, typ)):
            if quantity in table.get(key, {}):
                return table[key][quantity]
        return self.base.get(quantity)

    def __len__(self) -> int:
        """How many distributions the block gives (overrides included)."""
        return len(self.base) + sum(len(t) for over in (self.per_type, self.per_flight) for t in over.values())


__all__ = ["BOUND_KEYS", "FAMILIES", "OVERRIDES", "PER_REPLICATION", "PRESETS", "QUANTITIES", "TABLE1_DATA_RANGE",
           "UNITS", "Dist", "StochasticSpec", "problem", "spawn_streams", "stream"]
