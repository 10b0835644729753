"""Guidance: routes (fly-by with turn anticipation), the runway approach, speed targets, and the
phase logic with the paper's BADA/kinematic flip-flop. Pure functions on fleet arrays.

Local geometry for guidance uses the WGS-84 radii at the aircraft (a flat tangent frame), which is
exact to well under 0.1 % over the tens of NM that guidance looks ahead.
"""

from __future__ import annotations

import numpy as np

from viz_sim import units
from viz_sim.performance.schedule import descent_cas, scheduled_speed
from viz_sim.physics import airspeed
from viz_sim.physics.geodesy import radii
from viz_sim.physics.lateral import turn_radius, wrap_2pi, wrap_pi
from viz_sim.sim.state import APPROACH, CLIMB, CRUISE, DESCENT, LANDED, LOC, ROUTE

#: Approach intercept: desired track = course - atan(xte / L); L sets how sharply it intercepts.
INTERCEPT_LENGTH_M = 2500.0
#: A descent with no cleared altitude levels off here (no terrain model).
DESCENT_FLOOR_M = 1000.0 * units.FT


def local_offset(lat, lon, lat_to, lon_to, h=0.0):
    """(north, east) metres from (lat, lon) to (lat_to, lon_to) in the local tangent frame."""
    m, n = radii(lat)
    d_lon = wrap_pi(lon_to - lon)
    return (lat_to - lat) * (m + h), d_lon * (n + h) * np.cos(lat)


def bearing_distance(lat, lon, lat_to, lon_to):
    """True bearing (rad) and distance (m) from (lat, lon) to a point, local tangent frame."""
    dn, de = local_offset(lat, lon, lat_to, lon_to)
    return wrap_2pi(np.arctan2(de, dn)), np.hypot(dn, de)


def wind_correction(track, tas, wind_n, wind_e):
    """Heading (true) that makes good ``track`` in a wind blowing toward (wind_n, wind_e)."""
    cross = wind_e * np.cos(track) - wind_n * np.sin(track)  # wind to the right of track
    return wrap_2pi(track - np.arcsin(np.clip(cross / np.maximum(tas, 1.0), -1.0, 1.0)))


def route_track(state, setup, gs, bank_nom):
    """Desired true track along the route, and the waypoint index after fly-by sequencing.

    A waypoint is passed (fly-by) once the aircraft is within the turn anticipation distance
    R tan(|turn|/2) with R = GS^2 / (g tan(bank_nom)), or within half a step of it, or abeam or
    behind it within 2 R.
    """
    n = len(setup)
    flying = (state.lat_mode == ROUTE) & (state.wp_next < state.wp_end)
    k = np.where(flying, state.wp_next, 0)
    k = np.minimum(k, max(len(setup.wp_lat) - 1, 0))
    if len(setup.wp_lat) == 0:
        return np.zeros(n), state.wp_next, np.zeros(n, bool)
    brg, dist = bearing_distance(state.lat, state.lon, setup.wp_lat[k], setup.wp_lon[k])
    has_next = flying & (k + 1 < state.wp_end)
    k2 = np.minimum(k + 1, len(setup.wp_lat) - 1)
    brg2, _ = bearing_distance(setup.wp_lat[k], setup.wp_lon[k], setup.wp_lat[k2], setup.wp_lon[k2])
    turn = np.where(has_next, np.abs(wrap_pi(brg2 - brg)), 0.0)
    radius = turn_radius(gs, bank_nom)
    lead = radius * np.tan(0.5 * np.minimum(turn, np.radians(120.0)))
    # also passed once it is abeam or behind within two turn radii (a waypoint the turn could
    # not reach exactly must not make the aircraft circle back to it)
    behind = (np.abs(wrap_pi(brg - state.track_true)) > 0.5 * np.pi) & (dist < 2.0 * radius)
    passed = flying & ((dist <= np.maximum(lead, 0.5 * gs * 1.0 + 1.0)) | behind)
    wp_next = np.where(passed, state.wp_next + 1, state.wp_next)
    # the last waypoint passed: hold the track flown (the bearing to a point just passed is noise)
    track = np.where(passed, np.where(has_next, brg2, state.track_true), brg)
    return track, wp_next, passed


def approach_geometry(state, setup):
    """Along-track distance to go to the threshold (m, > 0 before it), cross-track error (m, > 0
    right of the final course), and the desired true track that intercepts the final course."""
    r = np.maximum(state.rwy, 0)
    if len(setup.rwy_lat) == 0:
        z = np.zeros(len(setup))
        return z, z, z
    course = setup.rwy_course_true[r]
    dn, de = local_offset(setup.rwy_lat[r], setup.rwy_lon[r], state.lat, state.lon)
    along = de * np.sin(course) + dn * np.cos(course)
    xte = de * np.cos(course) - dn * np.sin(course)
    track = wrap_2pi(course - np.arctan(xte / INTERCEPT_LENGTH_M))
    return -along, xte, track


def speed_target(state, setup, glob, h_agl_app, dt_isa=0.0):
    """Target CAS (m/s) per aircraft: a command, else the BADA/APF schedule for the phase.

    Approach flies BADA's descent schedule by height above the threshold (its low-altitude
    increments over 1.3 V_stall,LD), so the aircraft slows down as it nears the runway.
    """
    coef = setup.coef
    phase_for_schedule = np.where(state.phase == APPROACH, DESCENT, np.minimum(state.phase, 2))
    sched, held = scheduled_speed(coef, glob, phase_for_schedule, state.h, setup.mass)
    sched_cas = np.where(held, airspeed.mach_to_cas(sched, state.h, dt_isa), sched)
    app_cas = descent_cas(coef, glob, h_agl_app, setup.mass)
    target = np.where(state.phase == APPROACH, np.minimum(state.ias, app_cas), sched_cas)
    cmd = np.isfinite(state.spd_cmd)
    cmd_cas = np.where(state.spd_cmd_mach, airspeed.mach_to_cas(state.spd_cmd, state.h, dt_isa),
                       state.spd_cmd)
    target = np.where(cmd, cmd_cas, target)
    return np.minimum(target, coef.vmo), held & ~cmd


def altitude_target(state, ceiling):
    """The altitude a climb or descent levels off at: the cleared altitude, else the ceiling
    (climb) or DESCENT_FLOOR_M (descent)."""
    default = np.where(state.phase == CLIMB, ceiling, DESCENT_FLOOR_M)
    return np.where(np.isfinite(state.alt_cmd), state.alt_cmd, default)


def phase_after_clearance(phase, h, alt_cmd, tol=15.0):
    """A cleared altitude above/below the aircraft makes it climb/descend (BADA vertical): from
    cruise, and also when a climb or descent is re-cleared the other way (e.g. a go-around)."""
    vertical = (phase == CRUISE) | (phase == CLIMB) | (phase == DESCENT)
    up = vertical & np.isfinite(alt_cmd) & (alt_cmd > h + tol)
    down = vertical & np.isfinite(alt_cmd) & (alt_cmd < h - tol)
    return np.where(up, CLIMB, np.where(down, DESCENT, phase))


__all__ = [
    "APPROACH", "CLIMB", "CRUISE", "DESCENT", "LANDED", "LOC", "ROUTE", "approach_geometry",
    "altitude_target", "bearing_distance", "local_offset", "phase_after_clearance", "route_track",
    "speed_target", "wind_correction",
]
