"""The ``compare`` job: one traffic sample flown under several fleet mixes.

The scenario's ``fleet`` block is re-drawn with each mix (same count and seed:
:func:`viz_sim.scenario.mixes.scenario_with_mix`), so the mixes fly the same sample: only the
types, and what follows from them (scheduled speeds, masses, performance, fuel), differ. Written
flights are kept as they are; a scenario of written flights only has their types reassigned by
the same allocation (:func:`viz_sim.scenario.mixes.retyped_flights`).

Per mix: losses of separation, predicted conflicts, the closest approach, the mean time to cruise
(flights that started in climb) and to land, the fuel and CO2 (total, per flight, and the
difference from the first mix), and the altitude, distance flown and cumulative fuel against time.
Outputs: a table on stdout, ``DIR/compare.csv``, ``DIR/compare_flights.csv`` (each flight's fuel
under each mix) and ``DIR/compare.png`` (``--out``), and one
``.rrd`` holding one Rerun recording per mix (``--save``). SI inside; NM, ft at the edges.
"""

from __future__ import annotations

import csv
import math
import re
import shutil
import subprocess
import tempfile
from pathlib import Path

import numpy as np

from viz_sim import units
from viz_sim.errors import VizSimError
from viz_sim.io.atomic import atomic_path, atomic_text
from viz_sim.io.plots import compare_figure
from viz_sim.io.rerun_out import RecordTo
from viz_sim.jobs.common import arrivals_summary, final_observer, managed, output_dir, progress_bar, run_recorded
from viz_sim.performance.fuel import co2_kg
from viz_sim.scenario.loader import load_scenario_with_bada, with_weather
from viz_sim.scenario.mixes import mix_label, named_mixes, scenario_with_mix
from viz_sim.sim.build import build, declination_grid, load_weather
from viz_sim.sim.flights import ApproachGate, FlightTally
from viz_sim.sim.loop import n_steps
from viz_sim.sim.state import LANDED

#: Columns of compare.csv, in order: the keys of each row returned by :func:`compare`.
COLUMNS = ("mix", "types", "flights", "losses_of_separation", "predicted_conflicts", "min_separation_nm",
           "mean_time_to_cruise_s", "mean_time_to_land_s", "flights_completed", "fuel_kg", "co2_kg",
           "fuel_per_flight_kg", "co2_per_flight_kg", "fuel_vs_first_kg", "fuel_vs_first_pct",
           "wake_infringements", "landings_per_hour", "capacity_per_hour", "capacity_profiles_per_hour",
           "capacity_schedule_per_hour", "mean_delay_s", "p95_delay_s", "min_spacing_nm", "unstable_approaches")
#: Columns of compare_flights.csv: one row per flight per mix.
FLIGHT_COLUMNS = ("mix", "callsign", "type", "spawn_s", "end_state", "fuel_kg", "co2_kg", "fuel_vs_first_kg")
#: Samples kept per mix for the picture (flights x recorded steps); beyond it, decimated in time.
MAX_PICTURE_SAMPLES = 2_000_000


# ---------------------------------------------------------------------------------------- metrics


class FlightLog(FlightTally):
    """A run observer: the :class:`~viz_sim.sim.flights.FlightTally` (cruise and landing times,
    distance flown) and, every ``every`` steps and at each landing, the altitude (m) and the ground
    distance flown since spawn (m), NaN when not flying, and the fuel burnt by all flights (kg),
    for the picture; and the stabilised-approach gate (``gate``, :class:`ApproachGate`)."""

    def __init__(self, sim, max_samples: int = MAX_PICTURE_SAMPLES):
        super().__init__(sim)
        self.gate = ApproachGate(sim)
        n = len(sim.setup)
        n_steps = int(round(sim.scenario.duration_s / sim.config.dt))
        self.every = max(1, math.ceil((n_steps + 1) * n / max_samples))
        self.k = 0
        self._t: list[float] = []
        self._h: list[np.ndarray] = []
        self._d: list[np.ndarray] = []
        self._fuel: list[float] = []

    def __call__(self, state, monitor=None) -> None:
        landed_now = (state.phase == LANDED) & np.isnan(self.t_landed)
        shown = state.active | landed_now
        if self.k % self.every == 0 or landed_now.any():
            self._t.append(state.t)
            self._h.append(np.where(shown, state.h, np.nan).astype(np.float32))
            self._d.append(np.where(shown, self.flown, np.nan).astype(np.float32))
            self._fuel.append(float(np.sum(state.fuel_burnt)))
        super().__call__(state)  # (the distance of the step that follows)
        self.gate(state)
        self.k += 1

    @property
    def t(self) -> np.ndarray:
        """Sample times, s."""
        return np.asarray(self._t, dtype=float)

    @property
    def h(self) -> np.ndarray:
        """Altitudes, m, shape (samples, aircraft)."""
        return np.array(self._h, dtype=np.float32).reshape(len(self._t), len(self.spawn_t))

    @property
    def distance(self) -> np.ndarray:
        """Ground distance flown since spawn, m, shape (samples, aircraft)."""
        return np.array(self._d, dtype=np.float32).reshape(len(self._t), len(self.spawn_t))

    @property
    def fuel(self) -> np.ndarray:
        """Fuel burnt by all flights since the start, kg, shape (samples,)."""
        return np.asarray(self._fuel, dtype=float)


def _mean_or_none(x) -> float | None:
    x = np.asarray(x, dtype=float)
    x = x[np.isfinite(x)]
    return float(x.mean()) if x.size else None


def flight_times(spawn_t, started_climb, t_cruise, t_landed) -> tuple[float | None, float | None, int]:
    """(mean time to cruise, mean time to land, flights completed), seconds from spawn.

    Time to cruise: flights that started in climb and reached cruise; time to land: flights that
    landed; completed: landed, or reached cruise from climb. None when no flight counts."""
    spawn_t, t_cruise, t_landed = (np.asarray(a, dtype=float) for a in (spawn_t, t_cruise, t_landed))
    climbed = np.asarray(started_climb, dtype=bool) & np.isfinite(t_cruise)
    landed = np.isfinite(t_landed)
    return (_mean_or_none((t_cruise - spawn_t)[climbed]), _mean_or_none((t_landed - spawn_t)[landed]),
            int(np.count_nonzero(climbed | landed)))


def mix_row(name, mix, sim, result, log: FlightLog, first: dict | None = None, arrivals: dict | None = None) -> dict:
    """One row of the comparison (keys :data:`COLUMNS`; NM, s and kg; None where nothing counts);
    ``first``: the first mix's row (the fuel differences are against it); ``arrivals``: the
    arrival manager's summary (:func:`viz_sim.jobs.common.arrivals_summary`), None without one."""
    kind = np.asarray(result.events["kind"]) if len(result.events) else np.zeros(0, str)
    min_h = float(np.min(result.min_h_m)) if len(result.min_h_m) else math.inf
    to_cruise, to_land, completed = flight_times(log.spawn_t, log.started_climb, log.t_cruise, log.t_landed)
    return {
        "mix": name,
        "types": mix_label(mix),
        "flights": sim.n_per_rep,
        "losses_of_separation": int(np.count_nonzero(kind == "los")),
        "predicted_conflicts": int(np.count_nonzero(kind == "predicted")),
        "min_separation_nm": float(units.m_to_nm(min_h)) if math.isfinite(min_h) else None,
        "mean_time_to_cruise_s": to_cruise,
        "mean_time_to_land_s": to_land,
        "flights_completed": completed,
        **fuel_cells(log.records(sim)["fuel_kg"], first),
        "wake_infringements": int(np.count_nonzero(kind == "wake")),
        "landings_per_hour": None if arrivals is None else arrivals["landings_per_hour"],
        "capacity_per_hour": None if arrivals is None or arrivals["capacity"] is None
        else arrivals["capacity"]["landings_per_hour"],
        "capacity_profiles_per_hour": None if arrivals is None or arrivals["capacity"] is None
        else arrivals["capacity"]["profiles_landings_per_hour"],
        "capacity_schedule_per_hour": None if arrivals is None or arrivals["capacity"] is None
        else arrivals["capacity"]["schedule_landings_per_hour"],
        "mean_delay_s": None if arrivals is None else arrivals["delay"]["mean_s"],
        "p95_delay_s": None if arrivals is None else arrivals["delay"]["p95_s"],
        "min_spacing_nm": None if arrivals is None else min(
            (v["min_nm"] for v in arrivals["spacing_at_threshold"].values() if v["min_nm"] is not None), default=None),
        "unstable_approaches": int(np.count_nonzero(log.gate.unstable())),
    }


def fuel_cells(fuel_kg, first: dict | None) -> dict:
    """The fuel and CO2 columns of a mix's row (kg; the difference from ``first``, the first mix's
    row, in kg and % of it; None for the first mix itself)."""
    total = float(np.sum(fuel_kg))
    n = max(len(fuel_kg), 1)
    ref = first["fuel_kg"] if first is not None else None
    return {"fuel_kg": total, "co2_kg": float(co2_kg(total)), "fuel_per_flight_kg": total / n,
            "co2_per_flight_kg": float(co2_kg(total)) / n,
            "fuel_vs_first_kg": None if ref is None else total - ref,
            "fuel_vs_first_pct": None if not ref else 100.0 * (total - ref) / ref}


# ---------------------------------------------------------------------------------------- outputs


def _cell(v) -> str:
    if v is None:
        return ""
    if isinstance(v, float):
        return f"{v:.6g}"
    return str(v)


def table_lines(rows) -> list[str]:
    """The comparison as fixed-width text lines: a header, then one line per mix."""
    shown = {"mix": "mix", "types": "types", "flights": "flights", "losses_of_separation": "LoS",
             "predicted_conflicts": "predicted", "min_separation_nm": "min sep NM",
             "mean_time_to_cruise_s": "to cruise s",
             "mean_time_to_land_s": "to land s", "flights_completed": "completed", "fuel_kg": "fuel kg",
             "co2_kg": "CO2 kg", "fuel_per_flight_kg": "kg/flight", "fuel_vs_first_pct": "fuel vs 1st %"}
    if any(r.get("landings_per_hour") is not None for r in rows):  # (an arrival manager's scenario)
        shown.update({"wake_infringements": "wake", "landings_per_hour": "landings/h",
                      "capacity_per_hour": "capacity/h", "capacity_profiles_per_hour": "on profiles/h",
                      "capacity_schedule_per_hour": "on schedule/h", "mean_delay_s": "delay s",
                      "p95_delay_s": "delay p95 s", "min_spacing_nm": "min spacing NM",
                      "unstable_approaches": "unstable appr"})
    head = tuple(shown.values())
    fmt = {"min_separation_nm": "{:.2f}", "mean_time_to_cruise_s": "{:.0f}", "mean_time_to_land_s": "{:.0f}",
           "fuel_kg": "{:,.0f}", "co2_kg": "{:,.0f}", "fuel_per_flight_kg": "{:,.0f}", "fuel_vs_first_pct": "{:+.1f}",
           "landings_per_hour": "{:.1f}", "capacity_per_hour": "{:.1f}",
           "capacity_profiles_per_hour": "{:.1f}", "capacity_schedule_per_hour": "{:.1f}", "mean_delay_s": "{:.0f}",
           "p95_delay_s": "{:.0f}", "min_spacing_nm": "{:.2f}"}
    cells = [[("-" if r[k] is None else fmt.get(k, "{}").format(r[k])) for k in shown] for r in rows]
    widths = [max(len(h), *(len(c[i]) for c in cells)) for i, h in enumerate(head)]
    left = {0, 1}

    def line(values) -> str:
        return "  ".join(v.ljust(w) if i in left else v.rjust(w)
                         for i, (v, w) in enumerate(zip(values, widths, strict=True))).rstrip()

    return [line(head), *(line(c) for c in cells)]


def write_csv(target, rows, columns=COLUMNS) -> None:
    """compare.csv (or compare_flights.csv, ``columns`` :data:`FLIGHT_COLUMNS`): one row per item,
    written whole or not at all."""
    with atomic_text(target) as fh:
        w = csv.writer(fh)
        w.writerow(columns)
        for r in rows:
            w.writerow([_cell(r[k]) for k in columns])


def flight_rows(name, sim, log: FlightLog, first: dict | None = None) -> list[dict]:
    """Rows of compare_flights.csv for one mix (:data:`FLIGHT_COLUMNS`); ``first``: the first
    mix's rows by callsign (the differences are against the same flight under it)."""
    rec = log.records(sim)
    rows = []
    for i, cs in enumerate(rec["callsign"]):
        fuel = float(rec["fuel_kg"][i])
        ref = first.get(cs) if first is not None else None
        rows.append({"mix": name, "callsign": cs, "type": rec["type"][i], "spawn_s": float(rec["spawn_s"][i]),
                     "end_state": rec["end_state"][i], "fuel_kg": fuel, "co2_kg": float(rec["co2_kg"][i]),
                     "fuel_vs_first_kg": None if ref is None else fuel - ref["fuel_kg"]})
    return rows


def _strip_ansi(text: str) -> str:
    return re.sub(r"\x1b\[[0-9;]*m", "", text)


def merge_recordings(parts, target, expect: int) -> Path:
    """Merge per-mix .rrd files into ``target`` (written whole) with ``rerun rrd merge``, which
    keeps each recording (and its blueprint) apart; check it holds ``expect`` recordings."""
    from rerun.chunk import RrdReader

    from viz_sim.io.rerun_out import rerun_executable

    target = Path(target)
    with atomic_path(target, suffix=".rrd") as tmp:
        cmd = [rerun_executable(), "rrd", "merge", *(str(p) for p in parts), "-o", str(tmp)]
        proc = subprocess.run(cmd, capture_output=True, text=True, check=False)
        if proc.returncode != 0:
            last = [s for s in _strip_ansi(proc.stderr).splitlines() if s.strip()][-1:] or ["no message"]
            raise VizSimError(f"'rerun rrd merge' failed (exit code {proc.returncode}): {last[0].strip()}",
                              file=str(target), field="--save")
        found = len(RrdReader(tmp).recordings())
        if found != expect:
            raise VizSimError(f"the merged recording holds {found} recordings, expected {expect} (one per mix)",
                              file=str(target), field="--save")
    return target


# ---------------------------------------------------------------------------------------- the job


def _check_save(save) -> Path | None:
    if save is None:
        return None
    save = Path(save)
    if save.suffix != ".rrd":
        raise VizSimError(f"expected a path ending in .rrd, got {save}", field="--save")
    from viz_sim.io.rerun_out import rerun_executable

    try:
        rerun_executable()
    except VizSimError as exc:
        raise VizSimError(exc.message, field="--save") from None
    return save


def _parts_dir(save: Path) -> Path:
    """A hidden folder beside ``save`` for the per-mix recordings (removed after the merge)."""
    try:
        save.parent.mkdir(parents=True, exist_ok=True)
        return Path(tempfile.mkdtemp(prefix=f".{save.name}.", dir=save.parent))
    except OSError as exc:
        raise VizSimError(f"cannot write beside the recording: {exc.strerror}", file=str(save),
                          field="--save") from exc


def fly_mix(sim, *, label: str, progress: bool, record_to=None, recording_name=None, echo=print, view=None,
            extra=(), plan=None, final=None):
    """Fly one mix with a :class:`FlightLog` (and a Rerun recording to ``record_to``, an .rrd
    path, looking as ``view`` says: RecordTo's fields): ``(result, log)``. An interrupted run's
    recording is removed. ``plan``, ``final``: the arrival manager's plan and its final's observer,
    drawn in the recording as ``run`` draws them."""
    log = FlightLog(sim)
    bar = progress_bar(n_steps(sim), progress, label)
    try:
        record = RecordTo(save=Path(record_to), **(view or {})) if record_to is not None else None
        result, recording = run_recorded(sim, record, [log, *extra], bar, echo, recording_name)
    finally:
        if bar is not None:
            bar.close()
    if recording is not None:
        if result.interrupted:  # a mix flown in part is left out of the comparison
            recording.abort()
        else:
            if plan is not None and final is not None:
                from viz_sim.jobs.common import arrival_columns, record_arrivals

                record_arrivals(recording.rec, sim, plan, arrival_columns(sim, plan, final),
                                vz_scale=record.vz_scale)
            recording.close()
    return result, log


def compare(path, mixes, *, save=None, out_dir=None, bada_dir=None, progress=True, echo=print,
            weather=None, view=None) -> list[dict]:
    """Fly the scenario's traffic sample under each mix; returns one row per mix (:data:`COLUMNS`).

    ``mixes``: ``NAME=TYPE:FRACTION,...`` strings (or ``(name, mix)`` pairs). ``out_dir``: write
    compare.csv and compare.png there; ``save``: one .rrd with one Rerun recording per mix.
    Every mix is checked before the first one flies. On Ctrl-C the mixes finished so far are
    written, then KeyboardInterrupt is raised again. ``weather``: a weather file (``--weather``).
    """
    named = named_mixes(mixes)
    save = _check_save(save)
    scn, bada = load_scenario_with_bada(path, bada_dir)
    scn = with_weather(scn, weather)
    variants = [(name, mix, scenario_with_mix(scn, bada, mix)) for name, mix in named]
    wx = load_weather([v[2] for v in variants], bada)  # (read once, before any mix flies)
    out = output_dir(out_dir) if out_dir is not None else None
    decl = declination_grid(variants[0][2])  # the same points under every mix
    rows, series, parts, flights = [], [], [], []
    parts_dir = _parts_dir(save) if save is not None else None
    interrupted = False
    try:
        for k, (name, mix, scn_mix) in enumerate(variants):
            scn_mix, plan = managed(scn_mix, bada, echo)  # (each mix sequenced on its own: its speeds, its wakes)
            sim = build(scn_mix, bada, decl=decl, weather=wx)
            final = final_observer(sim, plan)
            part = parts_dir / f"mix{k:03d}.rrd" if parts_dir is not None else None
            result, log = fly_mix(sim, label=f"{Path(path).name} [{name}]", progress=progress, record_to=part,
                                  view=view, recording_name=f"{scn.name} — {name}", echo=echo,
                                  extra=[final] if final else (), plan=plan, final=final)
            if result.interrupted:
                interrupted = True
                break
            row = mix_row(name, mix, sim, result, log, rows[0] if rows else None,
                          arrivals_summary(sim, plan, final) if plan is not None else None)
            rows.append(row)
            flights += flight_rows(name, sim, log, {f["callsign"]: f for f in flights if f["mix"] == rows[0]["mix"]}
                                   if k else None)
            series.append((f"{name} ({row['types']}): {row['losses_of_separation']} LoS, "
                           f"{row['fuel_kg']:,.0f} kg fuel", log.t, log.h, log.distance, log.fuel))
            if part is not None:
                parts.append(part)
        for line in table_lines(rows) if rows else ():
            echo(line)
        where = []
        if out is not None and rows:
            write_csv(out / "compare.csv", rows)
            write_csv(out / "compare_flights.csv", flights, FLIGHT_COLUMNS)
            compare_figure(series, f"{scn.name}: {len(rows)} fleet mixes, {rows[0]['flights']} flights each",
                           out / "compare.png")
            where += [str(out / "compare.csv"), str(out / "compare_flights.csv"), str(out / "compare.png")]
        if save is not None and parts:
            merge_recordings(parts, save, len(parts))
            where.append(str(save))
        if where:
            echo(f"-> {', '.join(where)}")
        if save is not None and parts:
            echo(f"open the recordings with: rerun {save}")
    finally:
        if parts_dir is not None:
            shutil.rmtree(parts_dir, ignore_errors=True)
    if interrupted:
        echo(f"interrupted: {len(rows)} of {len(variants)} mixes finished; the outputs hold those")
        raise KeyboardInterrupt
    return rows


__all__ = ["COLUMNS", "FLIGHT_COLUMNS", "FlightLog", "compare", "flight_rows", "flight_times", "merge_recordings",
           "mix_row", "table_lines", "write_csv"]
