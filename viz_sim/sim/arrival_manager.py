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
separation. With ``spacing: time`` (time-based separation) the profiles are those flown in calm
air: the interval is the time the distance minimum takes without wind, whatever the wind.

Absorbing the delay ``slot - ETA``, in this order:

1. **speed**: the IAS over the route is cut, down to the type's minimum clean speed
   (V_min,CR + 10 kt, BADA 3.5-1: slower would take approach flaps), the flight cleared for the
   approach as its route ends (the approach's own speed law then takes over);
2. **path stretching by a dog-leg**: the leg from the entry point P to the merge point M (its
   route's first fix) is flown P -> S1 -> S2 -> M, S1 and S2 a quarter and three quarters of the
   way along it, both x off the line on the side away from the runway threshold (a controller's
   vectors off the direct line and back; on a downwind it is the trombone's extension). The path
   is 2 sqrt((L/4)^2 + x^2) - L/2 longer (L = |P M|); x is at most ``offset_max_nm``;
3. **holding** at the entry point, in whole laps of a racetrack (right turns, 2 turn radii apart,
   straight legs of up to ``hold_leg_min`` minutes, shortened so that the laps take exactly what
   speed and the whole dog-leg cannot), level at the entry altitude, cleared down on leaving it.

A delay plan does not land a flight on its slot exactly (turns cut corners, the descent meets the
slower speed at other heights), so the plan is corrected on the flown result: ``passes`` times, the
managed flights are flown with their plans and each plan's delay moved by its landing's miss.
What is recorded per flight: ETA, slot, the delay and its split by method, and the landing time of
the last pass. The spacing at the threshold is then measured by the run itself.

SI inside (m, s, m/s, rad). The planning is per scenario (not per Monte Carlo replication: a
replication's perturbations fly the nominal plan, as a controller's plan meets the day's errors).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np
from pyproj import Geod

from viz_sim import units
from viz_sim.airport.categories import scheme_categories
from viz_sim.airport.separation import radar_minimum_nm, runway_occupancy_s, runway_wake_table, scheme_minimum_nm
from viz_sim.errors import VizSimError
from viz_sim.performance.configuration import clean_min_cas
from viz_sim.physics.geodesy import ground_ecef
from viz_sim.scenario.schema import ArrivalsSpec, Command, Flight, Scenario, Waypoint
from viz_sim.separation.wake import SCHEME_COLUMN, along_to_go, runway_axes
from viz_sim.sim.state import APPROACH, LANDED

WGS84 = Geod(ellps="WGS84")
#: the speed cut stops this far above the clean configuration's least CAS (configuration.clean_min_cas)
CLEAN_MARGIN_MS = 2.0 * units.KT
#: the first trial flies this much past the scenario's end (then, if a flight has not landed, TRIAL_EXTRA_S);
#: the later ones to the last slot and TRIAL_AFTER_SLOT_S
TRIAL_FIRST_S, TRIAL_EXTRA_S, TRIAL_AFTER_SLOT_S = 1800.0, 3 * 3600.0, 900.0
#: the least delay that is planned at all (s): below it the flight flies its own trajectory
MIN_DELAY_S = 0.5
#: a plan aims this late of its slot and is done within LATE_S of that aim (early would infringe; a
#: landing flown again after a small change moves by a second or two: the step, the turns' geometry)
LATE_S = 2.5
#: rounds of repairs of losses of separation before the final, and the time each adds beyond the shortfall (s)
REPAIRS, REPAIR_STEP_S = 3, 5.0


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
    course while established on that runway's approach, every step."""

    def __init__(self, sim, runway_index: int):
        su = sim.setup
        self.r = runway_index
        self.axes = runway_axes(su.rwy_lat, su.rwy_lon, su.rwy_course_true)
        n = len(su)
        self.landed = np.full(n, np.nan)
        self.t, self.to_go = [], []

    def __call__(self, st, monitor=None) -> None:
        new = (st.phase == LANDED) & np.isnan(self.landed)
        self.landed[new] = st.t
        on = (st.phase == APPROACH) & (st.rwy == self.r)
        x, y, z, _vx, _vy, _vz = ground_ecef(st.lat, st.lon, st.track_true, st.gs)
        to_go = along_to_go(x, y, z, np.full(x.shape, self.r), *self.axes)  # (the wake check's measure)
        self.t.append(st.t)
        self.to_go.append(np.where(on, to_go, np.nan))

    def profiles(self):
        """(t (steps,), to_go (steps, flights)) with NaN where a flight is not on this final."""
        return np.asarray(self.t), np.asarray(self.to_go)

    def crossings(self) -> np.ndarray:
        """Per flight the time (s) it crossed the threshold, between the steps: its last distance to
        go on the final over the speed of its last step there (NaN: it did not land)."""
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
            v = (x[a, k] - x[b, k]) / (t[b] - t[a])
            out[k] = t[b] + x[b, k] / v if v > 0 else self.landed[k]
        return out


def _trial(scn: Scenario, bada, flights: list[Flight], runway: str, duration_s: float, calm: bool = False,
           separation: bool = False):
    """Fly ``flights`` alone (no separation check, unless ``separation``: then ``sim.events`` holds
    its events) for ``duration_s``: the simulation, their threshold crossings and final profiles."""
    from viz_sim.sim.build import build
    from viz_sim.sim.loop import run

    trial = dataclasses.replace(scn, flights=tuple(flights), duration_s=duration_s)
    if calm:
        trial = dataclasses.replace(trial, wind=None, weather=None)
    sim = build(trial, bada)
    obs = FinalObserver(sim, list(scn.runways).index(runway))
    # (ended once all have landed: the rest of the scenario's time would change nothing)
    res = run(sim, observers=[obs], separation=separation, predict=False,
              until=lambda st: bool(np.all(st.phase == LANDED)))
    t, to_go = obs.profiles()
    return sim, obs.crossings(), t, to_go, res.events


# ---------------------------------------------------------------- the interval between two landings

#: the reduced radar minimum applies within this distance of the threshold (ICAO Doc 4444 8.7.3.2)
REDUCED_MRS_WITHIN_M = 10.0 * units.NM


def required_interval_s(t, x_lead, x_follow, t_lead, t_follow, sep_m: float, rot_s: float,
                        sep_near_m: float | None = None) -> float:
    """The least time between the leader's and the follower's threshold crossings that keeps the
    follower at least ``sep_m`` behind the leader wherever the leader is on the final, the leader's
    runway occupancy ``rot_s`` its floor (NaN: none); ``sep_near_m`` (None: ``sep_m``) holds instead
    where the follower is within REDUCED_MRS_WITHIN_M of the threshold (the reduced radar minimum).

    ``t``: the trial's step times; ``x_lead``/``x_follow``: their distances to go there (NaN off the
    final); ``t_lead``/``t_follow``: their trial landings. Shifted to land ``d`` apart, the follower is
    at x_f(tau - d) when the leader is at x_l(tau) (tau: time to the leader's landing); d is found
    by bisection, the shortfall falling with d (the follower is further back).
    """
    on_l = np.isfinite(x_lead) & (t <= t_lead)
    tau_l, xl = t[on_l] - t_lead, x_lead[on_l]
    on_f = np.isfinite(x_follow)
    tau_f, xf = t[on_f] - t_follow, x_follow[on_f]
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


def _dogleg_waypoints(p, m, side: float, offset_m: float, line: int) -> list[Waypoint]:
    """S1, S2 of the dog-leg from p to m ((lat_deg, lon_deg) each), ``side`` +1 right of p -> m."""
    out = []
    for frac in (0.25, 0.75):
        az, _b, d = WGS84.inv(p[1], p[0], m[1], m[0])
        lon, lat, az_on = WGS84.fwd(p[1], p[0], az, frac * d)
        lon, lat, _c = WGS84.fwd(lon, lat, az_on + side * 90.0, offset_m)
        out.append(Waypoint(float(lat), float(lon), None, None, None, line))
    return out


def _dogleg_side(p, m, threshold) -> float:
    """+1 (right of p -> m) or -1: the side whose dog-leg lies further from the threshold."""
    far = []
    for side in (1.0, -1.0):
        s1 = _dogleg_waypoints(p, m, side, 1000.0, 0)[0]
        far.append(WGS84.inv(threshold[1], threshold[0], s1.lon_deg, s1.lat_deg)[2])
    return 1.0 if far[0] >= far[1] else -1.0


def _hold_waypoints(p, inbound_deg: float, radius_m: float, side_m: float, laps: int, line: int) -> list[Waypoint]:
    """``laps`` right-hand racetracks at p on the inbound course, as fly-by corners: p + 2R right,
    then back ``side_m`` along the outbound side, across, and in to p."""
    out = []
    lon1, lat1, _ = WGS84.fwd(p[1], p[0], inbound_deg + 90.0, 2.0 * radius_m)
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


def _split(d: float, fl: _Flyable, spec: ArrivalsSpec) -> dict:
    """The delay d (s) split into speed, dog-leg and hold (the order in the module docstring). The
    laps' straight legs are stretched or shrunk (0 .. ``hold_leg_min``) so that whole laps take
    what speed and the whole dog-leg cannot: the split is continuous in d."""
    speed_max = fl.route_time_s * max(fl.ias_ms / fl.v_min_ms - 1.0, 0.0)
    path_max = fl.path_eff * _path_max_s(fl, spec)
    d = max(d, 0.0)
    none = {"speed": 0.0, "path": 0.0, "laps": 0, "hold": 0.0, "hold_leg_m": 0.0, "unabsorbed": 0.0}
    if d <= speed_max:
        return {**none, "speed": d}
    if d <= speed_max + path_max or not spec.hold:
        path = min(d - speed_max, path_max)
        return {**none, "speed": speed_max, "path": path, "unabsorbed": d - speed_max - path}
    excess = d - speed_max - path_max
    lap_max, lap_min = _lap_s(fl, spec.hold_leg_min * 60.0 * fl.tas_ms), _lap_s(fl, 0.0)
    laps = int(math.ceil(excess / lap_max))
    lap = excess / laps
    speed, path = speed_max, path_max
    if lap < lap_min:  # (one lap shorter than a full turn cannot be flown: the rest takes less)
        lap = lap_min
        rest = d - lap
        speed = min(rest, speed_max)
        path = min(max(rest - speed, 0.0), path_max)
    leg = max(0.5 * (lap * fl.tas_ms - 2.0 * math.pi * fl.radius_m), 0.0)
    return {**none, "speed": speed, "path": path, "laps": laps, "hold": laps * lap, "hold_leg_m": leg}


def _path_max_s(fl: _Flyable, spec: ArrivalsSpec) -> float:
    """The whole dog-leg's added path over the spawn TAS (s), before calibration."""
    return float(dogleg_extra_m(fl.leg_m, units.nm_to_m(spec.offset_max_nm))) / max(fl.tas_ms, 1.0)


def _lap_s(fl: _Flyable, leg_m: float) -> float:
    """A racetrack lap's time at the spawn TAS: two straight legs of ``leg_m``, two half turns."""
    return (2.0 * leg_m + 2.0 * math.pi * fl.radius_m) / max(fl.tas_ms, 1.0)


def _planned_flight(fl: _Flyable, part: dict, spec: ArrivalsSpec) -> tuple[Flight, float, float]:
    """The flight flying its delay plan: (flight, IAS cut (NaN: none), dog-leg offset m)."""
    f = fl.flight
    p = (f.lat_deg, f.lon_deg)
    m = (f.route[0].lat_deg, f.route[0].lon_deg)
    extra: list[Waypoint] = []
    if part["laps"]:
        inbound = WGS84.inv(p[1], p[0], m[1], m[0])[0]
        # (the corners' fly-by turns take 2 R of each long side: the sides are the leg and 2 R)
        extra += _hold_waypoints(p, inbound, fl.radius_m, part["hold_leg_m"] + 2.0 * fl.radius_m, part["laps"],
                                 f.line)
    offset = dogleg_offset_m(fl.leg_m, part["path"] / fl.path_eff * fl.tas_ms) if part["path"] > 0.0 else 0.0
    if offset > 1.0:
        q = extra[-1] if extra else None
        extra += _dogleg_waypoints(p if q is None else (q.lat_deg, q.lon_deg), m, fl.side, offset, f.line)
    commands = f.commands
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
    cleared = f.cleared_alt_m
    if n_hold and n_hold < len(legs) and f.cleared_alt_m is not None:
        # (a stack: it holds level at its entry altitude, and is cleared down as it leaves the hold)
        cleared = f.alt_m
        if legs[n_hold].alt_m is None:
            legs[n_hold] = dataclasses.replace(legs[n_hold], alt_m=f.cleared_alt_m)
    return dataclasses.replace(f, route=tuple(legs), commands=commands, cleared_alt_m=cleared), ias, offset


def _calibrate(scn, bada, spec, base, fly, eta) -> None:
    """The speed cut's and the dog-leg's delays as flown, not as estimated: every flight flown once
    at its minimum clean speed, once on its whole dog-leg; ``route_time_s`` and ``path_eff`` set so
    that the split's largest parts are those flown (the descent meets the slower speed at other
    heights, the turns cut the dog-leg's corners)."""
    none = {"speed": 0.0, "path": 0.0, "laps": 0, "hold": 0.0, "hold_leg_m": 0.0, "unabsorbed": 0.0}
    end = float(np.max(eta)) + 2 * TRIAL_FIRST_S
    slow = [_planned_flight(fl, {**none, "speed": 1e6}, spec)[0] for fl in fly]
    got = _trial(scn, bada, slow, spec.runway, end)[1] - eta
    for fl, g in zip(fly, got, strict=True):
        gain = fl.ias_ms / fl.v_min_ms - 1.0
        if np.isfinite(g) and g > 1.0 and gain > 0:
            fl.route_time_s = float(g) / gain
        else:  # (no slower speed to fly)
            fl.v_min_ms = fl.ias_ms
    wide = [_planned_flight(fl, {**none, "path": _path_max_s(fl, spec)}, spec)[0] for fl in fly]
    got = _trial(scn, bada, wide, spec.runway, end)[1] - eta
    for fl, g in zip(fly, got, strict=True):
        est = _path_max_s(fl, spec)
        fl.path_eff = float(g) / est if np.isfinite(g) and g > 1.0 and est > 1.0 else 1.0


def _fly_plans(scn, bada, spec, base, fly, eta, slot_of, order, req, progress):
    """Each flight's plan for its slot, corrected on its flown landing (module docstring): (planned
    flights, splits, IAS cuts, dog-leg offsets, landings of the last pass, slots)."""
    n = len(base)
    slot_of = slot_of.copy()
    demand = slot_of + LATE_S - eta
    landed = eta.copy()
    parts = [None] * n
    planned = list(base)
    ias_cut = np.full(n, np.nan)
    offset_m = np.zeros(n)
    prev = best = None
    late = slot_of - eta > MIN_DELAY_S
    for k_pass in range(max(spec.passes, 1)):
        for k in range(n):
            if late[k]:
                parts[k] = _split(demand[k], fly[k], spec)
                planned[k], ias_cut[k], offset_m[k] = _planned_flight(fly[k], parts[k], spec)
            else:
                parts[k] = {"speed": 0.0, "path": 0.0, "laps": 0, "hold": 0.0, "hold_leg_m": 0.0, "unabsorbed": 0.0}
                planned[k], ias_cut[k], offset_m[k] = base[k], math.nan, 0.0
        if not late.any():
            break
        _s, landed, _t, _x, _e = _trial(scn, bada, planned, spec.runway, float(np.max(slot_of)) + TRIAL_AFTER_SLOT_S)
        miss = slot_of + LATE_S - landed
        worst = float(np.max(np.abs(np.where(np.isnan(miss), 0.0, miss))))
        if progress is not None:
            progress(k_pass + 1, worst)
        if best is None or worst < best[0]:  # (the passes' landings scatter by seconds: the best pass is kept)
            best = (worst, list(planned), list(parts), ias_cut.copy(), offset_m.copy(), landed.copy())
        if worst <= LATE_S:
            break
        # secant steps on each flight's (demand, landing) (a plan's delay is not its demand: turns cut
        # corners, the slower descent); slope 1 first, and kept within [0.5, 2] where it is noisy
        got = landed - eta
        if prev is None:
            step = miss
        else:
            dd, dg = demand - prev[0], got - prev[1]
            slope = np.where(np.abs(dg) > 1.0, dd / np.where(dg == 0.0, 1.0, dg), 1.0)
            step = miss * np.clip(slope, 0.5, 2.0)
        prev = (demand.copy(), got)
        demand = np.where(np.isnan(landed) | ~late, demand, demand + step)
    if best is not None:
        planned, parts, ias_cut, offset_m, landed = best[1:]
    return planned, parts, ias_cut, offset_m, landed, slot_of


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
    sim, eta, t, x, _e = _trial(scn, bada, base, spec.runway, scn.duration_s + TRIAL_FIRST_S)
    if np.isnan(eta).any():
        sim, eta, t, x, _e = _trial(scn, bada, base, spec.runway, scn.duration_s + TRIAL_EXTRA_S)
    if np.isnan(eta).any():
        k = int(np.flatnonzero(np.isnan(eta))[0])
        raise VizSimError(f"flight {base[k].callsign} does not land on {spec.runway} within "
                          f"{TRIAL_EXTRA_S / 3600:.0f} h of the scenario's end flying its route alone",
                          file=scn.file, line=base[k].line, field="arrivals.runway")
    if rwy.spacing == "time" and (scn.wind is not None or scn.weather is not None):
        _sim_c, eta_c, t_p, x_p, _e = _trial(scn, bada, base, spec.runway, float(np.nanmax(eta)) + TRIAL_FIRST_S,
                                         calm=True)
    else:
        eta_c, t_p, x_p = eta, t, x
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

    def required(a, b):
        wake_ab = 0.0 if table is None else float(wake_m[cat_idx[a], cat_idx[b]])
        floor = math.nan if table is None else float(rot[cat_idx[a]])
        sep_of[b] = max(wake_ab, mrs_far)
        return required_interval_s(t_p, x_p[:, a], x_p[:, b], eta_c[a], eta_c[b], max(wake_ab, mrs_far), floor,
                                   sep_near_m=max(wake_ab, mrs_near)) + spec.buffer_s

    # what each flight's delay can be absorbed with
    su = sim.setup
    v_min = clean_min_cas(su.coef, sim.config.glob, su.mass) + CLEAN_MARGIN_MS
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
                            _dogleg_side(p, m, thr)))
    n = len(base)
    _calibrate(scn, bada, spec, base, fly, eta)
    extra = np.zeros(n)  # s added behind the leader, per flight, by the repairs below
    cs_of = {f.callsign: k for k, f in enumerate(base)}
    for repair in range(REPAIRS + 1):
        order, slots, req = sequence(eta, lambda a, b: required(a, b) + extra[b])
        slot_of = np.empty(n)
        slot_of[order] = slots
        planned, parts, ias_cut, offset_m, landed, slot_of = _fly_plans(scn, bada, spec, base, fly, eta, slot_of,
                                                                        order, req, progress)
        slots = slot_of[order]
        if repair == REPAIRS:
            break
        # the plans flown together: a loss of separation between two of them before the final (the
        # final's spacing is the interval's) moves the later one back by the shortfall's time
        sim_c, _l, _t, _x, ev = _trial(scn, bada, planned, spec.runway, float(slots[-1]) + TRIAL_AFTER_SLOT_S,
                                       separation=True)
        los = ev[ev["kind"] == "los"] if ev.size else ev
        if los.size == 0:
            break
        pos = np.empty(n, dtype=int)
        pos[order] = np.arange(n)
        h_sep = scn.separation.horizontal_m
        for e in los:
            a, b = cs_of.get(sim_c.callsigns[int(e["a"])]), cs_of.get(sim_c.callsigns[int(e["b"])])
            if a is None or b is None:
                continue
            later = a if pos[a] > pos[b] else b
            extra[later] += (h_sep - float(e["min_h_m"])) / max(fly[later].tas_ms, 1.0) + REPAIR_STEP_S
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
        unmanaged=tuple(scn.flights[i].callsign for i in unmanaged))
    return out, plan


__all__ = ["ArrivalPlan", "FinalObserver", "bound_for", "manage_arrivals", "required_interval_s", "sequence"]
