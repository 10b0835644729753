"""Recorded flights (a track table, :mod:`viz_sim.io.tracks`) as a scenario whose flights start
where and when the real ones were first seen (``tracks-to-scenario``, and ``replay --fly``).

Per flight: the first report at ``MIN_GS_KT`` or more (airborne: the model flies no ground roll)
gives the spawn time, position, pressure altitude, the magnetic heading (the track less the WMM
declination at the time: with no wind, heading = track) and the IAS (TAS = ground speed, no wind,
ISA; within the type's VMO); the phase is the vertical trend of the first minute. The route is the
track simplified to waypoints (:func:`viz_sim.scenario.observed.route_points`: each turn corners of
at most 30 deg where its tangents meet, the straight parts by Douglas-Peucker at ``tolerance_m``), and
``alt_ft`` commands come at the times the flight began each climb or descent, to the level it
then held (:func:`viz_sim.scenario.observed.clearances`). A flight that
ends below 2,000 ft above a given runway within 10 NM of its threshold is cleared for the approach
when it first comes within 12 NM of it (its route ends there). A flight that turns gets the bank
it turned at as its nominal bank (``bank_nom_deg``). Speeds after the spawn follow the
BADA schedule. The YAML is commented: which real flight each entry came from.
"""

from __future__ import annotations

import datetime as dt
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from pyproj import Geod

from viz_sim import units
from viz_sim.errors import VizSimError
from viz_sim.physics.airspeed import tas_to_cas
from viz_sim.physics.magnetic import decimal_year, declination_deg, model_file
from viz_sim.scenario.observed import TURN_PIECE_DEG, clearances, route_points, trend, turn_bank_deg

MIN_GS_KT = 100.0
APPROACH_END_FT = 2000.0  # the last report below this above the runway ...
APPROACH_END_NM = 10.0  # ... and within this of its threshold: the flight landed there
APPROACH_CLEAR_NM = 12.0  # cleared for the approach when first this close
DEFAULT_TOLERANCE_M = 50.0
WGS84 = Geod(ellps="WGS84")


def parse_runway(text: str) -> tuple[str, tuple[float, float, float, float]]:
    """``NAME=LAT,LON,ELEV_FT,COURSE_MAG`` -> (name, (lat, lon, elev_ft, course_mag_deg))."""
    name, sep, body = text.partition("=")
    parts = body.split(",")
    try:
        vals = tuple(float(p) for p in parts)
    except ValueError:
        vals = ()
    if not sep or not name.strip() or len(vals) != 4 or abs(vals[0]) > 90 or abs(vals[1]) > 180:
        raise VizSimError(f"expected NAME=LAT,LON,ELEV_FT,COURSE_MAG (e.g. 27L=51.4648,-0.4341,78,268.65), "
                          f"got {text!r}", field="--runway")
    return name.strip(), vals


#: how a flight's type was chosen, in precedence order (the summary's order), and how each is said
TYPE_SOURCES = {"key": "by --type key", "typecode": "from typecode", "prefix": "by prefix rule",
                "default": "by default"}


@dataclass(frozen=True)
class TypeRules:
    """The ``--type`` rules: exact keys (an icao24 or a callsign, upper-cased), callsign prefixes
    (longest first) and the default (``*``); ``known``: typecodes already looked up in the BADA
    directory (a day has thousands of flights and a few dozen codes)."""

    exact: dict[str, str] = field(default_factory=dict)
    prefixes: tuple[tuple[str, str], ...] = ()
    default: str | None = None
    known: dict[str, bool] = field(default_factory=dict, compare=False, repr=False)

    def describe(self) -> str:
        """The rules as given (``EZY*=A320, *=A320``), for the scenario's header; '' if none."""
        return ", ".join([f"{k}={v}" for k, v in self.exact.items()] + [f"{k}*={v}" for k, v in self.prefixes]
                         + ([f"*={self.default}"] if self.default else []))


def parse_types(items, bada) -> TypeRules:
    """``--type`` strings -> :class:`TypeRules`: ``KEY=TYPE`` (KEY an icao24 or a callsign),
    ``PREFIX*=TYPE`` (callsigns starting with PREFIX) and ``*=TYPE`` (every other flight); keys
    are matched without regard to case. A TYPE the BADA directory ``bada`` does not know is an error."""
    exact, prefixes, default = {}, {}, None
    for it in items:
        k, sep, v = it.partition("=")
        k, v = k.strip().upper(), v.strip().upper()
        if not sep or not k or not v or "*" in k.rstrip("*") or k.endswith("**"):
            raise VizSimError(f"expected KEY=TYPE (KEY an icao24 or a callsign), PREFIX*=TYPE or *=TYPE, got {it!r}",
                              field="--type")
        try:
            bada.resolve(v)
        except VizSimError as exc:
            raise VizSimError(f"{it.strip()!r}: {exc.message}", field="--type") from None
        if k == "*":
            default = v
        elif k.endswith("*"):
            prefixes[k[:-1]] = v
        else:
            exact[k] = v
    return TypeRules(exact, tuple(sorted(prefixes.items(), key=lambda kv: -len(kv[0]))), default)


def _known(rules: TypeRules, bada, code: str) -> bool:
    """Whether the BADA directory knows ``code`` (looked up once per code)."""
    if code not in rules.known:
        try:
            bada.resolve(code)
            rules.known[code] = True
        except VizSimError:
            rules.known[code] = False
    return rules.known[code]


def type_choice(track, rules: TypeRules, bada) -> tuple[str | None, str | None, str]:
    """``(type, source, note)`` of a flight: the exact ``--type`` key (its icao24, then its
    callsign), else the table's typecode when the BADA directory knows it, else the longest
    ``--type`` prefix of its callsign, else the default; source a key of :data:`TYPE_SOURCES`
    (None: no type), note how it was chosen (for the flight's comment, or why none was)."""
    cs = (track.callsign or "").upper()
    for key in ((track.icao24 or "").upper(), cs):
        if key and key in rules.exact:
            return rules.exact[key], "key", f"by --type {key}"
    tc = track.typecode
    if tc and _known(rules, bada, tc):
        return tc, "typecode", "from typecode"
    if cs:
        for prefix, code in rules.prefixes:
            if cs.startswith(prefix):
                return code, "prefix", f"by prefix rule {prefix}*"
    if rules.default:
        return rules.default, "default", "by default"
    return None, None, (f"typecode {tc!r} not in the BADA directory" if tc else "no typecode")


def type_counts(counts: dict, skipped: int, rest: str = "skipped") -> str:
    """``12 by --type key, 30 from typecode, 700 by prefix rule, 100 by default, 5 skipped``: the
    flights of each :data:`TYPE_SOURCES` in ``counts``, and those without a type (``rest``)."""
    return ", ".join([f"{counts.get(k, 0)} {v}" for k, v in TYPE_SOURCES.items()] + [f"{skipped} {rest}"])


def parse_time(text) -> float | None:
    """``--from``/``--to``: ISO 8601 (UTC if no zone) or Unix seconds -> Unix seconds."""
    if text is None:
        return None
    try:
        return float(text)
    except ValueError:
        pass
    try:
        t = dt.datetime.fromisoformat(str(text).replace("Z", "+00:00"))
    except ValueError:
        raise VizSimError(f"expected a UTC time (ISO 8601 or Unix seconds), got {text!r}", field="--from/--to") \
            from None
    return (t if t.tzinfo else t.replace(tzinfo=dt.UTC)).timestamp()


def yaml_number(v, nd=6) -> str:
    """A number as a scenario's YAML writes it: at most ``nd`` decimals, no trailing zeros."""
    return f"{float(v):.{nd}f}".rstrip("0").rstrip(".")


def airborne(trk) -> tuple[int, int] | None:
    """``(first, end)``: the reports from the first at MIN_GS_KT or more to the last; None if fewer than two."""
    air = np.flatnonzero(trk.gs_ms >= MIN_GS_KT * units.KT)
    return None if air.size < 2 else (int(air[0]), int(air[-1]) + 1)


def air_vector(gs, track, wind_e, wind_n):
    """``(tas, heading_true)``: the air's velocity of a ground velocity (gs, track true, rad) in a wind
    toward (east, north): the ground velocity less the wind."""
    e, n = gs * np.sin(track) - wind_e, gs * np.cos(track) - wind_n
    return np.hypot(e, n), np.mod(np.arctan2(e, n), 2 * np.pi)


def flight_entry(trk, code, model, t0, runways, tolerance_m, air=(0.0, 0.0, 0.0), type_note: str = ""
                 ) -> tuple[list[str], float] | None:
    """The YAML lines of one flight and its last time (s from t0); None if it is never airborne.
    ``air``: the wind toward east and north (m/s) and dT_ISA (K) at its first airborne report (the
    weather's; else calm ISA): its IAS and heading are those of the ground velocity less the wind.
    ``type_note``: how its type was chosen (its comment line says so)."""
    span = airborne(trk)
    if span is None:
        return None
    i0, i1 = span
    t, lat, lon, alt = trk.t[i0:i1], trk.lat_deg[i0:i1], trk.lon_deg[i0:i1], trk.alt_m[i0:i1]
    gs, crs = trk.gs_ms[i0:i1], trk.track_rad[i0:i1]
    start = dt.datetime.fromtimestamp(float(t[0]), dt.UTC)
    decl = float(declination_deg(lat[0], lon[0], max(alt[0], 0.0), decimal_year(start)))
    tas, hdg_true = air_vector(gs[0], crs[0], air[0], air[1])
    hdg_mag = (np.degrees(hdg_true) - decl) % 360.0
    cas = float(tas_to_cas(tas, alt[0], air[2]))
    ias_kt = min(max(cas / units.KT, 60.0), model.vmo_ms / units.KT, 590.0)
    phase = trend(t, alt)
    # approach: the last report low and near a runway's threshold
    rwy_name, t_app = None, None
    for name, (rlat, rlon, elev_ft, _crs) in runways.items():
        _, _, d_end = WGS84.inv(lon[-1], lat[-1], rlon, rlat)
        if alt[-1] - elev_ft * units.FT <= APPROACH_END_FT * units.FT and d_end <= APPROACH_END_NM * units.NM:
            _, _, d = WGS84.inv(lon, lat, np.full(lon.shape, rlon), np.full(lat.shape, rlat))
            near = np.flatnonzero(np.asarray(d) <= APPROACH_CLEAR_NM * units.NM)
            rwy_name, t_app = name, float(t[near[0]])
            break
    # route: the turns' corners and the simplified straight parts (up to the approach clearance)
    wps = route_points(t, lat, lon, crs, tolerance_m)
    if t_app is not None:
        wps = [w for w in wps if w[0] < t_app]
    cl = clearances(t, alt)
    if t_app is not None:
        cl = [c for c in cl if c[0] < t_app]
    spawn = float(t[0] - t0)
    lines = [f"  # {trk.icao24} {trk.callsign or '(no callsign)'}, {code}{' ' + type_note if type_note else ''}: "
             f"seen {start.isoformat()} to "
             f"{dt.datetime.fromtimestamp(float(t[-1]), dt.UTC).isoformat()}, {t.size} reports (rows "
             f"{int(trk.rows[i0])}-{int(trk.rows[i1 - 1])}); IAS from ground speed {gs[0] / units.KT:.0f} kt"
             + ("" if air == (0.0, 0.0, 0.0) else
                f" less the wind, TAS {tas / units.KT:.0f} kt, dT_ISA {air[2]:+.1f} K"),
             f"  - callsign: {trk.flight_id}", f"    type: {code}", f"    phase: {phase}",
             f"    position: {{lat_deg: {yaml_number(lat[0])}, lon_deg: {yaml_number(lon[0])}, "
             f"alt_ft: {alt[0] / units.FT:.0f}}}",
             f"    heading_mag_deg: {hdg_mag:.2f}", f"    ias_kt: {ias_kt:.1f}", f"    spawn_s: {spawn:.1f}",
             f"    leave_s: {float(t[-1] - t0):.1f}"]  # (its twin leaves where the real flight was last seen)
    cmds = []
    if cl and cl[0][0] <= t[0] + 1e-6:
        lines.append(f"    cleared_alt_ft: {cl[0][1] / units.FT:.0f}")
        cl = cl[1:]
    elif phase != "cruise":  # climbing or descending to no observed level: cleared to its last altitude
        lines.append(f"    cleared_alt_ft: {round(alt[-1] / units.FT / 100.0) * 100:.0f}")
    for tc, a in cl:
        cmds.append(f"      - {{t_s: {tc - t0:.1f}, alt_ft: {a / units.FT:.0f}}}")
    if rwy_name is not None:
        cmds.append(f"      - {{t_s: {max(t_app - t0, spawn):.1f}, approach: {rwy_name}}}")
    bank = turn_bank_deg(t, gs, crs)
    if bank is not None:  # (the twin turns at the radius the real flight turned at)
        lines.append(f"    bank_nom_deg: {min(max(bank, 5.0), 45.0):.1f}")
    if wps:
        lines.append("    route:")
        lines += [f"      - {{lat_deg: {yaml_number(la)}, lon_deg: {yaml_number(lo)}}}" for _t, la, lo in wps]
    if cmds:
        lines.append("    commands:")
        lines += cmds
    return lines, float(t[-1] - t0)


def check_model_date(t_unix: float, file) -> None:
    """A VizSimError naming the track file if its date is outside every magnetic model."""
    try:
        model_file(decimal_year(dt.datetime.fromtimestamp(float(t_unix), dt.UTC)))
    except VizSimError as exc:
        raise VizSimError(exc.message, file=file, field="timestamp") from exc


def make_scenario(ts, bada, *, types=(), runways=(), tolerance_m: float = DEFAULT_TOLERANCE_M, name=None,
                  echo=print, bar=None, weather=None) -> tuple[str, dict]:
    """The scenario text of a :class:`~viz_sim.io.tracks.TrackSet` (and a report: flights, how
    their types were chosen (``types``: per :data:`TYPE_SOURCES` key), skipped, dropped reports);
    ``types``: the ``--type`` strings (:func:`parse_types`); flights without a known type are
    skipped with a warning each (the first 20). ``bar``: a tqdm-like progress bar, one update per
    flight. ``weather``: a :class:`~viz_sim.scenario.schema.WeatherSpec`: each flight's IAS and
    heading from its ground velocity less the file's wind at its first report, and the scenario
    flies through the file."""
    rules = parse_types(types, bada)
    rwys = dict(parse_runway(r) for r in runways)
    name = name or Path(ts.file).name
    typed, skipped, how = [], [], []  # (how: per typed flight, (source, note))
    for trk in ts.tracks:
        code, source, note = type_choice(trk, rules, bada)
        if code is None:
            skipped.append((trk, note))
        else:
            typed.append((trk, code))
            how.append((source, note))
    for trk, why in skipped[:20]:
        echo(f"warning: {trk.flight_id} ({trk.icao24}): no known aircraft type ({why}; give --type "
             f"{trk.icao24}=TYPE, {trk.callsign or trk.icao24}=TYPE or *=TYPE); skipped")
    if not typed:
        hint = "" if any(trk.typecode for trk, _ in skipped) else \
            "; no flight has a typecode: give a default, --type '*=A320', or callsign prefixes, --type 'EZY*=A320'"
        raise VizSimError(f"no flight with a known aircraft type ({len(skipped)} skipped){hint}", file=ts.file,
                          field="typecode")
    t0 = float(np.floor(min(trk.t[np.argmax(trk.gs_ms >= MIN_GS_KT * units.KT)] for trk, _ in typed)))
    check_model_date(t0, ts.file)
    airs = spawn_air(weather, typed) if weather is not None else {}
    body, t_end, never = [], 0.0, []
    models = {code: bada.resolve(code) for code in {code for _trk, code in typed}}
    counts = dict.fromkeys(TYPE_SOURCES, 0)
    for (trk, code), (source, note) in zip(typed, how, strict=True):
        entry = flight_entry(trk, code, models[code], t0, rwys, tolerance_m,
                             airs.get(trk.flight_id, (0.0, 0.0, 0.0)), type_note=note)
        if bar is not None:
            bar.update(1)
        if entry is None:
            never.append(trk)
            continue
        body += entry[0]
        t_end = max(t_end, entry[1])
        counts[source] += 1
    if not body:
        raise VizSimError("no flight is ever airborne (ground speed >= 100 kt)", file=ts.file)
    lat0 = np.mean([trk.lat_deg[0] for trk, _ in typed])
    lon0 = np.mean([trk.lon_deg[0] for trk, _ in typed])
    start = dt.datetime.fromtimestamp(t0, dt.UTC)
    n_fl = len(typed) - len(never)
    head = [f"# Made by viz-sim tracks-to-scenario from {name}: {n_fl} flights "
            f"({len(skipped)} without a known type and {len(never)} never airborne skipped; "
            f"{ts.dropped_gaps} reports without a position and {ts.dropped_spikes} spikes dropped).",
            f"# Types: {type_counts(counts, len(skipped))}"
            + (f" (--type {rules.describe()})." if rules.describe() else "."),
            f"# Route waypoints: turns' corners ({TURN_PIECE_DEG:g} deg at most), straight parts by Douglas-Peucker "
            f"at {tolerance_m:g} m; IAS = the "
            + ("ground speed as TAS (no wind) in ISA" if weather is None else
               "air speed (the ground velocity less the weather file's wind) at its temperature")
            + "; alt_ft commands where each climb or descent began.",
            f"name: Tracks of {name}",
            f"start: {start.isoformat().replace('+00:00', 'Z')}",
            f"duration_s: {np.ceil(t_end) + 60:.0f}", "dt_s: 1",
            f"origin: {{lat_deg: {lat0:.5f}, lon_deg: {lon0:.5f}}}"]
    if weather is not None:
        head.append(f"weather: {{file: '{weather.file}', engine: {weather.engine}}}")
    if rwys:
        head.append("runways:")
        for rname, (la, lo, el, crs) in rwys.items():
            head += [f"  {rname}:", f"    threshold: {{lat_deg: {la:g}, lon_deg: {lo:g}}}",
                     f"    elevation_ft: {el:g}", f"    course_mag_deg: {crs:g}"]
    text = "\n".join(head + ["flights:"] + body) + "\n"
    report = {"flights": n_fl, "types": counts, "skipped_no_type": len(skipped), "skipped_never_airborne": len(never),
              "dropped_no_position": ts.dropped_gaps, "dropped_spikes": ts.dropped_spikes, "rows": ts.rows}
    return text, report


def spawn_air(weather, typed) -> dict:
    """``{flight_id: (wind east, wind north, dT_ISA)}`` at each flight's first airborne report, from
    the weather file (read for those points and times only)."""
    from viz_sim.physics.atmosphere import pressure
    from viz_sim.scenario.weather import MARGIN_DEG, WeatherNeed, read_weather

    rows = [(trk.flight_id, span[0], trk) for trk, _ in typed if (span := airborne(trk)) is not None]
    if not rows:
        return {}
    lat = np.array([trk.lat_deg[i] for _, i, trk in rows])
    lon = np.array([trk.lon_deg[i] for _, i, trk in rows])
    alt = np.array([trk.alt_m[i] for _, i, trk in rows])
    t = np.array([trk.t[i] for _, i, trk in rows])
    box = (lat.min() - MARGIN_DEG, lat.max() + MARGIN_DEG, lon.min() - MARGIN_DEG, lon.max() + MARGIN_DEG)
    start = dt.datetime.fromtimestamp(float(t.min()), dt.UTC)
    p = pressure(alt)
    grid = read_weather(weather, WeatherNeed(box, box, start, dt.datetime.fromtimestamp(float(t.max()), dt.UTC),
                                             float(p.min()), float(p.max())))
    u, v, dti, _out = grid.at(np.radians(lat), np.radians(lon), alt, t - t.min())
    return {fid: (float(a), float(b), float(c)) for (fid, _, _), a, b, c in zip(rows, u, v, dti, strict=True)}


__all__ = ["TYPE_SOURCES", "TypeRules", "make_scenario", "parse_runway", "parse_time", "parse_types",
           "type_choice", "type_counts"]
