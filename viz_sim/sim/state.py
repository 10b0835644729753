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

from collections import namedtuple
from dataclasses import dataclass, fields, replace
from enum import IntEnum
from typing import NamedTuple

import numpy as np

from viz_sim.performance.codes import APPROACH, CLIMB, CRUISE, DESCENT, LANDED, PHASE_NAMES, Phase
from viz_sim.performance.coefficients import Coefficients, GlobalValues

__all__ = ["APPROACH", "BADA", "CLIMB", "CRUISE", "DESCENT", "HDG", "KINEMATIC", "LANDED", "LOC", "PHASE_NAMES",
           "ROUTE", "VSRC_NAMES", "FleetSetup", "FleetState", "LateralMode", "Phase", "StepConfig",
           "VerticalSource"]


class VerticalSource(IntEnum):
    """Where Vv and av come from: the paper's flip-flop between BADA and the kinematic values."""

    BADA = 0
    KINEMATIC = 1


class LateralMode(IntEnum):
    HDG = 0  # fly the commanded heading
    ROUTE = 1  # fly the route's legs
    LOC = 2  # intercept and follow the final approach course


BADA, KINEMATIC = (int(v) for v in VerticalSource)
VSRC_NAMES = tuple(v.name.lower() for v in VerticalSource)
HDG, ROUTE, LOC = (int(m) for m in LateralMode)


@dataclass(frozen=True)
class StepConfig:
    """Scenario-wide settings the step needs (SI)."""

    dt: float
    glob: GlobalValues
    declination: object  # a DeclinationGrid (has .table() and .declination_rad(lat, lon, h))
    dt_isa: float | np.ndarray = 0.0  # K: one value, or one per aircraft (Monte Carlo replications)
    tas_model: str = "bada"
    bada_vertical: bool = True  # False: ``vertical_model: kinematic``
    wind_n: float = 0.0  # m/s, the wind blows toward north
    wind_e: float = 0.0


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
    rwy_mode: np.ndarray  # int: guidance.APPROACH_GLIDE_PATH or APPROACH_DIRECT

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

    def arrays(self) -> StateArrays:
        """The state's arrays as the step kernel takes them (a NamedTuple, no copy)."""
        return StateArrays(*(getattr(self, k) for k in StateArrays._fields))

    @classmethod
    def from_arrays(cls, t: float, a: StateArrays) -> FleetState:
        return cls(t, *a)

    def empty_like(self) -> StateArrays:
        """Uninitialised arrays of this state's shapes and dtypes, for the step to write."""
        return StateArrays(*(np.empty_like(getattr(self, k)) for k in StateArrays._fields))


#: :class:`FleetState` without the clock, as a NamedTuple of its arrays (numba takes NamedTuples)
StateArrays = namedtuple("StateArrays", [f.name for f in fields(FleetState) if f.name != "t"])


class AircraftTable(NamedTuple):
    """Per-aircraft constants of :class:`FleetSetup` the step reads, plus the step's dT_ISA."""

    mass: np.ndarray
    spawn_t: np.ndarray
    bank_nom: np.ndarray
    bank_nom_low: np.ndarray
    roll_rate: np.ndarray
    av_cmd: np.ndarray
    acc_long: np.ndarray
    dt_isa: np.ndarray  # K


class RouteTable(NamedTuple):
    """The flat waypoint table (rad, m, m/s; NaN: no constraint)."""

    lat: np.ndarray
    lon: np.ndarray
    alt: np.ndarray
    ias: np.ndarray


class RunwayTable(NamedTuple):
    lat: np.ndarray
    lon: np.ndarray
    elev: np.ndarray
    course_true: np.ndarray
    course_mag: np.ndarray
    glide: np.ndarray
    mode: np.ndarray


def _c(a, dtype=float):
    return np.ascontiguousarray(a, dtype=dtype)


def aircraft_table(setup: FleetSetup, dt_isa) -> AircraftTable:
    n = len(setup)
    return AircraftTable(_c(setup.mass), _c(setup.spawn_t), _c(setup.bank_nom), _c(setup.bank_nom_low),
                         _c(setup.roll_rate), _c(setup.av_cmd), _c(setup.acc_long),
                         _c(np.broadcast_to(np.asarray(dt_isa, dtype=float), (n,))))


def route_table(setup: FleetSetup) -> RouteTable:
    return RouteTable(_c(setup.wp_lat), _c(setup.wp_lon), _c(setup.wp_alt), _c(setup.wp_ias))


def runway_table(setup: FleetSetup) -> RunwayTable:
    return RunwayTable(_c(setup.rwy_lat), _c(setup.rwy_lon), _c(setup.rwy_elev), _c(setup.rwy_course_true),
                       _c(setup.rwy_course_mag), _c(setup.rwy_glide), _c(setup.rwy_mode, np.int64))
