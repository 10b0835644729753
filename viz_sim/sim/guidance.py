"""Guidance for one aircraft: routes (fly-by with turn anticipation), the runway approach (lateral
intercept and the vertical glide), speed and altitude targets, and the phase a clearance sets.
Compiled functions the step calls (and, through its array forms, the fleet builder).

Local geometry uses the WGS-84 radii at the aircraft (a flat tangent frame,
:func:`viz_sim.physics.geodesy.local_offset_s`), exact to well under 0.1 % over the tens of NM
that guidance looks ahead.
"""

from __future__ import annotations

import math

from viz_sim import units
from viz_sim.performance.codes import APPROACH, CLIMB, CRUISE, DESCENT
from viz_sim.performance.schedule import descent_cas_s
from viz_sim.physics.airspeed import mach_to_cas_s
from viz_sim.physics.geodesy import (
    TWO_PI,
    bearing_distance_s,
    bearing_distance_sc_s,
    great_circle_offset_bsc_s,
    initial_bearing_s,
    local_offset_at_s,
    mod_s,
    radii_s,
    wrap_pi_s,
)
from viz_sim.physics.jit import elementwise, jit
from viz_sim.physics.lateral import turn_radius_tan_s

#: Approach intercept: desired track = course - atan(xte / L); L sets how sharply it intercepts.
INTERCEPT_LENGTH_M = 2500.0
#: A route leg is tracked (its cross-track error taken out, as an FMS's LNAV does: the leg's course
#: less atan(xte / INTERCEPT_LENGTH_M), an intercept of at most LEG_INTERCEPT_RAD) once the
#: aircraft is LEG_ENGAGE_RADII turn radii along it from its start; before that (the fly-by turn
#: onto it) the aircraft flies direct to the waypoint, so a fly-by arc is flown as before, and a
#: twin that overshot a turn comes back onto the leg instead of closing it only at the next waypoint.
LEG_ENGAGE_RADII = 2.0
LEG_INTERCEPT_RAD = math.radians(45.0)
#: A descent with no cleared altitude levels off here (no terrain model).
DESCENT_FLOOR_M = 1000.0 * units.FT
#: A cleared altitude further than this from the aircraft makes a cruise climb or descend.
CLEARANCE_TOL_M = 15.0
#: Turns beyond this are not anticipated further (the lead R tan(turn/2) would grow without bound).
MAX_ANTICIPATED_TURN_RAD = math.radians(120.0)
#: Glide-path capture: the deviation from the path is taken out over this time (far from the
#: threshold the extra descent is at most the path's own rate; closer than this it is the direct
#: glide onto the threshold, so the aircraft lands exactly on it).
GLIDE_CAPTURE_S = 20.0
APPROACH_GLIDE_PATH, APPROACH_DIRECT = 0, 1  # runway approach_mode codes


@jit
def phase_after_clearance_s(phase, h, alt_cmd):
    """A cleared altitude above/below the aircraft makes it climb/descend (BADA vertical): from
    cruise, and also when a climb or descent is re-cleared the other way (e.g. a go-around)."""
    if (phase == CRUISE or phase == CLIMB or phase == DESCENT) and not math.isnan(alt_cmd):
        if alt_cmd > h + CLEARANCE_TOL_M:
            return CLIMB
        if alt_cmd < h - CLEARANCE_TOL_M:
            return DESCENT
    return phase


@jit
def leg_track_s(lat, lon, sin_lat, cos_lat, leg_lat, leg_lon, route, k, radius, direct, to_go):
    """The desired true track on the leg from (leg_lat, leg_lon) to waypoint ``k`` of ``route``,
    ``to_go`` m away (bearing ``direct``): the leg's course here less atan(xte / INTERCEPT_LENGTH_M)
    (at most LEG_INTERCEPT_RAD) once the aircraft is LEG_ENGAGE_RADII ``radius`` along the leg; else
    ``direct``. No leg (NaN): ``direct``. ``sin_lat``, ``cos_lat``: of ``lat``.

    The cross-track error xte (right of the leg positive) is the leg's great circle's
    (:func:`~viz_sim.physics.geodesy.great_circle_offset_s`); the leg's course here is the
    bearing to the waypoint turned by atan(xte / to_go). A leg from the waypoint before (as passing
    it sets the leg) takes its great circle's constants from the route table (:func:`route_constants`)."""
    if math.isnan(leg_lat):
        return direct
    wp_lat, wp_lon = route[k].lat, route[k].lon
    if k > 0 and leg_lat == route[k - 1].lat and leg_lon == route[k - 1].lon:
        c1, s1, b12 = route[k].leg_c1, route[k].leg_s1, route[k].leg_b12
    else:
        c1, s1 = math.cos(leg_lat), math.sin(leg_lat)
        b12 = initial_bearing_s(c1, s1, leg_lon, wp_lat, wp_lon)
    xte, along = great_circle_offset_bsc_s(leg_lat, leg_lon, c1, s1, b12, lat, lon, sin_lat, cos_lat)
    if along < LEG_ENGAGE_RADII * radius:
        return direct  # (still in the turn onto the leg)
    course = direct + math.atan(xte / max(to_go, 1.0))
    corr = min(max(math.atan(xte / INTERCEPT_LENGTH_M), -LEG_INTERCEPT_RAD), LEG_INTERCEPT_RAD)
    return mod_s(course - corr, TWO_PI)


@jit
def route_constants(route):
    """Fill ``route``'s constants of the geometry (ROUTE_DTYPE, in place; returns it): per row k the
    bearing to row k + 1 (:func:`~viz_sim.physics.geodesy.bearing_distance_s`, the last row's to
    itself) and, of the great circle from row k - 1 to row k, the cosine and sine of its start's
    latitude and its initial bearing. The same functions on the same numbers as each step computed
    them, so a step that reads them flies bit for bit as one that computes them."""
    n = route.size
    for k in range(n):
        k2 = min(k + 1, n - 1)
        route[k].brg_next = bearing_distance_s(route[k].lat, route[k].lon, route[k2].lat, route[k2].lon)[0]
        kp = max(k - 1, 0)
        c1, s1 = math.cos(route[kp].lat), math.sin(route[kp].lat)
        route[k].leg_c1, route[k].leg_s1 = c1, s1
        route[k].leg_b12 = initial_bearing_s(c1, s1, route[kp].lon, route[k].lat, route[k].lon)
    return route


@jit
def route_track_s(lat, lon, track, gs, bank_nom, tan_bank_nom, roll_rate, wp_next, wp_end, route, dt, leg_lat,
                  leg_lon):
    """Desired true track along the route and the next waypoint after fly-by sequencing:
    ``(track, wp_next, passed)``. On the way to the waypoint the track is :func:`leg_track_s`'s on
    the leg from (leg_lat, leg_lon) (the waypoint passed before; NaN: none, direct to it).

    A waypoint is passed once the aircraft is within the turn anticipation distance
    R tan(|turn|/2) + GS T/2, with R = GS^2 / (g tan(bank_nom)) (``tan_bank_nom``: the aircraft's
    constant) and T = bank_nom / roll_rate the
    time to roll in (the heading turns as if the full-rate turn began T/2 after the roll began, and
    the roll-out ends it T/2 late) and half a step (the switch comes at the start of a step), so the
    turn flies the arc of radius R tangent to both legs; or
    within half a step's distance of it, or abeam or behind it
    within 2 R (a waypoint the turn could not reach exactly must not make it circle back). After the
    last waypoint it holds the track flown (the bearing to a point just passed is noise).
    """
    n_wp = route.size
    k = min(wp_next, n_wp - 1)
    sin_lat, cos_lat = math.sin(lat), math.cos(lat)  # (once for the bearing and the leg's offset)
    brg, dist = bearing_distance_sc_s(lat, lon, sin_lat, cos_lat, route[k].lat, route[k].lon)
    has_next = k + 1 < wp_end
    brg2 = route[k].brg_next  # (to waypoint k + 1: route_constants)
    turn = abs(wrap_pi_s(brg2 - brg)) if has_next else 0.0
    radius = turn_radius_tan_s(gs, tan_bank_nom)
    lead = radius * math.tan(0.5 * min(turn, MAX_ANTICIPATED_TURN_RAD))
    if turn > 0.0:  # (+ half a step: the switch comes at a step's start, on average half a step late)
        lead += 0.5 * gs * (bank_nom / max(roll_rate, 1e-3) + dt)
    behind = abs(wrap_pi_s(brg - track)) > 0.5 * math.pi and dist < 2.0 * radius
    passed = dist <= max(lead, 0.5 * gs * dt + 1.0) or behind
    if passed:
        return (brg2 if has_next else track), wp_next + 1, True
    return leg_track_s(lat, lon, sin_lat, cos_lat, leg_lat, leg_lon, route, k, radius, brg, dist), wp_next, False


@jit(inline="always")
def runway_offset_s(lat, lon, rwy):
    """Along-track distance to go to the threshold of runway ``rwy`` (a RUNWAY_DTYPE record; m, > 0
    before it) and cross-track error (m, > 0 right of the final course), in the tangent frame at the
    threshold (:func:`~viz_sim.physics.geodesy.local_offset_s`) with its constants
    (:func:`runway_constants`)."""
    dn, de = local_offset_at_s(rwy.lat, rwy.lon, rwy.m, rwy.n, rwy.cos_lat, lat, lon)
    along = de * rwy.sin_crs + dn * rwy.cos_crs
    xte = de * rwy.cos_crs - dn * rwy.sin_crs
    return -along, xte


@jit
def approach_geometry_s(lat, lon, rwy):
    """:func:`runway_offset_s` and the desired true track that intercepts the final course."""
    to_go, xte = runway_offset_s(lat, lon, rwy)
    return to_go, xte, mod_s(rwy.course_true - math.atan(xte / INTERCEPT_LENGTH_M), TWO_PI)


@jit
def runway_constants(rwy):
    """Fill the runway table's constants (RUNWAY_DTYPE, in place; returns it): the WGS-84 radii and
    cos of the threshold's latitude, the sine and cosine of the final's true course, the tangent of
    its glide path; the values each step computed two or three times an approach."""
    for r in range(rwy.size):
        rwy[r].m, rwy[r].n = radii_s(math.sin(rwy[r].lat))
        rwy[r].cos_lat = math.cos(rwy[r].lat)
        rwy[r].sin_crs, rwy[r].cos_crs = math.sin(rwy[r].course_true), math.cos(rwy[r].course_true)
        rwy[r].tan_glide = math.tan(rwy[r].glide)
    return rwy


@jit(inline="always")
def glide_path_height_s(to_go, glide):
    """The runway's glide path's height above the threshold (m) at ``to_go`` (m) from it:
    to_go tan(glide), 0 past the threshold."""
    return glide_path_height_tan_s(to_go, math.tan(glide))


@jit(inline="always")
def glide_path_height_tan_s(to_go, tan_glide):
    """:func:`glide_path_height_s` given tan(glide) (a runway's constant)."""
    return max(to_go, 0.0) * tan_glide


glide_path_height = elementwise(glide_path_height_s)


@jit
def approach_vv_s(h, elev, to_go, xte, gs, track, course, tan_glide, mode):
    """Vv of the approach (kinematic, the paper's flip-flop), m/s.

    ``APPROACH_DIRECT`` (the paper): the straight glide from wherever the aircraft is to the
    threshold, ``-(h - elev) / t_to_go`` with the time to go along the remaining straight distance.
    ``APPROACH_GLIDE_PATH``: the runway's glide path h_gp = elev + to_go tan(glide). On it, Vv is
    the path's rate -GS_along tan(glide); a deviation is taken out over GLIDE_CAPTURE_S (at most the
    path's rate extra while farther out than that), never climbing: an aircraft below the path holds
    its altitude until the path comes down to it, one above it descends to it first. Within
    GLIDE_CAPTURE_S of the threshold this is the direct glide, so it lands exactly on the threshold.
    ``tan_glide``: tan(glide), the runway's constant (:func:`runway_constants`).
    """
    gs_along = max(gs * math.cos(track - course), 1.0)
    if mode == APPROACH_DIRECT:
        return -(h - elev) / (max(math.hypot(to_go, xte), 1.0) / gs_along)
    rate = -gs_along * tan_glide
    t_go = max(to_go, 1.0) / gs_along
    dev = h - (elev + glide_path_height_tan_s(to_go, tan_glide))
    corr = dev / min(GLIDE_CAPTURE_S, t_go)
    if t_go > GLIDE_CAPTURE_S:
        corr = min(corr, -rate)
    return min(rate - corr, 0.0)


@jit
def wind_correction_s(track, tas, wind_n, wind_e):
    """True heading that makes good ``track`` in a wind blowing toward (wind_n, wind_e)."""
    if wind_n == 0.0 and wind_e == 0.0 and track != 0.0:
        # (calm: the cross wind below is +-0, so is its asin, and track - (+-0) is track itself for
        # every track but +-0: the same heading, bit for bit, without a cos, a sin and an asin)
        return mod_s(track, TWO_PI)
    cross = wind_e * math.cos(track) - wind_n * math.sin(track)  # wind to the right of track
    return mod_s(track - math.asin(min(max(cross / max(tas, 1.0), -1.0), 1.0)), TWO_PI)


@jit
def along_track_wind_s(wind_n, wind_e, track):
    """The wind's component along ``track`` (true, rad): positive a tailwind, negative a headwind."""
    return wind_n * math.cos(track) + wind_e * math.sin(track)


along_track_wind = elementwise(along_track_wind_s)


@jit(inline="always")  # (small and on every step: inlined into its callers)
def speed_target_s(co, gv, i, phase, h, ias, sched_cas, held, spd_cmd, spd_mach, h_app, mass, dti):
    """Target CAS (m/s) and whether it is the schedule's Mach: a command, else the BADA/APF
    schedule for the phase (``sched_cas``: its CAS, of a Mach where ``held``), never above V_MO.

    Approach flies BADA's descent schedule by height above the threshold, ``h_app`` (its
    low-altitude increments over 1.3 V_stall,LD), so the aircraft slows down as it nears the runway.
    """
    cmd = not math.isnan(spd_cmd)
    if cmd:
        target = mach_to_cas_s(spd_cmd, h, dti) if spd_mach else spd_cmd
    elif phase == APPROACH:
        target = min(ias, descent_cas_s(co, gv, i, h_app, mass))
    else:
        target = sched_cas
    return min(target, co[i].vmo), held and not cmd


@jit
def altitude_target_s(phase, alt_cmd, ceiling):
    """The altitude a climb or descent levels off at: the cleared altitude, else the ceiling (climb)
    or DESCENT_FLOOR_M (descent)."""
    if not math.isnan(alt_cmd):
        return alt_cmd
    return ceiling if phase == CLIMB else DESCENT_FLOOR_M
