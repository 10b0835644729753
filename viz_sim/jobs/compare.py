"""The ``compare`` job: one traffic sample flown under several fleet mixes.

The scenario's ``fleet`` block is re-drawn with each mix (same count and seed). The generator draws
the type permutation first and everything else (spawn times, positions, altitudes, headings) after
it from the same stream, so the mixes fly the same sample: only the types, and what follows from
them (scheduled speeds, masses, performance), differ. Written flights are kept as they are.

Per mix: losses of separation, predicted conflicts, the closest approach, the mean time to cruise
(flights that started in climb) and to land, and the altitude and distance flown of every flight
against time.
Outputs: a table on stdout, ``DIR/compare.csv`` and ``DIR/compare.png`` (``--out``), and one
``.rrd`` holding one Rerun recording per mix (``--save``). SI inside; NM, ft at the edges.
"""

from __future__ import annotations

import csv
import dataclasses
import math
import re
import shutil
import subprocess
import tempfile
from pathlib import Path

import click
import numpy as np

from viz_sim import units
from viz_sim.errors import VizSimError
from viz_sim.io.atomic import atomic_path, atomic_text
from viz_sim.sim.state import CLIMB, CRUISE, LANDED

#: Fractions of one mix must sum to 1 within this (three decimals: 0.333 x 3 is accepted).
MIX_SUM_TOL = 1e-3
#: Columns of compare.csv, in order: the keys of each row returned by :func:`compare`.
COLUMNS = ("mix", "types", "flights", "losses_of_separation", "predicted_conflicts", "min_separation_nm",
           "mean_time_to_cruise_s", "mean_time_to_land_s", "flights_completed")
#: Samples kept per mix for the picture (flights x recorded steps); beyond it, decimated in time.
MAX_PICTURE_SAMPLES = 2_000_000
_NAME = re.compile(r"[^\s=,:]+")
_EXAMPLE = "e.g. jets=A320:0.6,B738:0.4"


# ---------------------------------------------------------------------------------------- mixes


def parse_mix(text: str) -> tuple[str, tuple[tuple[str, float], ...]]:
    """``NAME=TYPE:FRACTION,TYPE:FRACTION,...`` -> ``(name, ((TYPE, fraction), ...))``.

    Types are upper-cased; each fraction is > 0 and <= 1, a type appears once, and the fractions
    sum to 1 within :data:`MIX_SUM_TOL`. Anything else raises a one-line VizSimError (``--mix``).
    """
    def bad(why: str) -> VizSimError:
        return VizSimError(f"expected NAME=TYPE:FRACTION,TYPE:FRACTION,... ({_EXAMPLE}); {why}", field="--mix")

    name, sep, body = str(text).partition("=")
    name = name.strip()
    if not sep or not _NAME.fullmatch(name):
        raise bad(f"got {text!r}: no NAME= before the mix" if not sep else
                  f"got the name {name!r} (a name is one word without '=', ',' or ':')")
    if not body.strip():
        raise bad(f"mix {name!r} lists no TYPE:FRACTION")
    mix: list[tuple[str, float]] = []
    for item in body.split(","):
        code, colon, frac_text = item.strip().partition(":")
        code = code.strip().upper()
        if not colon or not code or any(c.isspace() for c in code):
            raise bad(f"mix {name!r}: got {item.strip()!r}, not TYPE:FRACTION")
        try:
            frac = float(frac_text)
        except ValueError:
            raise bad(f"mix {name!r}: the fraction of {code} is {frac_text.strip()!r}, not a number") from None
        if not (math.isfinite(frac) and 0.0 < frac <= 1.0):
            raise bad(f"mix {name!r}: the fraction of {code} is {frac_text.strip()}, not in (0, 1]")
        if code in (c for c, _ in mix):
            raise bad(f"mix {name!r}: type {code} listed twice")
        mix.append((code, frac))
    total = math.fsum(f for _, f in mix)
    if abs(total - 1.0) > MIX_SUM_TOL:
        raise bad(f"mix {name!r}: the fractions sum to {total:.6g}, not to 1 (within {MIX_SUM_TOL:g})")
    return name, tuple(mix)


def mix_label(mix) -> str:
    """``((A320, 0.6), (B738, 0.4))`` -> ``"A320:0.6 B738:0.4"``."""
    return " ".join(f"{code}:{frac:g}" for code, frac in mix)


def named_mixes(mixes) -> list[tuple[str, tuple[tuple[str, float], ...]]]:
    """Parse ``NAME=...`` strings (or take ``(name, mix)`` pairs); at least one, names unique."""
    out = [parse_mix(m if isinstance(m, str) else f"{m[0]}=" + ",".join(f"{c}:{f!r}" for c, f in m[1]))
           for m in mixes]
    if not out:
        raise VizSimError(f"expected at least one --mix NAME=TYPE:FRACTION,... ({_EXAMPLE})", field="--mix")
    seen: set[str] = set()
    for name, _ in out:
        if name in seen:
            raise VizSimError(f"mix name {name!r} given twice; each --mix needs its own name", field="--mix")
        seen.add(name)
    return out


def scenario_with_mix(scn, bada, mix):
    """The scenario with its ``fleet`` re-drawn under ``mix`` (``((TYPE, fraction), ...)``).

    Same count, seed, window and geometry, so the same traffic sample with other types. The
    written flights are kept; every type must be known to ``bada``.
    """
    from viz_sim.scenario.fleet import expand_fleet
    if scn.fleet is None:
        raise VizSimError("expected a fleet block (a random fleet to re-draw under each mix); this "
                          "scenario has written flights only", file=scn.file, field="fleet")
    for code, _ in mix:
        try:
            bada.resolve(code)
        except VizSimError as exc:
            raise VizSimError(f"in the mix {mix_label(mix)}: {exc.message}", field="--mix") from None
    spec = dataclasses.replace(scn.fleet, mix=tuple(mix))
    written = tuple(f for f in scn.flights if not f.generated)
    generated = expand_fleet(spec, fixes=scn.fixes, runways=scn.runways, bada=bada, dt_isa_k=scn.dt_isa_k)
    return dataclasses.replace(scn, flights=written + generated, fleet=spec)


# ---------------------------------------------------------------------------------------- metrics


class FlightLog:
    """A run observer: per aircraft the first time seen in CRUISE and the landing time, and, every
    ``every`` steps and at each landing, the altitude (m) and the ground distance flown since spawn
    (m), NaN when not flying, for the picture. ``started_climb``: the scenario phase is climb."""

    def __init__(self, sim, max_samples: int = MAX_PICTURE_SAMPLES):
        n = len(sim.setup)
        self.dt = float(sim.config.dt)
        self.spawn_t = np.asarray(sim.setup.spawn_t, dtype=float)
        self.started_climb = np.asarray(sim.state.phase) == CLIMB
        self.t_cruise = np.full(n, np.nan)
        self.t_landed = np.full(n, np.nan)
        self.flown = np.zeros(n)
        n_steps = int(round(sim.scenario.duration_s / sim.config.dt))
        self.every = max(1, math.ceil((n_steps + 1) * n / max_samples))
        self.k = 0
        self._t: list[float] = []
        self._h: list[np.ndarray] = []
        self._d: list[np.ndarray] = []

    def __call__(self, state, monitor=None) -> None:
        cruise_now = state.spawned & (state.phase == CRUISE) & np.isnan(self.t_cruise)
        self.t_cruise[cruise_now] = state.t
        landed_now = (state.phase == LANDED) & np.isnan(self.t_landed)
        self.t_landed[landed_now] = state.t
        shown = state.active | landed_now
        if self.k % self.every == 0 or landed_now.any():
            self._t.append(state.t)
            self._h.append(np.where(shown, state.h, np.nan).astype(np.float32))
            self._d.append(np.where(shown, self.flown, np.nan).astype(np.float32))
        self.flown += np.where(state.active, state.gs, 0.0) * self.dt  # over the step that follows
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


def mix_row(name, mix, sim, result, log: FlightLog) -> dict:
    """One row of the comparison (keys :data:`COLUMNS`; NM and s; None where nothing counts)."""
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
    }


# ---------------------------------------------------------------------------------------- outputs


def _cell(v) -> str:
    if v is None:
        return ""
    if isinstance(v, float):
        return f"{v:.6g}"
    return str(v)


def table_lines(rows) -> list[str]:
    """The comparison as fixed-width text lines: a header, then one line per mix."""
    head = ("mix", "types", "flights", "LoS", "predicted", "min sep NM", "to cruise s", "to land s", "completed")
    fmt = {"min_separation_nm": "{:.2f}", "mean_time_to_cruise_s": "{:.0f}", "mean_time_to_land_s": "{:.0f}"}
    cells = [[("-" if r[k] is None else fmt.get(k, "{}").format(r[k])) for k in COLUMNS] for r in rows]
    widths = [max(len(h), *(len(c[i]) for c in cells)) for i, h in enumerate(head)]
    left = {0, 1}

    def line(values) -> str:
        return "  ".join(v.ljust(w) if i in left else v.rjust(w)
                         for i, (v, w) in enumerate(zip(values, widths, strict=True))).rstrip()

    return [line(head), *(line(c) for c in cells)]


def write_csv(target, rows) -> None:
    """compare.csv: the :data:`COLUMNS`, one row per mix, written whole or not at all."""
    with atomic_text(target) as fh:
        w = csv.writer(fh)
        w.writerow(COLUMNS)
        for r in rows:
            w.writerow([_cell(r[k]) for k in COLUMNS])


def compare_figure(series, title: str, target) -> None:
    """Altitude (ft) vs time (s), every flight of each mix a thin line in the mix's colour (the
    paper's Fig. 6 overlays types the same way), and beside it the ground distance flown (NM) vs
    time: on a shared route, lines that cross are one flight overtaking another.
    ``series``: ``(label, t_s, h_m, flown_m)`` per mix, the arrays (samples, flights)."""
    from viz_sim.io.plots import plt  # the project's matplotlib set-up (Agg backend

    fig, (ax_alt, ax_d) = plt.subplots(1, 2, figsize=(15, 6), constrained_layout=True)
    for k, (label, t, h, flown) in enumerate(series):
        colour = f"C{k % 10}"
        if h.size:
            ax_alt.plot(t, units.m_to_ft(h), color=colour, lw=0.8, alpha=0.75)
            ax_d.plot(t, units.m_to_nm(flown), color=colour, lw=0.8, alpha=0.75)
        ax_alt.plot([], [], color=colour, lw=2.0, label=label)  # one legend entry per mix
    ax_alt.set(xlabel="time (s)", ylabel="altitude (ft)", title="Altitude vs. time, by fleet mix")
    ax_d.set(xlabel="time (s)", ylabel="distance flown since spawn (NM)",
             title="Distance flown (on a shared route, crossing lines = overtaking)")
    for ax in (ax_alt, ax_d):
        ax.grid(True, alpha=0.3)
    ax_alt.legend(fontsize=8, loc="best")
    fig.suptitle(title)
    with atomic_path(target, suffix=".png") as tmp:
        fig.savefig(tmp, dpi=100, format="png")
    plt.close(fig)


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


def fly_mix(sim, *, label: str, progress: bool, record_to=None, recording_name=None, echo=print):
    """Fly one mix with a :class:`FlightLog` (and a Rerun recording to ``record_to``, an .rrd
    path): ``(result, log)``. An interrupted run's recording is removed."""
    from viz_sim.io.rerun_out import RecordTo, run_recorded
    from viz_sim.jobs.run import progress_bar
    from viz_sim.sim.loop import n_steps

    log = FlightLog(sim)
    bar = progress_bar(n_steps(sim), progress, label)
    try:
        record = RecordTo(save=Path(record_to)) if record_to is not None else None
        result, recording = run_recorded(sim, record, [log], bar, echo, recording_name)
    finally:
        if bar is not None:
            bar.close()
    if recording is not None:
        if result.interrupted:  # a mix flown in part is left out of the comparison
            recording.abort()
        else:
            recording.close()
    return result, log


def compare(path, mixes, *, save=None, out_dir=None, bada_dir=None, progress=True, echo=print) -> list[dict]:
    """Fly the scenario's traffic sample under each mix; returns one row per mix (:data:`COLUMNS`).

    ``mixes``: ``NAME=TYPE:FRACTION,...`` strings (or ``(name, mix)`` pairs). ``out_dir``: write
    compare.csv and compare.png there; ``save``: one .rrd with one Rerun recording per mix.
    Every mix is checked before the first one flies. On Ctrl-C the mixes finished so far are
    written, then KeyboardInterrupt is raised again.
    """
    from viz_sim.jobs.run import _output_dir
    from viz_sim.scenario.loader import load_scenario_with_bada
    from viz_sim.sim.build import build, declination_grid

    named = named_mixes(mixes)
    save = _check_save(save)
    scn, bada = load_scenario_with_bada(path, bada_dir)
    variants = [(name, mix, scenario_with_mix(scn, bada, mix)) for name, mix in named]
    out = _output_dir(out_dir) if out_dir is not None else None
    decl = declination_grid(variants[0][2])  # the same points under every mix
    rows, series, parts = [], [], []
    parts_dir = _parts_dir(save) if save is not None else None
    interrupted = False
    try:
        for k, (name, mix, scn_mix) in enumerate(variants):
            sim = build(scn_mix, bada, decl=decl)
            part = parts_dir / f"mix{k:03d}.rrd" if parts_dir is not None else None
            result, log = fly_mix(sim, label=f"{Path(path).name} [{name}]", progress=progress, record_to=part,
                                  recording_name=f"{scn.name} — {name}", echo=echo)
            if result.interrupted:
                interrupted = True
                break
            row = mix_row(name, mix, sim, result, log)
            rows.append(row)
            series.append((f"{name} ({row['types']}): {row['losses_of_separation']} LoS", log.t, log.h,
                           log.distance))
            if part is not None:
                parts.append(part)
        for line in table_lines(rows) if rows else ():
            echo(line)
        where = []
        if out is not None and rows:
            write_csv(out / "compare.csv", rows)
            compare_figure(series, f"{scn.name}: {len(rows)} fleet mixes, {rows[0]['flights']} flights each",
                           out / "compare.png")
            where += [str(out / "compare.csv"), str(out / "compare.png")]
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


# ---------------------------------------------------------------------------------------- CLI


@click.command("compare")
@click.argument("scenario_file", metavar="FILE", type=click.Path(dir_okay=False))
@click.option("--mix", "mixes", multiple=True, required=True, metavar="NAME=TYPE:FRACTION,...",
              help="A fleet mix to fly the scenario's fleet under (repeat for each mix), e.g. "
              "jets=A320:0.6,B738:0.4; fractions sum to 1 (within 0.001).")
@click.option("--save", "save_path", type=click.Path(dir_okay=False), default=None,
              help="Save one Rerun recording per mix in this .rrd file.")
@click.option("--out", "out_dir", type=click.Path(file_okay=False), default=None,
              help="Folder for compare.csv and compare.png.")
@click.option("--bada-dir", type=click.Path(file_okay=False, dir_okay=True), envvar="VIZ_SIM_BADA_DIR",
              default=None, help="BADA 3 directory; default: $VIZ_SIM_BADA_DIR or the open fleet.")
@click.option("--progress/--no-progress", default=True, show_default=True)
def compare_cmd(scenario_file, mixes, save_path, out_dir, bada_dir, progress) -> None:
    """Fly the same traffic sample (the scenario's fleet) under several fleet mixes and compare
    losses of separation, conflicts, closest approach and times to cruise and to land."""
    compare(scenario_file, mixes, save=save_path, out_dir=out_dir, bada_dir=bada_dir, progress=progress,
            echo=click.echo)


__all__ = ["COLUMNS", "FlightLog", "compare", "compare_cmd", "compare_figure", "flight_times", "merge_recordings",
           "mix_label", "mix_row", "named_mixes", "parse_mix", "scenario_with_mix", "table_lines", "write_csv"]
