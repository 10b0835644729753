"""FleetState: the paper's AIRCRAFT STATE as a struct of numpy arrays over all aircraft.

Axis 0 is flat: every aircraft of every Monte Carlo replication, with ``rep`` giving the
replication (aircraft interact only within their replication). The stepper never loops over it.

Dynamic state (changes every step): position (geodetic lat/lon, pressure altitude), magnetic
heading, IAS (= CAS), bank, Vv, av, flight phase, vertical source, configuration, guidance progress.
Commanded state: bank, heading and Vv commands, cleared altitude, speed target. Static per-aircraft
parameters (type coefficients, mass, roll rate, nominal bank, route, runway) live in
:class:`FleetSetup`, which the step reads but never changes.
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace

import numpy as np

from viz_sim.performance.coefficients import Coefficients

# flight phases (CLIMB/CRUISE/DESCENT share the codes of performance.configuration)
CLIMB, CRUISE, DESCENT, APPROACH, LANDED = 0, 1, 2, 3, 4
PHASE_NAMES = ("climb", "cruise", "descent", "approach", "landed")
# vertical source: the paper's flip-flop between BADA and the kinematic (commanded) values
BADA, KINEMATIC = 0, 1
VSRC_NAMES = ("bada", "kinematic")
# lateral modes
HDG, ROUTE, LOC = 0, 1, 2


@dataclass(frozen=True)
class FleetSetup:
    """Per-aircraft constants, gathered once when the fleet is built."""

    rep: np.ndarray  # int, replication index
    ac_id: np.ndarray  # int, global aircraft id (index into callsigns/types)
    type_idx: np.ndarray  # int, index into the scenario's type list
    coef: Coefficients  # BADA coefficients, one row per aircraft
    mass: np.ndarray  # kg
    spawn_t: np.ndarray  # s
    bank_nom: np.ndarray  # rad, nominal bank (BADA: 30 deg; 15 in take-off and landing)
    bank_nom_low: np.ndarray  # rad, nominal bank in take-off / landing
    roll_rate: np.ndarray  # rad/s
    av_cmd: np.ndarray  # m/s^2, commanded vertical acceleration magnitude (Eq. 11)
    acc_long: np.ndarray  # m/s^2, bounded longitudinal acceleration (GPF acc_long_max)
    # routes: flat waypoint table; the state holds each aircraft's active [wp_next, wp_end)
    wp_lat: np.ndarray
    wp_lon: np.ndarray
    wp_alt: np.ndarray  # m, NaN = no constraint
    wp_ias: np.ndarray  # m/s, NaN = no constraint
    # runways: one row per runway
    rwy_lat: np.ndarray
    rwy_lon: np.ndarray
    rwy_elev: np.ndarray  # m
    rwy_course_mag: np.ndarray  # rad
    rwy_course_true: np.ndarray  # rad
    rwy_glide: np.ndarray  # rad

    def __len__(self) -> int:
        return len(self.rep)


@dataclass(frozen=True)
class FleetState:
    """Dynamic and commanded state, SI units, one element per aircraft; ``t`` is the clock."""

    t: float
    lat: np.ndarray  # rad
    lon: np.ndarray  # rad
    h: np.ndarray  # m, pressure altitude
    hdg_mag: np.ndarray  # rad
    ias: np.ndarray  # m/s (IAS = CAS)
    bank: np.ndarray  # rad
    roll_rate: np.ndarray  # rad/s, the current rate of change of bank
    vv: np.ndarray  # m/s
    av: np.ndarray  # m/s^2
    phase: np.ndarray  # int8, PHASE codes
    vsrc: np.ndarray  # int8, BADA or KINEMATIC
    config: np.ndarray  # int8, BADA configuration code
    spawned: np.ndarray  # bool
    # commanded state
    bank_cmd: np.ndarray
    hdg_cmd: np.ndarray  # rad, magnetic
    vv_cmd: np.ndarray  # m/s
    vv_cmd_set: np.ndarray  # bool: a Vv command (kinematic) is in force
    alt_cmd: np.ndarray  # m, cleared altitude (NaN: none)
    spd_cmd: np.ndarray  # commanded IAS m/s or Mach (NaN: follow the schedule)
    spd_cmd_mach: np.ndarray  # bool
    lat_mode: np.ndarray  # int8: HDG, ROUTE or LOC (approach)
    wp_next: np.ndarray  # int, index into the waypoint table (== wp_end: route finished)
    wp_end: np.ndarray  # int, end of the active leg sequence (a direct-to may shorten it)
    rwy: np.ndarray  # int, runway index for approach (-1: none)
    # derived each step, kept for the sinks
    hdg_true: np.ndarray
    tas: np.ndarray
    gs: np.ndarray
    track_true: np.ndarray

    @property
    def active(self) -> np.ndarray:
        """Flying aircraft: spawned and not landed (the separation check uses these)."""
        return self.spawned & (self.phase != LANDED)

    def replace(self, **changes) -> FleetState:
        return replace(self, **changes)

    def take(self, index) -> FleetState:
        index = np.asarray(index)
        return FleetState(**{
            f.name: (getattr(self, f.name) if f.name == "t" else getattr(self, f.name)[index])
            for f in fields(self)
        })
