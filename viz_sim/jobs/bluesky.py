"""The ``from-bluesky`` job: a BlueSky ``.scn`` file read (:mod:`viz_sim.scenario.scn_file`), made a
scenario (:mod:`viz_sim.scenario.from_bluesky`), checked and written whole."""

from __future__ import annotations

from pathlib import Path

from viz_sim.errors import VizSimError
from viz_sim.io.atomic import atomic_text
from viz_sim.scenario.from_bluesky import convert, counts_text
from viz_sim.scenario.navdata import installed_navdata, load_navdata
from viz_sim.scenario.scn_file import read_scn


def navdata_for(folder):
    """BlueSky's navigation data: ``--navdata DIR``, else an installed ``bluesky-navdata``, else None."""
    if folder is not None:
        return load_navdata(folder)
    found = installed_navdata()
    return load_navdata(found) if found is not None else None


def from_bluesky(scn_path, out_path, *, navdata=None, types=(), start=None, duration_s=None, bada_dir=None,
                 echo=print, quiet=False, keep_going=False) -> dict:
    """Write the viz-sim scenario of a BlueSky scenario file to ``out_path`` (whole, and only if it
    loads); returns the report (flights, skipped, ignored commands, notes). ``navdata``: a folder of
    BlueSky's navigation data (names of airports, navaids and fixes)."""
    from viz_sim.performance.bada3 import default_bada_dir, load_bada_dir
    from viz_sim.scenario.envelope import envelope_warnings
    from viz_sim.scenario.loader import START_EXPECTED, load_scenario_text, utc_time

    bada = load_bada_dir(bada_dir if bada_dir is not None else default_bada_dir())
    if start is not None:
        try:
            start = utc_time(start).isoformat().replace("+00:00", "Z")
        except ValueError as exc:
            raise VizSimError(f"expected {START_EXPECTED} ({exc}), got {start!r}", field="--start") from None
    read = read_scn(scn_path)
    nav = navdata_for(navdata)
    text, report = convert(read, bada, navdata=nav, types=types, start=start, duration_s=duration_s,
                           echo=(lambda _m: None) if quiet else echo, source_name=Path(scn_path).name,
                           keep_going=keep_going)
    scn = load_scenario_text(text, str(out_path), bada)  # (a scenario that does not load is never written)
    warnings = envelope_warnings(scn, bada)
    for line in warnings if not quiet else ():
        echo(line)
    report["envelope_warnings"] = len(warnings)
    with atomic_text(out_path) as fh:
        fh.write(text)
    ign = counts_text(report["ignored"])
    skipped = sum(report["skipped_types"].values())
    if not quiet:
        echo(f"{out_path}: {report['flights']} flights from {scn_path} ({report['lines']} commands in "
             f"{report['files']} file{'s' if report['files'] > 1 else ''}); {skipped} flights skipped; "
             f"ignored: {ign or 'none'}"
             + (f"; {report['skipped_lines']} lines without a time prefix skipped" if report["skipped_lines"] else "")
             + (f"; {report['refused']} commands refused and skipped (--keep-going)" if report["refused"] else ""))
        for k, v in sorted(report["notes"].items()):
            echo(f"note: {k} (x{v})")
    return report


__all__ = ["from_bluesky", "navdata_for"]
