"""Typed, frozen scenario objects, all in SI units.

The YAML edge uses aviation units (ft, kt, ft/min, NM, degrees); :mod:`viz_sim.scenario.loader`
converts them with :mod:`viz_sim.units` at load time. Field names carry their unit: ``_m`` metres,
``_ms`` m/s, ``_ms2`` m/s^2, ``_rad`` radians, ``_rad_s`` rad/s, ``_s`` seconds, ``_kg``, ``_k``
kelvin; latitudes and longitudes stay in degrees (``_deg``, WGS-84). Headings and courses called
``_mag_`` are magnetic (converted to true by the simulator with the magnetic model at
:attr:`Scenario.start`); ``_true_`` ones are true.

The documented schema (SCHEMA.md) is returned by :func:`schema_text`.
"""

from __future__ import annotations

import importlib.resources
from dataclasses import dataclass, field
from datetime import datetime
from pathlib import Path

from viz_sim.scenario.stochastic import StochasticSpec

PHASES = ("climb", "cruise", "descent", "approach")
VERTICAL_MODELS = ("bada", "kinematic")
TAS_MODELS = ("bada", "paper")
#: Command kinds, one per command (``alt`` may also carry ``vv_ms``).
COMMAND_KINDS = ("heading", "ias", "alt", "vv", "direct_to", "approach")
#: The fractions of a fleet mix (the ``fleet`` block's ``mix`` and ``--mix NAME=TYPE:FRACTION,...``)
#: must sum to 1 within this: three decimals, so 0.333 + 0.333 + 0.333 is accepted.
MIX_SUM_TOL = 1e-3
#: runway approach_mode: the glide path at the runway's angle (default), or the paper's straight glide
#: from wherever the clearance finds the aircraft to the threshold
APPROACH_MODES = ("glide_path", "direct")
#: runway ``wake``: the wake turbulence separation scheme on final (or none: no wake minima, no wake alerts)
WAKE_SCHEMES = ("recat_eu", "icao", "none")
#: runway ``spacing``: distance-based minima, or time-based (the time the distance minimum takes in calm air)
SPACINGS = ("distance", "time")
#: how a weather file is read: by its first bytes (auto), as netCDF (netCDF4) or as GRIB (cfgrib)
WEATHER_ENGINES = ("auto", "netcdf", "grib")
#: Defaults of the optional fields (YAML units; SCHEMA.md documents each).
DEFAULTS = {
    "dt_s": 1.0, "dt_isa_k": 0.0, "horizontal_nm": 5.0, "vertical_ft": 1000.0, "lookahead_s": 120.0, "probe_s": 4.0,
    "vertical_model": "bada", "tas_model": "bada", "fuel": True, "seed": 0, "glide_deg": 3.0,
    "approach_mode": "glide_path", "wake": "recat_eu", "spacing": "distance", "reduced_mrs": False,
    "spawn_s": 0.0,
    "roll_rate_deg_s": 3.0, "av_cmd_fpm_s": 200.0, "callsign_prefix": "GEN",
}


@dataclass(frozen=True)
class GeoPoint:
    lat_deg: float
    lon_deg: float


@dataclass(frozen=True)
class Wind:
    """A uniform wind. ``direction_true_rad`` is where it blows FROM (meteorological), true."""

    direction_true_rad: float
    speed_ms: float


@dataclass(frozen=True)
class WeatherSpec:
    """The ``weather`` block (or ``--weather FILE``): a gridded wind and temperature file."""

    file: Path  # absolute (a relative path in the scenario is resolved against its folder)
    engine: str  # one of WEATHER_ENGINES
    given_by: str = "weather.file"  # the field named in errors ("--weather" from the command line)


@dataclass(frozen=True)
class Separation:
    horizontal_m: float
    vertical_m: float
    lookahead_s: float
    #: the conflict probe runs every probe_s of simulated time (a ground probe on each radar update)
    probe_s: float = DEFAULTS["probe_s"]


@dataclass(frozen=True)
class Runway:
    name: str
    threshold: GeoPoint
    elevation_m: float
    course_mag_rad: float
    glide_rad: float
    line: int
    approach_mode: str = "glide_path"  # APPROACH_MODES: follow the glide path, or the paper's direct glide
    #: separation on final (SCHEMA.md, runways): the wake scheme (WAKE_SCHEMES), distance- or time-based
    #: spacing (SPACINGS), the minimum radar separation (m; None: rules.yaml's 3 NM), whether the reduced
    #: MRS (2.5 NM within 10 NM of the threshold) is allowed, and a user's wake matrix (absolute path;
    #: None: the scheme's shipped table) whose categories are those of ``wake``
    wake: str = "recat_eu"
    spacing: str = "distance"
    mrs_m: float | None = None
    reduced_mrs: bool = False
    wake_table: Path | None = None


@dataclass(frozen=True)
class Fix:
    name: str
    lat_deg: float
    lon_deg: float
    line: int


@dataclass(frozen=True)
class Waypoint:
    """A route point; ``fix`` is the fix name when given by name (coordinates already resolved)."""

    lat_deg: float
    lon_deg: float
    fix: str | None
    alt_m: float | None
    ias_ms: float | None
    line: int


@dataclass(frozen=True)
class Command:
    """A time-tagged ATC command. Exactly the fields of its ``kind`` are set, the rest are None:

    heading -> heading_mag_rad; heading_true -> heading_true_rad (made magnetic when it is
    applied, with the declination at the aircraft then); ias -> ias_ms; mach -> mach; alt -> alt_m
    (and vv_ms if given together); vv -> vv_ms; direct_to -> fix; approach -> runway.
    """

    t_s: float
    kind: str
    heading_mag_rad: float | None = None
    heading_true_rad: float | None = None
    ias_ms: float | None = None
    mach: float | None = None
    alt_m: float | None = None
    vv_ms: float | None = None
    fix: str | None = None
    runway: str | None = None
    line: int = 0


@dataclass(frozen=True)
class Flight:
    """One aircraft. Written flights and those expanded from ``fleet`` (``generated=True``) alike.

    Exactly one of ``heading_mag_rad`` (written flights, fleet heading ranges) and
    ``heading_true_rad`` (fleet ``toward``/``approach``: initial bearing of the WGS-84 geodesic) is set.
    ``ias_ms`` is None only for ``ias_kt: schedule`` when no BADA directory was given to the loader
    (then: the BADA AV-mass schedule for the phase at the spawn altitude). ``mass_kg`` is always set
    when a BADA directory was given (from ``mass_fraction`` or the reference mass).
    ``bank_nom_rad`` None means the BADA GPF nominal bank angle.
    """

    callsign: str
    type: str  # ICAO code as written (upper-cased)
    bada_code: str | None  # model stem (e.g. "A320__") when a BADA directory was given
    phase: str  # one of PHASES
    lat_deg: float
    lon_deg: float
    position_fix: str | None  # the fix name when the position was given as {fix: NAME}
    alt_m: float
    heading_mag_rad: float | None
    heading_true_rad: float | None
    ias_ms: float | None
    mass_kg: float | None
    mass_fraction: float | None
    spawn_s: float
    route: tuple[Waypoint, ...]
    cleared_alt_m: float | None
    commands: tuple[Command, ...]  # sorted by t_s (stable)
    bank_nom_rad: float | None
    roll_rate_rad_s: float
    av_cmd_ms2: float
    generated: bool
    line: int  # line of the flight's mapping (or of ``fleet:`` for generated ones)
    ias_schedule: bool = False  # ``ias_kt: schedule`` (or a fleet without an IAS range): ias_ms is BADA's
    leave_s: float | None = None  # s: it leaves the traffic then (a recorded flight's last report); None: never
    approach_at_route_end: str | None = None  # runway: cleared for its approach when the route ends (None: not)


@dataclass(frozen=True)
class Region:
    lat_min_deg: float
    lat_max_deg: float
    lon_min_deg: float
    lon_max_deg: float


@dataclass(frozen=True)
class FleetSpec:
    """The ``fleet`` block as written (SI); :func:`viz_sim.scenario.fleet.expand_fleet` expands it."""

    count: int
    mix: tuple[tuple[str, float], ...]  # (type, fraction) in file order
    spawn_window_s: tuple[float, float]
    region: Region | None
    entry_fixes: tuple[str, ...]
    alt_range_m: tuple[float, float]
    phase: str
    ias_range_ms: tuple[float, float] | None  # None: BADA schedule
    heading_range_mag_rad: tuple[float, float] | None
    toward: str | None  # fix name
    approach: str | None  # runway name
    route: tuple[str, ...]
    mass_fraction_range: tuple[float, float] | None  # None: reference mass
    callsign_prefix: str
    seed: int
    line: int


@dataclass(frozen=True)
class ArrivalsSpec:
    """The ``arrivals`` block: an arrival manager for one runway (viz_sim.sim.arrival_manager)."""

    runway: str
    hold: bool = True  # hold at the entry point when speed and the arc are not enough
    hold_leg_min: float = 1.0  # min, the racetrack's straight legs
    offset_max_nm: float = 8.0  # NM, the dog-leg's largest offset off the direct line
    buffer_s: float = 0.0  # s added to every required interval
    passes: int = 3  # rounds of flown candidate ladders that refine the plans before the choosing one
    line: int = 0


@dataclass(frozen=True)
class Scenario:
    name: str
    file: str
    start: datetime  # timezone-aware, UTC
    duration_s: float
    dt_s: float
    origin: GeoPoint
    dt_isa_k: float
    wind: Wind | None
    separation: Separation
    vertical_model: str
    tas_model: str
    fuel: bool  # burn fuel (mass falls); False: the paper's constant mass
    bada_dir: Path | None  # absolute (resolved against the scenario file's folder)
    seed: int
    runways: dict[str, Runway]
    fixes: dict[str, Fix]
    flights: tuple[Flight, ...]  # written flights in file order, then generated ones by spawn time
    fleet: FleetSpec | None
    #: the ``stochastic`` block (Monte Carlo inputs; empty when the file has none)
    stochastic: StochasticSpec = field(default_factory=StochasticSpec)
    #: the ``weather`` block: wind and temperature from a file (None: ``wind`` and ``atmosphere``)
    weather: WeatherSpec | None = None
    #: the ``arrivals`` block: sequencing and delay absorption for one runway (None: none)
    arrivals: ArrivalsSpec | None = None


def schema_text() -> str:
    """The documented scenario schema (SCHEMA.md, shipped as package data)."""
    return importlib.resources.files("viz_sim.scenario").joinpath("SCHEMA.md").read_text("utf-8")
