"""The ``run`` job: load, build, fly with the sinks attached, write the outputs atomically."""

from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np

from viz_sim import units
from viz_sim.io.tables import AlertRow, TrajectoryWriter, alert_rows, write_alerts, write_flights, write_json
from viz_sim.jobs.common import (
    arrival_columns,
    arrivals_summary,
    final_observer,
    managed,
    output_dir,
    progress_bar,
    record_arrivals,
    run_recorded,
)
from viz_sim.performance.fuel import CO2_PER_KG_FUEL
from viz_sim.scenario.envelope import envelope_warnings
from viz_sim.scenario.loader import load_scenario_with_bada, with_weather
from viz_sim.sim.build import build
from viz_sim.sim.flights import GATE_HEIGHT_M, GATE_SINK_MS, ApproachGate, FlightTally
from viz_sim.sim.loop import n_steps
from viz_sim.sim.state import LANDED


def fuel_summary(sim, flights: dict) -> dict:
    """Fuel and CO2 (kg) for the scenario, per type and per flight (flights: FlightTally.records)."""
    fuel, co2 = np.asarray(flights["fuel_kg"]), np.asarray(flights["co2_kg"])
    per_type = {}
    for t in dict.fromkeys(sim.types):
        k = np.asarray(flights["type"]) == t
        per_type[t] = {"flights": int(k.sum()), "fuel_kg": round(float(fuel[k].sum()), 3),
                       "co2_kg": round(float(co2[k].sum()), 3)}
    return {
        "mass": "falls with the fuel burnt" if sim.config.fuel else "constant (fuel: false): fuel at that mass",
        "co2_per_kg_fuel": CO2_PER_KG_FUEL,
        "total_fuel_kg": round(float(fuel.sum()), 3), "total_co2_kg": round(float(co2.sum()), 3),
        "per_type": per_type,
        "per_flight": {cs: {"fuel_kg": round(float(f), 3), "co2_kg": round(float(c), 3)}
                       for cs, f, c in zip(flights["callsign"], fuel, co2, strict=True)},
    }


def weather_summary(sim, result) -> dict:
    """The air the run flew in: the weather file and what of it was read, or the uniform wind and dT_ISA."""
    wx, scn = sim.config.weather, sim.scenario
    if wx is None:
        return {"file": None, "dt_isa_k": scn.dt_isa_k,
                "wind": None if scn.wind is None else {
                    "from_deg_true": round(float(np.degrees(scn.wind.direction_true_rad)), 3),
                    "speed_kt": round(float(units.ms_to_kt(scn.wind.speed_ms)), 3)}}
    return {**wx.source, "dt_isa_offset_k": scn.dt_isa_k,
            "outside_aircraft_steps": int(result.weather_outside)}


def summary(sim, result, alerts: list[AlertRow], build_s, flights: dict | None = None) -> dict:
    """Counts, minimum separations, fuel and speed, as plain JSON types (aviation units)."""
    st = result.state
    los = [a for a in alerts if a.kind == "los"]
    pred = [a for a in alerts if a.kind == "predicted"]
    left = int(np.count_nonzero(flights["end_state"] == "left")) if flights is not None else \
        int(np.count_nonzero((st.phase == LANDED) & (sim.setup.leave_t <= st.t)))
    landed = int(np.count_nonzero(st.phase == LANDED)) - left
    min_h = float(np.min(result.min_h_m)) if np.isfinite(result.min_h_m).any() else None
    return {
        "scenario": sim.scenario.name,
        "file": str(sim.scenario.file),
        "flights": sim.n_per_rep,
        "replications": sim.n_reps,
        "duration_s": sim.scenario.duration_s,
        "dt_s": sim.config.dt,
        "simulated_s": result.sim_s,
        "interrupted": result.interrupted,
        "losses_of_separation": len(los),
        "predicted_conflicts": len(pred),
        "wake_infringements": sum(a.kind == "wake" for a in alerts),
        "min_separation": {
            "horizontal_nm_within_vertical_minimum":
                None if min_h is None else min_h / units.NM,
            "in_loss_min_h_nm": min((a.min_h_nm for a in los), default=None),
            "in_loss_min_v_ft": min((a.min_v_ft for a in los), default=None),
        },
        "landed": landed,
        "left": left,
        "min_mass_events": sum(a.kind == "min_mass" for a in alerts),
        **({"fuel": fuel_summary(sim, flights)} if flights is not None else {}),
        "weather": weather_summary(sim, result),
        "steps": result.steps,
        "aircraft_steps": result.aircraft_steps,
        "wall_s": round(result.wall_s, 4),
        "build_s": round(build_s, 4),
        "first_step_s": round(result.first_step_s, 4),  # (compiling, on a first run)
        "aircraft_steps_per_s": round(result.aircraft_steps_per_s, 1),  # (after the first step)
    }


def approach_summary(sim, gate: ApproachGate) -> dict:
    """summary.json's ``approaches``: the stabilised-approach gate (:class:`ApproachGate`), how many
    approaches went through it, which of them sank faster than its limit and the greatest sink rate."""
    through = ~np.isnan(gate.max_sink)
    bad = gate.unstable()
    names = np.asarray(sim.callsigns * sim.n_reps, dtype=object)
    return {"gate_ft": round(float(units.m_to_ft(GATE_HEIGHT_M)), 1),
            "sink_limit_fpm": round(float(units.ms_to_fpm(GATE_SINK_MS)), 1),
            "through_gate": int(through.sum()), "unstable": int(bad.sum()),
            "unstable_flights": [str(c) for c in names[bad]],
            "max_sink_fpm": round(float(units.ms_to_fpm(np.nanmax(gate.max_sink))), 1) if through.any() else None}


def run_scenario(path, out_dir=None, every=1, bada_dir=None, progress=True, echo=print,
                 picture=True, record=None, weather=None) -> int:
    """Run one scenario; returns the exit code (0, or 130 if interrupted).

    ``out_dir``: the tables (and picture); ``record``: a :class:`~viz_sim.io.rerun_out.RecordTo`
    for the Rerun recording, or None. At least one of the two. ``weather``: a weather file
    (``--weather``, in place of the scenario's)."""
    t0 = time.perf_counter()
    scn, bada = load_scenario_with_bada(path, bada_dir)
    for line in envelope_warnings(scn, bada):
        echo(line)
    scn, plan = managed(with_weather(scn, weather), bada, echo)
    sim = build(scn, bada)
    build_s = time.perf_counter() - t0
    final = final_observer(sim, plan)
    out = output_dir(out_dir) if out_dir is not None else None
    writer = bar = None
    tally = FlightTally(sim)
    gate = ApproachGate(sim)
    try:
        writer = TrajectoryWriter(out / "trajectories.parquet", sim, every=every) if out else None
        bar = progress_bar(n_steps(sim), progress, Path(path).name)
        result, recording = run_recorded(sim, record, [tally, gate, *([writer] if writer else []),
                                                       *([final] if final else [])], bar, echo)
    except BaseException:
        if writer is not None:
            writer.abort()
        raise
    finally:
        if bar is not None:
            bar.close()
    rrd = record.save if record is not None else None
    alerts = alert_rows(result.events, sim)
    flights = tally.records(sim)
    flights.update(sink_below_gate_m_s=gate.max_sink, unstable_approach=gate.unstable())
    summ = summary(sim, result, alerts, build_s, flights)
    summ["approaches"] = approach_summary(sim, gate)
    if plan is not None:
        flights.update(arrival_columns(sim, plan, final))
        summ["arrivals"] = arrivals_summary(sim, plan, final)
        if recording is not None:
            record_arrivals(recording.rec, sim, plan, flights, vz_scale=record.vz_scale)
    if out is not None:
        writer.close()
        write_alerts(out / "alerts.csv", alerts)
        write_flights(out / "flights.csv", flights)
        if rrd is not None:
            summ["recording"] = str(rrd)
        write_json(out / "summary.json", summ)
        if picture:
            import pyarrow.parquet as pq

            from viz_sim.io.plots import run_figure, weather_arrows

            cols = ["run", "t_s", "callsign", "lat_deg", "lon_deg", "alt_ft", "phase"]
            table = pq.read_table(out / "trajectories.parquet", columns=cols).to_pydict()
            wind = None
            if sim.config.weather is not None and table["t_s"]:  # the field at the median altitude flown, mid-run
                wind = weather_arrows(sim.config.weather, table["lat_deg"], table["lon_deg"],
                                      float(np.median(table["alt_ft"])), 0.5 * result.sim_s)
            run_figure(table, alerts, f"{scn.name}: {summ['losses_of_separation']} losses of "
                       f"separation, {summ['landed']} landed", out / "overview.png", wind=wind)
            ap = summ["approaches"]
            if ap["through_gate"]:  # (the approaches against the glide path and the gate)
                from viz_sim.io.plots import approach_figure

                rwys = [(r.threshold.lat_deg, r.threshold.lon_deg, float(units.m_to_ft(r.elevation_m)),
                         math.degrees(r.glide_rad)) for r in scn.runways.values()]
                approach_figure(table, rwys, ap["unstable_flights"],
                                f"{scn.name}: {ap['unstable']} of {ap['through_gate']} approaches unstable",
                                out / "approaches.png", ap["gate_ft"], ap["sink_limit_fpm"])
    where = ([f"{out}/"] if out is not None else []) + ([str(rrd)] if rrd is not None else [])
    compiling = f", {result.first_step_s:.0f} s of it compiling" if result.first_step_s > 2.0 else ""
    echo(f"{scn.name}: {summ['flights']} flights, {result.sim_s:g} s simulated in "
         f"{result.wall_s:.2f} s{compiling} ({summ['aircraft_steps_per_s']:.0f} aircraft-steps/s); "
         f"{summ['losses_of_separation']} losses of separation, {summ['wake_infringements']} wake "
         f"infringements, {summ['predicted_conflicts']} predicted conflicts, {summ['landed']} landed; "
         f"{summ['fuel']['total_fuel_kg']:,.0f} kg fuel, "
         f"{summ['fuel']['total_co2_kg']:,.0f} kg CO2 -> {', '.join(where) or 'the viewer'}")
    if plan is not None:
        a = summ["arrivals"]
        echo(f"arrivals to {a['runway']}: {a['landed']} of {a['managed']} landed, "
             + (f"{a['landings_per_hour']:.1f} landings per hour over the saturated period "
                f"({a['saturated_period']['landings']} landings"
                + (f"; its analytic capacity {a['capacity']['landings_per_hour']:.1f}, "
                   f"{a['capacity']['sequence_landings_per_hour']:.1f} over its own sequence, "
                   f"{a['capacity']['profiles_landings_per_hour']:.1f} on its speed profiles, "
                   f"{a['capacity']['schedule_landings_per_hour']:.1f} on the approach's speed schedule"
                   if a["capacity"] else "")
                + "), " if a["landings_per_hour"] else "")
             + f"delay mean {a['delay']['mean_s']} s, 95th percentile {a['delay']['p95_s']} s; "
             f"{a['spacing_below_minimum_at_threshold']} spacings at the threshold below their minimum")
    ap = summ["approaches"]
    if ap["unstable"]:
        echo(f"warning: {ap['unstable']} of {ap['through_gate']} approaches unstable: sinking faster than "
             f"{ap['sink_limit_fpm']:,.0f} ft/min below {ap['gate_ft']:,.0f} ft above the threshold (up to "
             f"{ap['max_sink_fpm']:,.0f} ft/min: {', '.join(ap['unstable_flights'][:5])}"
             f"{', ...' if ap['unstable'] > 5 else ''}; flights.csv: unstable_approach)")
    if result.weather_outside:
        echo(f"warning: {result.weather_outside:,} aircraft-steps flew outside the weather file's grid, on its edge "
             "values (summary.json: weather.outside_aircraft_steps)")
    if record is not None and record.serve and not result.interrupted:
        _serve_until_interrupted(echo)
    if recording is not None:
        recording.close()
    if rrd is not None:
        echo(f"open the recording with: rerun {rrd}")
    if result.interrupted:
        echo("interrupted: the outputs hold what was simulated (summary.json: interrupted=true)")
        return 130
    return 0


def _serve_until_interrupted(echo) -> None:
    echo("serving the recording; press Ctrl-C to stop")
    try:
        while True:
            time.sleep(3600)
    except KeyboardInterrupt:
        pass
