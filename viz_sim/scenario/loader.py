"""Scenario YAML -> :class:`~viz_sim.scenario.schema.Scenario`, strictly, with line numbers.

The file is composed into a node tree with PyYAML's SafeLoader (``yaml.compose``) and walked by
hand, so that every error names the line of the offending node; scalars are resolved with the
SafeLoader's own constructors. Every error is a :class:`~viz_sim.errors.VizSimError` with
``file`` = the scenario path, ``line`` = the 1-based line, ``field`` = a dotted path such as
``flights[2].position.alt_ft``. Units are converted to SI here, with :mod:`viz_sim.units`.
This is the scenario's one YAML reader: the ``stochastic`` block (Monte Carlo inputs) is read here
too, into ``Scenario.stochastic``.
"""

from __future__ import annotations

import difflib
import math
import reprlib
from dataclasses import replace
from datetime import UTC, datetime
from pathlib import Path

import yaml

from viz_sim import units
from viz_sim.errors import UnknownAircraftError, VizSimError
from viz_sim.scenario.fleet import expand_fleet, mass_of_fraction, schedule_ias
from viz_sim.scenario.schema import (
    APPROACH_MODES,
    DEFAULTS,
    MIX_SUM_TOL,
    PHASES,
    SPACINGS,
    TAS_MODELS,
    VERTICAL_MODELS,
    WAKE_SCHEMES,
    WEATHER_ENGINES,
    ArrivalsSpec,
    Command,
    Fix,
    FleetSpec,
    Flight,
    GeoPoint,
    Region,
    Runway,
    Scenario,
    Separation,
    Waypoint,
    WeatherSpec,
    Wind,
)
from viz_sim.scenario.stochastic import (
    BOUND_KEYS,
    FAMILIES,
    OVERRIDES,
    PER_REPLICATION,
    PRESETS,
    QUANTITIES,
    UNITS,
    Dist,
    StochasticSpec,
    problem,
)

# Ranges (YAML units); SCHEMA.md documents the same numbers.
LAT = (-90.0, 90.0)
LON = (-180.0, 180.0)
ALT_FT = (-1000.0, 60000.0)
ELEV_FT = (-1500.0, 15000.0)
IAS_KT = (40.0, 600.0)
VV_FPM = (-10000.0, 10000.0)
DT_ISA_K = (-50.0, 50.0)
WIND_KT = (0.0, 300.0)
MRS_NM = (0.0, 10.0)  # a runway's minimum radar separation, NM (above 0)
DT_S_MAX = 60.0
#: the separation block's keys: what each is, and its largest value (all above 0, the look-ahead from 0)
SEPARATION_LIMITS = {"horizontal_nm": ("a distance in NM", 100.0), "vertical_ft": ("a number of feet", 10000.0),
                     "lookahead_s": ("a time in seconds", 3600.0), "probe_s": ("a time in seconds", 600.0)}
FLEET_COUNT_MAX = 100000

#: Every mapping the loader reads and its keys (the SCHEMA.md test checks each one is documented).
KEYS: dict[str, tuple[str, ...]] = {
    "scenario": ("name", "start", "duration_s", "dt_s", "origin", "atmosphere", "wind", "separation",
                 "vertical_model", "tas_model", "fuel", "bada_dir", "seed", "runways", "fixes",
                 "flights", "fleet", "stochastic", "weather", "arrivals"),
    "point": ("lat_deg", "lon_deg"),
    "atmosphere": ("dt_isa_k",),
    "wind": ("direction_deg", "speed_kt"),
    "weather": ("file", "engine"),
    "separation": ("horizontal_nm", "vertical_ft", "lookahead_s", "probe_s"),
    "runway": ("threshold", "elevation_ft", "course_mag_deg", "glide_deg", "approach_mode", "wake", "spacing",
               "mrs_nm", "reduced_mrs", "wake_table"),
    "flight": ("callsign", "type", "phase", "position", "heading_mag_deg", "heading_true_deg", "ias_kt", "mass_kg",
               "mass_fraction", "spawn_s", "route", "cleared_alt_ft", "commands", "bank_nom_deg",
               "roll_rate_deg_s", "av_cmd_fpm_s", "leave_s", "approach_at_route_end"),
    "position": ("lat_deg", "lon_deg", "fix", "alt_ft"),
    "waypoint": ("fix", "lat_deg", "lon_deg", "alt_ft", "ias_kt"),
    "command": ("t_s", "heading_mag_deg", "heading_true_deg", "ias_kt", "mach", "alt_ft", "vv_fpm", "direct_to",
                "approach"),
    "fleet": ("count", "mix", "spawn_window_s", "region", "entry_fixes", "alt_ft", "phase", "ias_kt",
              "heading", "route", "mass_fraction", "callsign_prefix", "seed"),
    "arrivals": ("runway", "hold", "hold_leg_min", "offset_max_nm", "buffer_s", "passes"),
    "region": ("lat_min_deg", "lat_max_deg", "lon_min_deg", "lon_max_deg"),
    "heading": ("heading_mag_deg", "toward", "approach"),
    "stochastic": (*QUANTITIES, *OVERRIDES),
    # a distribution: dist: FAMILY and that family's parameters, or preset: NAME; min/max bounds
    "distribution": ("dist", "preset", *dict.fromkeys(k for names in FAMILIES.values() for k in names),
                     *BOUND_KEYS),
}
_ACTIONS = ("heading_mag_deg", "heading_true_deg", "ias_kt", "mach", "alt_ft", "vv_fpm", "direct_to", "approach")
#: a Mach command's range (BlueSky's: a speed between 0.1 and 1 is a Mach number)
MACH_RANGE = (0.1, 0.99)


def _line(node) -> int:
    return node.start_mark.line + 1


_short = reprlib.Repr()
_short.maxstring = _short.maxother = 60


def _got(node) -> str:
    """What a node holds, for a message: short and on one line whatever the file holds."""
    if isinstance(node, yaml.MappingNode):
        return "a mapping"
    if isinstance(node, yaml.SequenceNode):
        return "a list"
    if node.tag == "tag:yaml.org,2002:str":
        return _short.repr(node.value)
    return _short.repr(node.value)[1:-1] or "nothing"  # (an int, a float, a bool: the text as written)


def _as_text_hint(value) -> str:
    """For a number that YAML read as text (``1e3``: YAML 1.1 wants a point and a signed exponent), how
    to write it; else ''."""
    if not isinstance(value, str):
        return ""
    try:
        x = float(value)
    except ValueError:
        return ""
    if not math.isfinite(x):
        return ""
    written = yaml.safe_dump(x).split("\n", 1)[0]
    return f" (YAML reads {value.strip()} as text; write {written})"


def _fmt(x: float) -> str:
    return f"{x:g}"


class _Reader:
    """Walks the composed node tree of one file."""

    def __init__(self, file: str) -> None:
        self.file = file
        self._constructor = yaml.SafeLoader("")
        self.path_hint: str | None = None

    def err(self, message: str, node_or_line, field: str | None) -> VizSimError:
        line = node_or_line if isinstance(node_or_line, int) or node_or_line is None else _line(node_or_line)
        return VizSimError(message, file=self.file, line=line, field=field)

    # ---------------------------------------------------------------- structure

    def mapping(self, node, path: str, keys: tuple[str, ...], required: tuple[str, ...] = (),
                what: str = "a mapping") -> dict:
        """{key: value node}; rejects non-mappings, duplicate, unknown and missing keys."""
        if not isinstance(node, yaml.MappingNode):
            raise self.err(f"expected {what}, got {_got(node)}", node, path or None)
        out: dict = {}
        for knode, vnode in node.value:
            key = self.key(knode, path)
            field = f"{path}.{key}" if path else key
            if key in out:
                raise self.err(f"duplicate key {key!r} (first on line {_line(out[key][0])})", knode, field)
            if key not in keys:
                close = difflib.get_close_matches(key, keys, n=1, cutoff=0.6)
                hint = f"; did you mean {close[0]!r}?" if close else f"; expected one of {', '.join(keys)}"
                raise self.err(f"unknown key {key!r}{hint}", knode, field)
            out[key] = (knode, vnode)
        for key in required:
            if key not in out:
                raise self.err(f"missing required key {key!r}", node, f"{path}.{key}" if path else key)
        return {k: v for k, (_, v) in out.items()}

    def named_map(self, node, path: str, allow_int: bool = True) -> list[tuple[str, object, object]]:
        """A mapping NAME -> value: [(name, key node, value node)], rejecting duplicate names.
        ``allow_int``: a name written as a whole number (a runway ``27``) is taken as its text."""
        if not isinstance(node, yaml.MappingNode):
            raise self.err(f"expected a mapping of names, got {_got(node)}", node, path)
        seen: dict[str, object] = {}
        out = []
        for knode, vnode in node.value:
            name = self.key(knode, path, allow_int=allow_int)
            if name in seen:
                raise self.err(f"duplicate name {name!r} (first on line {_line(seen[name])})", knode,
                               f"{path}.{name}")
            seen[name] = knode
            out.append((name, knode, vnode))
        return out

    def key(self, knode, path: str, allow_int: bool = False) -> str:
        if not isinstance(knode, yaml.ScalarNode):
            raise self.err("expected a plain key, got " + _got(knode), knode, path or None)
        value = self.value(knode, path or None)
        if isinstance(value, str) and value.strip():
            return value
        if allow_int and isinstance(value, int) and not isinstance(value, bool):
            return knode.value
        raise self.err(f"expected a name, got {_got(knode)}", knode, path or None)

    def sequence(self, node, path: str, what: str = "a list") -> list:
        if not isinstance(node, yaml.SequenceNode):
            raise self.err(f"expected {what}, got {_got(node)}", node, path)
        return list(node.value)

    def value(self, node, path: str | None = None):
        self.path_hint = path
        if not isinstance(node, yaml.ScalarNode):
            return node
        try:
            return self._constructor.construct_object(node, deep=True)
        except (yaml.YAMLError, ValueError, OverflowError) as e:  # e.g. a timestamp in month 13
            raise self.err(f"unreadable value {node.value!r}: {getattr(e, 'problem', None) or e}", node,
                           self.path_hint) from None

    # ---------------------------------------------------------------- scalars

    def number(self, node, path: str, what: str, lo=None, hi=None, *, lo_open=False, hi_open=False,
               integer=False) -> float:
        """A finite number in [lo, hi] (open ends as flagged); ``what`` e.g. 'a number of feet'."""
        rng = ""
        if lo is not None and hi is not None:
            rng = f" between {_fmt(lo)}{' (exclusive)' if lo_open else ''} and {_fmt(hi)}" + \
                  (" (exclusive)" if hi_open else "")
        elif lo is not None:
            rng = f" {'above' if lo_open else 'of at least'} {_fmt(lo)}"
        elif hi is not None:
            rng = f" {'below' if hi_open else 'of at most'} {_fmt(hi)}"
        msg = f"expected {what}{rng}, got {_got(node)}"
        v = self.value(node, path) if isinstance(node, yaml.ScalarNode) else None
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise self.err(msg + _as_text_hint(v), node, path)
        if integer and not isinstance(v, int):
            raise self.err(msg, node, path)
        if not math.isfinite(v):
            raise self.err(msg, node, path)
        if lo is not None and (v < lo or (lo_open and v == lo)):
            raise self.err(msg, node, path)
        if hi is not None and (v > hi or (hi_open and v == hi)):
            raise self.err(msg, node, path)
        return v if integer else float(v)

    def string(self, node, path: str, what: str = "a string", allow_int: bool = True) -> str:
        """Non-blank text, stripped. ``allow_int``: a whole number is taken as written (a runway
        called 27, a fix called 123); without it a number is an error (quote it)."""
        v = self.value(node, path) if isinstance(node, yaml.ScalarNode) else None
        if isinstance(v, int) and not isinstance(v, bool) and isinstance(node, yaml.ScalarNode):
            if not allow_int:
                raise self.err(f"expected {what} (text: quote a number, e.g. '{node.value}'), got {_got(node)}",
                               node, path)
            v = node.value
        if not isinstance(v, str) or not v.strip():
            raise self.err(f"expected {what}, got {_got(node)}", node, path)
        return v.strip()

    def choice(self, node, path: str, options: tuple[str, ...]) -> str:
        v = self.value(node, path) if isinstance(node, yaml.ScalarNode) else None
        if not isinstance(v, str) or v not in options:
            close = difflib.get_close_matches(str(v), options, n=1) if isinstance(v, str) else []
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            raise self.err(f"expected one of {', '.join(options)}, got {_got(node)}{hint}", node, path)
        return v

    def boolean(self, node, path: str) -> bool:
        v = self.value(node, path) if isinstance(node, yaml.ScalarNode) else None
        if not isinstance(v, bool):
            raise self.err(f"expected true or false, got {_got(node)}", node, path)
        return v

    def range2(self, node, path: str, what: str, lo, hi) -> tuple[float, float]:
        """A [low, high] list of two numbers within [lo, hi], low <= high."""
        items = self.sequence(node, path, f"a [low, high] list of {what}")
        if len(items) != 2:
            raise self.err(f"expected a [low, high] list of two {what}, got {len(items)} items", node, path)
        a = self.number(items[0], f"{path}[0]", what, lo, hi)
        b = self.number(items[1], f"{path}[1]", what, lo, hi)
        if a > b:
            raise self.err(f"expected low <= high, got [{_fmt(a)}, {_fmt(b)}]", node, path)
        return a, b


# -------------------------------------------------------------------- sections


def _point(r: _Reader, node, path: str) -> GeoPoint:
    m = r.mapping(node, path, KEYS["point"], ("lat_deg", "lon_deg"), "a mapping with lat_deg and lon_deg")
    return GeoPoint(_lat(r, m["lat_deg"], f"{path}.lat_deg"), _lon(r, m["lon_deg"], f"{path}.lon_deg"))


def _lat(r, node, path):
    return r.number(node, path, "a latitude in degrees", *LAT)


def _lon(r, node, path):
    return r.number(node, path, "a longitude in degrees", *LON)


def _heading(r, node, path) -> float:
    return r.number(node, path, "a heading in degrees", 0.0, 360.0, hi_open=True) * units.DEG


def _alt(r, node, path) -> float:
    return r.number(node, path, "a number of feet", *ALT_FT) * units.FT


def _ias(r, node, path) -> float:
    return r.number(node, path, "an IAS in knots", *IAS_KT) * units.KT


#: libyaml's composer where PyYAML has it (about 10x faster on a 10,000-flight scenario), else
#: PyYAML's own; both give the same nodes and marks
COMPOSER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


START_EXPECTED = "a UTC ISO 8601 time with a zone, like 2024-06-01T12:00:00Z"


def utc_time(v) -> datetime:
    """A scenario's ``start`` (an ISO 8601 text or a datetime) in UTC; ValueError saying what is
    wrong (not such a time, or no time zone)."""
    if isinstance(v, str):
        v = datetime.fromisoformat(v.strip().replace("Z", "+00:00"))
    if not isinstance(v, datetime):
        raise ValueError("not a time")
    if v.tzinfo is None:
        raise ValueError("no time zone given")
    return v.astimezone(UTC)


def _start(r: _Reader, node) -> datetime:
    v = r.value(node, "start") if isinstance(node, yaml.ScalarNode) else None
    try:
        return utc_time(v)
    except ValueError as exc:
        why = " (no time zone given)" if "time zone" in str(exc) else ""
        raise r.err(f"expected {START_EXPECTED}{why}, got {_got(node)}", node, "start") from None


def _runway_spacing(r: _Reader, rw: dict, p: str, base: Path) -> dict:
    """A runway's separation-on-final keys (``wake``, ``spacing``, ``mrs_nm``, ``reduced_mrs``,
    ``wake_table``) as :class:`Runway` fields (SI); a ``wake_table`` file is read and checked here."""
    from viz_sim.airport.categories import scheme_categories
    from viz_sim.airport.separation import read_wake_table

    wake = r.choice(rw["wake"], f"{p}.wake", WAKE_SCHEMES) if "wake" in rw else DEFAULTS["wake"]
    out = {"wake": wake,
           "spacing": r.choice(rw["spacing"], f"{p}.spacing", SPACINGS) if "spacing" in rw else DEFAULTS["spacing"],
           "reduced_mrs": r.boolean(rw["reduced_mrs"], f"{p}.reduced_mrs") if "reduced_mrs" in rw
           else DEFAULTS["reduced_mrs"]}
    if "mrs_nm" in rw:
        out["mrs_m"] = r.number(rw["mrs_nm"], f"{p}.mrs_nm", "a distance in NM", *MRS_NM, lo_open=True) * units.NM
    if "wake_table" in rw:
        node, field = rw["wake_table"], f"{p}.wake_table"
        raw = r.string(node, field, "a wake matrix file path (FILE.csv)")
        if wake == "none":
            raise r.err("a wake matrix with wake: none; give wake: recat_eu or icao (the categories of the "
                        "file), or remove wake_table", node, field)
        path = (base / Path(raw).expanduser()).resolve()
        if not path.is_file():
            raise r.err(f"expected an existing matrix file, got {raw!r} ({path} does not exist)", node, field)
        table = read_wake_table(path)  # (its own errors name the matrix file, line and cell)
        cats = scheme_categories(wake)
        if set(table.categories) != set(cats):
            raise r.err(f"the matrix {raw!r} has the categories {', '.join(table.categories)}; wake: {wake} "
                        f"needs exactly {', '.join(cats)} (any order)", node, field)
        out["wake_table"] = path
    return out


class _Context:
    def __init__(self, r: _Reader, duration_s: float, fixes: dict[str, Fix], runways: dict[str, Runway],
                 bada) -> None:
        self.r, self.duration_s, self.fixes, self.runways, self.bada = r, duration_s, fixes, runways, bada

    def fix(self, node, path: str) -> Fix:
        name = self.r.string(node, path, "a fix name")
        if name not in self.fixes:
            raise self.r.err(f"unknown fix {name!r}{_suggest(name, self.fixes)}", node, path)
        return self.fixes[name]

    def runway(self, node, path: str) -> str:
        name = self.r.string(node, path, "a runway name")
        if name not in self.runways:
            raise self.r.err(f"unknown runway {name!r}{_suggest(name, self.runways)}", node, path)
        return name

    def time(self, node, path: str, lo: float = 0.0) -> float:
        return self.r.number(node, path, "a time in seconds", lo, self.duration_s)

    def model(self, node, path: str):
        """The BADA model of a type node (None without a BADA directory)."""
        code = self.r.string(node, path, "an ICAO aircraft type code").upper()
        if self.bada is None:
            return code, None
        try:
            return code, self.bada.resolve(code)
        except UnknownAircraftError as e:
            raise UnknownAircraftError(e.message, file=self.r.file, line=_line(node), field=path) from None


def _suggest(name: str, known) -> str:
    close = difflib.get_close_matches(name, list(known), n=3, cutoff=0.5)
    if close:
        return f"; did you mean {', '.join(repr(c) for c in close)}?"
    return "; none defined" if not known else f"; known: {', '.join(sorted(known)[:10])}"


def _waypoint(c: _Context, node, path: str) -> Waypoint:
    r = c.r
    m = r.mapping(node, path, KEYS["waypoint"], (), "a waypoint mapping ({fix: NAME} or {lat_deg, lon_deg})")
    fix = None
    if "fix" in m:
        if "lat_deg" in m or "lon_deg" in m:
            k = "lat_deg" if "lat_deg" in m else "lon_deg"
            raise r.err("give either fix or lat_deg/lon_deg, not both", m[k], f"{path}.{k}")
        f = c.fix(m["fix"], f"{path}.fix")
        lat, lon, fix = f.lat_deg, f.lon_deg, f.name
    else:
        for k in ("lat_deg", "lon_deg"):
            if k not in m:
                raise r.err(f"missing required key {k!r} (or give fix)", node, f"{path}.{k}")
        lat, lon = _lat(r, m["lat_deg"], f"{path}.lat_deg"), _lon(r, m["lon_deg"], f"{path}.lon_deg")
    alt = _alt(r, m["alt_ft"], f"{path}.alt_ft") if "alt_ft" in m else None
    ias = _ias(r, m["ias_kt"], f"{path}.ias_kt") if "ias_kt" in m else None
    return Waypoint(lat, lon, fix, alt, ias, _line(node))


def _command(c: _Context, node, path: str) -> Command:
    r = c.r
    m = r.mapping(node, path, KEYS["command"], ("t_s",), "a command mapping")
    t = c.time(m["t_s"], f"{path}.t_s")
    actions = [k for k in _ACTIONS if k in m]
    if set(actions) == {"alt_ft", "vv_fpm"}:
        actions = ["alt_ft"]
    if len(actions) != 1:
        where = m[actions[1]] if len(actions) > 1 else node
        got = ", ".join(actions) if actions else "none"
        raise r.err("expected exactly one action (heading_mag_deg, heading_true_deg, ias_kt, mach, alt_ft [with "
                    f"vv_fpm], vv_fpm, direct_to or approach), got {got}", where, path)
    a = actions[0]
    vv = None
    if "vv_fpm" in m:
        vv = r.number(m["vv_fpm"], f"{path}.vv_fpm", "a vertical speed in ft/min", *VV_FPM) * units.FPM
    p = f"{path}.{a}"
    if a == "heading_mag_deg":
        return Command(t, "heading", heading_mag_rad=_heading(r, m[a], p), line=_line(node))
    if a == "heading_true_deg":
        return Command(t, "heading_true", heading_true_rad=_heading(r, m[a], p), line=_line(node))
    if a == "ias_kt":
        return Command(t, "ias", ias_ms=_ias(r, m[a], p), line=_line(node))
    if a == "mach":
        return Command(t, "mach", mach=r.number(m[a], p, "a Mach number", *MACH_RANGE), line=_line(node))
    if a == "alt_ft":
        return Command(t, "alt", alt_m=_alt(r, m[a], p), vv_ms=vv, line=_line(node))
    if a == "vv_fpm":
        return Command(t, "vv", vv_ms=vv, line=_line(node))
    if a == "direct_to":
        return Command(t, "direct_to", fix=c.fix(m[a], p).name, line=_line(node))
    return Command(t, "approach", runway=c.runway(m[a], p), line=_line(node))


def _flight(c: _Context, node, path: str) -> Flight:
    r = c.r
    m = r.mapping(node, path, KEYS["flight"], ("callsign", "type", "phase", "position", "ias_kt"), "a flight mapping")
    given = [k for k in ("heading_mag_deg", "heading_true_deg") if k in m]
    if len(given) != 1:
        raise r.err("expected exactly one of heading_mag_deg and heading_true_deg, got "
                    + (", ".join(given) or "none"), m[given[1]] if given else node, path)
    callsign = r.string(m["callsign"], f"{path}.callsign", "a callsign", allow_int=False)
    if any(ch.isspace() for ch in callsign):
        raise r.err(f"expected a callsign without spaces, got {callsign!r}", m["callsign"], f"{path}.callsign")
    code, model = c.model(m["type"], f"{path}.type")
    phase = r.choice(m["phase"], f"{path}.phase", PHASES)
    pp = f"{path}.position"
    pos = r.mapping(m["position"], pp, KEYS["position"], ("alt_ft",),
                    "a position mapping ({fix: NAME} or {lat_deg, lon_deg}, and alt_ft)")
    fix = None
    if "fix" in pos:
        if "lat_deg" in pos or "lon_deg" in pos:
            k = "lat_deg" if "lat_deg" in pos else "lon_deg"
            raise r.err("give either fix or lat_deg/lon_deg, not both", pos[k], f"{pp}.{k}")
        f = c.fix(pos["fix"], f"{pp}.fix")
        lat, lon, fix = f.lat_deg, f.lon_deg, f.name
    else:
        for k in ("lat_deg", "lon_deg"):
            if k not in pos:
                raise r.err(f"missing required key {k!r} (or give fix)", m["position"], f"{pp}.{k}")
        lat, lon = _lat(r, pos["lat_deg"], f"{pp}.lat_deg"), _lon(r, pos["lon_deg"], f"{pp}.lon_deg")
    alt = _alt(r, pos["alt_ft"], f"{pp}.alt_ft")
    heading = _heading(r, m[given[0]], f"{path}.{given[0]}")
    heading_mag, heading_true = (heading, None) if given[0] == "heading_mag_deg" else (None, heading)
    ias = None
    schedule = isinstance(m["ias_kt"], yaml.ScalarNode) and m["ias_kt"].value == "schedule"
    if not schedule:
        ias = r.number(m["ias_kt"], f"{path}.ias_kt", "an IAS in knots (or 'schedule')", *IAS_KT) * units.KT
    mass_kg = mass_fraction = None
    if "mass_kg" in m and "mass_fraction" in m:
        raise r.err("give mass_kg or mass_fraction, not both", m["mass_fraction"], f"{path}.mass_fraction")
    if "mass_kg" in m:
        if model is None:
            mass_kg = r.number(m["mass_kg"], f"{path}.mass_kg", "a mass in kg", 0.0, lo_open=True)
        else:
            mass_kg = r.number(m["mass_kg"], f"{path}.mass_kg",
                               f"a mass in kg for {code} (BADA {model.code} min..max)",
                               model.mass_min_kg, model.mass_max_kg)
    if "mass_fraction" in m:
        mass_fraction = r.number(m["mass_fraction"], f"{path}.mass_fraction",
                                 "a mass fraction (0 = BADA min, 1 = max mass)", 0.0, 1.0)
    if model is not None:
        if mass_fraction is not None:
            mass_kg = mass_of_fraction(model.mass_min_kg, model.mass_max_kg, mass_fraction)
        elif mass_kg is None:
            mass_kg = model.mass_ref_kg
    spawn = c.time(m["spawn_s"], f"{path}.spawn_s") if "spawn_s" in m else DEFAULTS["spawn_s"]
    leave = c.time(m["leave_s"], f"{path}.leave_s", lo=spawn) if "leave_s" in m else None
    app_end = c.runway(m["approach_at_route_end"], f"{path}.approach_at_route_end") \
        if "approach_at_route_end" in m else None
    route = tuple(_waypoint(c, w, f"{path}.route[{i}]")
                  for i, w in enumerate(r.sequence(m["route"], f"{path}.route", "a list of waypoints"))) \
        if "route" in m else ()
    cleared = _alt(r, m["cleared_alt_ft"], f"{path}.cleared_alt_ft") if "cleared_alt_ft" in m else None
    commands = tuple(_command(c, x, f"{path}.commands[{i}]")
                     for i, x in enumerate(r.sequence(m["commands"], f"{path}.commands", "a list of commands"))) \
        if "commands" in m else ()
    commands = tuple(sorted(commands, key=lambda cmd: cmd.t_s))
    bank = (r.number(m["bank_nom_deg"], f"{path}.bank_nom_deg", "a bank angle in degrees", 0.0, 60.0,
                     lo_open=True) * units.DEG) if "bank_nom_deg" in m else None
    roll = r.number(m["roll_rate_deg_s"], f"{path}.roll_rate_deg_s", "a roll rate in deg/s", 0.0, 30.0,
                    lo_open=True) if "roll_rate_deg_s" in m else DEFAULTS["roll_rate_deg_s"]
    av = r.number(m["av_cmd_fpm_s"], f"{path}.av_cmd_fpm_s", "a vertical acceleration in ft/min per s",
                  0.0, 2000.0, lo_open=True) if "av_cmd_fpm_s" in m else DEFAULTS["av_cmd_fpm_s"]
    if ias is None and model is not None:
        ias = float(schedule_ias(c.bada, [model], [phase], [alt], [mass_kg], 0.0)[0])
    return Flight(
        callsign=callsign, type=code, bada_code=None if model is None else model.code, phase=phase,
        lat_deg=lat, lon_deg=lon, position_fix=fix, alt_m=alt, heading_mag_rad=heading_mag,
        heading_true_rad=heading_true, ias_ms=ias, mass_kg=mass_kg, mass_fraction=mass_fraction, spawn_s=spawn,
        route=route, cleared_alt_m=cleared, commands=commands, bank_nom_rad=bank,
        roll_rate_rad_s=roll * units.DEG, av_cmd_ms2=av * units.FPM_S, generated=False, line=_line(node),
        ias_schedule=schedule, leave_s=leave, approach_at_route_end=app_end,
    )


def _fleet(c: _Context, node, seed: int) -> tuple[FleetSpec, dict]:
    r = c.r
    p = "fleet"
    m = r.mapping(node, p, KEYS["fleet"], ("count", "mix", "spawn_window_s", "alt_ft", "phase", "heading"),
                  "a fleet mapping")
    count = r.number(m["count"], f"{p}.count", "a whole number of flights", 1, FLEET_COUNT_MAX, integer=True)
    mix = []
    models = {}
    for name, knode, vnode in r.named_map(m["mix"], f"{p}.mix"):
        code, model = c.model(knode, f"{p}.mix.{name}")
        frac = r.number(vnode, f"{p}.mix.{name}", "a fraction", 0.0, 1.0, lo_open=True)
        if code in models:
            raise r.err(f"type {code} listed twice", knode, f"{p}.mix.{name}")
        models[code] = model
        mix.append((code, frac))
    if not mix:
        raise r.err("expected at least one TYPE: fraction entry", m["mix"], f"{p}.mix")
    total = math.fsum(f for _, f in mix)
    if abs(total - 1.0) > MIX_SUM_TOL:
        raise r.err(f"expected fractions that sum to 1 (within {MIX_SUM_TOL:g}), got a sum of {total:.9g}",
                    m["mix"], f"{p}.mix")
    window = r.range2(m["spawn_window_s"], f"{p}.spawn_window_s", "times in seconds", 0.0, c.duration_s)
    if ("region" in m) == ("entry_fixes" in m):
        where = m["entry_fixes"] if "region" in m else node
        raise r.err("expected exactly one of region and entry_fixes", where,
                    f"{p}.entry_fixes" if "region" in m else f"{p}.region")
    region = None
    entry: tuple[str, ...] = ()
    if "region" in m:
        rp = f"{p}.region"
        g = r.mapping(m["region"], rp, KEYS["region"], KEYS["region"], "a region mapping")
        v = {k: (_lat if k.startswith("lat") else _lon)(r, g[k], f"{rp}.{k}") for k in KEYS["region"]}
        for a, b in (("lat_min_deg", "lat_max_deg"), ("lon_min_deg", "lon_max_deg")):
            if v[a] > v[b]:
                raise r.err(f"expected {a} <= {b}, got {_fmt(v[a])} > {_fmt(v[b])}", g[b], f"{rp}.{b}")
        region = Region(**v)
    else:
        items = r.sequence(m["entry_fixes"], f"{p}.entry_fixes", "a list of fix names")
        if not items:
            raise r.err("expected at least one fix name", m["entry_fixes"], f"{p}.entry_fixes")
        entry = tuple(c.fix(x, f"{p}.entry_fixes[{i}]").name for i, x in enumerate(items))
    alt = r.range2(m["alt_ft"], f"{p}.alt_ft", "feet", *ALT_FT)
    phase = r.choice(m["phase"], f"{p}.phase", PHASES)
    ias = None
    if "ias_kt" in m and not (isinstance(m["ias_kt"], yaml.ScalarNode) and m["ias_kt"].value == "schedule"):
        if not isinstance(m["ias_kt"], yaml.SequenceNode):
            raise r.err(f"expected a [low, high] list of knots or 'schedule', got {_got(m['ias_kt'])}",
                        m["ias_kt"], f"{p}.ias_kt")
        lo, hi = r.range2(m["ias_kt"], f"{p}.ias_kt", "knots", *IAS_KT)
        ias = (lo * units.KT, hi * units.KT)
    hp = f"{p}.heading"
    h = r.mapping(m["heading"], hp, KEYS["heading"], (),
                  "a heading mapping ({heading_mag_deg: [lo, hi]}, {toward: FIX} or {approach: RUNWAY})")
    given = [k for k in KEYS["heading"] if k in h]
    if len(given) != 1:
        raise r.err("expected exactly one of heading_mag_deg, toward and approach, got "
                    f"{', '.join(given) or 'none'}", h[given[1]] if given else m["heading"], hp)
    hrange = toward = approach = None
    if "heading_mag_deg" in h:
        lo, hi = r.range2(h["heading_mag_deg"], f"{hp}.heading_mag_deg", "degrees", 0.0, 360.0)
        hrange = (lo * units.DEG, hi * units.DEG)
    elif "toward" in h:
        toward = c.fix(h["toward"], f"{hp}.toward").name
        if toward in entry:
            raise r.err(f"fix {toward!r} is also an entry fix: no bearing to it from there", h["toward"],
                        f"{hp}.toward")
    else:
        approach = c.runway(h["approach"], f"{hp}.approach")
    route: tuple[str, ...] = ()
    if "route" in m:
        route = tuple(c.fix(x, f"{p}.route[{i}]").name
                      for i, x in enumerate(r.sequence(m["route"], f"{p}.route", "a list of fix names")))
    mf = r.range2(m["mass_fraction"], f"{p}.mass_fraction", "mass fractions", 0.0, 1.0) \
        if "mass_fraction" in m else None
    prefix = r.string(m["callsign_prefix"], f"{p}.callsign_prefix", "a callsign prefix") \
        if "callsign_prefix" in m else DEFAULTS["callsign_prefix"]
    fseed = r.number(m["seed"], f"{p}.seed", "a whole number", 0, 2**63 - 1, integer=True) if "seed" in m \
        else seed
    spec = FleetSpec(
        count=count, mix=tuple(mix), spawn_window_s=window, region=region, entry_fixes=entry,
        alt_range_m=(alt[0] * units.FT, alt[1] * units.FT), phase=phase, ias_range_ms=ias,
        heading_range_mag_rad=hrange, toward=toward, approach=approach, route=route,
        mass_fraction_range=mf, callsign_prefix=prefix, seed=fseed, line=_line(node),
    )
    return spec, models


_DIST = "a number or a distribution ({dist: FAMILY, ...} or {preset: NAME})"


def _arrivals(c: _Context, node) -> ArrivalsSpec:
    """The ``arrivals`` block (an arrival manager for one runway)."""
    r, p = c.r, "arrivals"
    m = r.mapping(node, p, KEYS["arrivals"], ("runway",), "an arrivals mapping")
    d = ArrivalsSpec(runway="")
    return ArrivalsSpec(
        runway=c.runway(m["runway"], f"{p}.runway"),
        hold=r.boolean(m["hold"], f"{p}.hold") if "hold" in m else d.hold,
        hold_leg_min=r.number(m["hold_leg_min"], f"{p}.hold_leg_min", "a leg time in minutes", 0.5, 5.0)
        if "hold_leg_min" in m else d.hold_leg_min,
        offset_max_nm=r.number(m["offset_max_nm"], f"{p}.offset_max_nm", "an offset in NM", 0.0, 30.0)
        if "offset_max_nm" in m else d.offset_max_nm,
        buffer_s=r.number(m["buffer_s"], f"{p}.buffer_s", "a buffer in seconds", 0.0, 600.0)
        if "buffer_s" in m else d.buffer_s,
        passes=int(r.number(m["passes"], f"{p}.passes", "a number of refining rounds", 0, 10, integer=True))
        if "passes" in m else d.passes,
        line=_line(node))


def _dist(r: _Reader, node, path: str, unit: str) -> Dist:
    """One distribution of the ``stochastic`` block: a bare number (a constant), ``{dist: FAMILY,
    <its parameters>}`` or ``{preset: NAME}``, either with optional ``min``/``max`` bounds."""
    if isinstance(node, yaml.ScalarNode):
        return Dist("constant", {"value": r.number(node, path, _DIST)}, unit=unit)
    if not isinstance(node, yaml.MappingNode):
        raise r.err(f"expected {_DIST}, got {_got(node)}", node, path)
    given = {}  # dist / preset -> its value node (the first, if written twice: mapping() rejects that)
    for knode, vnode in node.value:
        if isinstance(knode, yaml.ScalarNode) and knode.value in ("dist", "preset"):
            given.setdefault(knode.value, vnode)
    if len(given) != 1:
        raise r.err("expected exactly one of dist: FAMILY and preset: NAME, got "
                    f"{'both' if given else 'neither'}", node, path)
    if "dist" in given:
        family = r.choice(given["dist"], f"{path}.dist", tuple(FAMILIES))
        names = FAMILIES[family]
        m = r.mapping(node, path, ("dist", *names, *BOUND_KEYS), ("dist", *names))
        params = {k: r.number(m[k], f"{path}.{k}", "a number") for k in names}
    else:
        name = r.choice(given["preset"], f"{path}.preset", tuple(PRESETS))
        m = r.mapping(node, path, ("preset", *BOUND_KEYS), ("preset",))
        preset = PRESETS[name]
        if preset.unit != unit:
            raise r.err(f"preset {name} is in {preset.unit or 'no unit'}, but this value is in {unit or 'no unit'}",
                        m["preset"], f"{path}.preset")
        family, params = preset.family, dict(preset.params)
    lo, hi = (r.number(m[k], f"{path}.{k}", "a number") if k in m else None for k in BOUND_KEYS)
    why = problem(family, params, lo, hi, unit)
    if why:
        raise r.err(why, node, path)
    return Dist(family, params, lo, hi, unit=unit)


def _quantities(r: _Reader, node, path: str, keys: tuple[str, ...]) -> dict[str, object]:
    """A mapping quantity -> value node of the block (``keys``: the quantities allowed there)."""
    if isinstance(node, yaml.MappingNode):
        for knode, _v in node.value:
            if isinstance(knode, yaml.ScalarNode) and knode.value in PER_REPLICATION and knode.value not in keys:
                raise r.err(f"{knode.value} is drawn once per replication: give it at the top of the block",
                            knode, f"{path}.{knode.value}")
    return r.mapping(node, path, keys, (), "a mapping of quantity: distribution")


def _stochastic(r: _Reader, node) -> StochasticSpec:
    """The ``stochastic`` block: distributions for all flights, ``per_type`` and ``per_flight``."""
    p = "stochastic"
    top = _quantities(r, node, p, KEYS["stochastic"])
    base = {q: _dist(r, v, f"{p}.{q}", UNITS[q]) for q, v in top.items() if q not in OVERRIDES}
    nested: dict[str, dict] = {k: {} for k in OVERRIDES}
    per_flight_keys = tuple(q for q in QUANTITIES if q not in PER_REPLICATION)
    for over in OVERRIDES:
        if over not in top:
            continue
        for name, _k, v in r.named_map(top[over], f"{p}.{over}", allow_int=over == "per_type"):
            where = f"{p}.{over}.{name}"
            table = _quantities(r, v, where, per_flight_keys)
            name = name.upper() if over == "per_type" else name  # types are read upper-cased everywhere
            nested[over][name] = {q: _dist(r, d, f"{where}.{q}", UNITS[q]) for q, d in table.items()}
    return StochasticSpec(base, nested["per_type"], nested["per_flight"])


# -------------------------------------------------------------------- entry points


def load_scenario_text(text: str, filename: str = "<scenario>", bada=None, *, base_dir=None) -> Scenario:
    """Parse scenario YAML text. ``bada``: a BadaDirectory to validate types and resolve masses.

    ``base_dir`` (default: the folder of ``filename``) anchors a relative ``bada_dir``.
    """
    file = str(filename)
    r = _Reader(file)
    if not text.strip():
        raise VizSimError("the scenario file is empty", file=file, line=1)
    try:
        root = yaml.compose(text, Loader=COMPOSER)
    except yaml.MarkedYAMLError as e:
        mark = e.problem_mark or e.context_mark
        raise VizSimError(f"YAML syntax error: {e.problem or e.context}", file=file,
                          line=None if mark is None else mark.line + 1) from None
    except yaml.YAMLError as e:
        raise VizSimError(f"YAML error: {e}", file=file) from None
    if root is None:
        raise VizSimError("the scenario file is empty", file=file, line=1)
    top = r.mapping(root, "", KEYS["scenario"], ("name", "start", "duration_s", "origin"),
                    "a scenario mapping at the top level")
    name = r.string(top["name"], "name", "a scenario name")
    start = _start(r, top["start"])
    duration = r.number(top["duration_s"], "duration_s", "a duration in seconds", 0.0, lo_open=True)
    dt = r.number(top["dt_s"], "dt_s", "a time step in seconds", 0.0, DT_S_MAX, lo_open=True) \
        if "dt_s" in top else DEFAULTS["dt_s"]
    origin = _point(r, top["origin"], "origin")
    dt_isa = DEFAULTS["dt_isa_k"]
    if "atmosphere" in top:
        a = r.mapping(top["atmosphere"], "atmosphere", KEYS["atmosphere"])
        if "dt_isa_k" in a:
            dt_isa = r.number(a["dt_isa_k"], "atmosphere.dt_isa_k", "a temperature offset in K", *DT_ISA_K)
    wind = None
    if "wind" in top:
        w = r.mapping(top["wind"], "wind", KEYS["wind"], KEYS["wind"])
        wind = Wind(_heading(r, w["direction_deg"], "wind.direction_deg"),
                    r.number(w["speed_kt"], "wind.speed_kt", "a wind speed in knots", *WIND_KT) * units.KT)
    weather = None
    if "weather" in top:
        w = r.mapping(top["weather"], "weather", KEYS["weather"], ("file",), "a mapping with file (and engine)")
        raw = r.string(w["file"], "weather.file", "a weather file path (netCDF or GRIB)")
        base = Path(base_dir) if base_dir is not None else Path(file).parent
        path = (base / Path(raw).expanduser()).resolve()
        if not path.is_file():
            raise r.err(f"expected an existing weather file, got {raw!r} ({path} does not exist)", w["file"],
                        "weather.file")
        engine = r.choice(w["engine"], "weather.engine", WEATHER_ENGINES) if "engine" in w else "auto"
        if wind is not None:
            raise r.err("a uniform wind and a weather file: the file holds the wind; remove one", top["wind"],
                        "wind")
        weather = WeatherSpec(path, engine)
    sep = {"horizontal_nm": DEFAULTS["horizontal_nm"], "vertical_ft": DEFAULTS["vertical_ft"],
           "lookahead_s": DEFAULTS["lookahead_s"], "probe_s": DEFAULTS["probe_s"]}
    if "separation" in top:
        s = r.mapping(top["separation"], "separation", KEYS["separation"])
        for k, node in s.items():
            what, hi = SEPARATION_LIMITS[k]
            sep[k] = r.number(node, f"separation.{k}", what, 0.0, hi, lo_open=k != "lookahead_s")
    separation = Separation(sep["horizontal_nm"] * units.NM, sep["vertical_ft"] * units.FT, sep["lookahead_s"],
                            sep["probe_s"])
    vmodel = r.choice(top["vertical_model"], "vertical_model", VERTICAL_MODELS) \
        if "vertical_model" in top else DEFAULTS["vertical_model"]
    tmodel = r.choice(top["tas_model"], "tas_model", TAS_MODELS) if "tas_model" in top else DEFAULTS["tas_model"]
    fuel = r.boolean(top["fuel"], "fuel") if "fuel" in top else DEFAULTS["fuel"]
    bada_dir = None
    if "bada_dir" in top:
        raw = r.string(top["bada_dir"], "bada_dir", "a directory path")
        base = Path(base_dir) if base_dir is not None else Path(file).parent
        bada_dir = (base / Path(raw).expanduser()).resolve()
        if not bada_dir.is_dir():
            raise r.err(f"expected an existing directory, got {raw!r} ({bada_dir} does not exist)",
                        top["bada_dir"], "bada_dir")
    seed = r.number(top["seed"], "seed", "a whole number", 0, 2**63 - 1, integer=True) if "seed" in top \
        else DEFAULTS["seed"]

    fixes: dict[str, Fix] = {}
    if "fixes" in top:
        for fname, _k, v in r.named_map(top["fixes"], "fixes"):
            pt = _point(r, v, f"fixes.{fname}")
            fixes[fname] = Fix(fname, pt.lat_deg, pt.lon_deg, _line(v))
    runways: dict[str, Runway] = {}
    if "runways" in top:
        for rname, _k, v in r.named_map(top["runways"], "runways"):
            p = f"runways.{rname}"
            rw = r.mapping(v, p, KEYS["runway"], ("threshold", "elevation_ft", "course_mag_deg"), "a runway mapping")
            glide = r.number(rw["glide_deg"], f"{p}.glide_deg", "a glide slope in degrees", 0.0, 10.0,
                             lo_open=True) if "glide_deg" in rw else DEFAULTS["glide_deg"]
            runways[rname] = Runway(
                rname, _point(r, rw["threshold"], f"{p}.threshold"),
                r.number(rw["elevation_ft"], f"{p}.elevation_ft", "an elevation in feet", *ELEV_FT) * units.FT,
                _heading(r, rw["course_mag_deg"], f"{p}.course_mag_deg"), glide * units.DEG, _line(v),
                r.choice(rw["approach_mode"], f"{p}.approach_mode", APPROACH_MODES)
                if "approach_mode" in rw else DEFAULTS["approach_mode"],
                **_runway_spacing(r, rw, p, Path(base_dir) if base_dir is not None else Path(file).parent))

    c = _Context(r, duration, fixes, runways, bada)
    flights: list[Flight] = []
    seen: dict[str, int] = {}
    if "flights" in top:
        for i, fnode in enumerate(r.sequence(top["flights"], "flights", "a list of flights")):
            f = _flight(c, fnode, f"flights[{i}]")
            if f.callsign in seen:
                cs = r.mapping(fnode, f"flights[{i}]", KEYS["flight"])["callsign"]
                raise r.err(f"duplicate callsign {f.callsign!r} (first on line {seen[f.callsign]})", cs,
                            f"flights[{i}].callsign")
            seen[f.callsign] = _line(fnode)
            flights.append(f)
    spec = None
    if "fleet" in top:
        spec, models = _fleet(c, top["fleet"], seed)
        generated = expand_fleet(spec, fixes=fixes, runways=runways, bada=bada, dt_isa_k=dt_isa)
        for f in generated:
            if f.callsign in seen:
                node = r.mapping(top["fleet"], "fleet", KEYS["fleet"]).get("callsign_prefix", top["fleet"])
                raise r.err(f"generated callsign {f.callsign!r} clashes with the flight on line "
                            f"{seen[f.callsign]}; choose another callsign_prefix", node, "fleet.callsign_prefix")
        flights.extend(generated)
    if not flights:
        raise r.err("no flights: give flights, fleet or both", root, "flights")
    stochastic = _stochastic(r, top["stochastic"]) if "stochastic" in top else StochasticSpec()
    arrivals = _arrivals(c, top["arrivals"]) if "arrivals" in top else None
    return Scenario(
        name=name, file=file, start=start, duration_s=duration, dt_s=dt, origin=origin, dt_isa_k=dt_isa,
        wind=wind, separation=separation, vertical_model=vmodel, tas_model=tmodel, fuel=fuel,
        bada_dir=bada_dir, seed=seed, runways=runways, fixes=fixes, flights=tuple(flights), fleet=spec,
        stochastic=stochastic, weather=weather, arrivals=arrivals,
    )


def with_weather(scn: Scenario, path, engine: str = "auto") -> Scenario:
    """``scn`` flown through the weather file ``path`` (``--weather``: it replaces the scenario's
    ``weather`` block); a missing file, or a scenario with a uniform ``wind``, is a VizSimError."""
    if path is None:
        return scn
    spec = weather_spec(path, engine)
    if scn.wind is not None:
        raise VizSimError("the scenario has a uniform wind and --weather gives a file that holds the wind; "
                          "remove the scenario's wind block", file=scn.file, field="wind")
    return replace(scn, weather=spec)


def weather_spec(path, engine: str = "auto") -> WeatherSpec:
    """The weather file ``path`` of ``--weather`` (it must exist)."""
    p = Path(path).expanduser().resolve()
    if not p.is_file():
        raise VizSimError(f"expected an existing weather file, got {str(path)!r}", file=str(path), field="--weather")
    return WeatherSpec(p, engine, "--weather")


def read_scenario_file(path) -> str:
    """The text of a scenario file; a missing or unreadable file is a VizSimError naming it."""
    p = Path(path)
    if not p.exists():
        raise VizSimError("no such scenario file", file=str(path))
    if not p.is_file():
        raise VizSimError("not a file", file=str(path))
    try:
        return p.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as e:
        raise VizSimError(f"cannot read the scenario file: {e}", file=str(path)) from None


def load_scenario(path, bada=None) -> Scenario:
    """Load and validate a scenario file. ``bada``: a BadaDirectory (validates types, resolves masses)."""
    return load_scenario_text(read_scenario_file(path), str(path), bada)


def load_scenario_text_with_bada(text: str, filename: str = "<scenario>", bada_dir=None, *, base_dir=None):
    """(Scenario, BadaDirectory) of scenario text: the BADA directory is ``bada_dir`` (e.g.
    ``--bada-dir``), else the scenario's ``bada_dir``, else
    :func:`~viz_sim.performance.bada3.default_bada_dir`. ``base_dir`` as for :func:`load_scenario_text`."""
    from viz_sim.performance.bada3 import load_bada_dir

    first = load_scenario_text(text, filename, base_dir=base_dir) if bada_dir is None else None
    bada = load_bada_dir(bada_dir if bada_dir is not None else first.bada_dir)
    return load_scenario_text(text, filename, bada, base_dir=base_dir), bada


def load_scenario_with_bada(path, bada_dir=None):
    """(Scenario, BadaDirectory) of a scenario file, the BADA directory chosen as by
    :func:`load_scenario_text_with_bada`."""
    return load_scenario_text_with_bada(read_scenario_file(path), str(path), bada_dir)
