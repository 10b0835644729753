"""The ``viz-sim`` command line, every command of it: parse, call the job, report. Units at this edge
are aviation units (ft, kt, ft/min); errors are one line on stderr and exit code 2."""

from __future__ import annotations

import csv
import json
import sys

import click
import numpy as np

from viz_sim import units
from viz_sim.errors import VizSimError
from viz_sim.io.rerun_out import COLOUR_MODES, DEFAULT_CONNECT, LABEL_MODES, PLOT_MODES
from viz_sim.scenario.schema import MIX_SUM_TOL

BADA_DIR = click.option(
    "--bada-dir",
    type=click.Path(file_okay=False, dir_okay=True),
    envvar="VIZ_SIM_BADA_DIR",
    default=None,
    help="BADA 3 directory (OPF/APF/GPF/SYNONYM.NEW); default: $VIZ_SIM_BADA_DIR or the open fleet.",
)
WEATHER = click.option(
    "--weather", type=click.Path(dir_okay=False), default=None, metavar="FILE",
    help="Fly through this weather file (ERA5/GFS u, v, t on pressure levels, netCDF or GRIB) instead of "
    "the scenario's weather or wind.",
)



def view_options(fn):
    """The recording's look (--labels, --colour-by, --plots, --follow), handed to the command as one
    ``view`` dict of :class:`~viz_sim.io.rerun_out.RecordTo` fields."""
    import functools

    @click.option("--labels", type=click.Choice(LABEL_MODES), default="full", show_default=True,
                  help="The aircraft's data blocks: callsign type / level trend ground speed, the callsign, or none.")
    @click.option("--colour-by", "colour_by", type=click.Choice(COLOUR_MODES), default="type",
                  show_default=True, help="Colour aircraft and trails by type or by altitude.")
    @click.option("--plots", "plots", type=click.Choice(PLOT_MODES), default="auto",
                  show_default=True, help="Time series per aircraft, or per type (median, 5-95 %); auto: per "
                  "aircraft up to 100 aircraft.")
    @click.option("--follow", default=None, metavar="CALLSIGN", help="Add a 3D view that tracks this flight.")
    @click.option("--transition-ft", "transition_ft", type=click.FloatRange(min=0.0, max=60000.0), default=6000.0,
                  show_default=True, help="Transition altitude of the data blocks: flight levels above it, "
                  "A045-style altitudes at or below.")
    @functools.wraps(fn)
    def wrapped(*args, labels, colour_by, plots, follow, transition_ft, **kwargs):
        return fn(*args, view={"labels": labels, "colour_by": colour_by, "plots": plots, "follow": follow,
                               "transition_ft": transition_ft}, **kwargs)
    return wrapped


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(package_name="viz-sim")
def cli() -> None:
    """viz-sim: fly mixed fleets of airliners (hybrid kinematic/BADA model) and replay them."""


@cli.command("aircraft")
@BADA_DIR
@click.option("--json", "as_json", is_flag=True, help="Print one JSON list of objects.")
def aircraft_cmd(bada_dir, as_json) -> None:
    """List the aircraft types of a BADA 3 directory, with their ICAO and RECAT-EU wake categories."""
    from viz_sim.airport.categories import categorise
    from viz_sim.performance.bada3 import load_bada_dir

    bada = load_bada_dir(bada_dir)
    rows = []
    for code, stem, source in bada.codes():
        m = bada.models[stem]
        cats = categorise(code, m.wake, mtow_kg=m.mass_max_kg, span_m=m.span_m,
                          open_fleet=bada.source == "open fleet")
        rows.append(dict(code=code, file=m.file, engine=m.engine_type, wake=cats.icao, recat_eu=cats.recat_eu,
                         recat_eu_source=cats.recat_eu_source, mass_ref_kg=m.mass_ref_kg, source=source))
    if as_json:
        click.echo(json.dumps(rows, indent=1))
        return
    click.echo(f"{'code':<8}{'engine':<11}{'wake':<6}{'recat':<7}{'mass_ref_kg':>12}  {'source':<22}file")
    for r in rows:
        click.echo(f"{r['code']:<8}{r['engine']:<11}{r['wake']:<6}{r['recat_eu']:<7}{r['mass_ref_kg']:>12.0f}  "
                   f"{r['source']:<22}{r['file']}")


@cli.command("capacity")
@click.option("--mix", "mix", required=True, metavar="TYPE:FRACTION,...",
              help="The arrival mix by type (A320:0.6,B772:0.4) or by category of the wake table (D:0.6,B:0.4; "
              f"with a matrix file, by category only); fractions sum to 1 (within {MIX_SUM_TOL:g}).")
@click.option("--wake", default="recat_eu", show_default=True, metavar="recat_eu|icao|FILE.csv",
              help="Wake separation minima on final: RECAT-EU, ICAO Doc 4444, or a matrix file (header "
              "leader,CAT1,CAT2,... then one row of NM per leader category).")
@click.option("--common-path-nm", "common_path_nm", type=click.FloatRange(min=0, min_open=True), default=7.0,
              show_default=True, help="Length of the common final approach path, NM.")
@click.option("--speeds-kt", "speeds_kt", default=None, metavar="CAT=KT,...",
              help="Final approach speeds per category (default: the types' threshold speeds, BADA).")
@click.option("--rot-s", "rot_s", default=None, metavar="CAT=S,...",
              help="Arrival runway occupancy times per category (default: the assumed ones of rules.yaml).")
@click.option("--mrs-nm", "mrs_nm", type=click.FloatRange(min=0, min_open=True), default=None,
              help="Minimum radar separation, NM (default 3; 2.5 where the runway allows it within 10 NM).")
@click.option("--mass-fraction", "mass_fraction", type=click.FloatRange(0.0, 1.0), default=0.4, show_default=True,
              help="The landing mass of the types' threshold speeds, as a fraction of [m_min, m_max].")
@click.option("--speed-profile", "speed_profile", type=click.Choice(["threshold", "schedule"]), default="threshold",
              show_default=True, help="threshold: each category at its threshold speed along the whole common "
              "path (the classic model); schedule: each type down the glide path at its BADA descent schedule, as "
              "the simulator's approach flies it.")
@click.option("--glide-deg", "glide_deg", type=click.FloatRange(0.0, 10.0, min_open=True, max_open=True),
              default=3.0, show_default=True, help="The glide path's angle (with --speed-profile schedule).")
@click.option("--headwind-kt", "headwind_kt", type=float, default=0.0, show_default=True,
              help="Headwind along the final, kt (negative: a tailwind); the speeds are airspeeds.")
@click.option("--spacing", "spacing", type=click.Choice(["distance", "time"]), default="distance", show_default=True,
              help="distance: the minima as distances; time: time-based separation, each minimum the time it "
              "takes at the follower's airspeed (the same as distance in calm air).")
@BADA_DIR
@click.option("--json", "as_json", is_flag=True, help="Print one JSON object.")
def capacity_cmd(mix, wake, common_path_nm, speeds_kt, rot_s, mrs_nm, mass_fraction, speed_profile, glide_deg,
                 headwind_kt, spacing, bada_dir, as_json) -> None:
    """The error-free arrival capacity of one runway: the expected time between landings over the
    leader-follower pairs of the mix (closing and opening cases on the common path, runway occupancy
    as a floor), landings per hour and the matrix of pair times."""
    from viz_sim.jobs.capacity import capacity, report_lines

    result = capacity(mix, wake=wake, common_path_nm=common_path_nm, speeds_kt=speeds_kt, rot_s=rot_s,
                      mrs_nm=mrs_nm, bada_dir=bada_dir, mass_fraction=mass_fraction, speed_profile=speed_profile,
                      glide_deg=glide_deg, headwind_kt=headwind_kt, spacing=spacing)
    if as_json:
        click.echo(json.dumps(result, indent=1))
        return
    for line in report_lines(result):
        click.echo(line)


PROFILE_COLUMNS = ("t_s", "alt_ft", "vv_fpm", "av_fpm_s", "cas_kt", "tas_kt", "mach", "thrust_n",
                   "drag_n", "config", "mass_kg", "fuel_flow_kg_s", "fuel_burnt_kg")


@cli.command("profile")
@click.argument("type_code", metavar="TYPE")
@click.option("--phase", type=click.Choice(["climb", "descent"]), required=True)
@click.option("--ias", "ias_kt", type=click.FloatRange(min=0, min_open=True), default=None,
              help="Hold this IAS (kt) all the way, as the paper's 200 kt.")
@click.option("--schedule", is_flag=True, help="Follow the APF speed schedule (the default).")
@click.option("--dt-isa", "dt_isa", type=float, default=0.0, show_default=True,
              help="ISA temperature deviation, K.")
@click.option("--mass", "mass_kg", type=float, default=None, help="Mass, kg (default: reference).")
@click.option("--tas-model", type=click.Choice(["bada", "paper"]), default="bada",
              show_default=True)
@BADA_DIR
@click.option("--csv", "csv_path", type=click.Path(dir_okay=False), default=None)
@click.option("--png", "png_path", type=click.Path(dir_okay=False), default=None)
def profile_cmd(type_code, phase, ias_kt, schedule, dt_isa, mass_kg, tas_model, bada_dir, csv_path,
                png_path) -> None:
    """Integrate one aircraft's climb (0 ft to ceiling) or descent (ceiling to 0 ft) at dt = 1 s."""
    from viz_sim.performance.bada3 import load_bada_dir
    from viz_sim.performance.coefficients import GlobalValues
    from viz_sim.performance.profile import fly_profile

    if ias_kt is not None and schedule:
        raise VizSimError("give either --ias or --schedule, not both", field="--ias")
    bada = load_bada_dir(bada_dir)
    model = bada.resolve(type_code)
    glob = GlobalValues.from_gpf(bada.gpf)
    prof = fly_profile(model, glob, phase, None if ias_kt is None else ias_kt * units.KT,
                       dt_isa=dt_isa, mass=mass_kg, tas_model=tas_model)
    cols = (prof.t, units.m_to_ft(prof.h), units.ms_to_fpm(prof.vv), units.ms2_to_fpm_s(prof.av),
            units.ms_to_kt(prof.cas), units.ms_to_kt(prof.tas), prof.mach, prof.thrust, prof.drag)
    if csv_path:
        from viz_sim.io.atomic import atomic_text

        with atomic_text(csv_path) as fh:
            w = csv.writer(fh)
            w.writerow(PROFILE_COLUMNS)
            burnt = prof.fuel_burnt
            for i in range(len(prof.t)):
                w.writerow([f"{c[i]:.6g}" for c in cols] + [prof.config[i], f"{prof.mass:.6g}",
                                                            f"{prof.fuel_flow[i]:.6g}", f"{burnt[i]:.6g}"])
    if png_path:
        from viz_sim.io.plots import profile_figure

        speed = f"IAS {ias_kt:g} kt" if ias_kt is not None else "APF schedule"
        profile_figure(prof, f"{type_code} ({model.code}) {phase}, {speed}, dT_ISA {dt_isa:+g} K, "
                       f"tas_model={tas_model}", png_path)
    vv_fpm = cols[2]
    click.echo(
        f"{type_code} ({model.code}) {phase}: {prof.t[-1]:.0f} s, {cols[1][0]:.0f} -> "
        f"{cols[1][-1]:.0f} ft (ceiling {units.m_to_ft(prof.ceiling):.0f} ft), Vv "
        f"{vv_fpm.min():.0f}..{vv_fpm.max():.0f} ft/min, mean {vv_fpm.mean():.0f} ft/min, fuel "
        f"{prof.fuel_burnt[-1]:.0f} kg (mass held at {prof.mass:.0f} kg)"
    )


@cli.command("fleet-report")
@click.option("--types", "types", default=None, metavar="A320,B738,...",
              help="Comma-separated types (default: every type with WRAP statistics).")
@click.option("--json", "as_json", is_flag=True, help="Print one JSON object: segment rows and type summaries.")
@click.option("--png", "png_path", type=click.Path(dir_okay=False), default=None,
              help="Vertical rate vs altitude per type, the model over WRAP's bands.")
@BADA_DIR
def fleet_report_cmd(types, as_json, png_path, bada_dir) -> None:
    """Each type's climb and descent against WRAP's ADS-B statistics (needs viz-sim[fleet])."""
    from viz_sim.jobs.fleet_report import (
        fleet_report,
        range_table,
        rows_of,
        speed_rows_of,
        summaries_of,
        write_figure,
    )
    from viz_sim.performance.bada3 import load_bada_dir

    codes = [c.strip() for c in types.split(",") if c.strip()] if types else None
    if types is not None and not codes:
        raise VizSimError("expected comma-separated type codes, e.g. A320,B738", field="--types")
    bada = load_bada_dir(bada_dir)
    reports = fleet_report(bada, codes)
    if png_path:
        write_figure(reports, f"viz-sim ({bada.source}) against WRAP ADS-B statistics, ISA, APF schedule", png_path)
    if as_json:
        click.echo(json.dumps(dict(segments=rows_of(reports), types=summaries_of(reports),
                                   ranges=range_table(reports), speeds=speed_rows_of(reports)), indent=1))
        return
    for rows, title, unit in ((rows_of(reports), "segment", "fpm"), (speed_rows_of(reports), "segment CAS kt", "kt")):
        _echo_wrap_rows(rows, title, unit)
        click.echo("")
    click.echo(f"{'type':<6}{'m_ref kg':>9}{'Xcl ft':>8}{'WRAP':>7}{'Xdes ft':>8}{'WRAP':>7}{'reached':>8}"
               f"{'cr_init':>8}{'cr_max97':>9}{'5-25k s':>8}{'WRAP':>6}{'25-5k s':>8}{'WRAP':>6}")
    for s in summaries_of(reports):
        click.echo(f"{s['type']:<6}{s['mass_ref_kg']:>9}{_num(s['climb_crossover_ft'], 8)}"
                   f"{_num(s['wrap_climb_crossover_ft'])}{_num(s['descent_crossover_ft'], 8)}"
                   f"{_num(s['wrap_descent_crossover_ft'])}{_num(s['climb_reached_ft'], 8)}"
                   f"{_num(s['wrap_cruise_init_ft'], 8)}{_num(s['wrap_cruise_max_hi_ft'], 9)}"
                   f"{_num(s['climb_5k_25k_s'], 8)}{_num(s['wrap_climb_5k_25k_s'], 6)}"
                   f"{_num(s['descent_25k_5k_s'], 8)}{_num(s['wrap_descent_25k_5k_s'], 6)}")
    click.echo("")
    click.echo(f"{'segment':<19}{'types':>6}{'diff% min..max':>18}{'outside':>9}{'any mass':>9}")
    for r in range_table(reports):
        rng = ("-" if r["diff_min_pct"] is None else f"{r['diff_min_pct']:+.1f}..{r['diff_max_pct']:+.1f}")
        click.echo(f"{r['segment']:<19}{r['types']:>6}{rng:>18}{r['outside']:>9}{r['outside_any_mass']:>9}")


def _echo_wrap_rows(rows, title: str, unit: str) -> None:
    """fleet-report's table of rows against WRAP: the model's value, WRAP's mean and 95 % range, the
    difference, inside, and at m_min and m_max (``viz_<unit>``, ``wrap_mean_<unit>``, ...)."""
    click.echo(f"{'type':<6}{'WRAP':<6}{title:<19}{'viz':>7}{'WRAP':>7}{'lo':>7}{'hi':>7}{'diff%':>7}"
               f"  in {'m_min':>7}{'m_max':>7} all")
    v = {k: f"{k}_{unit}" for k in ("viz", "wrap_mean", "wrap_lo", "wrap_hi", "viz_min_mass", "viz_max_mass")}
    if unit == "kt":
        v["viz"] = "viz_cas_kt"
    for r in rows:
        diff = "-" if r["diff_pct"] is None else f"{r['diff_pct']:+.1f}"
        inside, all_masses = ("y" if r[k] else "N" for k in ("inside", "inside_all_masses"))
        click.echo(f"{r['type']:<6}{r['wrap_type']:<6}{r['segment']:<19}{_num(r[v['viz']])}"
                   f"{_num(r[v['wrap_mean']])}{_num(r[v['wrap_lo']])}{_num(r[v['wrap_hi']])}{diff:>7}  {inside} "
                   f"{_num(r[v['viz_min_mass']])}{_num(r[v['viz_max_mass']])}   {all_masses}")


def _num(x, width: int = 7) -> str:
    return f"{'-':>{width}}" if x is None else f"{x:>{width}.0f}"


@cli.command("schema")
def schema_cmd() -> None:
    """Print the documented scenario schema (Markdown)."""
    from viz_sim.scenario import schema_text

    click.echo(schema_text())


@cli.command("validate")
@click.argument("scenario_file", metavar="FILE", type=click.Path(dir_okay=False))
@BADA_DIR
def validate_cmd(scenario_file, bada_dir) -> None:
    """Check a scenario file (and its aircraft types) without running it."""
    from viz_sim.scenario.envelope import envelope_warnings
    from viz_sim.scenario.loader import load_scenario_with_bada
    from viz_sim.sim.build import load_weather

    scn, bada = load_scenario_with_bada(scenario_file, bada_dir)
    wx = load_weather([scn], bada)  # (read: its coverage of the scenario checked)
    for line in envelope_warnings(scn, bada):
        click.echo(line)
    types = sorted({f.type for f in scn.flights})
    n_stochastic = len(scn.stochastic)
    click.echo(f"{scenario_file}: ok: '{scn.name}', {len(scn.flights)} flights "
               f"({', '.join(types)}), {scn.duration_s:g} s at dt {scn.dt_s:g} s, BADA {bada.path}, "
               f"{n_stochastic} stochastic quantit{'y' if n_stochastic == 1 else 'ies'}"
               + ("" if wx is None else f", weather {wx.source['file']} ({wx.source['n_times']} times, "
                  f"{len(wx.source['levels_hpa'])} levels)"))


@cli.command("run")
@click.argument("scenario_file", metavar="FILE", type=click.Path(dir_okay=False))
@click.option("--out", "out_dir", type=click.Path(file_okay=False), default=None,
              help="Folder for trajectories.parquet, alerts.csv, summary.json and overview.png.")
@click.option("--every", type=click.IntRange(min=1), default=1, show_default=True,
              help="Write every K-th step to trajectories.parquet.")
@click.option("--save", "save_path", type=click.Path(dir_okay=False), default=None,
              help="Save the Rerun recording to this .rrd file.")
@click.option("--spawn", is_flag=True, help="Stream the recording to a new native Rerun viewer.")
@click.option("--serve", is_flag=True, help="Serve the web viewer on localhost and print its URL.")
@click.option("--connect", "connect_addr", is_flag=False, flag_value=DEFAULT_CONNECT, default=None,
              metavar="[ADDR]", help=f"Stream to a running viewer (default address {DEFAULT_CONNECT}).")
@click.option("--no-record", is_flag=True, help="No Rerun recording (the tables of --out only).")
@click.option("--record-every", type=click.IntRange(min=1), default=1, show_default=True,
              help="Record every K-th step in the Rerun recording (decimation for long runs).")
@click.option("--vz-scale", type=click.FloatRange(min=0, min_open=True), default=1.0, show_default=True,
              help="Vertical exaggeration of the 3D view.")
@view_options
@BADA_DIR
@WEATHER
@click.option("--progress/--no-progress", default=True, show_default=True)
@click.option("--png/--no-png", "picture", default=True, show_default=True,
              help="Also draw DIR/overview.png (tracks and altitude vs time).")
def run_cmd(scenario_file, out_dir, every, save_path, spawn, serve, connect_addr, no_record,
            record_every, vz_scale, bada_dir, weather, progress, picture, view) -> None:
    """Fly a scenario; record it for the Rerun viewer and/or write its tables.

    With none of --save/--spawn/--serve/--connect the recording is saved as <scenario>.rrd (in
    --out DIR if given, else here)."""
    from pathlib import Path

    from viz_sim.io.rerun_out import RecordTo
    from viz_sim.jobs.run import run_scenario

    viewer = spawn or serve or connect_addr is not None
    if no_record and (viewer or save_path):
        raise VizSimError("--no-record cannot be combined with --save/--spawn/--serve/--connect",
                          field="--no-record")
    if no_record and out_dir is None:
        raise VizSimError("nothing to write: give --out DIR or drop --no-record", field="--out")
    record = None
    if not no_record:
        if save_path is None and not viewer:
            save_path = Path(out_dir or ".") / f"{Path(scenario_file).stem}.rrd"
        if save_path is not None and Path(save_path).suffix != ".rrd":
            raise VizSimError(f"expected a path ending in .rrd, got {save_path}", field="--save")
        record = RecordTo(save=None if save_path is None else Path(save_path), spawn=spawn, serve=serve,
                          connect=connect_addr, every=record_every, vz_scale=vz_scale, **view)
    code = run_scenario(scenario_file, out_dir, every=every, bada_dir=bada_dir, progress=progress,
                        echo=click.echo, picture=picture, record=record, weather=weather)
    if code:
        sys.exit(code)


@cli.command("compare")
@click.argument("scenario_file", metavar="FILE", type=click.Path(dir_okay=False))
@click.option("--mix", "mixes", multiple=True, required=True, metavar="NAME=TYPE:FRACTION,...",
              help="A fleet mix to fly the scenario's fleet under (repeat for each mix), e.g. "
              f"jets=A320:0.6,B738:0.4; fractions sum to 1 (within {MIX_SUM_TOL:g}).")
@click.option("--save", "save_path", type=click.Path(dir_okay=False), default=None,
              help="Save one Rerun recording per mix in this .rrd file.")
@click.option("--out", "out_dir", type=click.Path(file_okay=False), default=None,
              help="Folder for compare.csv and compare.png.")
@view_options
@BADA_DIR
@WEATHER
@click.option("--progress/--no-progress", default=True, show_default=True)
def compare_cmd(scenario_file, mixes, save_path, out_dir, bada_dir, weather, progress, view) -> None:
    """Fly the same traffic sample (the scenario's fleet) under several fleet mixes and compare
    losses of separation, conflicts, closest approach and times to cruise and to land."""
    from viz_sim.jobs.compare import compare

    compare(scenario_file, mixes, save=save_path, out_dir=out_dir, bada_dir=bada_dir, progress=progress,
            echo=click.echo, weather=weather, view=view)


@cli.command("tracks-to-scenario")
@click.argument("tracks", metavar="TRACKS", type=click.Path(dir_okay=False))
@click.option("--out", "out_path", type=click.Path(dir_okay=False), required=True, help="The scenario YAML to write.")
@click.option("--type", "types", multiple=True, metavar="KEY=TYPE",
              help="A flight's ICAO type (repeat): KEY=TYPE for the flight whose icao24 or callsign is KEY, "
                   "else the typecode column (a type the BADA directory knows), else PREFIX*=TYPE for callsigns "
                   "starting with PREFIX (the longest wins), else *=TYPE for every other flight.")
@click.option("--from", "t_from", default=None, metavar="T", help="Only reports at or after T (ISO 8601 or Unix s).")
@click.option("--to", "t_to", default=None, metavar="T", help="Only reports at or before T.")
@click.option("--runway", "runways", multiple=True, metavar="NAME=LAT,LON,ELEV_FT,COURSE_MAG",
              help="A runway; a flight ending below 2,000 ft near it gets the approach command (repeat).")
@click.option("--tolerance-m", type=click.FloatRange(min=1.0), default=50.0, show_default=True,
              help="Douglas-Peucker tolerance of the route's straight parts, m.")
@BADA_DIR
@WEATHER
@click.option("--progress/--no-progress", default=True, show_default=True)
def tracks_to_scenario_cmd(tracks, out_path, types, t_from, t_to, runways, tolerance_m, bada_dir, weather,
                           progress) -> None:
    """Turn recorded tracks (traffic/OpenSky columns, Parquet or CSV) into a scenario whose flights
    start where and when the real ones were first seen, with routes and the observed clearances."""
    from viz_sim.jobs.tracks import tracks_to_scenario

    tracks_to_scenario(tracks, out_path, types=types, runways=runways, t_from=t_from, t_to=t_to,
                       tolerance_m=tolerance_m, bada_dir=bada_dir, progress=progress, echo=click.echo,
                       weather=weather)


@cli.command("from-bluesky")
@click.argument("scn_file", metavar="FILE.scn", type=click.Path(dir_okay=False))
@click.option("--out", "out_path", type=click.Path(dir_okay=False), required=True, help="The scenario YAML to write.")
@click.option("--navdata", type=click.Path(file_okay=False), default=None, metavar="DIR",
              help="BlueSky's navigation data (airports.dat, nav.dat, fix.dat) for the names the file uses; "
                   "default: an installed bluesky-navdata package. Not shipped with viz-sim (GPL).")
@click.option("--type", "types", multiple=True, metavar="KEY=TYPE",
              help="A flight's ICAO type (repeat): KEY=TYPE for the callsign KEY, else the file's type when the "
                   "BADA directory knows it (or a synonym), else PREFIX*=TYPE, else *=TYPE.")
@click.option("--start", default=None, metavar="UTC",
              help="The scenario's start (the magnetic model's date); default: the file's DATE, else "
                   "2025-01-01T00:00:00Z.")
@click.option("--duration-s", type=click.FloatRange(min=0, min_open=True), default=None,
              help="How long to fly; default: 1,800 s after the last timed command.")
@click.option("--keep-going", is_flag=True,
              help="Skip (warn and count) each command that would stop the conversion (an aircraft not created, "
                   "an argument that cannot be read, a name the navigation data lacks), as BlueSky reads on.")
@BADA_DIR
def from_bluesky_cmd(scn_file, out_path, navdata, types, start, duration_s, keep_going, bada_dir) -> None:
    """Turn a BlueSky scenario (.scn) into a viz-sim scenario: its flights, routes, timed commands
    and separation settings, each entry commented with the line it came from."""
    from viz_sim.jobs.bluesky import from_bluesky

    from_bluesky(scn_file, out_path, navdata=navdata, types=types, start=start, duration_s=duration_s,
                 bada_dir=bada_dir, echo=click.echo, keep_going=keep_going)


@cli.command("replay")
@click.argument("tracks", metavar="TRACKS", type=click.Path(dir_okay=False))
@click.option("--scenario", "scenario_file", type=click.Path(dir_okay=False), default=None,
              help="Fly this scenario's flights as the twins of the real ones of the same callsign.")
@click.option("--fly", is_flag=True, help="Fly the twins of the scenario tracks-to-scenario makes of TRACKS.")
@click.option("--save", "save_path", type=click.Path(dir_okay=False), default=None,
              help="The Rerun recording (.rrd); default DIR/<name>.rrd with --out.")
@click.option("--out", "out_dir", type=click.Path(file_okay=False), default=None,
              help="Folder for errors.parquet and errors.csv (with twins).")
@click.option("--type", "types", multiple=True, metavar="KEY=TYPE",
              help="As for tracks-to-scenario: KEY=TYPE, PREFIX*=TYPE, *=TYPE (the real flights' labels too).")
@click.option("--runway", "runways", multiple=True, metavar="NAME=LAT,LON,ELEV_FT,COURSE_MAG",
              help="As for tracks-to-scenario.")
@click.option("--dt", "dt_s", type=click.FloatRange(min=0.1, max=60.0), default=1.0, show_default=True,
              help="The replay's clock without twins, s (with twins: the scenario's step).")
@view_options
@BADA_DIR
@WEATHER
@click.option("--progress/--no-progress", default=True, show_default=True)
def replay_cmd(tracks, scenario_file, fly, save_path, out_dir, types, runways, dt_s, bada_dir, weather,
               progress, view) -> None:
    """Replay recorded flights in Rerun (real/, with separation alerts) and, with --fly or
    --scenario, their simulated twins (sim/) and the errors between them."""
    from viz_sim.jobs.replay import replay

    if fly and scenario_file is not None:
        raise VizSimError("give --fly or --scenario, not both", field="--fly")
    if save_path is None and out_dir is None:
        raise VizSimError("expected --save OUT.rrd or --out DIR (where the recording goes)", field="--save")
    rep = replay(tracks, scenario=scenario_file, fly=fly, save=save_path, out_dir=out_dir, types=types,
                 runways=runways, bada_dir=bada_dir, dt_s=dt_s, progress=progress, echo=click.echo,
                 weather=weather, view=view)
    line = (f"{rep['flights']} real flights: {rep['real_losses_of_separation']} losses of separation, "
            f"{rep['real_predicted_conflicts']} predicted conflicts")
    if "twins_compared" in rep:
        errs = rep["errors"]
        xt = [e["cross_track_rmse_m"] for e in errs]
        line += f"; {rep['twins_compared']} twins flown, cross-track RMSE median {np.median(xt):.0f} m" if xt else ""
    click.echo(line + (f" -> {rep['recording']}" if "recording" in rep else ""))


@cli.command("montecarlo")
@click.argument("scenario_file", metavar="FILE", type=click.Path(dir_okay=False))
@click.option("--runs", type=click.IntRange(min=1), required=True, help="Number of replications R.")
@click.option("--seed", type=click.IntRange(min=0), default=None, help="Default: the scenario's seed.")
@click.option("--mix", "mixes", multiple=True, metavar="NAME=TYPE:FRACTION,...",
              help="Fleet mix of the scenario's fleet (repeatable: one study per mix).")
@click.option("--processes", type=click.IntRange(min=1), default=None,
              help="Processes on this machine, one numba thread each (default: one per core for a study of "
              "10 million aircraft slot-steps or more, else 1: this process alone).")
@click.option("--workers", type=click.IntRange(min=1), default=None, help="A local Dask cluster of N workers.")
@click.option("--scheduler", default=None, metavar="tcp://HOST:PORT", help="An existing Dask cluster.")
@click.option("--out", "out_dir", type=click.Path(file_okay=False), default=None,
              help="Folder for runs.parquet, events.parquet, summary.json, min_separation.png.")
@click.option("--record-worst", type=click.IntRange(min=0), default=0, show_default=True,
              help="Record the K replications of smallest minimum separation to DIR/worst-<i>.rrd.")
@click.option("--chunk", type=click.IntRange(min=1), default=250, show_default=True,
              help="Replications per batch of arrays (memory bound).")
@view_options
@BADA_DIR
@WEATHER
@click.option("--progress/--no-progress", default=True, show_default=True)
def montecarlo_cmd(scenario_file, runs, seed, mixes, processes, workers, scheduler, out_dir, record_worst, chunk,
                   bada_dir, weather, progress, view) -> None:
    """Stochastic replications of a scenario: rates of losses of separation with confidence intervals."""
    from viz_sim.jobs.montecarlo import montecarlo

    if workers is not None and scheduler is not None:
        raise VizSimError("give either --workers or --scheduler, not both", field="--workers")
    if processes is not None and (workers is not None or scheduler is not None):
        raise VizSimError("give either --processes or a Dask cluster (--workers, --scheduler), not both",
                          field="--processes")
    if record_worst and out_dir is None:
        raise VizSimError("--record-worst needs --out DIR", field="--record-worst")
    montecarlo(scenario_file, runs, seed=seed, mixes=mixes, processes=processes, workers=workers, scheduler=scheduler,
               out_dir=out_dir, record_worst=record_worst, chunk=chunk, bada_dir=bada_dir, progress=progress,
               echo=click.echo, weather=weather, view=view)


@cli.command("snapshot")
@click.argument("rrd", metavar="OUT.rrd", type=click.Path(dir_okay=False))
@click.option("--time", "time_s", type=float, required=True, help="Moment on sim_time, s.")
@click.option("--png", "png_path", type=click.Path(dir_okay=False), required=True)
@click.option("--view", default=None, help="One view by name (default: the whole viewer): "
              "'3D airspace', 'Plan (top-down)', 'Map', 'Altitude (ft)', 'Vv (ft/min)', "
              "'av (ft/min/s)', 'Alerts'.")
@click.option("--size", default="1600x1000", show_default=True, help="Viewer size in points.")
def snapshot_cmd(rrd, time_s, png_path, view, size) -> None:
    """A picture of a recording at a moment, rendered by Rerun's viewer run headless."""
    import re

    from viz_sim.jobs.snapshot import snapshot

    if not re.fullmatch(r"[1-9][0-9]{1,4}x[1-9][0-9]{1,4}", size):
        raise VizSimError(f"expected WIDTHxHEIGHT, got {size!r}", field="--size")
    path = snapshot(rrd, time_s, png_path, view=view, size=size)
    click.echo(f"{path}: {rrd} at t = {time_s:g} s" + (f", view '{view}'" if view else ""))


@cli.command("bench")
@click.option("--n", "ns", default="100,1000,5000,10000", show_default=True,
              help="Comma-separated fleet sizes.")
@click.option("--sim-s", type=click.FloatRange(min=1), default=3600.0, show_default=True)
@click.option("--record", is_flag=True, help="Also fly each N with the Rerun recording and report "
              "the time it adds, the .rrd size and the peak RSS.")
@click.option("--record-every", type=click.IntRange(min=1), default=1, show_default=True,
              help="With --record: record every K-th step.")
@click.option("--montecarlo", "mc", is_flag=True, help="Instead: --runs replications of the example "
              "arrival stream (40 min), on this machine's cores (or --processes N, or --workers N Dask workers).")
@click.option("--runs", type=click.IntRange(min=1), default=1000, show_default=True)
@click.option("--processes", type=click.IntRange(min=1), default=None,
              help="With --montecarlo: processes (default: as montecarlo chooses; 1: this process alone).")
@click.option("--workers", type=click.IntRange(min=1), default=None)
@click.option("--weather", "weather", is_flag=True, help="Also fly each N through a GENERATED day of weather "
              "(0.25 deg, 10 levels, hourly, over the fleet's region), interleaved with plain runs, and report "
              "the ratio and the memory.")
@click.option("--pairs", type=click.IntRange(min=1), default=3, show_default=True,
              help="With --weather: plain/weather runs per N.")
@click.option("--profile", "profile", is_flag=True, help="Instead: per N, the share of the wall time in each "
              "stage of the step, the separation search and monitor, the per-step Python work and (with "
              "--record) the recording.")
@click.option("--json", "as_json", is_flag=True, help="Print one JSON list of objects.")
def bench_cmd(ns, sim_s, record, record_every, mc, runs, processes, workers, weather, pairs, profile,
              as_json) -> None:
    """Speed and memory of the stepper with separation detection on (synthetic mixed fleets)."""
    from viz_sim.jobs.bench import bench, bench_montecarlo, bench_profile

    if mc:
        if processes is not None and workers is not None:
            raise VizSimError("give either --processes or --workers, not both", field="--processes")
        row = bench_montecarlo(runs, workers=workers, processes=processes, echo=click.echo, as_json=as_json)
        if as_json:
            click.echo(json.dumps(row))
        return

    try:
        sizes = [int(x) for x in ns.split(",") if x.strip()]
    except ValueError as exc:
        raise VizSimError(f"expected comma-separated integers, got {ns!r}", field="--n") from exc
    if not sizes or min(sizes) < 1:
        raise VizSimError(f"expected positive fleet sizes, got {ns!r}", field="--n")
    if profile:
        rows = bench_profile(sizes, sim_s, echo=click.echo, as_json=as_json, record_every=record_every if record else 0)
        if as_json:
            click.echo(json.dumps(rows))
        return
    rows = bench(sizes, sim_s, echo=click.echo, as_json=as_json,
                 record_every=record_every if record else 0, weather_pairs=pairs if weather else 0)
    if as_json:
        click.echo(json.dumps(rows))


def main(argv=None) -> int:
    """Entry point: one-line errors, exit code 2 on bad input, no tracebacks."""
    try:
        cli.main(args=argv, prog_name="viz-sim", standalone_mode=False)
    except VizSimError as exc:
        click.echo(f"viz-sim: error: {exc}", err=True)
        return 2
    except (click.exceptions.Abort, KeyboardInterrupt):  # (a run's own Ctrl-C is handled in run)
        click.echo("viz-sim: aborted", err=True)
        return 130
    except click.ClickException as exc:
        exc.show()
        return 2 if exc.exit_code in (1, 2) else exc.exit_code
    except click.exceptions.Exit as exc:
        return exc.exit_code
    except SystemExit as exc:
        return int(exc.code or 0)
    return 0


if __name__ == "__main__":
    sys.exit(main())


def run() -> None:
    """Console-script wrapper of :func:`main`."""
    sys.exit(main())
