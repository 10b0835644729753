"""Monte Carlo: R stochastic replications of one scenario, batched through the stepper on its
replication axis, and their statistics (the paper's purpose: how often aircraft come close).

* The scenario's ``stochastic`` block names distributions (:mod:`viz_sim.scenario.stochastic`) for the
  spawn time offset, a position offset, the IAS offset, the commanded climb Vv and av, the mass
  fraction and a pilot delay of every command; ``per_type`` and ``per_flight`` override them.
* Replication k draws from its own stream ``stochastic.stream(seed, k)`` (numpy SeedSequence spawn
  key k), one uniform per flight per quantity in a fixed order, so its inputs, and so its result,
  do not depend on how many replications run together, on the chunking or on the worker count.
* Replications run in chunks of ``chunk`` (one batch of arrays each, memory bounded); chunks run
  in-process, on a local Dask cluster (``workers``) or on an existing one (``scheduler``).
"""

from __future__ import annotations

import dataclasses
import math
import uuid
from pathlib import Path

import numpy as np
import yaml

from viz_sim import units
from viz_sim.errors import VizSimError
from viz_sim.io.tables import ALERT_COLUMNS, alert_rows
from viz_sim.sim.state import CLIMB, CRUISE, LANDED

#: the quantities of the ``stochastic`` block, in draw order (fixed: streams stay aligned)
QUANTITIES = ("spawn_offset_s", "position_offset_nm", "position_bearing_deg", "ias_offset_kt",
              "climb_vv_fpm", "av_cmd_fpm_s", "mass_fraction", "pilot_delay_s", "dt_isa_k")
#: drawn once per replication (its first uniform), for every flight of it
PER_REPLICATION = ("dt_isa_k",)
UNITS = {"spawn_offset_s": "s", "position_offset_nm": "NM", "position_bearing_deg": "deg", "ias_offset_kt": "kt",
         "climb_vv_fpm": "ft/min", "av_cmd_fpm_s": "ft/min/s", "mass_fraction": "", "pilot_delay_s": "s",
         "dt_isa_k": "K"}
RUN_COLUMNS = ("replication", "seed", "losses_of_separation", "predicted_conflicts", "min_separation_nm",
               "flights_completed", "flight_hours")


@dataclasses.dataclass(frozen=True)
class StochasticSpec:
    """Distributions per quantity: global, per type and per flight (callsign)."""

    base: dict
    per_type: dict
    per_flight: dict

    def dist_for(self, quantity, callsign, typ):
        for table, key in ((self.per_flight, callsign), (self.per_type, typ)):
            if quantity in table.get(key, {}):
                return table[key][quantity]
        return self.base.get(quantity)


def _python(node):
    return yaml.SafeLoader("").construct_object(node, deep=True)


@dataclasses.dataclass(frozen=True)
class Source:
    """A scenario as text, so a Dask task carries it to workers on other machines (which do not
    see the submitting machine's files). ``base_dir`` anchors a relative ``bada_dir``."""

    text: str
    name: str
    base_dir: str

    @classmethod
    def read(cls, path) -> Source:
        from viz_sim.scenario.loader import _read

        return cls(_read(path), str(path), str(Path(path).resolve().parent))

    def load(self, bada_dir=None):
        """(Scenario, BadaDirectory), as ``load_scenario_with_bada`` does for a file."""
        from viz_sim.performance.bada3 import load_bada_dir
        from viz_sim.scenario.loader import load_scenario_text

        first = load_scenario_text(self.text, self.name, base_dir=self.base_dir) if bada_dir is None else None
        bada = load_bada_dir(bada_dir if bada_dir is not None else first.bada_dir)
        return load_scenario_text(self.text, self.name, bada, base_dir=self.base_dir), bada


def load_stochastic(path, text: str | None = None) -> StochasticSpec:
    """The ``stochastic`` block of a scenario file (or its ``text``; empty if none). Errors name
    FILE:LINE and the field."""
    from viz_sim.scenario.stochastic import parse_dist

    text = Path(path).read_text(encoding="utf-8") if text is None else text
    root = yaml.compose(text, Loader=yaml.SafeLoader)
    node = None
    if isinstance(root, yaml.MappingNode):
        for k, v in root.value:
            if k.value == "stochastic":
                node = v
    if node is None:
        return StochasticSpec({}, {}, {})

    def err(msg, n, field):
        return VizSimError(msg, file=str(path), line=n.start_mark.line + 1, field=field)

    def block(n, where, allow_nested):
        if not isinstance(n, yaml.MappingNode):
            raise err("expected a mapping of quantity: distribution", n, where)
        out, nested = {}, {"per_type": {}, "per_flight": {}}
        for k, v in n.value:
            key = k.value
            field = f"{where}.{key}"
            if allow_nested and key in nested:
                if not isinstance(v, yaml.MappingNode):
                    raise err("expected a mapping of NAME: {quantity: distribution}", v, field)
                for nk, nv in v.value:
                    nested[key][nk.value] = block(nv, f"{field}.{nk.value}", False)[0]
                continue
            if not allow_nested and key in PER_REPLICATION:
                raise err(f"{key} is drawn once per replication: give it at the top of the block", k, field)
            if key not in QUANTITIES:
                raise err(f"unknown quantity {key!r}; expected one of {', '.join(QUANTITIES)}"
                          + (", per_type, per_flight" if allow_nested else ""), k, field)
            try:
                out[key] = parse_dist(_python(v), field, UNITS[key])
            except ValueError as exc:
                raise err(str(exc), v, field) from None
        return out, nested

    base, nested = block(node, "stochastic", True)
    return StochasticSpec(base, nested["per_type"], nested["per_flight"])


def draw(spec: StochasticSpec, sim, seed: int, reps) -> dict:
    """Per-flight draws of replications ``reps`` (global indices): {quantity: (len(reps), n)}."""
    from viz_sim.scenario.stochastic import stream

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
    for row, k in enumerate(reps):
        rng = stream(seed, int(k))
        for q in QUANTITIES:
            u = rng.random(n)  # always n uniforms per quantity: the stream does not depend on the spec
            for d, idx in groups[q]:
                out[q][row, idx] = d.from_uniform(u[:1] if q in PER_REPLICATION else u[idx])
    return out


def perturbed(sim, spec: StochasticSpec, seed: int, reps):
    """``sim`` (built with ``len(reps)`` replications) with replication r's draws applied."""
    from viz_sim.physics.geodesy import advance
    from viz_sim.sim.build import initialise
    from viz_sim.sim.commands import CommandTable

    n, R = sim.n_per_rep, len(reps)
    if len(sim.setup.spawn_t) != R * n:
        raise ValueError(f"the simulation holds {len(sim.setup.spawn_t) // n} replications, not {R}")
    d = {q: v.reshape(-1) for q, v in draw(spec, sim, seed, reps).items()}  # flat: rep-major
    st, su = sim.state, sim.setup

    spawn = np.maximum(su.spawn_t + np.nan_to_num(d["spawn_offset_s"]), 0.0)
    mass = np.where(np.isnan(d["mass_fraction"]), su.mass,
                    su.coef.mass_min + d["mass_fraction"] * (su.coef.mass_max - su.coef.mass_min))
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
    st2 = st.replace(lat=lat, lon=lon, ias=ias, spawned=spawn <= 1e-9,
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


class _Tally:
    """Per replication: flight time (active aircraft-steps) and completed flights."""

    def __init__(self, sim):
        self.rep = np.asarray(sim.setup.rep)
        self.R = sim.n_reps
        self.active_steps = np.zeros(self.R)
        self.dt = sim.config.dt
        self.climbing = np.asarray(sim.state.phase) == CLIMB
        self.reached = np.zeros(len(self.rep), bool)
        self.landed = np.zeros(len(self.rep), bool)

    def __call__(self, state, monitor=None):
        act = state.spawned & (state.phase != LANDED)
        self.active_steps += np.bincount(self.rep[act], minlength=self.R)
        self.reached |= self.climbing & (state.phase == CRUISE)
        self.landed |= state.phase == LANDED

    def completed(self):
        return np.bincount(self.rep[self.reached | self.landed], minlength=self.R)


def run_chunk(source, bada_dir, seed: int, start: int, count: int, mix=None, backend="numba"):
    """Replications ``start .. start + count - 1`` of ``source`` (a :class:`Source` or a path):
    (runs rows, events rows, aircraft-steps). A pure function of its arguments (a Dask task)."""
    from viz_sim.sim.build import build
    from viz_sim.sim.loop import run

    source = source if isinstance(source, Source) else Source.read(source)
    scn, bada = source.load(bada_dir)
    if mix is not None:
        from viz_sim.jobs.compare import scenario_with_mix

        scn = scenario_with_mix(scn, bada, mix)
    spec = load_stochastic(source.name, source.text)
    sim = perturbed(build(scn, bada, n_reps=count), spec, seed, range(start, start + count))
    tally = _Tally(sim)
    res = run(sim, observers=[tally], backend=backend)
    if res.interrupted:
        raise KeyboardInterrupt
    n = sim.n_per_rep
    ev = res.events
    ev_rep = ev["a"] // n
    los = np.bincount(ev_rep[ev["kind"] == "los"], minlength=count)
    pred = np.bincount(ev_rep[ev["kind"] == "predicted"], minlength=count)
    done = tally.completed()
    rows = []
    for r in range(count):
        mh = res.min_h_m[r]
        rows.append({"replication": start + r, "seed": int(seed), "losses_of_separation": int(los[r]),
                     "predicted_conflicts": int(pred[r]),
                     "min_separation_nm": float(units.m_to_nm(mh)) if np.isfinite(mh) else math.nan,
                     "flights_completed": int(done[r]),
                     "flight_hours": float(tally.active_steps[r] * tally.dt / 3600.0)})
    # the rows of alerts.csv (callsigns, NM, ft), their run being the replication within the chunk
    events = [{"replication": start + a[0], **dict(zip(ALERT_COLUMNS[1:], a[1:], strict=True))}
              for a in alert_rows(ev, sim)]
    return rows, events, int(res.aircraft_steps)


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
    for key, k in (("losses_of_separation", los), ("predicted_conflicts", pred)):
        rate, lo, hi = poisson_rate_ci(k, hours)
        out[key] = {"count": k, "per_flight_hour": rate, "ci95": [lo, hi]}
    m, lo, hi = mean_ci([r["min_separation_nm"] for r in rows])
    mins = [r["min_separation_nm"] for r in rows if np.isfinite(r["min_separation_nm"])]
    out["min_separation_nm"] = {"mean": m, "ci95": [lo, hi], "min": min(mins) if mins else None}
    out["flights_completed_mean"] = float(np.mean([r["flights_completed"] for r in rows])) if rows else None
    return out


# ------------------------------------------------------------------------------------ the study


def _run_all(path, bada_dir, seed, runs, chunk, mix, client, bar):
    """All chunks of one mix: rows sorted by replication, events, aircraft-steps. With a Dask
    ``client`` the chunks are tasks (retried twice); a chunk that still fails stops the study."""
    parts = chunks(runs, chunk)
    results = {}
    if client is None:
        for start, count in parts:
            results[start] = run_chunk(path, bada_dir, seed, start, count, mix)
            if bar is not None:
                bar.update(count)
    else:
        from distributed import as_completed

        tag = uuid.uuid4().hex[:12]  # keys unique to this study on a shared scheduler
        futs = {client.submit(run_chunk, path, bada_dir, seed, s, c, mix, key=f"viz-sim-mc-{tag}-{s}",
                              retries=2, pure=False): (s, c) for s, c in parts}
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
    rows, events, steps = [], [], 0
    for s, _c in parts:
        r, e, k = results[s]
        rows += r
        events += e
        steps += k
    if len(rows) != runs or [r["replication"] for r in rows] != list(range(runs)):
        raise VizSimError(f"expected {runs} replications, got {len(rows)}", field="montecarlo")
    return rows, events, steps


def montecarlo(path, runs: int, *, seed=None, mixes=(), workers=None, scheduler=None, out_dir=None,
               record_worst: int = 0, chunk: int = 250, bada_dir=None, progress=True, echo=print) -> dict:
    """Run the study; write ``DIR/runs.parquet``, ``events.parquet``, ``summary.json``,
    ``min_separation.png`` (and ``worst-<i>.rrd``). Returns the summary."""
    import time

    from viz_sim.jobs.run import progress_bar

    if runs < 1:
        raise VizSimError(f"expected at least one replication, got {runs}", field="--runs")
    source = Source.read(path)  # the text travels with each task (workers may be elsewhere)
    scn, bada = source.load(bada_dir)
    load_stochastic(path, source.text)  # fail early on a bad block
    seed = scn.seed if seed is None else int(seed)
    named = [(None, None)]
    if mixes:
        from viz_sim.jobs.compare import named_mixes, scenario_with_mix

        named = named_mixes(mixes)
        for _name, mix in named:
            scenario_with_mix(scn, bada, mix)  # every mix checked before the first flies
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
        # at least two chunks per worker, so every worker has work (results do not depend on it)
        n_workers = max(len(client.scheduler_info().get("workers", {})), 1)
        chunk = max(1, min(chunk, math.ceil(runs / (2 * n_workers))))
    t0 = time.perf_counter()
    all_rows, all_events, steps = [], [], 0
    bar = progress_bar(runs * len(named), progress, Path(path).name, unit="run")
    try:
        for name, mix in named:
            rows, events, k = _run_all(source, bada_dir, seed, runs, chunk, mix, client, bar)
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
    wall = time.perf_counter() - t0
    summary = {"scenario": scn.name, "file": str(path), "seed": seed, "runs": runs,
               "flights_per_run": len(scn.flights), "duration_s": scn.duration_s,
               "results": [summarise([r for r in all_rows if r["mix"] == (n or "")], n) for n, _ in named]}
    timing = {"wall_s": round(wall, 3), "aircraft_steps": steps,
              "aircraft_steps_per_s": round(steps / max(wall, 1e-9), 1)}
    if out_dir is not None:
        from viz_sim.jobs.run import _output_dir

        out = _output_dir(out_dir)
        _write_tables(out, all_rows, all_events, summary)
        _histogram(out / "min_separation.png", all_rows, [n for n, _ in named], scn.name, runs)
        if record_worst:
            _record_worst(path, bada_dir, seed, all_rows, named, record_worst, out, echo)
    for res in summary["results"]:
        lo = res["losses_of_separation"]
        ci = lo["ci95"]
        echo(f"{res.get('mix') or scn.name}: {res['replications']} runs, {res['flight_hours']:.1f} flight h, "
             f"{lo['count']} losses of separation = {lo['per_flight_hour'] or 0:.4f} per flight h "
             f"(95 % CI {ci[0] or 0:.4f}-{ci[1] or 0:.4f}); closest approach "
             + ("none within the vertical minimum" if res["min_separation_nm"]["min"] is None
                else f"{res['min_separation_nm']['min']:.3f} NM"))
    echo(f"{runs * len(named)} replications in {wall:.1f} s ({runs * len(named) / max(wall, 1e-9):.1f} runs/s, "
         f"{timing['aircraft_steps_per_s']:.0f} aircraft-steps/s)")
    return {**summary, "timing": timing}


def _write_tables(out, rows, events, summary):
    import pyarrow as pa
    import pyarrow.parquet as pq

    from viz_sim.io.atomic import atomic_path
    from viz_sim.io.tables import write_json

    cols = ("mix",) + RUN_COLUMNS
    t = pa.table({c: [r[c] for r in rows] for c in cols})
    with atomic_path(out / "runs.parquet") as tmp:
        pq.write_table(t, tmp)
    events = sorted(events, key=lambda e: (e["mix"], e["replication"], e["start_s"], e["kind"], e["callsign_a"],
                                            e["callsign_b"]))  # (the same order however it was chunked)
    ecols = ("mix", "replication", "kind", "callsign_a", "callsign_b", "start_s", "end_s", "min_h_nm",
             "min_v_ft", "t_min_s")
    schema = pa.schema([("mix", pa.string()), ("replication", pa.int64()), ("kind", pa.string()),
                        ("callsign_a", pa.string()), ("callsign_b", pa.string())]
                       + [(c, pa.float64()) for c in ecols[5:]])
    et = pa.table({c: [e[c] for e in events] for c in ecols}, schema=schema)
    with atomic_path(out / "events.parquet") as tmp:
        pq.write_table(et, tmp)
    write_json(out / "summary.json", summary)  # (no wall time: the same seed gives the same file)


def _histogram(path, rows, names, title, runs):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from viz_sim.io.atomic import atomic_path

    fig, ax = plt.subplots(figsize=(8, 4.5))
    vals = [[r["min_separation_nm"] for r in rows if r["mix"] == (n or "") and np.isfinite(r["min_separation_nm"])]
            for n in names]
    allv = [v for vs in vals for v in vs]
    bins = np.linspace(0, max(allv + [6.0]), 40)
    for n, v in zip(names, vals, strict=True):
        ax.hist(v, bins=bins, alpha=0.6, label=f"{n or 'scenario'} ({len(v)} of {runs})")
    ax.axvline(5.0, color="red", lw=1, ls="--", label="5 NM minimum")
    ax.set_xlabel("closest horizontal approach within 1,000 ft per replication (NM)")
    ax.set_ylabel("replications")
    ax.set_title(f"{title}: minimum separation")
    ax.legend()
    fig.tight_layout()
    with atomic_path(path, suffix=".png") as tmp:
        fig.savefig(tmp, format="png", dpi=110)
    plt.close(fig)


def _record_worst(path, bada_dir, seed, rows, named, k, out, echo):
    """Fly again, one at a time, the k replications with the smallest minimum separation and record
    each to DIR/worst-<i>.rrd (the same draws: replication j's stream)."""
    from viz_sim.io.rerun_out import RecordTo, run_recorded
    from viz_sim.scenario.loader import load_scenario_with_bada
    from viz_sim.sim.build import build

    finite = [r for r in rows if np.isfinite(r["min_separation_nm"])]
    worst = sorted(finite, key=lambda r: (r["min_separation_nm"], r["mix"], r["replication"]))[:k]
    scn0, bada = load_scenario_with_bada(path, bada_dir)
    spec = load_stochastic(path)
    mixes = dict(named)
    for i, r in enumerate(worst, 1):
        scn = scn0
        if r["mix"]:
            from viz_sim.jobs.compare import scenario_with_mix

            scn = scenario_with_mix(scn0, bada, mixes[r["mix"]])
        sim = perturbed(build(scn, bada, n_reps=1), spec, seed, [r["replication"]])
        target = out / f"worst-{i}.rrd"
        _result, rec = run_recorded(sim, RecordTo(save=target), echo=echo,
                                    recording_name=f"{scn.name} replication {r['replication']} {r['mix']}".strip())
        rec.close()
        echo(f"{target}: replication {r['replication']} {r['mix']} (min {r['min_separation_nm']:.2f} NM)")
