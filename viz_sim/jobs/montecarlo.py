"""The ``montecarlo`` job: the study of :mod:`viz_sim.jobs.study` (R stochastic replications of a
scenario, per fleet mix), its tables, histogram and summary, and the closest replications flown
again with their Rerun recordings."""

from __future__ import annotations

import numpy as np

from viz_sim.io.atomic import atomic_path
from viz_sim.io.plots import min_separation_figure, save_png
from viz_sim.io.rerun_out import RecordTo
from viz_sim.io.tables import ALERT_COLUMNS, write_json
from viz_sim.jobs.common import output_dir, run_recorded
from viz_sim.jobs.study import ARRIVAL_RUN_COLUMNS, RUN_COLUMNS, Study, perturbed, planned, run_study
from viz_sim.scenario.mixes import scenario_with_mix
from viz_sim.sim.build import build

#: the columns of events.parquet: the mix, the replication, then those of alerts.csv after its ``run``
EVENT_COLUMNS = ("mix", "replication", *ALERT_COLUMNS[1:])


def montecarlo(path, runs: int, *, seed=None, mixes=(), processes=None, workers=None, scheduler=None, out_dir=None,
               record_worst: int = 0, chunk: int = 250, bada_dir=None, progress=True, echo=print,
               weather=None, view=None) -> dict:
    """Run the study; write ``DIR/runs.parquet``, ``events.parquet``, ``summary.json``,
    ``min_separation.png`` (and ``worst-<i>.rrd``). Returns the summary (and ``"timing"``)."""
    study = run_study(path, runs, seed=seed, mixes=mixes, processes=processes, workers=workers, scheduler=scheduler,
                      chunk=chunk, bada_dir=bada_dir, progress=progress, weather=weather)
    scn, summary, timing = study.scenario, study.summary(), study.timing()
    if out_dir is not None:
        out = output_dir(out_dir)
        _write_tables(out, study.rows, study.events, summary)
        values = [(n, [r["min_separation_nm"] for r in study.rows
                       if r["mix"] == (n or "") and np.isfinite(r["min_separation_nm"])]) for n, _ in study.mixes]
        save_png(min_separation_figure(values, runs, scn.name, scn.separation), out / "min_separation.png", 110)
        if record_worst:
            _record_worst(study, record_worst, out, echo, view)
    for res in summary["results"]:
        lo = res["losses_of_separation"]
        ci = lo["ci95"]
        echo(f"{res.get('mix') or scn.name}: {res['replications']} runs, {res['flight_hours']:.1f} flight h, "
             f"{lo['count']} losses of separation = {lo['per_flight_hour'] or 0:.4f} per flight h "
             f"(95 % CI {ci[0] or 0:.4f}-{ci[1] or 0:.4f}); wake infringements "
             f"{_rate_text(res['wake_infringements'])}; closest approach "
             + ("none within the vertical minimum" if res["min_separation_nm"]["min"] is None
                else f"{res['min_separation_nm']['min']:.3f} NM")
             + f"; fuel {_mean_ci_text(res['fuel_kg'])} kg, CO2 {_mean_ci_text(res['co2_kg'])} kg per run")
        ua = res.get("unstable_approaches")
        if ua and ua["count"]:
            echo(f"  unstable approaches (sinking over 1,000 ft/min below 1,000 ft): {ua['count']} of "
                 f"{ua['approaches']} = {100 * ua['share']:.1f} % (95 % CI {100 * ua['ci95'][0]:.1f}-"
                 f"{100 * ua['ci95'][1]:.1f} %)")
        arr = res.get("arrivals")
        if arr:
            echo(f"  arrivals: {_mean_ci_text(arr['landings_per_hour'], 1)} landings per hour, delay mean "
                 f"{_mean_ci_text(arr['mean_delay_s'])} s, 95th percentile {_mean_ci_text(arr['p95_delay_s'])} s")
    n_runs, wall = runs * len(study.mixes), study.wall_s
    procs = timing["processes"]
    echo(f"{n_runs} replications in {wall:.1f} s ({n_runs / max(wall, 1e-9):.1f} runs/s, "
         f"{timing['aircraft_steps_per_s']:.0f} aircraft-steps/s"
         + (f", {procs} processes)" if procs > 1 else ")"))
    return {**summary, "timing": timing}


def _rate_text(stat) -> str:
    ci = stat["ci95"]
    return (f"{stat['count']} = {stat['per_flight_hour'] or 0:.4f} per flight h "
            f"(95 % CI {ci[0] or 0:.4f}-{ci[1] or 0:.4f})")


def _mean_ci_text(stat, digits: int = 0) -> str:
    m, (lo, hi) = stat["mean"], stat["ci95"]
    if m is None:
        return "-"
    return f"{m:,.{digits}f}" + (f" (95 % CI {lo:,.{digits}f}-{hi:,.{digits}f})" if lo is not None else "")


def _write_tables(out, rows, events, summary):
    import pyarrow as pa
    import pyarrow.parquet as pq

    cols = ("mix",) + RUN_COLUMNS
    # (the arrival figures: null, not NaN, without an arrivals block or a saturated period)
    t = pa.table({c: pa.array([None if not np.isfinite(r[c]) else r[c] for r in rows], pa.float64())
                  if c in ARRIVAL_RUN_COLUMNS else [r[c] for r in rows] for c in cols})
    with atomic_path(out / "runs.parquet") as tmp:
        pq.write_table(t, tmp)
    events = sorted(events, key=lambda e: (e["mix"], e["replication"], e["start_s"], e["kind"], e["callsign_a"],
                                            e["callsign_b"]))  # (the same order however it was chunked)
    schema = pa.schema([("mix", pa.string()), ("replication", pa.int64()), ("kind", pa.string()),
                        ("callsign_a", pa.string()), ("callsign_b", pa.string())]
                       + [(c, pa.float64()) for c in EVENT_COLUMNS[5:]])
    # (required_nm: a wake event's minimum; null, not NaN, for the other kinds)
    et = pa.table({c: [None if c == "required_nm" and not np.isfinite(e[c]) else e[c] for e in events]
                   for c in EVENT_COLUMNS}, schema=schema)
    with atomic_path(out / "events.parquet") as tmp:
        pq.write_table(et, tmp)
    write_json(out / "summary.json", summary)  # (no wall time: the same seed gives the same file)


def _record_worst(study: Study, k: int, out, echo, view=None):
    """Fly again, one at a time, the k replications with the smallest minimum separation and record
    each to DIR/worst-<i>.rrd (the same draws: replication j's stream)."""
    finite = [r for r in study.rows if np.isfinite(r["min_separation_nm"])]
    worst = sorted(finite, key=lambda r: (r["min_separation_nm"], r["mix"], r["replication"]))[:k]
    scn0, bada = study.scenario, study.bada
    mixes = dict(study.mixes)
    for i, r in enumerate(worst, 1):
        scn = planned(scenario_with_mix(scn0, bada, mixes[r["mix"]]) if r["mix"] else scn0, bada)
        sim = perturbed(build(scn, bada, n_reps=1), scn.stochastic, study.seed, [r["replication"]])
        target = out / f"worst-{i}.rrd"
        _result, rec = run_recorded(sim, RecordTo(save=target, **(view or {})), echo=echo,
                                    recording_name=f"{scn.name} replication {r['replication']} {r['mix']}".strip())
        rec.close()
        echo(f"{target}: replication {r['replication']} {r['mix']} (min {r['min_separation_nm']:.2f} NM)")


__all__ = ["EVENT_COLUMNS", "montecarlo"]
