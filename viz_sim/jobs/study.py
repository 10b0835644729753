"""The Monte Carlo study, shared by the ``montecarlo`` and ``bench --montecarlo`` jobs: R stochastic
replications of one scenario, batched through the stepper on its replication axis, and their
statistics (the paper's purpose: how often aircraft come close).

* The scenario's ``stochastic`` block (``Scenario.stochastic``, read by the loader; the distributions
  in :mod:`viz_sim.scenario.stochastic`) names distributions for the spawn time offset, a position
  offset, the IAS offset, the commanded climb Vv and av, the mass fraction and a pilot delay of
  every command; ``per_type`` and ``per_flight`` override them.
* Replication k draws from its own stream ``stochastic.stream(seed, k)`` (numpy SeedSequence spawn
  key k), one uniform per flight per quantity in a fixed order, so its inputs, and so its result,
  do not depend on how many replications run together, on the chunking or on the worker count.
* Replications run in chunks of ``chunk`` (one batch of arrays each, memory bounded); chunks run
  in-process, on a local Dask cluster (``workers``) or on an existing one (``scheduler``).

This module computes; writing the outputs and reporting is the jobs' part.
"""

from __future__ import annotations

import dataclasses
import math
import time
import uuid
from pathlib import Path

import numpy as np

from viz_sim import units
from viz_sim.errors import VizSimError
from viz_sim.io.tables import ALERT_COLUMNS, alert_columns
from viz_sim.jobs.common import progress_bar
from viz_sim.jobs.processes import run_shared, usable_cores
from viz_sim.performance.fuel import co2_kg
from viz_sim.physics.geodesy import advance
from viz_sim.scenario.fleet import mass_of_fraction
from viz_sim.scenario.loader import load_scenario_text_with_bada, read_scenario_file, with_weather
from viz_sim.scenario.mixes import named_mixes, scenario_with_mix
from viz_sim.scenario.stochastic import PER_REPLICATION, QUANTITIES, StochasticSpec, stream
from viz_sim.sim import warm
from viz_sim.sim.build import build, initialise, load_weather
from viz_sim.sim.commands import CommandTable
from viz_sim.sim.flights import ApproachGate, FlightTally
from viz_sim.sim.loop import run
from viz_sim.sim.state import CLIMB

#: the columns of one replication's row (runs.parquet, with the mix's name before them)
RUN_COLUMNS = ("replication", "seed", "losses_of_separation", "predicted_conflicts", "min_separation_nm",
               "flights_completed", "flight_hours", "fuel_kg", "co2_kg", "min_mass_events", "wake_infringements",
               "landings_per_hour", "mean_delay_s", "p95_delay_s", "approaches", "unstable_approaches")
#: a replication's arrival stream figures (NaN without an arrivals block; viz_sim.sim.landings.stream_metrics)
ARRIVAL_RUN_COLUMNS = ("landings_per_hour", "mean_delay_s", "p95_delay_s")


@dataclasses.dataclass(frozen=True)
class Source:
    """A scenario as text, so a Dask task carries it to workers on other machines (which do not
    see the submitting machine's files). ``base_dir`` anchors a relative ``bada_dir``."""

    text: str
    name: str
    base_dir: str
    weather: str | None = None  # ``--weather`` (a path every worker must see, as a relative weather.file)

    @classmethod
    def read(cls, path, weather=None) -> Source:
        return cls(read_scenario_file(path), str(path), str(Path(path).resolve().parent),
                   None if weather is None else str(Path(weather).expanduser().resolve()))

    def load(self, bada_dir=None):
        """(Scenario, BadaDirectory), as ``load_scenario_with_bada`` does for a file."""
        scn, bada = load_scenario_text_with_bada(self.text, self.name, bada_dir, base_dir=self.base_dir)
        return with_weather(scn, self.weather), bada


def draw(spec: StochasticSpec, sim, seed: int, reps) -> dict:
    """Per-flight draws of replications ``reps`` (global indices): {quantity: (len(reps), n)}."""
    n = sim.n_per_rep
    out = {q: np.full((len(reps), n), np.nan) for q in QUANTITIES}
    dists = {q: [spec.dist_for(q, cs, t) for cs, t in zip(sim.callsigns, sim.types, strict=True)]
             for q in QUANTITIES}
    groups = {}
    for q in QUANTITIES:  # flights sharing one distribution are mapped together
        by = {}
        for i, d in enumerate(dists[q]):
            if d is not None:
                by.setdefault(id(d), (d, []))[1].append(i)
        groups[q] = list(by.values())
    uniforms = {q: np.empty((len(reps), n)) for q in QUANTITIES}
    for row, k in enumerate(reps):
        rng = stream(seed, int(k))
        for q in QUANTITIES:
            uniforms[q][row] = rng.random(n)  # always n per quantity: the stream does not depend on the spec
    # (the map is elementwise: one call per distribution over every replication's uniforms gives
    # each draw exactly as one call per replication would, without scipy's per-call cost)
    for q in QUANTITIES:
        for d, idx in groups[q]:
            if q in PER_REPLICATION:
                out[q][:, idx] = d.from_uniform(uniforms[q][:, :1])
            else:
                out[q][:, idx] = d.from_uniform(uniforms[q][:, idx])
    return out


def perturbed(sim, spec: StochasticSpec, seed: int, reps, draws=None):
    """``sim`` (built with ``len(reps)`` replications) with replication r's draws applied (``draws``:
    :func:`draw`'s of the same replications, made elsewhere; None: made here)."""
    n, R = sim.n_per_rep, len(reps)
    if len(sim.setup.spawn_t) != R * n:
        raise ValueError(f"the simulation holds {len(sim.setup.spawn_t) // n} replications, not {R}")
    if draws is None:
        draws = draw(spec, sim, seed, reps)
    d = {q: v.reshape(-1) for q, v in draws.items()}  # flat: rep-major
    st, su = sim.state, sim.setup

    spawn = np.maximum(su.spawn_t + np.nan_to_num(d["spawn_offset_s"]), 0.0)
    mass = np.where(np.isnan(d["mass_fraction"]), su.mass,
                    mass_of_fraction(su.coef.mass_min, su.coef.mass_max, d["mass_fraction"]))
    av_cmd = np.where(np.isnan(d["av_cmd_fpm_s"]), su.av_cmd, units.fpm_s_to_ms2(d["av_cmd_fpm_s"]))
    su2 = dataclasses.replace(su, spawn_t=spawn, mass=mass, av_cmd=av_cmd)
    # position: moved by the drawn distance toward the drawn true bearing (the stepper's WGS-84
    # midpoint update, one "second" at that velocity)
    dist_m = units.nm_to_m(np.nan_to_num(d["position_offset_nm"]))
    brg = np.radians(np.nan_to_num(d["position_bearing_deg"]))
    lat, lon = advance(st.lat, st.lon, 0.0, dist_m * np.cos(brg), dist_m * np.sin(brg), 1.0)
    ias = st.ias + units.kt_to_ms(np.nan_to_num(d["ias_offset_kt"]))
    vv_draw = units.fpm_to_ms(d["climb_vv_fpm"])
    climb_cmd = ~np.isnan(vv_draw) & (st.phase == CLIMB)
    st2 = st.replace(lat=lat, lon=lon, ias=ias, spawned=spawn <= 1e-9, mass=mass,
                     vv_cmd=np.where(climb_cmd, vv_draw, st.vv_cmd),
                     vv_cmd_set=st.vv_cmd_set | climb_cmd)
    tab = sim.commands
    delay = np.nan_to_num(d["pilot_delay_s"])[tab.ac] if tab.t.size else np.zeros(0)
    tab2 = CommandTable.build(tab.t + np.maximum(delay, 0.0), tab.ac, tab.kind, tab.value, tab.value2)
    cfg = sim.config
    if not np.isnan(d["dt_isa_k"]).all():  # one temperature per replication (the kernel takes one per aircraft)
        cfg = dataclasses.replace(cfg, dt_isa=np.where(np.isnan(d["dt_isa_k"]), cfg.dt_isa, d["dt_isa_k"]))
    st2 = initialise(st2, su2, cfg)  # TAS, ground speed, BADA Vv/av of the drawn IAS, mass, dT_ISA
    return dataclasses.replace(sim, setup=su2, state=st2, commands=tab2, config=cfg)


def planned(scn, bada):
    """The scenario with its ``arrivals`` block's plan (every replication flies the nominal plan:
    a controller's plan meets the day's errors); the scenario itself without one. Deterministic,
    so every chunk and every Dask worker plans the same."""
    return planned_with_plan(scn, bada)[0]


def planned_with_plan(scn, bada):
    """(:func:`planned`'s scenario, the plan or None)."""
    from viz_sim.jobs.common import managed

    return managed(scn, bada, echo=lambda *_a: None)


def _last(store: dict, key, make):
    """``make()``, kept in ``store`` under ``key`` as the one entry this process remembers (every
    chunk of a study asks for the same one). Read into a local: the thread that makes a worker's
    draws may replace it meanwhile."""
    got = store.get(key)
    if got is None:
        got = make()
        store.clear()
        store[key] = got
    return got


#: the last planned scenario of this process, by its source and mix (see run_chunk)
_PLANNED: dict = {}


def _chunk_key(source, bada_dir, mix) -> tuple:
    """What a chunk's scenario is a function of (the keys of this process's caches of it)."""
    return (source.text, source.name, source.base_dir, source.weather, str(bada_dir), repr(mix))


#: the last scenario and BADA directory this process loaded for chunks, by their source (see _chunk_scenario)
_LOADED: dict = {}


def _chunk_scenario(source, bada_dir, mix):
    """(the scenario of a chunk, with its mix and its arrivals plan; BADA; the plan or None)."""
    # (read once per process: every chunk's scenario text and BADA files are the same, and parsing
    # them took 60-80 ms a chunk)
    scn, bada = _last(_LOADED, _chunk_key(source, bada_dir, None), lambda: source.load(bada_dir))
    if mix is not None:
        scn = scenario_with_mix(scn, bada, mix)
    if scn.arrivals is None:
        return scn, bada, None
    # (planned once per process and mix: every chunk's plan is the same)
    scn, plan = _last(_PLANNED, _chunk_key(source, bada_dir, mix), lambda: planned_with_plan(scn, bada))
    return scn, bada, plan


#: the one-replication fleet of the last chunk scenario whose draws this process made (chunk_draws)
_DRAWN: dict = {}


def chunk_draws(source, bada_dir, seed: int, start: int, count: int, mix=None) -> dict:
    """:func:`draw` of replications ``start .. start + count - 1`` of :func:`run_chunk`'s scenario,
    as ``run_chunk`` would make them: for a process that hands the chunk to another with its draws,
    so that one need not import scipy's distributions (half a second of a worker's start)."""
    source = source if isinstance(source, Source) else Source.read(source)

    def make():
        scn, bada, _plan = _chunk_scenario(source, bada_dir, mix)
        return scn.stochastic, build(scn, bada, n_reps=1)  # (the draws read its flights, not its states)

    spec, sim = _last(_DRAWN, _chunk_key(source, bada_dir, mix), make)
    return draw(spec, sim, seed, range(start, start + count))


def run_chunk(source, bada_dir, seed: int, start: int, count: int, mix=None, weather=None, draws=None):
    """Replications ``start .. start + count - 1`` of ``source`` (a :class:`Source` or a path):
    (runs rows, events rows, aircraft-steps). A pure function of its arguments (a Dask task).
    ``weather``: the scenario's weather file as read already (in-process; a Dask task reads it).
    ``draws``: the chunk's :func:`draw` (:func:`chunk_draws`), made by the caller; None: made here."""
    source = source if isinstance(source, Source) else Source.read(source)
    scn, bada, plan = _chunk_scenario(source, bada_dir, mix)
    sim = perturbed(build(scn, bada, n_reps=count, weather=weather), scn.stochastic, seed, range(start, start + count),
                    draws)
    tally = FlightTally(sim)
    gate = ApproachGate(sim)
    crossings = None
    if plan is not None:
        from viz_sim.sim.arrival_manager import Crossings

        crossings = Crossings(sim, list(scn.runways).index(plan.runway))
    # (the observers keep no state but the last: the step may leave its idle aircraft unwritten)
    res = run(sim, observers=[tally, gate, *([crossings] if crossings else [])], reuse=True)
    if res.interrupted:
        raise KeyboardInterrupt
    n = sim.n_per_rep
    ev = res.events
    ev_rep = ev["a"] // n
    los = np.bincount(ev_rep[ev["kind"] == "los"], minlength=count)
    pred = np.bincount(ev_rep[ev["kind"] == "predicted"], minlength=count)
    wake = np.bincount(ev_rep[ev["kind"] == "wake"], minlength=count)
    light = np.bincount(ev_rep[ev["kind"] == "min_mass"], minlength=count)
    fuel = np.bincount(np.asarray(sim.setup.rep), weights=np.asarray(res.state.fuel_burnt), minlength=count)
    completed = (tally.started_climb & np.isfinite(tally.t_cruise)) | np.isfinite(tally.t_landed)
    done = np.bincount(np.asarray(sim.setup.rep)[completed], minlength=count)
    flown_s = np.bincount(np.asarray(sim.setup.rep), weights=tally.time_flown, minlength=count)
    rep_of = np.asarray(sim.setup.rep)
    approaches = np.bincount(rep_of[~np.isnan(gate.max_sink)], minlength=count)
    unstable = np.bincount(rep_of[gate.unstable()], minlength=count)
    rows = []
    for r in range(count):
        mh = res.min_h_m[r]
        rows.append({"replication": start + r, "seed": int(seed), "losses_of_separation": int(los[r]),
                     "predicted_conflicts": int(pred[r]),
                     "min_separation_nm": float(units.m_to_nm(mh)) if np.isfinite(mh) else math.nan,
                     "flights_completed": int(done[r]),
                     "flight_hours": float(flown_s[r] / 3600.0),
                     "fuel_kg": float(fuel[r]), "co2_kg": float(co2_kg(fuel[r])), "min_mass_events": int(light[r]),
                     "wake_infringements": int(wake[r]),
                     **_arrival_figures(sim, plan, crossings, r),
                     "approaches": int(approaches[r]), "unstable_approaches": int(unstable[r])})
    # the rows of alerts.csv (callsigns, NM, ft), their run being the replication within the chunk
    cols = alert_columns(ev, sim)
    names = ("replication", *ALERT_COLUMNS[1:])
    events = [dict(zip(names, row, strict=True))
              for row in zip([start + r for r in cols.pop("run")], *cols.values(), strict=True)]
    return rows, events, int(res.aircraft_steps)


def _arrival_figures(sim, plan, crossings, r: int) -> dict:
    """Replication r's stream figures (:data:`ARRIVAL_RUN_COLUMNS`; NaN without a plan)."""
    if plan is None:
        return {c: math.nan for c in ARRIVAL_RUN_COLUMNS}
    from viz_sim.sim.landings import stream_metrics

    n = sim.n_per_rep
    k_of = {cs: k for k, cs in enumerate(sim.callsigns)}
    idx = r * n + np.array([k_of[cs] for cs in plan.callsign])  # (replication-major aircraft)
    return stream_metrics(plan.slot_s, plan.eta_s, crossings.time[idx])


def chunks(runs: int, chunk: int):
    return [(s, min(chunk, runs - s)) for s in range(0, runs, chunk)]


def poisson_rate_ci(k: int, exposure_h: float, level: float = 0.95):
    """Rate per flight hour and its exact (Garwood) confidence interval for a Poisson count."""
    from scipy.stats import chi2

    if exposure_h <= 0:
        return None, None, None
    a = 1.0 - level
    lo = 0.0 if k == 0 else chi2.ppf(a / 2, 2 * k) / 2.0
    hi = chi2.ppf(1 - a / 2, 2 * k + 2) / 2.0
    return k / exposure_h, lo / exposure_h, hi / exposure_h


def binomial_ci(k: int, n: int, level: float = 0.95) -> tuple[float, float]:
    """The exact (Clopper-Pearson) confidence interval of a share k / n."""
    from scipy.stats import beta

    a = 1.0 - level
    lo = 0.0 if k == 0 else float(beta.ppf(a / 2, k, n - k + 1))
    hi = 1.0 if k == n else float(beta.ppf(1 - a / 2, k + 1, n - k))
    return lo, hi


def mean_ci(x, level: float = 0.95):
    """Mean and Student-t confidence interval of the finite values of x."""
    from scipy.stats import t as student

    x = np.asarray(x, float)
    x = x[np.isfinite(x)]
    if x.size == 0:
        return None, None, None
    m = float(x.mean())
    if x.size < 2:
        return m, None, None
    h = float(student.ppf(0.5 + level / 2, x.size - 1) * x.std(ddof=1) / np.sqrt(x.size))
    return m, m - h, m + h


def summarise(rows, name=None) -> dict:
    """Rates per flight hour with 95 % confidence intervals, and the minimum separation."""
    los = sum(r["losses_of_separation"] for r in rows)
    pred = sum(r["predicted_conflicts"] for r in rows)
    hours = sum(r["flight_hours"] for r in rows)
    out = {"replications": len(rows), "flight_hours": round(hours, 6)}
    if name is not None:
        out = {"mix": name, **out}
    wake = sum(r["wake_infringements"] for r in rows)
    for key, k in (("losses_of_separation", los), ("wake_infringements", wake), ("predicted_conflicts", pred)):
        rate, lo, hi = poisson_rate_ci(k, hours)
        out[key] = {"count": k, "per_flight_hour": rate, "ci95": [lo, hi]}
    m, lo, hi = mean_ci([r["min_separation_nm"] for r in rows])
    mins = [r["min_separation_nm"] for r in rows if np.isfinite(r["min_separation_nm"])]
    out["min_separation_nm"] = {"mean": m, "ci95": [lo, hi], "min": min(mins) if mins else None}
    out["flights_completed_mean"] = float(np.mean([r["flights_completed"] for r in rows])) if rows else None
    for key in ("fuel_kg", "co2_kg"):  # per replication: all its flights
        m, lo, hi = mean_ci([r[key] for r in rows])
        out[key] = {"mean": m, "ci95": [lo, hi]}
    out["min_mass_events"] = sum(r["min_mass_events"] for r in rows)
    n_app = sum(r["approaches"] for r in rows)
    if n_app:  # (the stabilised-approach gate: the share of approaches over its limit, Clopper-Pearson)
        k = sum(r["unstable_approaches"] for r in rows)
        out["unstable_approaches"] = {"count": k, "approaches": n_app, "share": k / n_app,
                                      "ci95": list(binomial_ci(k, n_app))}
    if any(np.isfinite(r.get("landings_per_hour", math.nan)) for r in rows):  # (an arrivals block)
        out["arrivals"] = {}
        for key in ARRIVAL_RUN_COLUMNS:
            m, lo, hi = mean_ci([r[key] for r in rows])
            out["arrivals"][key] = {"mean": m, "ci95": [lo, hi]}
    return out


#: the smallest study (replications x flights x steps) spread over processes by default: a spawned
#: process needs 1.4 s to start, and this process flies 10 million aircraft slot-steps in 2-3 s (a
#: 250-replication chunk of arrivals.yaml, 12 million, in 2.7-3.4 s on one thread)
SPREAD_MIN_SLOT_STEPS = 10e6


def default_processes(scn, runs: int) -> int:
    """The processes a study of ``runs`` replications of ``scn`` (over all its mixes) flies on by
    default: this machine's cores, or one for a small study (starting a process would cost more
    than it saves)."""
    work = runs * len(scn.flights) * scn.duration_s / scn.dt_s
    return usable_cores() if work >= SPREAD_MIN_SLOT_STEPS else 1


def _spread_chunk(chunk: int, runs: int, n: int) -> int:
    """The chunk size that gives each of ``n`` workers or processes at least two chunks, so every one
    has work (results do not depend on it)."""
    return max(1, min(chunk, math.ceil(runs / (2 * n))))


def _on_this_machine(source, bada_dir, seed, runs, chunk, named, bar, weather, processes) -> list:
    """The chunks of every mix of ``named`` ((name, mix) pairs) on this process and ``processes - 1``
    worker processes (:func:`viz_sim.jobs.processes.run_shared`: one set of workers for the whole
    study): per mix, {start: chunk result}."""
    parts = chunks(runs, chunk)
    sizes = dict(parts)
    names = [name for name, _mix in named]
    tasks = [((m, s), (source, bada_dir, seed, s, c, mix)) for m, (_n, mix) in enumerate(named) for s, c in parts]
    # (this process flies with the weather it read already; a worker reads its own)
    results = run_shared(run_chunk, tasks, processes,
                         done=None if bar is None else lambda key: bar.update(sizes[key[1]]),
                         label=lambda key: f"replications {key[1]}-{key[1] + sizes[key[1]] - 1}"
                         + (f" of mix {names[key[0]]}" if names[key[0]] else ""),
                         workers_after_first=not warm.cached(), here=lambda *args: run_chunk(*args, weather),
                         # (a worker is handed its chunk's draws: they are cheap here, where scipy is loaded)
                         prepare=lambda args: (*args, None, chunk_draws(*args)))
    return [{s: results[(m, s)] for s, _c in parts} for m in range(len(named))]


def _on_dask(source, bada_dir, seed, runs, chunk, mix, client, bar) -> dict:
    """The chunks of one mix as Dask tasks (retried twice; a chunk that still fails stops the
    study): {start: chunk result}."""
    from distributed import as_completed

    results = {}
    tag = uuid.uuid4().hex[:12]  # keys unique to this study on a shared scheduler
    futs = {client.submit(run_chunk, source, bada_dir, seed, s, c, mix, key=f"viz-sim-mc-{tag}-{s}",
                          retries=2, pure=False): (s, c) for s, c in chunks(runs, chunk)}
    failed = []
    for fut in as_completed(futs):
        s, c = futs[fut]
        try:
            results[s] = fut.result()
        except Exception as exc:  # noqa: BLE001 (reported, not dropped)
            failed.append((s, c, exc))
            continue
        if bar is not None:
            bar.update(c)
    if failed:
        s, c, exc = failed[0]
        missing = sum(c for _, c, _ in failed)
        raise VizSimError(f"{missing} of {runs} replications failed after 2 retries (first: replications "
                          f"{s}-{s + c - 1}: {type(exc).__name__}: {exc})", field="montecarlo")
    return results


def _joined(results: dict, runs: int):
    """One mix's chunk results ({start: (rows, events, aircraft-steps)}) as rows sorted by
    replication, events and aircraft-steps; every replication there once, or an error."""
    rows, events, steps = [], [], 0
    for s in sorted(results):
        r, e, k = results[s]
        rows += r
        events += e
        steps += k
    if len(rows) != runs or [r["replication"] for r in rows] != list(range(runs)):
        raise VizSimError(f"expected {runs} replications, got {len(rows)}", field="montecarlo")
    return rows, events, steps


@dataclasses.dataclass(frozen=True)
class Study:
    """The replications of one study: the scenario (and its BADA directory), the seed, the mixes
    flown (``(None, None)`` for the scenario's own), one row per replication and mix (:data:`RUN_COLUMNS`
    and ``mix``), every event (the alert rows with ``replication`` and ``mix``), and the cost."""

    scenario: object
    bada: object
    file: str
    seed: int
    runs: int
    mixes: list
    rows: list
    events: list
    aircraft_steps: int
    wall_s: float
    #: the processes of this machine that flew it (1 on a Dask cluster: its workers are elsewhere)
    processes: int = 1

    def summary(self) -> dict:
        """Rates per flight hour with 95 % confidence intervals, per mix (plain JSON types; no
        wall time, so the same seed gives the same summary)."""
        scn = self.scenario
        return {"scenario": scn.name, "file": self.file, "seed": self.seed, "runs": self.runs,
                "flights_per_run": len(scn.flights), "duration_s": scn.duration_s,
                "weather_file": None if scn.weather is None else str(scn.weather.file),
                "results": [summarise([r for r in self.rows if r["mix"] == (n or "")], n) for n, _ in self.mixes]}

    def timing(self) -> dict:
        return {"wall_s": round(self.wall_s, 3), "aircraft_steps": self.aircraft_steps, "processes": self.processes,
                "aircraft_steps_per_s": round(self.aircraft_steps / max(self.wall_s, 1e-9), 1)}

    def report(self) -> dict:
        """The summary and the timing (``"timing"``)."""
        return {**self.summary(), "timing": self.timing()}


def run_study(path, runs: int, *, seed=None, mixes=(), workers=None, scheduler=None, chunk: int = 250,
              bada_dir=None, progress=True, weather=None, processes=None) -> Study:
    """R = ``runs`` replications of the scenario file ``path`` (under each of ``mixes``, NAME=TYPE:FRACTION
    strings, if given), on this machine (``processes``: this process and worker ones, one per usable
    core by default; 1: this process alone), on ``workers`` local Dask workers or on the Dask
    ``scheduler``. ``seed``: default the scenario's. Every mix is checked before the first flies."""
    if runs < 1:
        raise VizSimError(f"expected at least one replication, got {runs}", field="--runs")
    source = Source.read(path, weather)  # the text travels with each task (workers may be elsewhere)
    scn, bada = source.load(bada_dir)
    seed = scn.seed if seed is None else int(seed)
    named = [(None, None)]
    variants = [scn]
    if mixes:
        named = named_mixes(mixes)
        variants = [scenario_with_mix(scn, bada, mix) for _name, mix in named]  # every mix checked first
    wx = load_weather(variants, bada)  # (read once, before any replication flies; Dask workers read their own)
    client = cluster = None
    if scheduler is not None or workers is not None:
        from distributed import Client, LocalCluster

        if scheduler is not None:
            client = Client(scheduler)
        else:
            # one thread per worker process, numba's included: N workers on N cores, no oversubscription
            cluster = LocalCluster(n_workers=int(workers), threads_per_worker=1, processes=True,
                                   dashboard_address=None, host="127.0.0.1",
                                   env={"NUMBA_NUM_THREADS": "1", "OMP_NUM_THREADS": "1"})
            client = Client(cluster)
        n_workers = max(len(client.scheduler_info().get("workers", {})), 1)
        chunk = _spread_chunk(chunk, runs, n_workers)
    else:
        if processes is None:
            processes = default_processes(scn, runs * len(named))
        processes = int(processes)
        if processes < 1:
            raise VizSimError(f"expected at least one process, got {processes}", field="--processes")
        if processes > 1:
            chunk = _spread_chunk(chunk, runs, processes)
    t0 = time.perf_counter()
    all_rows, all_events, steps = [], [], 0
    bar = progress_bar(runs * len(named), progress, Path(path).name, unit="run")
    try:
        if client is None:
            per_mix = _on_this_machine(source, bada_dir, seed, runs, chunk, named, bar, wx, processes)
        for k_mix, (name, mix) in enumerate(named):
            got = per_mix[k_mix] if client is None else _on_dask(source, bada_dir, seed, runs, chunk, mix, client, bar)
            rows, events, k = _joined(got, runs)
            for r in rows:
                r["mix"] = name or ""
            for e in events:
                e["mix"] = name or ""
            all_rows += rows
            all_events += events
            steps += k
    finally:
        if bar is not None:
            bar.close()
        if client is not None:
            client.close()
        if cluster is not None:
            cluster.close()
    return Study(scenario=scn, bada=bada, file=str(path), seed=seed, runs=runs, mixes=named, rows=all_rows,
                 events=all_events, aircraft_steps=steps, wall_s=time.perf_counter() - t0,
                 processes=1 if client is not None else processes)


__all__ = ["ARRIVAL_RUN_COLUMNS", "RUN_COLUMNS", "Source", "Study", "binomial_ci", "chunk_draws", "chunks", "draw",
           "mean_ci",
           "perturbed", "poisson_rate_ci", "run_chunk", "run_study", "summarise"]
