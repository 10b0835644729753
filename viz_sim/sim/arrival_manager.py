"""An arrival manager: the flights bound for a runway sequenced first-come-first-served by their
estimated time at the threshold, each given a landing slot, and the delay absorbed the way
controllers absorb it. The estimates come from the model itself: the managed flights are flown
alone (no separation, no interaction) and their landing times and final-approach profiles read.

Sequence and slots. Flights land in the order of their estimates (ETA, the unconstrained landing
time). The first keeps its ETA; flight k gets ``slot_k = max(ETA_k, slot_{k-1} + T_{k-1,k})``.
T is the least interval between the two threshold crossings that keeps the follower at least its
minimum S behind the leader everywhere on the common final (both established on the runway's
approach), found on their own flown profiles of distance to go against time: with constant speeds
it is the classic closing/opening case of :mod:`viz_sim.airport.capacity` (S/v_j, or
(gamma + S)/v_j - gamma/v_i), and the leader's runway occupancy time is its floor. S is the larger
of the wake minimum (the runway's matrix, leader x follower category) and the minimum radar
separation. With ``spacing: time`` (time-based separation) S is a time: the distance minimum's
at the follower's airspeed, held as a distance at its ground speed (S GS/TAS wherever the follower
is on the final; the wake check's definition), so that in a headwind the follower comes closer
and the interval in time stays the calm air's.

Absorbing the delay ``slot - ETA``, in this order:

1. **speed**: the IAS over the route is cut, down to the type's minimum clean speed
   (V_min,CR + 10 kt, BADA 3.5-1: slower would take approach flaps), the flight cleared for the
   approach as its route ends (the approach's own speed law then takes over). A slower idle
   descent is a shallower one (BADA's Eq. 2-5 nearer the least drag), so a plan whose descent at
   its speed would leave it more than HIGH_JOIN_M above its cleared altitude at the route's end is
   given the rate that reaches that altitude before it (a Vv command, Eq. 11-12;
   :func:`_descent_rate`), as is an estimate that joins that high flown alone;
2. **path stretching by a dog-leg**: the leg from the entry point P to the merge point M (its
   route's first fix) is flown P -> S1 -> S2 -> R -> M, S1 and S2 a quarter and half of the way
   along it, both x off the line on the side toward the runway threshold (a controller's vectors
   off the direct line and back, inside the entries: a stream's dog-leg then stays clear of the
   other entries' holds, which lie outside them), R back on the line three quarters of the way
   along, so that the flight meets M on its own inbound course (not from beyond M, on the
   runway's side of it, where the final's traffic flies). The path is 2 sqrt((L/4)^2 + x^2) - L/2
   longer (L = |P M|); x is at most ``offset_max_nm``;
3. **holding** at the entry point, in whole laps of a racetrack (turning away from the dog-leg's
   side, so that the dog-leg passes clear of the laps: left turns where the dog-leg is on the
   right; 2 turn radii apart,
   straight legs of up to ``hold_leg_min`` minutes, shortened so that the laps take exactly what
   speed and the whole dog-leg cannot), in its fix's stepping stack (:func:`stack_schedule`: above
   the holders that leave before it, stepping down as the levels below are freed), cleared down on
   leaving it. The stacks are set on the first plans' hold exits, and set again where a repair (the
   plans flown together, a loss of separation before the final moves the later flight back) has
   made a holder of a flight that had no level, and it loses separation in its hold with another
   flight at its fix (:func:`held_unstacked_in_loss`).

Each method's largest delay is flown first, not estimated (one calibration trial: the speed cut,
the whole dog-leg, and holds of one and two laps with no legs and one with legs, at the cut speed).
A plan still does not land a flight on its slot exactly (turns cut corners, the descent meets the
slower speed at other heights, a lap's half turns cannot be shortened), so the slots are met on
flown results: every flight's plans for a ladder of candidate delays around its estimate are flown
together in one trial (the flights are independent there: no separation check), and each delay
is read off its ladder where the flown landing meets the slot (``passes`` refining rounds, the
ladders narrowing); then choosing rounds take, per flight in landing order, the least flown
candidate that lands no earlier than its slot, the next slot chained on that flown landing and the
interval taken on the two chosen plans' own flown profiles (the undelayed estimates' intervals
only seed the chain: a delayed plan meets the final at other heights and speeds). The run flies the chosen
plans, so its landings are theirs. What is recorded per flight: ETA, slot, the delay and its split
by method, and the chosen plan's landing. The spacing at the threshold is then measured by the run.

SI inside (m, s, m/s, rad). The planning is per scenario (not per Monte Carlo replication: a
replication's perturbations fly the nominal plan, as a controller's plan meets the day's errors).
"""

from __future__ import annotations

import dataclasses
import functools
import math
from dataclasses import dataclass

import numpy as np
from pyproj import Geod

from viz_sim import units
from viz_sim.airport.categories import scheme_categories
from viz_sim.airport.separation import radar_minimum_nm, runway_occupancy_s, runway_wake_table, scheme_minimum_nm
from viz_sim.errors import VizSimError
from viz_sim.performance.codes import DESCENT
from viz_sim.performance.configuration import clean_min_cas
from viz_sim.performance.vertical import vertical
from viz_sim.physics.airspeed import cas_to_tas
from viz_sim.physics.geodesy import ground_ecef
from viz_sim.scenario.schema import ArrivalsSpec, Command, Flight, Scenario, Waypoint
from viz_sim.separation.wake import SCHEME_COLUMN, along_to_go, runway_axes
from viz_sim.sim.build import declination_grid
from viz_sim.sim.state import APPROACH, LANDED

WGS84 = Geod(ellps="WGS84")
#: the speed cut stops this far above the clean configuration's least CAS (configuration.clean_min_cas)
CLEAN_MARGIN_MS = 2.0 * units.KT
#: the first trial flies this much past the scenario's end (then, if a flight has not landed, TRIAL_EXTRA_S);
#: the later ones to the last slot and TRIAL_AFTER_SLOT_S
TRIAL_FIRST_S, TRIAL_EXTRA_S, TRIAL_AFTER_SLOT_S = 1800.0, 3 * 3600.0, 900.0
#: the least delay that is planned at all (s): below it the flight flies its own trajectory
MIN_DELAY_S = 0.5
#: the hold's calibration flies legs this long (m)
HOLD_CAL_LEG_M = 6000.0
#: rounds of repairs of losses of separation before the final, and the time each adds beyond the shortfall (s)
REPAIRS, REPAIR_STEP_S = 3, 5.0
#: a repaired pair still losing separation is moved again only if the repair took it this much further apart (m)
REPAIR_GAIN_M = 50.0
#: a plan's descent is to reach its cleared altitude this far before its route's end (m), where it is
#: cleared for the approach and joins the glide path from below; the steepest rate asked for (m/s:
#: 3,000 ft/min, a bound, not a statistic: WRAP's descents below the constant-CAS segment, the
#: arrivals' altitudes, are 1,150-1,240 ft/min typical and 1,490-1,580 at their fastest for
#: arrivals.yaml's types, where its managed plans ask for 1,265-2,488)
LEVEL_BEFORE_END_M, DESCENT_VV_MAX_MS = 3.0 * units.NM, 3000.0 * units.FPM
#: ... asked for only where BADA's descent would leave the flight more than this above its cleared
#: altitude at the route's end (m; half the 1,000 ft a join is allowed above it, the prediction's
#: margin: at a threshold of 1,000 ft, arrivals.yaml's ARR01 joined 1,128 ft above it)
HIGH_JOIN_M = 500.0 * units.FT


@dataclass(frozen=True)
class ArrivalPlan:
    """Per managed flight, in landing order (SI: s, m/s)."""

    runway: str
    callsign: tuple[str, ...]
    category: tuple[str, ...]  # the wake category in the runway's table
    eta_s: np.ndarray  # the unconstrained landing time
    slot_s: np.ndarray
    required_s: np.ndarray  # the interval behind the one before (NaN for the first)
    required_m: np.ndarray  # the separation minimum behind the one before, away from the threshold (NaN first)
    delay_s: np.ndarray  # slot - ETA
    speed_s: np.ndarray  # delay planned by the speed cut
    path_s: np.ndarray  # by the dog-leg (the rest of the delay over the holds)
    hold_s: np.ndarray  # by the holding laps (laps x lap time as planned)
    hold_laps: np.ndarray  # int
    ias_ms: np.ndarray  # the cut IAS (NaN: none)
    offset_m: np.ndarray  # the dog-leg's offset (0: none)
    landed_s: np.ndarray  # the landing of the last planning pass (NaN: did not land)
    unmanaged: tuple[str, ...]  # bound for the runway but not managed (no route), in file order
    stack_met: int = 0  # entries that meet their fix's stack (stack_schedule)
    stack_raised: int = 0  # flights entering at their stack's level, above their entry altitude

    def rows(self) -> dict[str, dict]:
        """callsign -> what ``flights.csv`` carries of the plan (SI)."""
        out = {}
        for k, cs in enumerate(self.callsign):
            out[cs] = {"sequence": k + 1, "eta_s": float(self.eta_s[k]), "slot_s": float(self.slot_s[k]),
                       "delay_s": float(self.delay_s[k]), "delay_speed_s": float(self.speed_s[k]),
                       "delay_path_s": float(self.path_s[k]), "delay_hold_s": float(self.hold_s[k]),
                       "hold_laps": int(self.hold_laps[k])}
        return out


# ---------------------------------------------------------------- the flights bound for the runway

def bound_for(scn: Scenario, runway: str) -> tuple[list[int], list[int]]:
    """(managed, unmanaged) flight indices: those with an approach to ``runway`` that do not start
    in approach; managed are those with a route (its first fix is the merge point)."""
    managed, unmanaged = [], []
    for i, f in enumerate(scn.flights):
        bound = f.approach_at_route_end == runway or any(c.kind == "approach" and c.runway == runway
                                                         for c in f.commands)
        if not bound or f.phase == "approach":
            continue
        (managed if f.route else unmanaged).append(i)
    return managed, unmanaged


def _cleared_at_route_end(f: Flight, runway: str) -> Flight:
    """The flight as the manager flies it: no timed approach command, cleared as its route ends."""
    return dataclasses.replace(f, commands=tuple(c for c in f.commands if c.kind != "approach"),
                               approach_at_route_end=runway)


# ---------------------------------------------------------------- trials: the model's own estimates

class FinalObserver:
    """A run observer: per flight its landing time, and its distance to go (m) along the runway's
    course while established on that runway's approach, every step; with ``ratio`` also its ground
    speed over its TAS there (a time-based minimum's distance scale, :mod:`viz_sim.separation.wake`)."""

    def __init__(self, sim, runway_index: int, ratio: bool = False):
        su = sim.setup
        self.r = runway_index
        self.axes = runway_axes(su.rwy_lat, su.rwy_lon, su.rwy_course_true)
        n = len(su)
        self.landed = np.full(n, np.nan)
        self.t, self.to_go = [], []
        self.ratio = [] if ratio else None

    def __call__(self, st, monitor=None) -> None:
        new = (st.phase == LANDED) & np.isnan(self.landed)
        self.landed[new] = st.t
        on = (st.phase == APPROACH) & (st.rwy == self.r)
        x, y, z, _vx, _vy, _vz = ground_ecef(st.lat, st.lon, st.track_true, st.gs)
        to_go = along_to_go(x, y, z, np.full(x.shape, self.r), *self.axes)  # (the wake check's measure)
        self.t.append(st.t)
        self.to_go.append(np.where(on, to_go, np.nan))
        if self.ratio is not None:
            tas = np.asarray(st.tas)
            self.ratio.append(np.where(on & (tas > 0.0), np.asarray(st.gs) / np.where(tas > 0.0, tas, 1.0), np.nan))

    def profiles(self):
        """(t (steps,), to_go (steps, flights)) with NaN where a flight is not on this final."""
        return np.asarray(self.t), np.asarray(self.to_go)

    def ratios(self) -> np.ndarray:
        """GS / TAS (steps, flights) on this final (NaN off it); needs ``ratio``."""
        return np.asarray(self.ratio)

    def crossings(self) -> np.ndarray:
        """Per flight the time (s) it crossed the threshold (:func:`crossing_time`; NaN: it did not land)."""
        t, x = self.profiles()
        out = np.full(self.landed.shape, np.nan)
        if t.size < 2:
            return out
        for k in np.flatnonzero(np.isfinite(self.landed)):  # (once per landing, after the run)
            on = np.flatnonzero(np.isfinite(x[:, k]) & (t < self.landed[k]))
            if on.size < 2:
                out[k] = self.landed[k]
                continue
            a, b = on[-2], on[-1]
            out[k] = crossing_time(t[a], x[a, k], t[b], x[b, k], self.landed[k])
        return out


def crossing_time(t_a, x_a, t_b, x_b, t_landed):
    """The threshold crossing between the steps (s): the last distance to go on the final ``x_b``
    (at ``t_b``) over the speed of the last step there (from ``x_a`` at ``t_a``); the landing
    step's time ``t_landed`` where that speed is not positive."""
    v = (np.asarray(x_a) - x_b) / np.maximum(np.asarray(t_b) - t_a, 1e-9)
    return np.where(v > 0, t_b + np.asarray(x_b) / np.where(v > 0, v, 1.0), t_landed)


class Crossings:
    """A run observer of every aircraft's threshold crossing on one runway (:func:`crossing_time`),
    streaming: the last two steps on its final, not the whole profile (a Monte Carlo batch)."""

    def __init__(self, sim, runway_index: int):
        su = sim.setup
        self.r = runway_index
        self.axes = runway_axes(su.rwy_lat, su.rwy_lon, su.rwy_course_true)
        n = len(su)
        self.t_at = np.full((2, n), np.nan)
        self.x_at = np.full((2, n), np.nan)
        self.time = np.full(n, np.nan)

    def __call__(self, st, monitor=None) -> None:
        new = np.flatnonzero((st.phase == LANDED) & np.isnan(self.time))
        if new.size:
            ok = np.isfinite(self.t_at[0, new])
            self.time[new] = np.where(ok, crossing_time(self.t_at[0, new], self.x_at[0, new], self.t_at[1, new],
                                                        self.x_at[1, new], st.t), st.t)
        on = np.flatnonzero((st.phase == APPROACH) & (st.rwy == self.r))
        if on.size:
            x, y, z, _vx, _vy, _vz = ground_ecef(st.lat[on], st.lon[on], st.track_true[on], st.gs[on])
            self.t_at[0, on], self.x_at[0, on] = self.t_at[1, on], self.x_at[1, on]
            self.t_at[1, on] = st.t
            self.x_at[1, on] = along_to_go(x, y, z, np.full(on.size, self.r), *self.axes)


def _trial(scn: Scenario, bada, flights: list[Flight], duration_s: float, *, runway: str,
           separation: bool = False, decl=None, observers=(), ratio: bool = False):
    """Fly ``flights`` alone (no separation check, unless ``separation``: then ``sim.events`` holds
    its events) for ``duration_s``: the simulation, their threshold crossings, final profiles (the
    step times, the distances to go and, with ``ratio``, GS / TAS on the final: else None) and events.
    ``decl``: the declination grid to fly on (None: the trial's own); ``observers``: callables of
    the simulation, each giving one more observer of the run."""
    from viz_sim.sim.build import build
    from viz_sim.sim.loop import run

    trial = dataclasses.replace(scn, flights=tuple(flights), duration_s=duration_s)
    sim = build(trial, bada, decl=decl)
    obs = FinalObserver(sim, list(scn.runways).index(runway), ratio=ratio)
    # (ended once all have landed: the rest of the scenario's time would change nothing)
    res = run(sim, observers=[obs, *(make(sim) for make in observers)], separation=separation, predict=False,
              until=lambda st: bool(np.all(st.phase == LANDED)))
    t, to_go = obs.profiles()
    return sim, obs.crossings(), t, to_go, obs.ratios() if ratio else None, res.events


class JoinHeights:
    """A run observer of each aircraft's altitude (m) as it is first on its approach (NaN: not yet)."""

    def __init__(self):
        self.h = None

    def bind(self, sim) -> JoinHeights:
        self.h = np.full(len(sim.setup), np.nan)
        return self

    def __call__(self, st, monitor=None) -> None:
        new = (st.phase == APPROACH) & np.isnan(self.h)
        self.h[new] = st.h[new]


class HoldExits:
    """A run observer of the time each aircraft left its hold: passed the first ``hold_wps[k]``
    waypoints of its route (0: no hold, out from the start); and of the time it was first on its
    approach (``t_final``, +inf: not yet). :meth:`bind` a simulation first."""

    def __init__(self, hold_wps):
        self.hold_wps = np.asarray(hold_wps, dtype=np.int64)
        self.t_exit = np.where(self.hold_wps > 0, np.inf, -np.inf)
        self.t_final = np.full(self.hold_wps.size, np.inf)
        self.end = None

    def bind(self, sim) -> HoldExits:
        self.end = np.asarray(sim.state.wp_next) + self.hold_wps
        return self

    def __call__(self, st, monitor=None) -> None:
        out = (st.wp_next >= self.end) & np.isposinf(self.t_exit)  # (still holding until now)
        self.t_exit[out] = st.t
        on = (st.phase == APPROACH) & np.isposinf(self.t_final)
        self.t_final[on] = st.t


# ---------------------------------------------------------------- the interval between two landings

#: the reduced radar minimum applies within this distance of the threshold (ICAO Doc 4444 8.7.3.2)
REDUCED_MRS_WITHIN_M = 10.0 * units.NM


def required_interval_s(t, x_lead, x_follow, t_lead, t_follow, sep_m: float, rot_s: float,
                        sep_near_m: float | None = None, ratio_follow=None) -> float:
    """The least time between the leader's and the follower's threshold crossings that keeps the
    follower at least ``sep_m`` behind the leader wherever the leader is on the final, the leader's
    runway occupancy ``rot_s`` its floor (NaN: none); ``sep_near_m`` (None: ``sep_m``) holds instead
    where the follower is within REDUCED_MRS_WITHIN_M of the threshold (the reduced radar minimum).

    ``t``: the trial's step times; ``x_lead``/``x_follow``: their distances to go there (NaN off the
    final); ``t_lead``/``t_follow``: their trial landings. ``ratio_follow`` (None: 1): the follower's
    GS / TAS there, by which the minimum is scaled where the follower is: a time-based minimum, the
    distance minimum's time at the follower's airspeed, as a distance at its ground speed (the wake
    check's definition, :mod:`viz_sim.separation.wake`). Shifted to land ``d`` apart, the follower is
    at x_f(tau - d) when the leader is at x_l(tau) (tau: time to the leader's landing); d is found
    by bisection, the shortfall falling with d (the follower is further back).
    """
    on_l = np.isfinite(x_lead) & (t <= t_lead)
    tau_l, xl = t[on_l] - t_lead, x_lead[on_l]
    on_f = np.isfinite(x_follow)
    tau_f, xf = t[on_f] - t_follow, x_follow[on_f]
    rf = None if ratio_follow is None else np.nan_to_num(np.asarray(ratio_follow)[on_f], nan=1.0)
    floor = 0.0 if not np.isfinite(rot_s) else float(rot_s)
    if tau_l.size == 0 or tau_f.size == 0:
        return max(floor, sep_m / 60.0)

    # (before its final the follower is taken on at its speed of the final's first 10 s, straight on:
    # the leader's entry to the common path binds in the opening case, the follower still outside it)
    k10 = min(int(np.searchsorted(tau_f, tau_f[0] + 10.0)), tau_f.size - 1)
    v_in = (xf[0] - xf[k10]) / (tau_f[k10] - tau_f[0]) if k10 > 0 else 0.0

    def short(d):
        q = tau_l - d  # the follower's own time to landing when the leader is at tau_l
        ok = q <= tau_f[-1]
        if not ok.any():
            return -1.0
        x_f = np.where(q[ok] < tau_f[0], xf[0] + v_in * (tau_f[0] - q[ok]), np.interp(q[ok], tau_f, xf))
        need = sep_m if sep_near_m is None else np.where(x_f <= REDUCED_MRS_WITHIN_M, sep_near_m, sep_m)
        if rf is not None:  # (before its final: the ratio of its final's first step)
            need = need * np.interp(q[ok], tau_f, rf)
        return float(np.max(need - (x_f - xl[ok])))

    lo, hi = 0.0, 60.0
    while short(hi) > 0.0 and hi < 3600.0:
        lo, hi = hi, 2.0 * hi
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        if short(mid) > 0.0:
            lo = mid
        else:
            hi = mid
    return max(hi, floor)


def sequence(eta, required) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(landing order, slots, required intervals, both in that order): first come first served by
    ETA, ``required(a, b)`` the interval behind a of b (flight indices); slot = max(ETA, previous
    slot + T); the first's interval NaN."""
    eta = np.asarray(eta, dtype=float)
    order = np.argsort(eta, kind="stable")
    slots = np.empty(order.size)
    req = np.full(order.size, np.nan)
    for k, i in enumerate(order):  # (a scan: each slot is set by the one before)
        if k == 0:
            slots[k] = eta[i]
            continue
        req[k] = required(order[k - 1], i)
        slots[k] = max(eta[i], slots[k - 1] + req[k])
    return order, slots, req


# ---------------------------------------------------------------- the delay's geometry

def dogleg_extra_m(leg_m, offset_m):
    """The path a dog-leg adds (m): 2 sqrt((L/4)^2 + x^2) - L/2 (module docstring, item 2)."""
    return 2.0 * np.hypot(0.25 * np.asarray(leg_m), offset_m) - 0.5 * np.asarray(leg_m)


def dogleg_offset_m(leg_m: float, extra_m: float) -> float:
    """The offset x that adds ``extra_m``: the inverse of :func:`dogleg_extra_m`."""
    half = 0.5 * (extra_m + 0.5 * leg_m)
    return math.sqrt(max(half * half - (0.25 * leg_m) ** 2, 0.0))


#: the dog-leg's corners: (fraction of |P M| along the line, offset in units of x); the last one is
#: back on the line, so the flight meets M on its own inbound course
DOGLEG_CORNERS = ((0.25, 1.0), (0.5, 1.0), (0.75, 0.0))


def _dogleg_waypoints(p, m, side: float, offset_m: float, line: int) -> list[Waypoint]:
    """S1, S2, R of the dog-leg from p to m ((lat_deg, lon_deg) each), ``side`` +1 right of p -> m."""
    out = []
    az, _b, d = WGS84.inv(p[1], p[0], m[1], m[0])
    for frac, off in DOGLEG_CORNERS:
        lon, lat, az_back = WGS84.fwd(p[1], p[0], az, frac * d)  # (pyproj gives the back azimuth)
        if off:
            lon, lat, _c = WGS84.fwd(lon, lat, az_back + 180.0 + side * 90.0, off * offset_m)
        out.append(Waypoint(float(lat), float(lon), None, None, None, line))
    return out


def _dogleg_side(p, m, threshold) -> float:
    """+1 (right of p -> m) or -1: the side whose dog-leg lies nearer the threshold (inside the
    entries: the other entries' holds lie outside them)."""
    dist = []
    for side in (1.0, -1.0):
        s1 = _dogleg_waypoints(p, m, side, 1000.0, 0)[0]
        dist.append(WGS84.inv(threshold[1], threshold[0], s1.lon_deg, s1.lat_deg)[2])
    return 1.0 if dist[0] <= dist[1] else -1.0


def _hold_waypoints(p, inbound_deg: float, radius_m: float, side_m: float, laps: int, line: int,
                    turn: float = 1.0) -> list[Waypoint]:
    """``laps`` racetracks at p on the inbound course, as fly-by corners: p + 2R to the side of
    ``turn`` (+1 right: a right-hand hold, -1 left), then back ``side_m`` along the outbound side,
    across, and in to p."""
    out = []
    lon1, lat1, _ = WGS84.fwd(p[1], p[0], inbound_deg + turn * 90.0, 2.0 * radius_m)
    lon2, lat2, _ = WGS84.fwd(lon1, lat1, inbound_deg + 180.0, side_m)
    lon3, lat3, _ = WGS84.fwd(p[1], p[0], inbound_deg + 180.0, side_m)
    for _ in range(laps):
        for lat, lon in ((lat1, lon1), (lat2, lon2), (lat3, lon3), (p[0], p[1])):
            out.append(Waypoint(float(lat), float(lon), None, None, None, line))
    return out


@dataclass
class _Flyable:
    """What the planning knows of one managed flight from the first trial (SI)."""

    flight: Flight
    route_time_s: float  # s: the speed cut's delay is route_time_s (ias / v_cut - 1), calibrated
    ias_ms: float  # its IAS at spawn
    v_min_ms: float  # the least IAS the cut goes to
    tas_ms: float  # at spawn
    radius_m: float  # turn radius at spawn (its nominal bank)
    leg_m: float  # |P M|
    side: float
    path_eff: float = 1.0  # the flown delay of the whole dog-leg over its straight-line estimate
    # the hold as flown at the cut speed (calibrated; these defaults are the spawn-speed estimate):
    hold_entry_s: float = 0.0  # the first lap's excess (the turn into the pattern)
    hold_lap_s: float = 0.0  # a lap with no straight legs (0: 2 pi R at the spawn TAS)
    hold_v_ms: float = 0.0  # the speed along the legs (0: the spawn TAS)
    stack: tuple | None = None  # its level in its fix's stack over time (None: the entry altitude); stack_schedule
    route_m: float = 0.0  # its path from the entry point through its route to the route's end (m)
    descent: tuple | None = None  # BADA's descent to its cleared altitude (_descent_rates: CAS, h, path)
    join_bias_m: float = 0.0  # its flown join height less the one _join_height predicts (m)
    base_vv: Command | None = None  # the descent rate its estimate flew with (None: BADA's)


def _split(d: float, fl: _Flyable, spec: ArrivalsSpec) -> dict:
    """The delay d (s) split into speed, dog-leg and hold (the order in the module docstring). The
    laps' straight legs are stretched or shrunk (0 .. ``hold_leg_min``) so that whole laps take
    what speed and the whole dog-leg cannot; where the laps with no legs take more than that (one
    lap's two half turns are longer than two legs), the dog-leg, then the speed, give back the
    difference: the split is continuous in d while they can."""
    speed_max = fl.route_time_s * max(fl.ias_ms / fl.v_min_ms - 1.0, 0.0)
    path_max = fl.path_eff * _path_max_s(fl, spec)
    d = max(d, 0.0)
    none = _no_delay()
    if d <= speed_max:
        return {**none, "speed": d}
    if d <= speed_max + path_max or not spec.hold:
        path = min(d - speed_max, path_max)
        return {**none, "speed": speed_max, "path": path, "unabsorbed": d - speed_max - path}
    lap0, v = _hold_lap0_s(fl), _hold_v_ms(fl)
    lap_max = lap0 + 2.0 * spec.hold_leg_min * 60.0
    excess = d - speed_max - path_max - fl.hold_entry_s
    laps = max(int(math.ceil(excess / lap_max)), 1)
    lap = excess / laps
    speed, path = speed_max, path_max
    if lap < lap0:  # (a lap shorter than a full turn cannot be flown: the speed and dog-leg give back the rest)
        lap = lap0
        rest = d - fl.hold_entry_s - laps * lap0
        speed = min(max(rest, 0.0), speed_max)
        path = min(max(rest - speed, 0.0), path_max)
    leg = max(0.5 * (lap - lap0) * v, 0.0)
    return {**none, "speed": speed, "path": path, "laps": laps, "hold": fl.hold_entry_s + laps * lap,
            "hold_leg_m": leg}


def _hold_lap0_s(fl: _Flyable) -> float:
    """A lap with no straight legs (s): calibrated, else two half turns at the spawn TAS."""
    return fl.hold_lap_s if fl.hold_lap_s > 0.0 else 2.0 * math.pi * fl.radius_m / max(fl.tas_ms, 1.0)


def _hold_v_ms(fl: _Flyable) -> float:
    return fl.hold_v_ms if fl.hold_v_ms > 0.0 else max(fl.tas_ms, 1.0)


def _path_max_s(fl: _Flyable, spec: ArrivalsSpec) -> float:
    """The whole dog-leg's added path over the spawn TAS (s), before calibration."""
    return float(dogleg_extra_m(fl.leg_m, units.nm_to_m(spec.offset_max_nm))) / max(fl.tas_ms, 1.0)


def _planned_flight(fl: _Flyable, part: dict, spec: ArrivalsSpec, descent_rate: bool = True
                    ) -> tuple[Flight, float, float]:
    """The flight flying its delay plan: (flight, IAS cut (NaN: none), dog-leg offset m);
    ``descent_rate``: with its descent rate where it would join high (:func:`_descent_rate`)."""
    f = fl.flight
    p = (f.lat_deg, f.lon_deg)
    m = (f.route[0].lat_deg, f.route[0].lon_deg)
    extra: list[Waypoint] = []
    if part["laps"]:
        inbound = WGS84.inv(p[1], p[0], m[1], m[0])[0]
        # (the corners' fly-by turns take 2 R of each long side: the sides are the leg and 2 R)
        # (on the side away from the dog-leg: the dog-leg's legs pass clear of the laps, and the
        # flight leaving the hold onto its dog-leg does not cut through the holders behind it)
        extra += _hold_waypoints(p, inbound, fl.radius_m, part["hold_leg_m"] + 2.0 * fl.radius_m, part["laps"],
                                 f.line, turn=-fl.side)
    offset = dogleg_offset_m(fl.leg_m, part["path"] / fl.path_eff * fl.tas_ms) if part["path"] > 0.0 else 0.0
    if offset > 1.0:
        q = extra[-1] if extra else None
        extra += _dogleg_waypoints(p if q is None else (q.lat_deg, q.lon_deg), m, fl.side, offset, f.line)
    # (its estimate's descent rate, if any, is not the plan's: a holder descends past X at BADA's,
    # and a plan's own is set for its speed and path below)
    commands = tuple(c for c in f.commands if c is not fl.base_vv)
    ias = math.nan
    route = f.route
    n_hold = 4 * part["laps"]  # (the hold's waypoints come first)
    if part["speed"] > MIN_DELAY_S:
        # t_route (v / v_cut - 1) = the speed part: the cut IAS
        ias = max(fl.ias_ms / (1.0 + part["speed"] / fl.route_time_s), fl.v_min_ms)
        commands = tuple(sorted((*commands, Command(f.spawn_s, "ias", ias_ms=ias, line=f.line)),
                                key=lambda c: c.t_s))
        route = tuple(dataclasses.replace(w, ias_ms=min(w.ias_ms, ias)) if w.ias_ms is not None else w
                      for w in route)
    legs = [*extra, *route]
    cleared, alt0 = f.cleared_alt_m, f.alt_m
    if descent_rate and not n_hold:
        commands = _descent_rate(fl, f, offset, ias, commands)
    if n_hold:
        # (it leaves the hold level and descends past X, clear of every lap flown behind the fix)
        legs.insert(n_hold, _exit_point(p, legs[n_hold], f.line))
    if n_hold and n_hold + 1 < len(legs) and f.cleared_alt_m is not None:
        # (it holds level, at its entry altitude or its stack's levels, and is cleared down past X)
        cleared = f.alt_m
        if fl.stack is not None:
            # (the stack's level at the entry, then its step-downs as timed clearances, up to the
            # hold's planned end; a stack higher than the flight's entry altitude has it enter at
            # its level: area control keeps it there, above the holders)
            cleared = stack_level_m(fl.stack, f.spawn_s)
            alt0 = max(f.alt_m, cleared)
            lap = _hold_lap0_s(fl) + 2.0 * part["hold_leg_m"] / _hold_v_ms(fl)
            end = f.spawn_s + max(fl.hold_entry_s, 0.0) + part["laps"] * lap - STACK_LAST_S
            steps = [Command(float(t), "alt", alt_m=float(h), line=f.line)
                     for t, h in zip(*fl.stack, strict=True) if f.spawn_s < t < end]
            if steps:
                commands = tuple(sorted((*commands, *steps), key=lambda c: c.t_s))
        if legs[n_hold + 1].alt_m is None:
            legs[n_hold + 1] = dataclasses.replace(legs[n_hold + 1], alt_m=f.cleared_alt_m)
    return dataclasses.replace(f, route=tuple(legs), commands=commands, cleared_alt_m=cleared, alt_m=alt0), ias, offset


#: BADA's descent is integrated over this many altitudes, at this many CAS, to tell where it
#: reaches the cleared altitude
DESCENT_LEVELS, DESCENT_SPEEDS = 9, 5


def _descent_rates(sim, flights: list[Flight], v_min) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Where BADA's descent (Eq. 2-5, calm ISA, at a held CAS) takes each flight from its entry
    altitude down to its cleared altitude: (CAS (n, S), altitudes (n, L) from the entry down, the
    path flown to each (n, S, L), m: the integral of TAS / -Vv over altitude), at S CAS from its
    minimum clean speed to its entry IAS."""
    su = sim.setup
    h0 = np.array([f.alt_m for f in flights])
    h1 = np.array([min(f.alt_m, f.alt_m if f.cleared_alt_m is None else f.cleared_alt_m) for f in flights])
    lo, hi = np.minimum(v_min, sim.state.ias), np.maximum(v_min, sim.state.ias)
    cas = np.linspace(lo, hi, DESCENT_SPEEDS, axis=1)
    h = np.linspace(h0, h1, DESCENT_LEVELS, axis=1)
    along = np.zeros((len(flights), DESCENT_SPEEDS, DESCENT_LEVELS))
    for j in range(DESCENT_SPEEDS):
        per_m = np.empty_like(h)  # path per metre of descent (m/m): TAS / -Vv
        for k in range(DESCENT_LEVELS):
            v = vertical(su.coef, sim.config.glob, DESCENT, h[:, k], cas[:, j], False, su.mass)
            per_m[:, k] = v.tas / np.maximum(-v.vv, 0.1)
        dh = -np.diff(h, axis=1)
        along[:, j, 1:] = np.cumsum(0.5 * (per_m[:, 1:] + per_m[:, :-1]) * dh, axis=1)
    return cas, h, along


def _route_m(f: Flight) -> float:
    """The path from the flight's entry point through its route to the route's end (m)."""
    return float(WGS84.line_length([f.lon_deg, *(w.lon_deg for w in f.route)],
                                   [f.lat_deg, *(w.lat_deg for w in f.route)]))


def _join_height(descent: tuple, cas: float, path_m: float) -> float:
    """The altitude (m) BADA's descent at ``cas`` (one flight's :func:`_descent_rates`) is at
    ``path_m`` along (its cleared altitude, the table's last, once it has reached it)."""
    cas_grid, h, along_h = descent
    # (the descent's path to each altitude at this CAS, between the grid's two nearest speeds)
    j = int(np.clip(np.searchsorted(cas_grid, cas) - 1, 0, len(cas_grid) - 2))
    w = float(np.clip((cas - cas_grid[j]) / max(cas_grid[j + 1] - cas_grid[j], 1e-9), 0.0, 1.0))
    return float(np.interp(path_m, (1.0 - w) * along_h[j] + w * along_h[j + 1], h))


def _rate_command(f: Flight, cas: float, path_m: float) -> Command:
    """The Vv command from its entry (the vertical-turning code, Eq. 11-12) that takes the flight
    down to its cleared altitude LEVEL_BEFORE_END_M before ``path_m``, at most DESCENT_VV_MAX_MS."""
    tas = float(cas_to_tas(cas, 0.5 * (f.alt_m + f.cleared_alt_m)))
    need = (f.alt_m - f.cleared_alt_m) * tas / max(path_m - LEVEL_BEFORE_END_M, 0.5 * path_m)
    return Command(f.spawn_s, "vv", vv_ms=-min(need, DESCENT_VV_MAX_MS), line=f.line)


def _with(commands: tuple, c: Command) -> tuple:
    return tuple(sorted((*commands, c), key=lambda k: k.t_s))


def _descent_rate(fl: _Flyable, f: Flight, offset_m: float, ias_ms: float, commands: tuple) -> tuple:
    """``commands`` and, where BADA's idle descent at the plan's
    speed would leave the flight more than HIGH_JOIN_M above its cleared altitude at its route's
    end (the slower the speed, the shallower the descent; predicted by :func:`_join_height` less
    the bias its estimate flew with), the rate that reaches that altitude before it
    (:func:`_rate_command`): the controller's "descend at ... ft/min", so that a flight slowed to
    absorb its delay does not join the glide path high."""
    if f.cleared_alt_m is None or f.alt_m <= f.cleared_alt_m or fl.descent is None:
        return commands
    cas = fl.ias_ms if math.isnan(ias_ms) else ias_ms
    path = fl.route_m + float(dogleg_extra_m(fl.leg_m, offset_m))
    if _join_height(fl.descent, cas, path) + fl.join_bias_m - f.cleared_alt_m <= HIGH_JOIN_M:
        return commands
    return _with(commands, _rate_command(f, cas, path))


#: a flight leaving its hold stays level this far past the fix (or half way to its next waypoint),
#: clear of the laps flown behind it, before it descends (m)
HOLD_EXIT_M = 6.0 * units.NM


def _exit_point(p, nxt: Waypoint, line: int) -> Waypoint:
    """X: the point HOLD_EXIT_M (at most half way) from the hold's fix ``p`` toward ``nxt``."""
    az, _b, d = WGS84.inv(p[1], p[0], nxt.lon_deg, nxt.lat_deg)
    lon, lat, _c = WGS84.fwd(p[1], p[0], az, min(HOLD_EXIT_M, 0.5 * d))
    return Waypoint(float(lat), float(lon), None, None, None, line)


def hold_waypoints(laps: int) -> int:
    """How many route waypoints a plan of ``laps`` puts before its dog-leg and route: the laps' four
    corners each and the exit point X."""
    return 4 * laps + (1 if laps else 0)


#: the stacks' levels: from this (ft; Heathrow's stacks start at 7,000 ft, or a lower entry's
#: altitude) up in 1,000 ft steps; the time (s) a level is kept free after its holder has left the
#: hold (it flies level to X, HOLD_EXIT_M on, before it descends), before the one above steps down
#: into it; and the time (s) each further holder above waits behind the one below it (a 1,000 ft
#: step at a holding speed's idle descent takes 45-140 s, median 60 s, in saturated.yaml's stacks:
#: the one below is mostly at its new level before the one above leaves its own)
STACK_BOTTOM_FT, STACK_STEP_FT, STACK_MARGIN_S, STACK_STAGGER_S = 7000.0, 1000.0, 240.0, 75.0


def stack_schedule(fix, t_in, t_out, entry_m, holding):
    """Stepping stacks, as London's are flown: a flight enters its fix's stack above the holders
    that leave before it, the bottom one leaves, and those above step down a level each, the lowest
    first. Flight k's level at time t (m) is the stack's bottom (STACK_BOTTOM_FT, or the lowest
    holder's entry altitude there if lower) plus STACK_STEP_FT for every holder j at its fix that
    leaves before it (``t_out``, ties by index) and is there at t: ``t_in_j <= t < t_out_j +
    STACK_MARGIN_S + STACK_STAGGER_S * b``, b the holders between j and k then. So the levels
    never cross (the order they leave in is the order they stack in), each leaves from as low as
    the stack has come down, and a level is stepped into only once the one below has left it.

    Returns, per flight, its levels from each time on (times, levels; the first at ``t_in``), None
    where it does not hold; how many enter above their entry altitude (their stack is higher:
    the plan has them enter at their stack's level, as area control would keep them there); and the
    entries that meet the stack: a flight (holding or not) whose entry level at its fix (its stack
    level where that is higher) is within a step of a holder's level there when it enters."""
    n = len(fix)
    step = STACK_STEP_FT * units.FT
    out: list[tuple[np.ndarray, np.ndarray] | None] = [None] * n
    for k in range(n):
        if not holding[k]:
            continue
        ahead = [j for j in range(n) if j != k and holding[j] and fix[j] == fix[k] and (t_out[j], j) < (t_out[k], k)]
        bottom = min(STACK_BOTTOM_FT * units.FT, min(entry_m[j] for j in range(n) if holding[j] and fix[j] == fix[k]))
        until = {j: t_out[j] + STACK_MARGIN_S + STACK_STAGGER_S * sum(
            1 for i in ahead if (t_out[j], j) < (t_out[i], i) and t_in[i] <= t_out[j]) for j in ahead}
        times = sorted({t_in[k], *(t_in[j] for j in ahead if t_in[k] < t_in[j] < t_out[k]),
                        *(u for u in until.values() if t_in[k] < u < t_out[k])})
        t = np.array(times, dtype=float)
        below = np.array([sum(1 for j in ahead if t_in[j] <= tt < until[j]) for tt in t])
        out[k] = (t, bottom + step * below)
    met = raised = 0
    for j in range(n):
        enter = entry_m[j]
        if out[j] is not None and stack_level_m(out[j], t_in[j]) > enter + 1.0:
            enter = stack_level_m(out[j], t_in[j])
            raised += 1
        others = [k for k in range(n) if k != j and out[k] is not None and fix[k] == fix[j]
                  and out[k][0][0] <= t_in[j] < t_out[k]]
        met += any(abs(stack_level_m(out[k], t_in[j]) - enter) < step - 1.0 for k in others)
    return out, raised, met


def held_unstacked_in_loss(a, b, t_los, fix, t_in, t_out, holding, stacked) -> bool:
    """Whether one of the losses of separation (flights ``a[i]`` and ``b[i]`` closest at
    ``t_los[i]``) is between a holder without a level in its fix's stack (``stacked[k]`` False),
    during its hold or its level flight out of it (``t_in[k] <= t <= t_out[k] + STACK_MARGIN_S``),
    and another flight at that fix: a repair's delay made it a holder after the stacks were set, and
    it holds at its entry altitude inside the stack."""
    for p, q, t in zip(a, b, t_los, strict=True):
        for k, o in ((p, q), (q, p)):
            if holding[k] and not stacked[k] and t_in[k] <= t <= t_out[k] + STACK_MARGIN_S and fix[o] == fix[k]:
                return True
    return False


def stack_level_m(stack, t: float) -> float:
    """The level (m) a :func:`stack_schedule` entry gives at time t (its first before its first time)."""
    times, levels = stack
    return float(levels[max(int(np.searchsorted(times, t, side="right")) - 1, 0)])


#: a stack's step-down is commanded only this long (s) before the hold's planned end, at the latest
#: (a later one would undo the descent clearance it gets past X)
STACK_LAST_S = 30.0
#: the stacks are set at most this many times per plan (the first plans' exits, then again when a
#: repair has made a holder without a level of a flight that loses separation in its hold)
STACK_ROUNDS = 3


def _calibrate(trial, spec, fly, eta) -> None:
    """The speed cut's, the dog-leg's and the hold's delays as flown, not as estimated: every flight
    flown (together, in one trial) at its minimum clean speed; on its whole dog-leg; and at that
    speed holding one lap with no legs, two such laps, and one lap with legs of HOLD_CAL_LEG_M.
    ``route_time_s``, ``path_eff`` and the hold's entry, lap and leg speed set from what they took
    (the descent meets the slower speed at other heights, the turns cut the dog-leg's corners, the
    hold is flown at the cut speed)."""
    none = _no_delay()
    cases = [{**none, "speed": 1e6}, {**none, "path": 0.0}]
    if spec.hold:
        cases += [{**none, "speed": 1e6, "laps": 1}, {**none, "speed": 1e6, "laps": 2},
                  {**none, "speed": 1e6, "laps": 1, "hold_leg_m": HOLD_CAL_LEG_M}]
    flights = []
    for fl in fly:
        for j, c in enumerate(cases):
            c = {**c, "path": _path_max_s(fl, spec)} if j == 1 else c
            # (at BADA's descent: the cut's and dog-leg's delays as a holder, which is given no
            # descent rate, flies them; a non-holder's ladder meets its slot with its rate)
            f = _planned_flight(fl, c, spec, descent_rate=False)[0]
            flights.append(dataclasses.replace(f, callsign=f"{f.callsign}#{j}"))
    end = float(np.max(eta)) + 2 * TRIAL_FIRST_S
    got = trial(flights, end)[1].reshape(len(fly), len(cases)) - eta[:, None]
    for fl, g in zip(fly, got, strict=True):
        gain = fl.ias_ms / fl.v_min_ms - 1.0
        slow_ok = np.isfinite(g[0]) and g[0] > 1.0 and gain > 0
        if slow_ok:
            fl.route_time_s = float(g[0]) / gain
        else:  # (no slower speed to fly)
            fl.v_min_ms = fl.ias_ms
        est = _path_max_s(fl, spec)
        fl.path_eff = float(g[1]) / est if np.isfinite(g[1]) and g[1] > 1.0 and est > 1.0 else 1.0
        if spec.hold and np.all(np.isfinite(g[2:])) and g[3] > g[2] > 0.0 and g[4] > g[2]:
            speed = float(g[0]) if slow_ok else 0.0
            fl.hold_lap_s = float(g[3] - g[2])
            fl.hold_entry_s = float(g[2]) - speed - fl.hold_lap_s
            fl.hold_v_ms = 2.0 * HOLD_CAL_LEG_M / float(g[4] - g[2])


#: the refinement rounds' candidate delays around each flight's current estimate (s): (first, last,
#: step) of the rounds that interpolate (the first, the middle ones, the last of them), then the
#: choosing round's (one-sided: a choice is never early, and the chain of slots drifts only later)
LADDER_COARSE, LADDER_MIDDLE, LADDER_FINE = (-120.0, 360.0, 30.0), (-30.0, 30.0, 4.0), (-8.0, 8.0, 1.0)
LADDER_CHOOSE = (-2.0, 60.0, 1.0)
#: the choosing round aims this much behind each slot (s): a landing flown again in the run, among
#: the other flights, is the candidate's to a fraction of a second
AIM_LATE_S = 0.5
#: choosing rounds at most (another while a flight found no candidate late enough, or landed more
#: than a rung after its slot)
CHOOSE_ROUNDS = 5
#: a choice's slot and its own flown interval settled in at most this many candidate changes
CHOOSE_INTERVAL_ITERATIONS = 3


def _no_delay() -> dict:
    return {"speed": 0.0, "path": 0.0, "laps": 0, "hold": 0.0, "hold_leg_m": 0.0, "unabsorbed": 0.0}


def _fly_ladder(trial, spec, fly, demand, duration_s):
    """Every flight's plans for the candidate delays ``demand`` (n, K) flown together in one trial
    (independent: no separation check): their landings (n, K), NaN where one did not land, the
    trial's step times and the final's distance to go and GS / TAS (steps, n, K; None: not flown
    with ``ratio``)."""
    n, k_cand = demand.shape
    flights = []
    for k, fl in enumerate(fly):
        for j in range(k_cand):
            d = float(demand[k, j])
            f = _planned_flight(fl, _split(d, fl, spec), spec)[0] if d > MIN_DELAY_S else fl.flight
            flights.append(dataclasses.replace(f, callsign=f"{f.callsign}#{j}"))
    _sim, landed, t, x, r, _e = trial(flights, duration_s)
    return (landed.reshape(n, k_cand), t, x.reshape(t.size, n, k_cand),
            None if r is None else r.reshape(t.size, n, k_cand))


def _demand_for(target: float, demand: np.ndarray, landed: np.ndarray) -> float:
    """The delay whose plan lands at ``target``, on the flown ladder (demand, landing) taken piecewise
    linear: the first crossing of the target (the least delay); beyond the ladder's ends, slope 1."""
    ok = np.isfinite(landed)
    d, got = demand[ok], landed[ok]
    if d.size == 0:
        return float(demand[0])
    if target <= got[0]:
        return float(d[0] + target - got[0])
    for j in range(d.size - 1):
        if got[j] < target <= got[j + 1]:
            return float(d[j] + (target - got[j]) * (d[j + 1] - d[j]) / (got[j + 1] - got[j]))
    return float(d[-1] + target - got[-1])


def _ladder(centre: np.ndarray, window) -> np.ndarray:
    """Candidate delays (n, K): ``centre`` plus the window's offsets, none below 0."""
    lo, hi, step = window
    return np.maximum(centre[:, None] + np.arange(lo, hi + 0.5 * step, step)[None, :], 0.0)


def _plan_slots(trial, spec, fly, eta, order, required, progress, flown_interval=None) -> dict:
    """The landing slots and each flight's delay plan, on flown ladders of candidate plans:

    in landing order, ``slot_k = max(ETA_k, landing_{k-1} + T_k)`` (``required[k]``: T_k behind the
    one before, NaN for the first); each round flies every flight's candidates (:func:`_fly_ladder`)
    and moves its delay to the one whose flown landing is its slot (:func:`_demand_for`, the chain
    taken on the slots); the last round chooses, per flight in order, the least candidate that lands
    no earlier than its slot, and chains the next slot on that flown landing. A landing as a function
    of the planned delay has jumps (a whole lap, a turn that cuts a corner), which is why it is
    flown, not modelled. ``flown_interval(a, b, t, x_a, x_b, landing_a, landing_b, ratio_b)`` (None: not
    used: ``required`` throughout): the interval behind a of b on flown profiles, which replaces
    ``required`` from the first round on (on the candidates nearest the slots, then on the two chosen
    plans). Returns slots, delays, landings and the splits, per
    flight index."""
    n = len(fly)
    slot = np.empty(n)
    centre = np.zeros(n)
    prev = None
    for k in order:  # (the nominal chain: each landing on its slot)
        slot[k] = eta[k] if prev is None else max(eta[k], slot[prev] + required[k])
        centre[k] = slot[k] - eta[k]
        prev = k
    late = centre > MIN_DELAY_S
    p = spec.passes
    rounds = [] if p == 0 else [LADDER_COARSE] if p == 1 else [LADDER_COARSE, *[LADDER_MIDDLE] * (p - 2), LADDER_FINE]
    for r, window in enumerate(rounds):
        if not late.any():
            break
        demand = _ladder(centre, window)
        landed, t, x, rr = _fly_ladder(trial, spec, fly, demand,
                                       float(np.max(slot)) + window[1] + TRIAL_AFTER_SLOT_S)
        prev = None
        worst = 0.0
        near = np.zeros(n, dtype=int)
        for k in order:
            slot[k] = eta[k] if prev is None else max(eta[k], slot[prev] + required[k])
            near[k] = int(np.argmin(np.where(np.isfinite(landed[k]), np.abs(landed[k] - slot[k]), np.inf)))
            if prev is not None and flown_interval is not None:  # (as in the choosing round, below)
                need = flown_interval(prev, k, t, x[:, prev, near[prev]], x[:, k, near[k]], landed[prev, near[prev]],
                                      landed[k, near[k]], None if rr is None else rr[:, k, near[k]])
                slot[k] = max(eta[k], slot[prev] + need)
            if slot[k] - eta[k] > MIN_DELAY_S:
                centre[k] = max(_demand_for(slot[k] + AIM_LATE_S, demand[k], landed[k]), 0.0)
                worst = max(worst, abs(float(landed[k, near[k]] - slot[k])))
            else:
                centre[k] = 0.0
            prev = k
        late = centre > MIN_DELAY_S
        if progress is not None:
            progress(r + 1, worst)
    # the choosing rounds: each plan a flown candidate, the chain on their landings; again, about
    # the choices moved by their misses, while a flight found no candidate late enough
    best = None
    for r in range(CHOOSE_ROUNDS):
        demand = _ladder(centre, LADDER_CHOOSE)
        demand[~late] = 0.0
        landed, t, x, rr = _fly_ladder(trial, spec, fly, demand,
                                       float(np.max(slot)) + LADDER_CHOOSE[1] + TRIAL_AFTER_SLOT_S)
        got = _choose(order, eta, required, demand, landed, t, (x, rr), flown_interval)
        early = got["slot"] + AIM_LATE_S - got["landed"]
        short = float(np.nanmax(np.where(np.isnan(early), np.inf, early)))
        # (a delayed flight landing more than a rung after its slot: its ladder did not reach down to
        # it, the slot having moved earlier on the flown intervals; the time is lost to the chain)
        slow = np.where(got["slot"] - eta > MIN_DELAY_S, np.maximum(-early - LADDER_CHOOSE[2], 0.0), 0.0)
        lost = float(np.nansum(slow))
        if progress is not None:
            progress(len(rounds) + r + 1, float(np.nanmax(np.abs(got["landed"] - got["slot"]))))
        if best is None or (max(short, 0.0), lost) < best[0]:
            best = ((max(short, 0.0), lost), got)
        if short <= 0.0 and lost == 0.0:
            break
        centre = np.maximum(got["demand"] + np.maximum(early, 0.0) - slow, 0.0)
        late = late | (got["slot"] - eta > MIN_DELAY_S)
    got = best[1]
    parts = [_split(d, fl, spec) if d > MIN_DELAY_S else _no_delay() for d, fl in zip(got["demand"], fly, strict=True)]
    return {**got, "parts": parts}


def _choose(order, eta, required, demand, landed, t, prof, flown_interval) -> dict:
    """The choosing round's chain (:func:`_plan_slots`): per flight in landing order, its slot behind
    the one before's flown landing and the least candidate that lands no earlier than it. ``prof``:
    the ladder's distances to go and GS / TAS (steps, n, K)."""
    x, rr = prof
    n = eta.size
    slot = np.empty(n)
    chosen = np.zeros(n)
    got = np.full(n, np.nan)
    pick = np.zeros(n, dtype=int)
    used = np.asarray(required, dtype=float).copy()

    def first_not_early(k, at):
        ok = np.flatnonzero(np.isfinite(landed[k]) & (landed[k] >= at + AIM_LATE_S))
        if ok.size:
            return int(ok[np.argmin(landed[k, ok])])
        return int(np.argmax(np.where(np.isfinite(landed[k]), landed[k], -np.inf)))

    prev = None
    for k in order:
        slot[k] = eta[k] if prev is None else max(eta[k], got[prev] + required[k])
        j = first_not_early(k, slot[k])
        if prev is not None and flown_interval is not None:
            # (a delayed plan meets its final at other heights and speeds than its undelayed estimate:
            # the interval is the two chosen plans' own, on their flown profiles, shorter or longer)
            for it in range(CHOOSE_INTERVAL_ITERATIONS):
                need = flown_interval(prev, k, t, x[:, prev, pick[prev]], x[:, k, j], got[prev], landed[k, j],
                                      None if rr is None else rr[:, k, j])
                used[k] = need
                if got[prev] + need <= slot[k] and (it > 0 or got[prev] + need >= slot[k] - AIM_LATE_S):
                    break
                slot[k] = max(eta[k], got[prev] + need)
                j = first_not_early(k, slot[k])
            else:  # (the last candidate's own interval, where the iterations still moved it)
                need = flown_interval(prev, k, t, x[:, prev, pick[prev]], x[:, k, j], got[prev], landed[k, j],
                                      None if rr is None else rr[:, k, j])
                used[k] = need
                slot[k] = max(slot[k], eta[k], got[prev] + need)
        pick[k], chosen[k], got[k] = j, demand[k, j], landed[k, j]
        prev = k
    return {"slot": slot, "landed": got, "demand": chosen, "required": used}


# ---------------------------------------------------------------- the manager

def manage_arrivals(scn: Scenario, bada, spec: ArrivalsSpec | None = None,
                    progress=None) -> tuple[Scenario, ArrivalPlan]:
    """The scenario with its arrivals to ``spec.runway`` sequenced and their delays planned (the
    module docstring), and the plan."""
    spec = scn.arrivals if spec is None else spec
    if spec is None:
        raise VizSimError("no arrivals block to manage", file=scn.file, field="arrivals")
    rwy = scn.runways[spec.runway]
    table = runway_wake_table(rwy.wake, rwy.wake_table)
    managed, unmanaged = bound_for(scn, spec.runway)
    if not managed:
        raise VizSimError(f"no flight with a route and an approach to {spec.runway} to manage", file=scn.file,
                          line=spec.line, field="arrivals.runway")
    base = [_cleared_at_route_end(scn.flights[i], spec.runway) for i in managed]
    time_based = rwy.spacing == "time"
    # (every trial on the scenario's own declination grid: the run's, and built once, not per trial;
    # GS / TAS on the final kept where the minima are times)
    trial = functools.partial(_trial, scn, bada, runway=spec.runway, decl=declination_grid(scn), ratio=time_based)

    def estimate(flights):
        joins = JoinHeights()
        got = trial(flights, scn.duration_s + TRIAL_FIRST_S, observers=[joins.bind])
        if np.isnan(got[1]).any():
            joins = JoinHeights()
            got = trial(flights, scn.duration_s + TRIAL_EXTRA_S, observers=[joins.bind])
        if np.isnan(got[1]).any():
            k = int(np.flatnonzero(np.isnan(got[1]))[0])
            raise VizSimError(f"flight {flights[k].callsign} does not land on {spec.runway} within "
                              f"{TRIAL_EXTRA_S / 3600:.0f} h of the scenario's end flying its route alone",
                              file=scn.file, line=flights[k].line, field="arrivals.runway")
        return got, joins.h

    (sim, eta, t, x, ratio, _e), h_join = estimate(base)
    # (a flight that joins its final high flying its route alone is given a descent rate, and the
    # estimates flown again; the join heights flown set the bias of BADA's descent as predicted)
    v_min = clean_min_cas(sim.setup.coef, sim.config.glob, sim.setup.mass) + CLEAN_MARGIN_MS
    descent = _descent_rates(sim, base, v_min)
    route_m = [_route_m(f) for f in base]
    bias = np.zeros(len(base))
    base_vv: list[Command | None] = [None] * len(base)
    for k, f in enumerate(base):
        cas = float(sim.state.ias[k])
        bias[k] = h_join[k] - _join_height(tuple(d[k] for d in descent), cas, route_m[k])
        if f.cleared_alt_m is not None and np.isfinite(h_join[k]) and h_join[k] - f.cleared_alt_m > HIGH_JOIN_M:
            base_vv[k] = _rate_command(f, cas, route_m[k])
            base[k] = dataclasses.replace(f, commands=_with(f.commands, base_vv[k]))
    if any(c is not None for c in base_vv):
        (sim, eta, t, x, ratio, _e), _h = estimate(base)
    # wake categories (the build's, per aircraft) and minima, leader x follower, in the scheme's order
    mrs_far = rwy.mrs_m if rwy.mrs_m is not None else units.nm_to_m(radar_minimum_nm())
    mrs_near = units.nm_to_m(radar_minimum_nm(reduced=True)) if rwy.reduced_mrs else mrs_far
    if table is None:
        cats = ["-"] * len(base)
    else:
        names = scheme_categories(rwy.wake)
        cat_idx = np.asarray(sim.wake_cat, dtype=np.intp)[:, SCHEME_COLUMN[rwy.wake]]
        cats = [names[c] for c in cat_idx]
        wake_m = units.nm_to_m(scheme_minimum_nm(table, rwy.wake))
        rot = runway_occupancy_s(table)[table.index(names)]

    sep_of = {}

    def flown_interval(a, b, t, xa, xb, ta, tb, rb):
        wake_ab = 0.0 if table is None else float(wake_m[cat_idx[a], cat_idx[b]])
        floor = math.nan if table is None else float(rot[cat_idx[a]])
        sep_of[b] = max(wake_ab, mrs_far)
        # (time-based: the minimum's calm-air time at the follower's airspeed, as a distance at its
        # ground speed, wherever it is on the final: in a headwind the follower comes closer)
        return required_interval_s(t, xa, xb, ta, tb, max(wake_ab, mrs_far), floor,
                                   sep_near_m=max(wake_ab, mrs_near),
                                   ratio_follow=rb if time_based else None) + spec.buffer_s

    def required(a, b):
        return flown_interval(a, b, t, x[:, a], x[:, b], eta[a], eta[b], None if ratio is None else ratio[:, b])

    # what each flight's delay can be absorbed with
    su = sim.setup
    st0 = sim.state
    thr = (rwy.threshold.lat_deg, rwy.threshold.lon_deg)
    fly = []
    for k, f in enumerate(base):
        p, m = (f.lat_deg, f.lon_deg), (f.route[0].lat_deg, f.route[0].lon_deg)
        bank = float(su.bank_nom[k])
        tas = float(max(st0.tas[k], 50.0))
        # (route_time_s: set by _calibrate from the flown full speed cut)
        fly.append(_Flyable(f, 1.0, float(st0.ias[k]), float(v_min[k]), tas,
                            tas * tas / (9.80665 * math.tan(bank)), float(WGS84.inv(m[1], m[0], p[1], p[0])[2]),
                            _dogleg_side(p, m, thr), route_m=route_m[k], descent=tuple(d[k] for d in descent),
                            join_bias_m=float(bias[k]) if np.isfinite(bias[k]) else 0.0, base_vv=base_vv[k]))
    n = len(base)
    _calibrate(trial, spec, fly, eta)
    extra = np.zeros(n)  # s added behind the leader, per flight, by the repairs below
    cs_of = {f.callsign: k for k, f in enumerate(base)}
    stacked = not spec.hold  # (the stacks' levels: set once, on the first plans' hold exits)
    stack_met = stack_raised = stack_rounds = 0
    t_in = np.array([f.spawn_s for f in base])
    fix = [(round(f.lat_deg, 4), round(f.lon_deg, 4)) for f in base]
    entry = np.array([f.alt_m for f in base])
    repair = 0
    best = None
    tried, hopeless = {}, set()  # pairs moved apart by a repair (the later one and the time), given up on
    while True:
        order, _slots, req = sequence(eta, lambda a, b: required(a, b) + extra[b])
        req_of = np.empty(n)
        req_of[order] = req
        got = _plan_slots(trial, spec, fly, eta, order, req_of, progress,
                          flown_interval=lambda a, b, *prof: flown_interval(a, b, *prof) + extra[b])
        parts, landed = got["parts"], got["landed"]
        planned, ias_cut, offset_m = [], np.full(n, np.nan), np.zeros(n)
        for k in range(n):
            if got["demand"][k] > MIN_DELAY_S:
                f, ias_cut[k], offset_m[k] = _planned_flight(fly[k], parts[k], spec)
            else:
                f = base[k]
            planned.append(f)
        slots, req = got["slot"][order], got["required"][order]
        # the plans flown together: the holds' exits (for the stacks), and a loss of separation
        # between two of them out of their holds and before the final (the final's spacing is the
        # interval's) moves the later one back by the shortfall's time
        exits = HoldExits([4 * p["laps"] for p in parts])
        sim_c, _l, _t, _x, _r, ev = trial(planned, float(slots[-1]) + TRIAL_AFTER_SLOT_S, separation=True,
                                      observers=[exits.bind])
        holding = np.array([p["laps"] > 0 for p in parts])
        t_out = np.where(np.isfinite(exits.t_exit), exits.t_exit, got["slot"])
        los = ev[ev["kind"] == "los"] if ev.size else ev
        # (stacked on the first plans' hold exits; again, up to STACK_ROUNDS times in all, when a
        # repair's delay has made a holder of a flight without a level that then loses separation
        # in its hold with another flight at its fix: new stacks move every level, so not for a new
        # holder that holds clear of the others)
        base_of = [cs_of.get(cs) for cs in sim_c.callsigns]  # (a trial aircraft's flight; None: not managed)
        pairs = [(base_of[int(e["a"])], base_of[int(e["b"])], float(e["t_min_s"])) for e in los
                 if base_of[int(e["a"])] is not None and base_of[int(e["b"])] is not None]
        if not stacked or (stack_rounds < STACK_ROUNDS and spec.hold and pairs and held_unstacked_in_loss(
                *zip(*pairs, strict=True), fix, t_in, t_out, holding, [fl.stack is not None for fl in fly])):
            stacked = True
            stack_rounds += 1
            if holding.any():
                stacks, stack_raised, stack_met = stack_schedule(fix, t_in, t_out, entry, holding)
                for k in range(n):
                    fly[k].stack = stacks[k]
                continue  # (planned again at the stacks' levels)
        # (the round flown with the fewest losses is kept, the earliest of equals: a repair that does
        # not separate a pair (a path that meets the final's traffic whatever the timing) only costs
        # the time it moved the later one back)
        if best is None or los.size < best[0]:
            best = (los.size, dict(order=order, parts=parts, landed=landed, planned=planned,
                                   ias_cut=ias_cut, offset_m=offset_m, slots=slots, req=req))
        if repair == REPAIRS:
            break
        if los.size:
            los = los[(los["t_min_s"] >= exits.t_exit[los["a"]]) & (los["t_min_s"] >= exits.t_exit[los["b"]])]
        if los.size and time_based:
            # (two flights both on the final are as close as the time-based interval puts them: the
            # calm-air time of the distance minimum, by definition; moving the later back would
            # give back what time-based spacing gains in a headwind)
            both = (los["t_min_s"] >= exits.t_final[los["a"]]) & (los["t_min_s"] >= exits.t_final[los["b"]])
            los = los[~both]
        if los.size == 0:
            break
        pos = np.empty(n, dtype=int)
        pos[order] = np.arange(n)
        h_sep = scn.separation.horizontal_m
        changed = False
        for e in los:
            a, b = base_of[int(e["a"])], base_of[int(e["b"])]
            if a is None or b is None:
                continue
            later = a if pos[a] > pos[b] else b
            pair = (min(a, b), max(a, b))
            if pair in hopeless:
                continue
            min_h = float(e["min_h_m"])
            if pair in tried and min_h <= tried[pair][2] + REPAIR_GAIN_M:
                # (moved back and no further apart: a geometry that delay does not separate, such as
                # a path that meets the final's traffic whatever the timing; the time is given back)
                who, added, _h = tried.pop(pair)
                extra[who] -= added
                hopeless.add(pair)
                changed = True
                continue
            add = (h_sep - min_h) / max(fly[later].tas_ms, 1.0) + REPAIR_STEP_S
            extra[later] += add
            tried[pair] = (later, add + (tried[pair][1] if pair in tried else 0.0), min_h)
            changed = True
        if not changed:
            break
        repair += 1
    kept = best[1]
    order, parts, landed, planned = kept["order"], kept["parts"], kept["landed"], kept["planned"]
    ias_cut, offset_m, slots, req = kept["ias_cut"], kept["offset_m"], kept["slots"], kept["req"]
    flights = list(scn.flights)
    for k, i in enumerate(managed):
        flights[i] = planned[k]
    out = dataclasses.replace(scn, flights=tuple(flights))
    pick = np.asarray(order)
    plan = ArrivalPlan(
        runway=spec.runway, callsign=tuple(base[k].callsign for k in pick), category=tuple(cats[k] for k in pick),
        eta_s=eta[pick], slot_s=slots, required_s=req,
        required_m=np.array([sep_of.get(int(k), math.nan) for k in pick]), delay_s=slots - eta[pick],
        speed_s=np.array([parts[k]["speed"] for k in pick]), path_s=np.array([parts[k]["path"] for k in pick]),
        hold_s=np.array([parts[k]["hold"] for k in pick]),
        hold_laps=np.array([parts[k]["laps"] for k in pick], dtype=int), ias_ms=ias_cut[pick],
        offset_m=offset_m[pick], landed_s=np.asarray(landed)[pick],
        unmanaged=tuple(scn.flights[i].callsign for i in unmanaged), stack_met=stack_met, stack_raised=stack_raised)
    return out, plan


__all__ = ["ArrivalPlan", "Crossings", "FinalObserver", "bound_for", "crossing_time", "manage_arrivals",
           "required_interval_s", "sequence"]
