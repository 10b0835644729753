"""From a typed Scenario to the arrays the stepper advances: FleetSetup, FleetState, StepConfig and
the command table, for R replications stacked on one flat axis (``rep`` tells them apart).

Per-type BADA coefficients are gathered once (``coef.take(type_index)``), so the step never looks
anything up per aircraft.
"""

from __future__ import annotations

import datetime as _dt
import functools
from dataclasses import dataclass, replace

import numpy as np

from viz_sim.errors import VizSimError
from viz_sim.performance.bada3 import BadaDirectory
from viz_sim.performance.coefficients import GlobalValues, gather
from viz_sim.physics.atmosphere import pressure
from viz_sim.physics.magnetic import DeclinationGrid
from viz_sim.physics.weather import WeatherGrid
from viz_sim.scenario.schema import Scenario
from viz_sim.scenario.weather import MARGIN_DEG as WEATHER_MARGIN_DEG
from viz_sim.scenario.weather import WeatherNeed, read_weather
from viz_sim.sim import commands as cmd
from viz_sim.sim import warm
from viz_sim.sim.guidance import APPROACH_DIRECT, APPROACH_GLIDE_PATH
from viz_sim.sim.state import (
    APPROACH,
    BADA,
    CLIMB,
    CRUISE,
    DESCENT,
    HDG,
    KINEMATIC,
    LOC,
    ROUTE,
    FleetSetup,
    FleetState,
    StepConfig,
)
from viz_sim.sim.step import initialise

APPROACH_MODES = {"glide_path": APPROACH_GLIDE_PATH, "direct": APPROACH_DIRECT}
PHASE_CODES = {"climb": CLIMB, "cruise": CRUISE, "descent": DESCENT, "approach": APPROACH}
#: Margin around the scenario's points for the declination grid: the farthest an airliner can go.
MAX_GROUND_SPEED_MS = 320.0


@dataclass(frozen=True)
class Simulation:
    """Everything a run needs; ``callsigns``/``types`` are per aircraft of one replication."""

    scenario: Scenario
    setup: FleetSetup
    state: FleetState
    config: StepConfig
    commands: cmd.CommandTable
    callsigns: tuple[str, ...]
    types: tuple[str, ...]
    models: tuple[str, ...]  # BADA model code per aircraft
    n_reps: int
    #: (aircraft, 2) wake category indices per aircraft of one replication: RECAT-EU (0 A .. 5 F) and
    #: ICAO (0 J .. 3 L), from :func:`viz_sim.airport.categories.categorise` of its BADA model
    wake_cat: np.ndarray | None = None

    @property
    def n_per_rep(self) -> int:
        return len(self.callsigns)


def scenario_points(scn: Scenario) -> tuple[list[float], list[float]]:
    """(lat_deg, lon_deg) of every point the scenario names: origin, flights, routes, fixes, runways."""
    lats = [scn.origin.lat_deg] + [f.lat_deg for f in scn.flights]
    lons = [scn.origin.lon_deg] + [f.lon_deg for f in scn.flights]
    for f in scn.flights:
        lats += [w.lat_deg for w in f.route]
        lons += [w.lon_deg for w in f.route]
    for p in list(scn.fixes.values()):
        lats.append(p.lat_deg)
        lons.append(p.lon_deg)
    for r in scn.runways.values():
        lats.append(r.threshold.lat_deg)
        lons.append(r.threshold.lon_deg)
    return lats, lons


def reach_box(scn: Scenario) -> tuple[float, float, float, float]:
    """(lat_min, lat_max, lon_min, lon_max), deg: the scenario's points plus the distance a flight can cover."""
    lats, lons = scenario_points(scn)
    # (uncapped: a day's replay flies twins on for hours after their real flights end, and a 30 deg
    # cap let one leave the grid about 4 h in; the whole globe at 1 deg costs 6 s to build, once.
    # Latitudes stop at 89 deg: a twin flying north for a day still gets there, about 6 h in)
    margin = min(MAX_GROUND_SPEED_MS * scn.duration_s / 111e3 + 0.5, 180.0)
    lat_lo, lat_hi = max(min(lats) - margin, -89.0), min(max(lats) + margin, 89.0)
    lon_margin = margin / max(np.cos(np.radians(max(abs(lat_lo), abs(lat_hi)))), 0.05)
    lon_lo, lon_hi = min(lons) - lon_margin, max(lons) + lon_margin
    if lon_hi - lon_lo >= 360.0:
        lon_lo, lon_hi = -180.0, 179.999
    return lat_lo, lat_hi, lon_lo, lon_hi


def declination_grid(scn: Scenario) -> DeclinationGrid:
    """A WMM grid (the model of the scenario's date) over every point of the scenario plus the
    distance a flight can cover."""
    try:
        return _declination_grid(scn.start, reach_box(scn))
    except VizSimError as exc:  # (a date outside every model: the scenario's start)
        raise VizSimError(exc.message, file=scn.file, field="start") from exc


@functools.lru_cache(maxsize=8)
def _declination_grid(start, box) -> DeclinationGrid:
    # (kept per date and box: a Monte Carlo builds its scenario once a chunk, a study once a mix,
    # and the same grid (frozen) serves them all instead of a WMM evaluation each, 0.3 s)
    return DeclinationGrid.build(start, *box, alt_layers_m=(0.0, 14000.0), step_deg=1.0)


def weather_need(scn: Scenario, bada: BadaDirectory) -> WeatherNeed:
    """What the scenario asks of its weather file: its points plus a margin, its time window, and the
    pressures from its lowest to its highest altitude (a climb without a cleared altitude: to its
    type's maximum operating altitude)."""
    lats, lons = scenario_points(scn)
    m = WEATHER_MARGIN_DEG
    box = (max(min(lats) - m, -90.0), min(max(lats) + m, 90.0), min(lons) - m, max(lons) + m)
    alts = [r.elevation_m for r in scn.runways.values()]
    for f in scn.flights:
        alts += [f.alt_m] + [w.alt_m for w in f.route if w.alt_m is not None]
        alts += [c.alt_m for c in f.commands if c.alt_m is not None]
        if f.cleared_alt_m is not None:
            alts.append(f.cleared_alt_m)
        elif f.phase == "climb":
            alts.append(bada.resolve(f.type).hmo_m)
    end = scn.start + _dt.timedelta(seconds=scn.duration_s)
    return WeatherNeed(box, reach_box(scn), scn.start, end, float(pressure(max(alts))),
                       float(pressure(min(alts))))


def load_weather(scenarios, bada: BadaDirectory) -> WeatherGrid | None:
    """The weather file of the first scenario, read for all of them (fleet mixes of one traffic
    sample: the same file, region and window; the levels of every mix's types), or None."""
    spec = scenarios[0].weather
    if spec is None:
        return None
    needs = [weather_need(s, bada) for s in scenarios]
    first = needs[0]
    return read_weather(spec, replace(first, p_top_pa=min(n.p_top_pa for n in needs),
                                      p_bottom_pa=max(n.p_bottom_pa for n in needs)))


def build(scn: Scenario, bada: BadaDirectory, n_reps: int = 1, decl: DeclinationGrid | None = None,
          weather: WeatherGrid | None = None) -> Simulation:
    """Instantiate the scenario's flights for ``n_reps`` identical replications. ``weather``: the
    scenario's weather file as read already (else it is read here, if the scenario has one)."""
    warm.start()  # (on a first run, the separation kernels compile in a second process meanwhile)
    glob = GlobalValues.from_gpf(bada.gpf)
    decl = declination_grid(scn) if decl is None else decl
    flights = scn.flights
    if not flights:
        raise VizSimError("expected at least one flight (flights or fleet)", file=scn.file,
                          field="flights")
    models, model_index, type_idx = [], {}, []
    for f in flights:
        m = bada.resolve(f.type)
        if m.code not in model_index:
            model_index[m.code] = len(models)
            models.append(m)
        type_idx.append(model_index[m.code])
    type_idx = np.asarray(type_idx)
    coef1 = gather(models, glob).take(type_idx)
    if weather is None:
        weather = load_weather([scn], bada)
    rwy_names = list(scn.runways)
    rwy_of = {n: i for i, n in enumerate(rwy_names)}
    rw = [scn.runways[n] for n in rwy_names]
    rwy_lat = np.radians([r.threshold.lat_deg for r in rw])
    rwy_lon = np.radians([r.threshold.lon_deg for r in rw])
    rwy_course_mag = np.array([r.course_mag_rad for r in rw])
    rwy_decl = decl.declination_rad(rwy_lat, rwy_lon, np.zeros(len(rw))) if rw else np.zeros(0)

    n = len(flights)
    wp_lat, wp_lon, wp_alt, wp_ias = [], [], [], []
    wp_first, wp_route_end = np.zeros(n, int), np.zeros(n, int)
    c_t, c_ac, c_kind, c_val, c_val2 = [], [], [], [], []
    mass = np.empty(n)
    for i, f in enumerate(flights):
        wp_first[i] = len(wp_lat)
        for w in f.route:
            wp_lat.append(np.radians(w.lat_deg))
            wp_lon.append(np.radians(w.lon_deg))
            wp_alt.append(np.nan if w.alt_m is None else w.alt_m)
            wp_ias.append(np.nan if w.ias_ms is None else w.ias_ms)
        wp_route_end[i] = len(wp_lat)
        route_fixes = [w.fix for w in f.route]
        m = models[type_idx[i]]
        mass[i] = m.mass_ref_kg if f.mass_kg is None else f.mass_kg
        for c in f.commands:
            if c.kind == "heading":
                entries = [(cmd.HEADING, c.heading_mag_rad, 0.0)]
            elif c.kind == "heading_true":
                entries = [(cmd.HEADING_TRUE, c.heading_true_rad, 0.0)]
            elif c.kind == "ias":
                entries = [(cmd.IAS, c.ias_ms, 0.0)]
            elif c.kind == "mach":
                entries = [(cmd.MACH, c.mach, 0.0)]
            elif c.kind == "alt":
                entries = [(cmd.ALTITUDE, c.alt_m, 0.0)]
                if c.vv_ms is not None:
                    entries.append((cmd.VV, c.vv_ms, 0.0))
            elif c.kind == "vv":
                entries = [(cmd.VV, c.vv_ms, 0.0)]
            elif c.kind == "direct_to":
                if c.fix in route_fixes:
                    k = wp_first[i] + route_fixes.index(c.fix)
                    entries = [(cmd.DIRECT_TO, k, wp_route_end[i])]
                else:  # a fix off the route: a one-leg sequence appended to the table
                    fx = scn.fixes[c.fix]
                    k = len(wp_lat)
                    wp_lat.append(np.radians(fx.lat_deg))
                    wp_lon.append(np.radians(fx.lon_deg))
                    wp_alt.append(np.nan)
                    wp_ias.append(np.nan)
                    entries = [(cmd.DIRECT_TO, k, k + 1)]
            else:  # approach
                entries = [(cmd.APPROACH_CMD, rwy_of[c.runway], 0.0)]
            for kind, val, val2 in entries:
                c_t.append(c.t_s)
                c_ac.append(i)
                c_kind.append(kind)
                c_val.append(val)
                c_val2.append(val2)

    lat = np.radians([f.lat_deg for f in flights])
    lon = np.radians([f.lon_deg for f in flights])
    h = np.array([f.alt_m for f in flights])
    decl0 = decl.declination_rad(lat, lon, h)
    hdg = np.array([f.heading_mag_rad if f.heading_mag_rad is not None else np.nan for f in flights])
    hdg_true0 = np.array([f.heading_true_rad if f.heading_true_rad is not None else np.nan
                          for f in flights])
    hdg = np.where(np.isnan(hdg), np.mod(hdg_true0 - decl0, 2 * np.pi), hdg)
    phase = np.array([PHASE_CODES[f.phase] for f in flights], dtype=np.int8)
    rwy = np.full(n, -1)
    for i, f in enumerate(flights):
        if f.phase == "approach":
            first = [c.runway for c in f.commands if c.kind == "approach"]
            if first:
                rwy[i] = rwy_of[first[0]]
            elif len(rw) == 1:
                rwy[i] = 0
            else:
                raise VizSimError("expected an 'approach: RUNWAY' command for a flight that starts "
                                  "in approach (the scenario has several runways)", file=scn.file,
                                  line=f.line, field=f"flights[{i}].phase")
    has_route = wp_route_end > wp_first
    lat_mode = np.where(phase == APPROACH, LOC, np.where(has_route, ROUTE, HDG)).astype(np.int8)
    ias = np.array([np.nan if f.ias_ms is None else f.ias_ms for f in flights])
    alt_cmd = np.array([np.nan if f.cleared_alt_m is None else f.cleared_alt_m for f in flights])
    bank_nom = np.array([glob.bank_nom_rad if f.bank_nom_rad is None else f.bank_nom_rad
                         for f in flights])
    # (a flight's own bank, as a recorded flight turned, holds in every configuration: a departure's
    # turns at 25 deg flown at BADA's 15 deg of take-off are 1.7 times as wide)
    bank_low = np.array([glob.bank_nom_to_ld_rad if f.bank_nom_rad is None else f.bank_nom_rad for f in flights])

    # ---- replicate R times on the flat axis
    R = int(n_reps)

    def tile(a):
        return np.tile(np.asarray(a), R)

    N = n * R
    coef = coef1.take(np.tile(np.arange(n), R))
    offs = np.repeat(np.arange(R), n)
    n_wp = len(wp_lat)
    setup = FleetSetup(
        rep=offs, ac_id=tile(np.arange(n)) + offs * n, type_idx=tile(type_idx), coef=coef,
        mass=tile(mass), spawn_t=tile([f.spawn_s for f in flights]),
        leave_t=tile([np.inf if f.leave_s is None else f.leave_s for f in flights]),
        app_rwy=tile([-1.0 if f.approach_at_route_end is None else float(rwy_of[f.approach_at_route_end])
                      for f in flights]),
        bank_nom=tile(bank_nom), bank_nom_low=tile(bank_low),
        roll_rate=tile([f.roll_rate_rad_s for f in flights]),
        av_cmd=tile([f.av_cmd_ms2 for f in flights]), acc_long=np.full(N, glob.acc_long_max_ms2),
        wp_lat=np.tile(np.asarray(wp_lat, float), R), wp_lon=np.tile(np.asarray(wp_lon, float), R),
        wp_alt=np.tile(np.asarray(wp_alt, float), R), wp_ias=np.tile(np.asarray(wp_ias, float), R),
        rwy_lat=rwy_lat, rwy_lon=rwy_lon,
        rwy_elev=np.array([r.elevation_m for r in rw]), rwy_course_mag=rwy_course_mag,
        rwy_course_true=np.mod(rwy_course_mag + rwy_decl, 2 * np.pi),
        rwy_glide=np.array([r.glide_rad for r in rw]),
        rwy_mode=np.array([APPROACH_MODES[r.approach_mode] for r in rw], dtype=np.int64),
    )
    wp_shift = offs * n_wp
    z = np.zeros(N)
    vsrc = np.where(tile(phase) == APPROACH, KINEMATIC, BADA).astype(np.int8)
    if scn.vertical_model == "kinematic":
        vsrc[:] = KINEMATIC
    state = FleetState(
        t=0.0, lat=tile(lat), lon=tile(lon), h=tile(h), hdg_mag=tile(hdg), ias=tile(ias), bank=z.copy(),
        roll_rate=z.copy(), vv=z.copy(), av=z.copy(), phase=tile(phase).astype(np.int8), vsrc=vsrc,
        config=np.zeros(N, np.int8), spawned=tile([f.spawn_s for f in flights]) <= 1e-9,
        bank_cmd=z.copy(), hdg_cmd=tile(hdg), vv_cmd=z.copy(), vv_cmd_set=np.zeros(N, bool),
        alt_cmd=tile(alt_cmd), spd_cmd=np.full(N, np.nan), spd_cmd_mach=np.zeros(N, bool),
        lat_mode=tile(lat_mode), wp_next=tile(wp_first) + wp_shift, wp_end=tile(wp_route_end) + wp_shift,
        leg_lat=np.full(N, np.nan), leg_lon=np.full(N, np.nan),
        rwy=tile(rwy), mass=setup.mass.copy(), fuel_flow=z.copy(), fuel_burnt=z.copy(),
        wind_n=z.copy(), wind_e=z.copy(), dt_isa=z.copy(),
        hdg_true=np.mod(tile(hdg) + tile(decl0), 2 * np.pi), tas=z.copy(), gs=z.copy(),
        track_true=np.mod(tile(hdg) + tile(decl0), 2 * np.pi),
    )
    # commands: replicate with the aircraft and waypoint offsets
    c_ac = np.asarray(c_ac, int)
    c_kind = np.asarray(c_kind, int)
    c_val = np.asarray(c_val, float)
    c_val2 = np.asarray(c_val2, float)
    is_dct = c_kind == cmd.DIRECT_TO
    reps = np.repeat(np.arange(R), len(c_t))
    table = cmd.CommandTable.build(
        np.tile(np.asarray(c_t, float), R), np.tile(c_ac, R) + reps * n, np.tile(c_kind, R),
        np.tile(c_val, R) + np.where(np.tile(is_dct, R), reps * n_wp, 0),
        np.tile(c_val2, R) + np.where(np.tile(is_dct, R), reps * n_wp, 0),
    )
    wind_n = wind_e = 0.0
    if scn.wind is not None:  # the wind blows FROM direction: its velocity points the other way
        wind_n = -scn.wind.speed_ms * np.cos(scn.wind.direction_true_rad)
        wind_e = -scn.wind.speed_ms * np.sin(scn.wind.direction_true_rad)
    cfg = StepConfig(dt=scn.dt_s, glob=glob, declination=decl, dt_isa=scn.dt_isa_k,
                     tas_model=scn.tas_model, bada_vertical=scn.vertical_model == "bada",
                     wind_n=float(wind_n), wind_e=float(wind_e), fuel=scn.fuel, weather=weather)
    state = initialise(state, setup, cfg)
    return Simulation(scn, setup, state, cfg, table, tuple(f.callsign for f in flights),
                      tuple(f.type for f in flights), tuple(models[k].code for k in type_idx), R,
                      wake_categories(models, bada)[type_idx])


def wake_categories(models, bada: BadaDirectory) -> np.ndarray:
    """(len(models), 2) wake category indices of each BADA model: RECAT-EU, ICAO (the order of
    :data:`viz_sim.separation.wake.SCHEME_COLUMN`)."""
    from viz_sim.airport.categories import categorise, indices

    open_fleet = bada.source == "open fleet"
    cats = [categorise(m.code, m.wake, mtow_kg=m.mass_max_kg, span_m=m.span_m, open_fleet=open_fleet)
            for m in models]
    return np.column_stack([indices([c.recat_eu for c in cats], "recat_eu"),
                            indices([c.icao for c in cats], "icao")]).reshape(len(models), 2).astype(np.int64)
