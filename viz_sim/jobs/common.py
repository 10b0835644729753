"""What the jobs share: the progress bar, the output folder, and flying a simulation with its
observers and (optionally) its Rerun recording. A job imports this module and the layers below,
never another job."""

from __future__ import annotations

import os
import sys
from pathlib import Path

import numpy as np

from viz_sim.errors import VizSimError
from viz_sim.io.rerun_out import Recording, RecordTo
from viz_sim.sim import loop


def progress_bar(total: int, enabled: bool, desc: str, unit: str = "step"):
    """A tqdm bar on stderr (rate and ETA), or None."""
    if not enabled:
        return None
    from tqdm import tqdm

    return tqdm(total=total, desc=desc, unit=unit, file=sys.stderr, dynamic_ncols=True,
                mininterval=0.5, smoothing=0.1)


def output_dir(out_dir) -> Path:
    """The ``--out`` folder, created if need be; a VizSimError if it cannot be written."""
    out = Path(out_dir)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise VizSimError(f"cannot create the output folder: {exc.strerror}", file=str(out),
                          field="--out") from exc
    if not os.access(out, os.W_OK):
        raise VizSimError("the output folder is not writable", file=str(out), field="--out")
    return out


def run_recorded(sim, record: RecordTo | None, observers=(), progress=None, echo=print,
                 recording_name: str | None = None, timings: dict | None = None):
    """Fly ``sim`` with ``observers`` and, when ``record`` is given, its Rerun recording (a
    :class:`~viz_sim.io.rerun_sink.RerunRecorder`, one more observer, to a
    :class:`~viz_sim.io.rerun_out.Recording`): ``(result, recording)``. Every step and alert is
    sent; the caller closes the recording (or aborts it). On an exception the recording is aborted.
    ``timings``: as :func:`viz_sim.sim.loop.run`'s."""
    recording = recorder = None
    try:
        if record is not None:
            from viz_sim.io.rerun_sink import RerunRecorder  # (imports rerun: only when recording)

            recording = Recording(sim, record, echo=echo, recording_name=recording_name)
            recorder = RerunRecorder(sim, recording.rec, **record.recorder_options())
        result = loop.run(sim, observers=[*observers, *([recorder] if recorder else [])], progress=progress,
                          timings=timings)
        if recorder is not None:
            recorder.finish(result.events)
            recording.reframe(recorder.frame)
    except BaseException:
        if recording is not None:
            recording.abort()
        raise
    return result, recording


def managed(scn, bada, echo=print):
    """The scenario with its ``arrivals`` block's plan flown (:mod:`viz_sim.sim.arrival_manager`),
    and the plan; (scn, None) without the block."""
    if scn.arrivals is None:
        return scn, None
    import time

    from viz_sim.sim.arrival_manager import manage_arrivals

    t0 = time.perf_counter()
    out, plan = manage_arrivals(scn, bada)
    miss = plan.landed_s - plan.slot_s
    unmanaged = f"; not managed (no route): {', '.join(plan.unmanaged)}" if plan.unmanaged else ""
    echo(f"arrival manager: {len(plan.callsign)} arrivals to {plan.runway} sequenced in "
         f"{time.perf_counter() - t0:.1f} s; delay mean {float(np.mean(plan.delay_s)):.0f} s, "
         f"max {float(np.max(plan.delay_s)):.0f} s; planned landings {float(np.nanmin(miss)):+.1f} .. "
         f"{float(np.nanmax(miss)):+.1f} s of their slots{unmanaged}"
         + (f"; {plan.stack_raised} enter above their altitude, at their stack's level" if plan.stack_raised else "")
         + (f"; {plan.stack_met} entries within 1,000 ft of a holder's level at their fix" if plan.stack_met else ""))
    return out, plan


def final_observer(sim, plan):
    """The observer of the managed runway's final, or None without a plan."""
    if plan is None:
        return None
    from viz_sim.sim.arrival_manager import FinalObserver

    # (a runway spaced by time: also GS / TAS on the final, the scale of its minima)
    return FinalObserver(sim, list(sim.scenario.runways).index(plan.runway),
                         ratio=sim.scenario.runways[plan.runway].spacing == "time")


def arrivals_summary(sim, plan, obs) -> dict:
    """The run's landings on the managed runway (:mod:`viz_sim.sim.landings`), aviation units."""
    from viz_sim import units
    from viz_sim.sim import landings

    k_of = {cs: k for k, cs in enumerate(sim.callsigns)}
    order = np.array([k_of[cs] for cs in plan.callsign])
    t, to_go = obs.profiles()
    crossed = obs.crossings()
    landed = crossed[order]
    first, last = landings.saturated_period(plan.slot_s, plan.eta_s, landed)
    spacing = landings.threshold_spacing(t, to_go, crossed, order)
    interval = np.concatenate([[np.nan], np.diff(landed)])
    pairs = landings.pair_spacing(plan.category, spacing, interval, plan.required_m)
    delay = landings.delay_stats(landed - plan.eta_s)

    def nm(x):
        return None if not np.isfinite(x) else round(float(x) / units.NM, 3)

    def sec(x):
        return None if not np.isfinite(x) else round(float(x), 1)

    capacity = _capacity_as_flown(sim, plan, t, to_go, crossed, order, first, last,
                                  None if obs.ratio is None else obs.ratios())
    below = int(np.sum(spacing[1:] < plan.required_m[1:] - 1.0))
    # (by time: the intervals between landings shorter than the planned required intervals, which on
    # a runway spaced by time are the distance minima's calm-air times)
    short = int(np.sum(interval[1:] < plan.required_s[1:] - 1.0))
    return {
        "runway": plan.runway, "managed": len(plan.callsign), "not_managed": list(plan.unmanaged),
        "landed": int(np.isfinite(landed).sum()),
        "landings_per_hour": None if last <= first else round(landings.landing_rate_per_h(landed, first, last), 2),
        "saturated_period": None if last <= first else {
            "first": plan.callsign[first], "last": plan.callsign[last], "landings": last - first + 1,
            "from_s": sec(landed[first]), "to_s": sec(landed[last])},
        "delay": {k: sec(v) for k, v in delay.items()},
        "planned_delay": {k: sec(v) for k, v in landings.delay_stats(plan.delay_s).items()},
        "spacing_below_minimum_at_threshold": below,
        "interval_below_required_at_threshold": short,
        "entries_meeting_stack": plan.stack_met,
        "entries_raised_to_stack": plan.stack_raised,
        "spacing_at_threshold": {
            key: {"n": v["n"], "mean_nm": nm(v["mean_m"]), "min_nm": nm(v["min_m"]),
                  "required_nm": nm(v.get("required_m", np.nan)), "mean_interval_s": sec(v["mean_interval_s"]),
                  "min_interval_s": sec(v["min_interval_s"])} for key, v in pairs.items()},
        "capacity": capacity,
    }


def _capacity_as_flown(sim, plan, t, to_go, crossed, order, first, last, ratio=None) -> dict | None:
    """``summary.json``'s ``arrivals.capacity``: the analytic capacity of the run's saturated period
    (:func:`viz_sim.sim.landings.capacity_as_flown`), its common path the median distance at which the
    managed flights joined the final; aviation units."""
    from viz_sim import units
    from viz_sim.airport.separation import pair_matrix_m, radar_minimum_nm, runway_occupancy_s, runway_wake_table
    from viz_sim.sim import landings

    rwy = sim.scenario.runways[plan.runway]
    mrs_nm = units.m_to_nm(rwy.mrs_m) if rwy.mrs_m is not None else radar_minimum_nm()
    table = runway_wake_table(rwy.wake, rwy.wake_table)
    if table is None:
        names, sep, rot = ["-"], np.array([[units.nm_to_m(mrs_nm)]]), np.array([np.nan])
    else:
        names, sep, rot = list(table.categories), pair_matrix_m(table, mrs_nm), runway_occupancy_s(table)
    joined = [x[np.isfinite(x)] for x in to_go[:, order].T]
    entry = [float(x[0]) for x in joined if x.size]
    if not entry:
        return None
    sep_ref = float(units.nm_to_m(mrs_nm))
    gamma = float(np.median(entry))
    got = landings.capacity_as_flown(list(plan.category), names, sep, rot,
                                     landings.final_time_s(t, to_go, crossed, sep_ref)[order], sep_ref,
                                     gamma, first, last, profiles=(t, to_go[:, order], crossed[order], *(
                                         () if ratio is None else (ratio[:, order],))),
                                     schedule=None if last <= first else
                                     _schedule_profiles(sim, plan.runway, order, gamma + float(sep.max())))
    if got is None:
        return None
    return {"landings_per_hour": round(got["landings_per_hour"], 2),
            "schedule_landings_per_hour": round(got["schedule_landings_per_hour"], 2),
            "sequence_landings_per_hour": round(got["sequence_landings_per_hour"], 2),
            "profiles_landings_per_hour": round(got["profile_landings_per_hour"], 2),
            "profiles_sequence_landings_per_hour": round(got["profile_sequence_landings_per_hour"], 2),
            "common_path_nm": round(float(units.m_to_nm(np.median(entry))), 2), "mrs_nm": float(mrs_nm),
            "mix": {c: round(float(p), 4) for c, p in zip(got["categories"], got["mix"], strict=True)},
            "speeds_kt": {c: round(float(units.ms_to_kt(v)), 2)
                          for c, v in zip(got["categories"], got["speeds_ms"], strict=True)}}


def _schedule_profiles(sim, runway: str, order, reach_m: float) -> tuple:
    """Each managed flight's modelled time to go (s), in landing order, on a grid to ``reach_m``:
    its type down the runway's glide path at its BADA descent schedule, ISA, at its mass at spawn
    (:mod:`viz_sim.performance.approach_speeds`: what the approach flies, from its law alone), in
    the scenario's ``wind`` block's headwind along the final (a weather file's: not modelled, calm);
    on a runway spaced by time also each one's GS / TAS there: (grid, time to go[, ratio])."""
    from viz_sim.performance.approach_speeds import path_time_to_go_s, profile_grid_m
    from viz_sim.sim.guidance import along_track_wind, glide_path_height

    scn, su = sim.scenario, sim.setup
    rwy = scn.runways[runway]
    course = float(np.asarray(su.rwy_course_true)[list(scn.runways).index(runway)])
    # (the build's uniform wind, 0 without a wind block; against the runway's course: a headwind)
    headwind = -float(along_track_wind(sim.config.wind_n, sim.config.wind_e, course))
    grid = profile_grid_m(reach_m)
    rows = np.asarray(order)
    got = path_time_to_go_s(su.coef.take(rows), sim.config.glob, np.asarray(su.mass)[rows], grid,
                            glide_path_height(grid, rwy.glide_rad), rwy.elevation_m, headwind_ms=headwind,
                            ratio=rwy.spacing == "time")
    return (grid, *got) if rwy.spacing == "time" else (grid, got)


def arrival_columns(sim, plan, obs) -> dict:
    """flights.csv's arrival columns per aircraft (empty where not managed), SI seconds."""
    n = len(sim.callsigns)
    rows = plan.rows()
    crossed = obs.crossings()
    cols = {c: np.full(n, np.nan) for c in ("sequence", "eta_s", "slot_s", "landed_s", "delay_s", "delay_speed_s",
                                            "delay_path_s", "delay_hold_s", "hold_laps")}
    for k, cs in enumerate(sim.callsigns):
        r = rows.get(cs)
        if r is None:
            continue
        for c, v in r.items():
            cols[c][k] = v
        cols["landed_s"][k] = crossed[k]
        cols["delay_s"][k] = crossed[k] - r["eta_s"]
    return cols


def record_arrivals(rec, sim, plan, cols, vz_scale: float = 1.0) -> None:
    """The plan in a Rerun recording: its holds and dog-legs as paths, and the sequence (slots and
    landings on the timeline, the queue's text panel) from flights.csv's arrival columns ``cols``
    (:func:`arrival_columns`)."""
    from viz_sim.io.rerun_sink import log_arrival_sequence, log_delay_paths

    log_delay_paths(rec, sim.scenario, plan, vz_scale=vz_scale)
    k_of = {cs: k for k, cs in enumerate(sim.callsigns)}
    log_arrival_sequence(rec, sim.scenario, [
        {"callsign": cs, "category": plan.category[j],
         **{c: float(cols[c][k_of[cs]]) for c in ("eta_s", "slot_s", "landed_s", "delay_s", "delay_speed_s",
                                                  "delay_path_s", "delay_hold_s")},
         "hold_laps": int(cols["hold_laps"][k_of[cs]])} for j, cs in enumerate(plan.callsign)])


__all__ = ["arrival_columns", "arrivals_summary", "final_observer", "managed", "output_dir", "progress_bar",
           "record_arrivals", "run_recorded"]
