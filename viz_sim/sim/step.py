"""One step of the hybrid kinematic/kinetic model for the whole fleet (all replications at once).

:func:`step_kernel` is one compiled loop over aircraft (``prange``: both cores). For each aircraft
it composes the physics functions in the order of the paper's model; it holds no physics of its own
beyond the flip-flop wiring. An aircraft not flying (not yet spawned, landed, leaving the traffic)
is copied through and finished as the monitor's input first (:func:`idle_s`), nothing more; for a
flying one:

0. the air (:func:`air_s`): the pressure at the pressure altitude; with a weather file, the wind and
   the temperature's deviation from ISA interpolated at the aircraft (:mod:`viz_sim.physics.weather`),
   which become its wind and dT_ISA for everything below (else the scenario's uniform ones);
1. cleared altitudes turn cruise into climb/descent;
2. lateral guidance (heading, route fly-by, approach intercept) -> commanded heading and bank;
3. speed: target CAS (command or BADA/APF schedule), flown at a bounded longitudinal acceleration
   that takes its share of the excess power (BADA's energy share);
4. vertical: BADA Vv/av (Eq. 2-10) in climb and descent, with the commanded Vv set to BADA's; the
   vertical-turning code (Eq. 11) for a commanded Vv and for level-off at a cleared altitude; the
   kinematic approach glide onto the runway threshold; Eq. 12 for the altitude;
5. roll and turn (bank angle and roll rate only), magnetic -> true heading with the local WMM
   declination, wind, and the midpoint position update on the WGS-84 radii;
6. touchdown at the threshold;
7. fuel (BADA 3.9) at the thrust the phase flies: max climb thrust in climb, the drag in cruise,
   BADA's descent thrust in descent and approach; the mass falls by it (``fuel: false``: kept),
   to BADA's minimum mass at the least.

Every structure is named: each is a structured array, a record per aircraft (or waypoint, runway)
with named fields: the state (:data:`~viz_sim.sim.state.STATE_DTYPE`, in and out), the aircraft
constants (:data:`~viz_sim.sim.state.AIRCRAFT_DTYPE`), their BADA coefficients
(:meth:`~viz_sim.performance.coefficients.Coefficients.table`) and GPF values, the route and
runway tables, the declination grid, the step's settings, a per-aircraft cache and the monitor's ECEF output.
(Records, not NamedTuples of arrays: compiled code reads a record's fields without the reference
counting that every array taken out of a tuple costs, which made the step three times slower.)
:class:`Stepper` builds them once and calls the kernel like a function of the state.
"""

from __future__ import annotations

import math
import time
from typing import NamedTuple

import numpy as np
from numba import prange

from viz_sim import units
from viz_sim.errors import VizSimError
from viz_sim.performance.codes import APPROACH, CLIMB, CRUISE, DESCENT, LANDED, LD, TO
from viz_sim.performance.configuration import configuration_s, max_altitude_s
from viz_sim.performance.energy_share import speed_change_s
from viz_sim.performance.fuel import fuel_flow_s
from viz_sim.performance.schedule import scheduled_cas_s
from viz_sim.performance.vertical import vertical_s
from viz_sim.physics import atmosphere as atm
from viz_sim.physics.airspeed import tas_to_cas_s
from viz_sim.physics.geodesy import (
    TWO_PI,
    advance_sc_s,
    ground_ecef_s,
    ground_ecef_sc_s,
    mod_s,
    sin_cos_add_s,
    wrap_pi_s,
)
from viz_sim.physics.jit import for_cores, jit
from viz_sim.physics.lateral import lateral_step_s, sign_s
from viz_sim.physics.magnetic import declination_s
from viz_sim.physics.tas_model import cas_hold_s, mach_hold_s
from viz_sim.physics.vertical_turn import altitude_step_s, level_off_vv_s, vertical_turn_s
from viz_sim.physics.weather import (
    N_NODES,
    WeatherTable,
    blend_s,
    bracket_s,
    cell_s,
    gather_s,
    level_s,
    no_weather,
    weather_s,
)
from viz_sim.sim.cycles import cycles
from viz_sim.sim.guidance import (
    APPROACH_GLIDE_PATH,
    altitude_target_s,
    approach_geometry_s,
    approach_vv_s,
    glide_path_height_tan_s,
    phase_after_clearance_s,
    route_track_s,
    runway_offset_s,
    speed_target_s,
    wind_correction_s,
)
from viz_sim.sim.state import (
    BADA,
    HDG,
    KINEMATIC,
    LOC,
    ROUTE,
    STATE_DTYPE,
    FleetState,
    aircraft_table,
    distinct_rows,
    records,
    route_table,
    runway_table,
)

#: Kinematic-only defaults (``vertical_model: kinematic``): the paper's mean climb Vv (Fig. 1).
KINEMATIC_CLIMB_VV = 2500.0 * units.FPM
KINEMATIC_DESCENT_VV = -1500.0 * units.FPM
CAPTURE_TOL_M = 0.3  # snap onto a cleared altitude once this close and level
LEVEL_VV_MS = 0.01  # "level" for that snap (2 ft/min)
LANDING_XTE_M = 150.0  # a threshold crossing further off the centreline is a go-around
GO_AROUND_HEIGHT_M = 3000.0 * units.FT
SPAWN_TOL_S = 1e-9  # an aircraft spawned at t is there in the state of time t
#: the step's loop runs over this many chunks of aircraft (at most), spread over the threads
CHUNKS = 256


class StepSettings(NamedTuple):
    dt: float  # s
    paper: bool  # the paper's TAS model (Eq. 6-7) instead of BADA's exact one
    bada_vertical: bool  # False: ``vertical_model: kinematic``
    wind_n: float  # m/s, the uniform wind blows toward north
    wind_e: float
    fuel: bool  # the mass falls by the fuel burnt (False: the paper's constant mass)
    weather: bool  # wind and dT_ISA from the weather grid (the uniform wind is then unused)
    profile: bool  # count each stage's cycles per aircraft (``viz-sim bench --profile``)


def step_settings(cfg, profile: bool = False) -> StepSettings:
    """The scalar settings of a :class:`~viz_sim.sim.state.StepConfig`, as the kernels take them."""
    return StepSettings(float(cfg.dt), cfg.tas_model == "paper", bool(cfg.bada_vertical), float(cfg.wind_n),
                        float(cfg.wind_e), bool(cfg.fuel), cfg.weather is not None, bool(profile))


#: the step's stages as ``bench --profile`` counts them (columns of the per-aircraft cycle counts):
#: a flying aircraft's record copied into the new state (and the test that it flies), the air
#: (pressure, weather, air data), the reads of its fields and tables that start its step (most of
#: them its memory's first touch in the step), the declination, lateral guidance, the target speed,
#: the vertical model (BADA and kinematic, the flip-flop), fuel, the roll and turn (the lateral
#: law), the position (the move on the ellipsoid, touchdown, the new state and the monitor's
#: input), and the aircraft not flying (unspawned, landed)
STAGES = ("copy", "air", "reads", "declination", "guidance", "speed", "vertical", "fuel", "turn", "position",
          "not_flying")
(S_COPY, S_AIR, S_READS, S_DECL, S_GUIDANCE, S_SPEED, S_VERTICAL, S_FUEL, S_TURN, S_POSITION,
 S_IDLE) = range(len(STAGES))


@jit(inline="always")  # (a few instructions, called with constants)
def _lap(on, prof, i, stage, c0):
    """With ``on``: the cycles since ``c0`` added to aircraft i's ``stage``; the counter now."""
    if not on:
        return c0
    c1 = cycles()
    prof[i, stage] += c1 - c0
    return c1


def weather_table(cfg) -> WeatherTable:
    """The step's weather argument: the scenario's grid, or an unread placeholder."""
    return no_weather() if cfg.weather is None else cfg.weather.table()


#: per aircraft, kept between steps: the pressure (and the weather's levels) of an unchanged h, the
#: air data of an unchanged (h, CAS, dT_ISA), the scheduled speed of an unchanged (h, schedule
#: phase), the sines and cosines of the position (the next step's come from these by angle
#: addition: a step moves ~1e-5 rad, each adds ~1e-16 of rounding), and the monitor's ECEF input of
#: an aircraft not flying (not yet spawned, or landed: its position and velocity are frozen, and in
#: an arrival stream most aircraft are, most of the time). NaN keys (never equal) force the
#: computation.
CACHE_DTYPE = np.dtype([(k, np.float64) for k in (
    "h", "p",  # the pressure at h
    "wx_k", "wx_w", "wx_out",  # the weather's levels around h: the lower one's index, the weight, 1.0 if outside
    "wx_it", "wx_kk", "wx_ii", "wx_jj",  # keys (time, level, cell) of the aircraft's row of weather nodes
    "ias", "dti",  # with h, keys of the air data below
    "tas", "dtas", "d2tas", "dtas_dcas",
    "sched_h", "sched_phase",  # keys of the scheduled speed below
    "sched_held", "sched_cas",  # 1.0 if the schedule holds a Mach; the CAS it holds
    "lat", "sin_lat", "cos_lat", "lon", "sin_lon", "cos_lon",
    "idle_lat", "idle_lon", "idle_track", "idle_gs",  # keys of the ground ECEF below, of an aircraft not flying
    "idle_x", "idle_y", "idle_z", "idle_vx", "idle_vy", "idle_vz")], align=True)
#: the separation monitor's input, one row of a (9, n) array per quantity, so that each is a
#: contiguous column the searches take as it is (no copy per step): ground position and ground
#: velocity in ECEF (m, m/s), and of the new state its pressure altitude, Vv and 1.0 where flying
GROUND_ROWS = ("x", "y", "z", "vx", "vy", "vz", "h", "vv", "active")
GX, GY, GZ, GVX, GVY, GVZ, GH, GVV, GACTIVE = range(len(GROUND_ROWS))


def monitor_columns(ground: np.ndarray) -> tuple:
    """The separation monitor's input from the step's (9, n) ``ground`` array: its rows, the last
    (1.0 where flying) as booleans."""
    return (*ground[:GACTIVE], ground[GACTIVE] != 0.0)


def empty_cache(n: int) -> np.ndarray:
    out = records(CACHE_DTYPE, n)
    out.view(np.float64)[:] = np.nan
    return out


@jit(inline="always")
def _write_monitored(g, so, i):
    g[GH, i], g[GVV, i] = so[i].h, so[i].vv
    g[GACTIVE, i] = 1.0 if (so[i].spawned and so[i].phase != LANDED) else 0.0


@jit(inline="always")
def _write(g, i, sp, cp, sl, cl, v_n, v_e):
    x, y, z, vx, vy, vz = ground_ecef_sc_s(sp, cp, sl, cl, v_n, v_e)
    g[GX, i], g[GY, i], g[GZ, i], g[GVX, i], g[GVY, i], g[GVZ, i] = x, y, z, vx, vy, vz


@jit(inline="always")
def _write_ground(g, i, lat, lon, track, gs):
    x, y, z, vx, vy, vz = ground_ecef_s(lat, lon, track, gs)
    g[GX, i], g[GY, i], g[GZ, i], g[GVX, i], g[GVY, i], g[GVZ, i] = x, y, z, vx, vy, vz


@jit(inline="always")
def _write_idle(g, cache, i, lat, lon, track, gs):
    """:func:`_write_ground` of an aircraft not flying, from ``cache`` while its frozen
    (lat, lon, track, gs) are those it was computed of (the same values: computed once)."""
    if not (lat == cache[i].idle_lat and lon == cache[i].idle_lon and track == cache[i].idle_track
            and gs == cache[i].idle_gs):
        x, y, z, vx, vy, vz = ground_ecef_s(lat, lon, track, gs)
        cache[i].idle_lat, cache[i].idle_lon, cache[i].idle_track, cache[i].idle_gs = lat, lon, track, gs
        cache[i].idle_x, cache[i].idle_y, cache[i].idle_z = x, y, z
        cache[i].idle_vx, cache[i].idle_vy, cache[i].idle_vz = vx, vy, vz
    g[GX, i], g[GY, i], g[GZ, i] = cache[i].idle_x, cache[i].idle_y, cache[i].idle_z
    g[GVX, i], g[GVY, i], g[GVZ, i] = cache[i].idle_vx, cache[i].idle_vy, cache[i].idle_vz


@jit(inline="always")
def vertical_flip_flop_s(phase, h, vv, vv_bada, av_bada, vv_cmd, vv_set, h_tgt, av_mag, vv_app, dt,
                         bada_vertical):
    """The paper's flip-flop of the vertical source, Eq. 11-12 and the level-off:
    ``(h_new, vv_new, av, vv_cmd_new, reached, use_bada)``.

    In climb and descent Vv is BADA's (and the commanded Vv is set to it, which disables the
    vertical-turning code) unless a Vv command is in force or the cleared altitude is being
    captured; then the vertical-turning code (Eq. 11) flies toward the commanded Vv, or toward the
    level-off Vv that stops on the cleared altitude. In approach Vv is the kinematic glide
    (``vv_app``, constant over the step); in cruise the aircraft is level.
    """
    in_bada = phase == CLIMB or phase == DESCENT
    if vv_set:
        vv_free = vv_cmd
    elif bada_vertical:
        vv_free = vv_bada
    else:
        vv_free = KINEMATIC_CLIMB_VV if phase == CLIMB else KINEMATIC_DESCENT_VV
    toward = sign_s(h_tgt - h)
    capturing = False
    vv_target = 0.0
    if in_bada:  # (only climb and descent capture a level)
        vv_cap = level_off_vv_s(h, h_tgt, vv_free if toward * vv_free > 0 else 0.0, av_mag, vv, dt)
        capturing = abs(vv_cap) < abs(vv_free) - 1e-9
        vv_target = vv_cap if capturing else vv_free
    use_bada = in_bada and bada_vertical and not vv_set and not capturing
    if phase == APPROACH:
        vv_target = vv_app
    if use_bada:
        vv_now, av_now = vv_bada, av_bada
    elif phase == APPROACH:
        vv_now, av_now = vv_app, 0.0
    else:
        vv_now, av_now = vv, vertical_turn_s(vv, vv_target, av_mag, dt)
    h_new, vv_new = altitude_step_s(h, vv_now, av_now, dt)  # Eq. 12 and Eq. 11
    # reached the cleared altitude: crossed it, or within CAPTURE_TOL_M slowly enough to stop
    crossed = in_bada and (h_new - h_tgt) * toward >= 0.0 and toward != 0
    near = in_bada and abs(vv_new) <= LEVEL_VV_MS and (
        abs(h_tgt - h_new) <= CAPTURE_TOL_M or abs(h_tgt - h) <= CAPTURE_TOL_M)
    reached = crossed or near
    if reached:
        h_new = h_tgt
    if reached or phase == CRUISE:
        vv_new = 0.0
    if phase == CRUISE:
        av_now = 0.0
    # (a commanded Vv is kept while it is in force, through the capture, rather than replaced by
    # the capture's own Vv: a clearance given during the capture is then flown at the commanded rate)
    return h_new, vv_new, av_now, (vv_cmd if vv_set else vv_bada if use_bada else vv_target), reached, use_bada


@jit(parallel=True)
def step_kernel(t, si, so, ac, co, gva, route, rwy_tab, dec, wx, cfg, cache, nodes, ground, prof, quiet, skip):
    """Advance every aircraft by ``cfg.dt``: read the state ``si``, write the new one to ``so`` and
    the monitor's input to ``ground``; returns ``(left, at_min_mass, outside_weather, skipped)``: how
    many aircraft left the declination grid, how many reached BADA's minimum mass in this step, how
    many flew outside the weather grid (``wx``, read when ``cfg.weather``) on its edge values, and
    how many quiet aircraft were not written (``skip``).
    ``prof``: (N, len(STAGES)) int64, each stage's cycles added per aircraft when ``cfg.profile``
    (else unread: any shape).

    ``quiet`` (N float64, kept by the caller between steps): for an aircraft not flying whose last
    step left its record and monitor input as they were, the time bound of that: +inf landed, its
    spawn time not yet spawned; -inf otherwise (:func:`idle_s` sets it every step). ``skip``: ``so``
    and ``ground`` already hold the state and monitor input of the step before ``si`` (buffers used
    in turn, both steps' inputs their own outputs), so an aircraft still quiet in this step
    (``t + dt + SPAWN_TOL_S < quiet``) is left as it is there: its new record is that one, field for
    field (the bytes that align a record are never read).

    (The body is a function called once per chunk of aircraft, so its arguments are passed once a
    chunk, not once an aircraft.)"""
    n = si.size
    n_chunks = min(n, CHUNKS)
    bad = 0
    hits = 0
    outside = 0
    skipped = 0
    for c in prange(n_chunks):
        b, m, o, q = step_range(c * n // n_chunks, (c + 1) * n // n_chunks, t, si, so, ac, co, gva, route,
                                rwy_tab, dec, wx, cfg, cache, nodes, ground, prof, quiet, skip)
        bad += b
        hits += m
        outside += o
        skipped += q
    return bad, hits, outside, skipped


@jit
def step_range(lo, hi, t, si, so, ac, co, gva, route, rwy_tab, dec, wx, cfg, cache, nodes, ground, prof, quiet,
               skip):
    """Aircraft lo..hi-1 (one call per chunk: the structures are passed once, not per aircraft);
    ``gva``: the GPF record as a one-element array (a record cannot cross into a parallel loop)."""
    gv = gva[0]
    wg, wl, wd = wx.grid, wx.lnp, wx.data  # (out of the tuple once a chunk, not once an aircraft)
    it, wt, out_t = bracket_s(t, wx.t)  # (the time's place in the weather: the same for every aircraft)
    bad = 0
    hits = 0
    outside = 0
    skipped = 0
    t_next = t + cfg.dt + SPAWN_TOL_S  # (idle_s's test of a spawn in this step)
    for i in range(lo, hi):
        if skip and t_next < quiet[i]:  # quiet, and stays so: its record in so is already this one
            skipped += 1
            continue
        c = cycles() if cfg.profile else 0
        if idle_s(i, t, cfg.dt, si, so, ac, cache, ground, quiet):  # (not flying: no air, no call)
            _lap(cfg.profile, prof, i, S_IDLE, c)
            continue
        c = _lap(cfg.profile, prof, i, S_COPY, c)
        quiet[i] = -np.inf
        air = air_s(i, si, cache, nodes, wg, wl, wd, it, wt, out_t, cfg.weather)
        c = _lap(cfg.profile, prof, i, S_AIR, c)
        r = step_aircraft(i, si, so, ac, co, gv, route, rwy_tab, dec, air, cfg, cache, ground, prof, c)
        bad += r & 1
        hits += (r >> 1) & 1
        outside += r >> 2
    return bad, hits, outside, skipped


@jit(inline="always")
def air_s(i, si, cache, nodes, wg, wl, wd, it, wt, out_t, weather):
    """Aircraft i's air at the start of its step: ``(pressure, wind east, wind north, the weather's
    deviation from ISA, outside the weather)`` (zeros without weather). The pressure and the
    weather's levels are kept in ``cache`` while the altitude is unchanged, and the weather nodes
    around the aircraft in ``nodes[i]`` while its cell, levels and times are."""
    h = si[i].h
    if h == cache[i].h:
        p_h = cache[i].p
    else:
        p_h = atm.pressure_s(h)
        cache[i].h, cache[i].p = h, p_h
        cache[i].ias = np.nan  # (the air data of the step are of another h)
        if weather:  # the weather's levels around h
            k, wk, out_p = level_s(wl, wg, math.log(p_h))
            cache[i].wx_k, cache[i].wx_w, cache[i].wx_out = k, wk, 1.0 if out_p else 0.0
    if not weather:
        return p_h, 0.0, 0.0, 0.0, False
    # weather_s in its parts: the 16 nodes are copied out of the grid only when the aircraft's cell,
    # levels or times change (every minute or two), and weighed from its own record every step
    ii, wi, jj, wj, out_h = cell_s(wg, si[i].lat, si[i].lon)
    k = int(cache[i].wx_k)
    if it != cache[i].wx_it or k != cache[i].wx_kk or ii != cache[i].wx_ii or jj != cache[i].wx_jj:
        gather_s(wg, wd, it, k, ii, jj, nodes[i])
        cache[i].wx_it, cache[i].wx_kk, cache[i].wx_ii, cache[i].wx_jj = it, k, ii, jj
    u, v, dev = blend_s(nodes[i], wt, cache[i].wx_w, wi, wj)
    return p_h, u, v, dev, out_h or out_t or cache[i].wx_out != 0.0


@jit(inline="always")
def idle_s(i, t, dt, si, so, ac, cache, ground, quiet):
    """Aircraft i's record copied into ``so``, spawned and roll rate of the step set; if it is not
    flying (not yet spawned, landed, or leaving the traffic now) its frozen state finished as the
    monitor's input, ``quiet[i]`` set (see :func:`step_kernel`), and True (else False:
    :func:`step_aircraft` flies it)."""
    so[i] = si[i]
    spawn_t = ac[i].spawn_t
    so[i].spawned = si[i].spawned or spawn_t <= t + dt + SPAWN_TOL_S
    so[i].roll_rate = 0.0
    phase = si[i].phase
    if si[i].spawned and phase != LANDED and ac[i].leave_t <= t + SPAWN_TOL_S:  # it leaves the traffic
        so[i].phase = phase = LANDED
    if not si[i].spawned or phase == LANDED:  # frozen, but still the monitor's input
        if phase == LANDED:
            so[i].fuel_flow = 0.0
        _write_idle(ground, cache, i, si[i].lat, si[i].lon, si[i].track_true, si[i].gs)
        _write_monitored(ground, so, i)
        # quiet: nothing written differs from what it was, to the bit (its monitor input is a function
        # of the fields copied: an idle aircraft's last step before this was idle too, or its touchdown)
        same = (so[i].spawned == si[i].spawned and phase == si[i].phase and _plus_zero(si[i].roll_rate)
                and (phase != LANDED or _plus_zero(si[i].fuel_flow)))
        quiet[i] = (np.inf if phase == LANDED else spawn_t) if same else -np.inf
        return True
    return False


@jit(inline="always")
def _plus_zero(x):
    """x is +0.0 (what :func:`idle_s` writes), not -0.0 nor anything else."""
    return x == 0.0 and math.copysign(1.0, x) > 0.0


@jit
def step_aircraft(i, si, so, ac, co, gv, route, rwy_tab, dec, air, cfg, cache, ground, prof, c):
    """One aircraft's step (see :func:`step_kernel`); ``air``: its :func:`air_s`. Returns 1 if it
    left the declination grid, plus 2 if it reached the minimum mass, plus 4 if it was outside the
    weather grid. ``prof``, ``c``: the stages' cycle counts and the counter at the call (with
    ``cfg.profile``; :func:`_lap`)."""
    on = cfg.profile
    n_wp = route.size
    n_rwy = rwy_tab.size
    dt = cfg.dt
    calm = not cfg.weather and cfg.wind_n == 0.0 and cfg.wind_e == 0.0
    bad = 0
    phase = si[i].phase  # (flying: idle_s has copied its record and found it spawned and not landed)
    dti, mass = ac[i].dt_isa, si[i].mass
    ci = ac[i].co_row  # (its row of the coefficient table)
    lat, lon, h, hdg, ias, bank, vv = (si[i].lat, si[i].lon, si[i].h, si[i].hdg_mag, si[i].ias, si[i].bank,
                                      si[i].vv)
    hdg_cmd, alt_cmd, spd_cmd, spd_mach = si[i].hdg_cmd, si[i].alt_cmd, si[i].spd_cmd, si[i].spd_cmd_mach
    lat_mode, wp_next, rwy = si[i].lat_mode, si[i].wp_next, si[i].rwy
    phase = phase_after_clearance_s(phase, h, alt_cmd)
    c = _lap(on, prof, i, S_READS, c)
    decl = declination_s(lat, lon, h, dec)
    if math.isnan(decl):
        bad += 1
        decl = 0.0
    c = _lap(on, prof, i, S_DECL, c)
    # ---- the air: the wind and dT_ISA (the weather grid's at the start of the step, else the uniform
    # ones), the air data (kept while h, CAS and dT_ISA are unchanged)
    p_h, w_e, w_n, dev, out_wx = air
    if cfg.weather:
        dti += dev
        if out_wx:
            bad += 4
    else:
        w_n, w_e = cfg.wind_n, cfg.wind_e
    if ias == cache[i].ias and dti == cache[i].dti:
        tas0, dtas0, d2tas0, dtas_dcas = cache[i].tas, cache[i].dtas, cache[i].d2tas, cache[i].dtas_dcas
    else:
        tas0, dtas0, d2tas0, dtas_dcas = cas_hold_s(ias, h, dti, cfg.paper, p_h)
        cache[i].ias, cache[i].dti, cache[i].tas = ias, dti, tas0
        cache[i].dtas, cache[i].d2tas, cache[i].dtas_dcas = dtas0, d2tas0, dtas_dcas
    c = _lap(on, prof, i, S_AIR, c)
    gs0 = max(si[i].gs, 1.0)
    config = si[i].config
    low = config == TO or config == LD
    bank_nom = ac[i].bank_nom_low if low else ac[i].bank_nom
    # ---- lateral guidance -> commanded magnetic heading
    flying_route = lat_mode == ROUTE and wp_next < si[i].wp_end
    passed = False
    track_cmd = 0.0
    wp_new = wp_next
    if flying_route:
        tan_bank = ac[i].tan_bank_nom_low if low else ac[i].tan_bank_nom
        track_cmd, wp_new, passed = route_track_s(lat, lon, si[i].track_true, gs0, bank_nom, tan_bank, ac[i].roll_rate,
                                                  wp_next, si[i].wp_end, route, dt, si[i].leg_lat, si[i].leg_lon)
        if passed:  # (the waypoint passed starts the next leg)
            kp = min(wp_next, n_wp - 1)
            so[i].leg_lat, so[i].leg_lon = route[kp].lat, route[kp].lon
    r = max(rwy, 0)
    to_go, xte, elev, crs_true, crs_mag = 0.0, 0.0, 0.0, 0.0, 0.0
    if n_rwy > 0:
        elev, crs_true, crs_mag = rwy_tab[r].elev, rwy_tab[r].course_true, rwy_tab[r].course_mag
    if n_rwy > 0 and (lat_mode == LOC or phase == APPROACH):
        to_go, xte, l_track = approach_geometry_s(lat, lon, rwy_tab[r])
        if lat_mode == LOC:
            track_cmd = l_track
    if flying_route or lat_mode == LOC:
        hdg_cmd = mod_s(wind_correction_s(track_cmd, tas0, w_n, w_e) - decl, TWO_PI)
    cleared_app = False
    if lat_mode == ROUTE and wp_new >= si[i].wp_end:
        lat_mode = HDG
        # (cleared for the approach as the route ends: as the command would be, from the next step)
        cleared_app = ac[i].app_rwy >= 0.0 and n_rwy > 0 and phase != APPROACH
    if passed and wp_new < si[i].wp_end and n_wp > 0:  # the new leg's constraints become clearances
        kw = min(wp_new, n_wp - 1)
        if not math.isnan(route[kw].alt):
            alt_cmd = route[kw].alt
        if not math.isnan(route[kw].ias):
            spd_cmd, spd_mach = route[kw].ias, False
    c = _lap(on, prof, i, S_GUIDANCE, c)
    # ---- speed: target CAS (the schedule's is kept while h and its phase are unchanged)
    h_ground = elev if phase == APPROACH else 0.0
    ph_s = min(phase, DESCENT)  # (an approach flies the descent's performance and schedule)
    # (not keyed on dT_ISA: the CAS of a scheduled Mach at a pressure altitude does not depend on it)
    if h == cache[i].sched_h and ph_s == cache[i].sched_phase:
        held, sched_cas = cache[i].sched_held != 0.0, cache[i].sched_cas
    else:
        held, sched_cas = scheduled_cas_s(co, gv, ci, ph_s, h, mass, dti)
        cache[i].sched_h, cache[i].sched_phase = h, ph_s
        cache[i].sched_held, cache[i].sched_cas = held, sched_cas
    h_app = h - elev
    if phase == APPROACH and n_rwy > 0 and rwy_tab[r].mode == APPROACH_GLIDE_PATH:
        # (the speed law by the height the glide path has at its distance to go, where the flight is
        # above it: one that joins the final high slows down where the path would have it, as a pilot
        # flies the approach's speeds by distance, not at the speed of its height)
        h_app = min(h_app, glide_path_height_tan_s(to_go, rwy_tab[r].tan_glide))
    target, mach_target = speed_target_s(co, gv, ci, phase, h, ias, sched_cas, held, spd_cmd, spd_mach, h_app,
                                         mass, dti)
    acc = ac[i].acc_long
    dcas = target - ias
    mach_held = mach_target and abs(dcas) <= acc * dt
    c = _lap(on, prof, i, S_SPEED, c)
    # ---- vertical: BADA (Eq. 2-10) at the held CAS or Mach, or kinematic (Eq. 11), flip-flop
    ceiling = max_altitude_s(co, ci, mass, dti)
    h_tgt = altitude_target_s(phase, alt_cmd, ceiling)
    v_tas, v_dtas, v_d2tas, v_cas = tas0, dtas0, d2tas0, ias
    if mach_held and phase != CRUISE:  # the Mach of the current TAS, held: V = M a(h)
        v_tas, v_dtas, v_d2tas = mach_hold_s(tas0 / atm.speed_of_sound_s(h, dti), h, dti)
        v_cas = tas_to_cas_s(v_tas, h, dti)
    v_vv, v_av, v_f = 0.0, 0.0, 1.0
    in_bada = phase == CLIMB or phase == DESCENT
    ph_v = DESCENT if phase == APPROACH else phase  # (an approach flies the descent's thrust)
    b_vv, b_av, thrust, _d, f_config, b_f = vertical_s(co, gv, ci, ph_v, h, v_tas, v_dtas, v_d2tas, v_cas, p_h,
                                                       bank, h_ground, mass, dti, -1)
    if in_bada:
        v_vv, v_av, v_f = b_vv, b_av, b_f
    c = _lap(on, prof, i, S_VERTICAL, c)
    # ---- fuel (BADA 3.9) at the thrust of the phase, and the mass it leaves
    ff = fuel_flow_s(co, ci, ph_v, f_config, h, v_tas, thrust)
    mass_new = mass
    hit = 0
    if cfg.fuel:
        mass_new = mass - ff * dt
        if mass_new <= co[ci].mass_min:  # BADA's minimum mass: kept there, and said so once
            hit = 2 if mass > co[ci].mass_min else 0
            mass_new = co[ci].mass_min
    c = _lap(on, prof, i, S_FUEL, c)
    vv_set = si[i].vv_cmd_set
    if vv_set and (h_tgt - h) * si[i].vv_cmd < 0.0:
        # (a commanded rate away from the cleared altitude is not flown: the clearance is, at the
        # phase's own rate; held, it would leave the aircraft level short of its clearance)
        vv_set = False
    split = in_bada and cfg.bada_vertical and not vv_set and not mach_held
    a_cas, vv_bada = speed_change_s(v_vv, v_f, atm.geometric_factor_s(h, dti), v_tas, dtas_dcas, dcas, dt,
                                    acc, split)
    vv_app = 0.0
    if phase == APPROACH and n_rwy > 0:  # (an approach always has its runway: the build sees to it)
        vv_app = approach_vv_s(h, elev, to_go, xte, gs0, si[i].track_true, crs_true, rwy_tab[r].tan_glide,
                               rwy_tab[r].mode)
    h_new, vv_new, av_now, vv_cmd, reached, use_bada = vertical_flip_flop_s(
        phase, h, vv, vv_bada, v_av, si[i].vv_cmd, vv_set, h_tgt, ac[i].av_cmd, vv_app, dt,
        cfg.bada_vertical)
    vsrc = BADA if (use_bada or (phase == CRUISE and cfg.bada_vertical)) else KINEMATIC
    phase_new = CRUISE if reached else phase
    if reached:
        vv_set = False
    c = _lap(on, prof, i, S_VERTICAL, c)
    # ---- roll, turn, position
    bank_cmd, bank_new, hdg_new, hdg_mid = lateral_step_s(hdg, bank, hdg_cmd, tas0, bank_nom, ac[i].roll_rate,
                                                          dt)
    c = _lap(on, prof, i, S_TURN, c)
    ias_new = ias + a_cas * dt
    # TAS at mid-step, first order in the (small) CAS and altitude changes
    tas_mid = tas0 + 0.5 * (dtas_dcas * (ias_new - ias) + dtas0 * (h_new - h))
    ht = hdg_mid + decl
    v_n = tas_mid * math.cos(ht) + w_n
    v_e = tas_mid * math.sin(ht) + w_e
    if lat == cache[i].lat:  # sin, cos of this latitude: the last step's, kept
        s0, c0 = cache[i].sin_lat, cache[i].cos_lat
    else:
        s0, c0 = math.sin(lat), math.cos(lat)
    lat_new, lon_new, lat_mid, s_mid, c_mid = advance_sc_s(lat, lon, s0, c0, 0.5 * (h + h_new), v_n, v_e, dt)
    # ---- touchdown: crossing the threshold in approach
    touch = False
    if phase == APPROACH and n_rwy > 0:
        to_go_new = runway_offset_s(lat_new, lon_new, rwy_tab[r])[0]
        if to_go_new <= 0.0:
            if abs(xte) <= LANDING_XTE_M:
                touch = True
                frac = min(max(to_go / max(to_go - to_go_new, 1e-9), 0.0), 1.0)
                lat_new = lat + frac * (lat_new - lat)
                lon_new = lon + frac * wrap_pi_s(lon_new - lon)
                h_new = elev
                phase_new = LANDED
            else:  # go-around
                phase_new = CLIMB
                alt_cmd = elev + GO_AROUND_HEIGHT_M
                lat_mode = HDG
                hdg_cmd = crs_mag
                so[i].rwy = -1
    ph_c = min(phase_new, DESCENT)
    hg = elev if phase_new == APPROACH else h_ground
    # ---- the new state
    so[i].lat, so[i].lon, so[i].h, so[i].hdg_mag = lat_new, lon_new, h_new, hdg_new
    so[i].ias, so[i].bank, so[i].roll_rate = ias_new, bank_new, (bank_new - bank) / dt
    so[i].vv = 0.0 if touch else vv_new
    so[i].av = 0.0 if touch else av_now
    so[i].bank_cmd, so[i].hdg_cmd, so[i].vv_cmd, so[i].alt_cmd = bank_cmd, hdg_cmd, vv_cmd, alt_cmd
    so[i].spd_cmd, so[i].spd_cmd_mach = spd_cmd, spd_mach
    so[i].hdg_true = mod_s(hdg_new + decl, TWO_PI)
    so[i].tas = tas_mid
    if calm and tas_mid > 0.0:  # atan2(v_e, v_n) = ht and |(v_n, v_e)| = tas_mid (to rounding)
        so[i].gs, so[i].track_true = tas_mid, mod_s(ht, TWO_PI)
    else:
        so[i].gs, so[i].track_true = math.sqrt(v_n * v_n + v_e * v_e), mod_s(math.atan2(v_e, v_n), TWO_PI)
    so[i].phase, so[i].vsrc = phase_new, vsrc
    so[i].config = configuration_s(co, gv, ci, ph_c, h_new - hg, ias_new, mass)
    so[i].vv_cmd_set, so[i].lat_mode, so[i].wp_next = vv_set, lat_mode, wp_new
    so[i].mass, so[i].fuel_flow, so[i].fuel_burnt = mass_new, ff, si[i].fuel_burnt + ff * dt
    so[i].wind_n, so[i].wind_e, so[i].dt_isa = w_n, w_e, dti
    if cleared_app and phase_new != LANDED:
        # (and the route's speed control ends: the approach's speed law slows it from here)
        so[i].rwy, so[i].lat_mode = int(ac[i].app_rwy), LOC
        so[i].phase, so[i].vsrc, so[i].vv_cmd_set = APPROACH, KINEMATIC, False
        so[i].spd_cmd, so[i].spd_cmd_mach = np.nan, False
    # the monitor's input, in this loop rather than a second pass over the new state
    if touch:
        _write_ground(ground, i, lat_new, lon_new, so[i].track_true, so[i].gs)
    else:  # sin, cos of lat_new from lat_mid's by angle addition; the ground velocity is (v_n, v_e)
        s_new, c_new = sin_cos_add_s(s_mid, c_mid, lat_new - lat_mid)
        d_lon = wrap_pi_s(lon_new - lon)
        if lon == cache[i].lon and abs(d_lon) < 1e-3:  # (not so near a pole that d_lon is large)
            sl, cl = sin_cos_add_s(cache[i].sin_lon, cache[i].cos_lon, d_lon)
        else:
            sl, cl = math.sin(lon_new), math.cos(lon_new)
        _write(ground, i, s_new, c_new, sl, cl, v_n, v_e)
        cache[i].lat, cache[i].sin_lat, cache[i].cos_lat = lat_new, s_new, c_new
        cache[i].lon, cache[i].sin_lon, cache[i].cos_lon = lon_new, sl, cl
    _write_monitored(ground, so, i)
    _lap(on, prof, i, S_POSITION, c)
    return bad + hit


class Stepper:
    """The step for one built fleet: the kernel's tables gathered once; call it with a state to get
    the next (``ground_ecef``: the new state and the monitor's ECEF input of its position).

    ``reuse``: the new states are written into two buffers in turn, and the aircraft that stay
    quiet (not spawned yet, or landed, their record unchanged) are not written at all: a state it
    returned is then valid until two steps later, when its buffer holds a new state. For a caller
    that keeps no state beyond the next step (a Monte Carlo chunk, whose slots are mostly idle);
    the states are the same, field for field."""

    def __init__(self, setup, cfg, profile: bool = False, reuse: bool = False):
        self.cfg = cfg
        self.reuse = bool(reuse)
        n = len(setup)
        self.quiet = np.full(n, -np.inf)  # (see step_kernel)
        self._buffers = (self._outputs(n), self._outputs(n)) if self.reuse else None
        self._turn = 0  # (the buffer the next step writes)
        self._last_out = None  # (the records the last step wrote, and if its input was its own too)
        self._last_own = False
        self._touched = None  # (the aircraft a command changed since the last step: see touched())
        #: quiet aircraft left unwritten, summed over the steps (``reuse``)
        self.skipped = 0
        # (a row per distinct coefficient record, not per aircraft: the rows a step reads stay in cache)
        self.co, co_row = distinct_rows(setup.coef.table())
        self.ac = aircraft_table(setup, cfg.dt_isa, co_row)
        self.gv = cfg.glob.table()
        self.route = route_table(setup)
        self.rwy = runway_table(setup)
        self.dec = cfg.declination.table()
        self.wx = weather_table(cfg)
        self.settings = step_settings(cfg, profile)
        #: with ``profile``: each stage's cycles summed per aircraft (STAGES), and the kernel's wall (s)
        self.cycles = np.zeros((len(setup) if profile else 1, len(STAGES)), np.int64)
        self.kernel_s = 0.0
        self.cache = empty_cache(len(setup))
        # the weather nodes around each aircraft (a row each with a weather file)
        self.nodes = np.zeros((len(setup) if cfg.weather is not None else 1, N_NODES))
        self.ground_ecef = None  # (state, (x, y, z, vx, vy, vz, h, vv, active)) of the last step
        self.min_mass_hits = 0  # aircraft that reached the minimum mass in the last step
        self.weather_outside = 0  # aircraft-steps flown outside the weather grid (on its edge values), so far

    def _args(self, state: FleetState, out: np.ndarray, ground: np.ndarray, skip: bool = False) -> tuple:
        """:func:`step_kernel`'s arguments for ``state``, writing the new state to ``out`` and the
        monitor's input to ``ground`` (``skip``: the quiet aircraft are there already)."""
        return (state.t, state.records(), out, self.ac, self.co, self.gv, self.route, self.rwy, self.dec, self.wx,
                self.settings, self.cache, self.nodes, ground, self.cycles, self.quiet, skip)

    @staticmethod
    def _outputs(n: int) -> tuple[np.ndarray, np.ndarray]:
        return records(STATE_DTYPE, n, zero=False), np.empty((len(GROUND_ROWS), n))

    def compile(self, state: FleetState) -> None:
        """Compile (or load from numba's cache) the step for this fleet's argument types, flying nothing:
        the run loop does it before its first separation check, while the separation kernels compile
        in a second process (:mod:`viz_sim.sim.warm`)."""
        if hasattr(step_kernel, "compile"):  # (not under NUMBA_DISABLE_JIT)
            from numba import typeof

            args = self._args(state, *self._outputs(len(state.lat)))
            for_cores(step_kernel).compile(tuple(typeof(a) for a in args))

    def touched(self, index) -> None:
        """With ``reuse``: the aircraft ``index`` of the next state were changed (by commands) after
        this stepper returned the state that one was made from (:meth:`FleetState.replace`). The
        others' records are that state's, field for field, so they may stay unwritten; these are
        written in the next two steps (the buffers hold their records from before the change)."""
        if self.reuse:
            self._touched = np.asarray(index, np.int64)
            self.quiet[self._touched] = -np.inf

    def __call__(self, state: FleetState) -> FleetState:
        skip = False
        touched, self._touched = self._touched, None
        if self.reuse:
            # the buffer written now holds the state before ``state``: a quiet aircraft's record there
            # is its new one only if this state and the one before came out of this stepper unchanged
            # (or changed only where touched() said)
            last = self._last_out
            own = last is not None and (state.records() is last
                                        or (touched is not None and state.packed_from() is last))
            skip, self._last_own = own and self._last_own, own
            out, ground = self._buffers[self._turn]
            self._turn ^= 1
            self._last_out = out
        else:
            out, ground = self._outputs(len(state.lat))
        t0 = time.perf_counter() if self.settings.profile else 0.0
        bad, self.min_mass_hits, outside, skipped = for_cores(step_kernel)(*self._args(state, out, ground, skip))
        self.skipped += skipped
        if touched is not None:  # (its quiet bound of this step compares its new record with a changed one)
            self.quiet[touched] = -np.inf
        if self.settings.profile:
            self.kernel_s += time.perf_counter() - t0
        self.weather_outside += outside
        if bad:  # (the grid covers what a flight can reach, to 89 deg of latitude: one line, not a traceback)
            raise VizSimError(f"{bad} aircraft left the declination grid at t = {state.t:.0f} s (it covers the "
                              "scenario's points plus the distance a flight can cover in its duration, to 89 deg "
                              "of latitude)")
        new = FleetState.from_records(state.t + self.cfg.dt, out)
        self.ground_ecef = (new, monitor_columns(ground))
        return new


@jit  # (once per run: serial, cheaper to compile than a parallel loop)
def initial_kernel(t, si, so, ac, co, gva, rwy_tab, wx, cfg):
    """What the scenario leaves to the model, filled in: the scheduled IAS where none is given,
    BADA's Vv and av in climb and descent, the configuration, TAS, ground speed and track, the
    starting mass (FleetSetup's), the fuel flow of the first step and the air at time t."""
    for i in range(si.size):
        initial_aircraft(i, t, si, so, ac, co, gva[0], rwy_tab, wx.grid, wx.t, wx.lnp, wx.data, cfg)


@jit(nrt=True)  # (makes an array)
def initial_aircraft(i, t, si, so, ac, co, gv, rwy_tab, wg, wt, wl, wd, cfg):
    so[i] = si[i]
    h, phase, mass, dti = si[i].h, si[i].phase, ac[i].mass, ac[i].dt_isa
    ci = ac[i].co_row  # (its row of the coefficient table)
    p = atm.pressure_s(h)
    w_n, w_e = cfg.wind_n, cfg.wind_e
    if cfg.weather:
        it, wt_, _o = bracket_s(t, wt)
        k, wk, _o = level_s(wl, wg, math.log(p))
        w_e, w_n, dev, _o = weather_s(wg, wd, si[i].lat, si[i].lon, it, wt_, k, wk, np.empty(N_NODES))
        dti += dev
    ph = min(phase, DESCENT)
    ias = si[i].ias
    if math.isnan(ias):
        held, sched_cas = scheduled_cas_s(co, gv, ci, ph, h, mass, dti)
        ias = speed_target_s(co, gv, ci, phase, h, 1e9, sched_cas, held, np.nan, False, h, mass, dti)[0]
    tas, dtas, d2tas, _ = cas_hold_s(ias, h, dti, cfg.paper, p)
    h_ground = 0.0
    if phase == APPROACH and si[i].rwy >= 0:
        h_ground = rwy_tab[si[i].rwy].elev
    vv, av, thrust, _d, config, _f = vertical_s(co, gv, ci, ph, h, tas, dtas, d2tas, ias, p, 0.0, h_ground, mass, dti,
                                                -1)
    so[i].mass, so[i].fuel_burnt = mass, 0.0
    so[i].fuel_flow = fuel_flow_s(co, ci, ph, config, h, tas, thrust)
    if not ((phase == CLIMB or phase == DESCENT) and cfg.bada_vertical):
        vv, av = 0.0, 0.0
    v_n = tas * math.cos(si[i].hdg_true) + w_n
    v_e = tas * math.sin(si[i].hdg_true) + w_e
    so[i].wind_n, so[i].wind_e, so[i].dt_isa = w_n, w_e, dti
    so[i].ias, so[i].tas, so[i].vv, so[i].av, so[i].config = ias, tas, vv, av, config
    so[i].gs, so[i].track_true = math.hypot(v_n, v_e), mod_s(math.atan2(v_e, v_n), TWO_PI)


def initialise(state: FleetState, setup, cfg) -> FleetState:
    """:func:`initial_kernel` for a built fleet (the scenario's state at t = 0)."""
    out = records(STATE_DTYPE, len(state.lat))
    co, co_row = distinct_rows(setup.coef.table())
    initial_kernel(state.t, state.records(), out, aircraft_table(setup, cfg.dt_isa, co_row), co, cfg.glob.table(),
                   runway_table(setup), weather_table(cfg), step_settings(cfg))
    return FleetState.from_records(state.t, out)
