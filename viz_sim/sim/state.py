"""FleetState: the paper's AIRCRAFT STATE as a struct of numpy arrays over all aircraft.

Axis 0 is flat: every aircraft of every Monte Carlo replication, with ``rep`` giving the
replication (aircraft interact only within their replication). The stepper never loops over it.

Dynamic state (changes every step): position (geodetic lat/lon, pressure altitude), magnetic
heading, IAS (= CAS), bank, Vv, av, flight phase, vertical source, configuration, guidance progress,
mass and fuel. Commanded state: bank, heading and Vv commands, cleared altitude, speed target. Static per-aircraft
parameters (type coefficients, starting mass, roll rate, nominal bank, route, runway) live in
:class:`FleetSetup`, which the step reads but never changes.
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace
from enum import IntEnum
from functools import cached_property

import numpy as np

from viz_sim.performance.codes import APPROACH, CLIMB, CRUISE, DESCENT, LANDED, PHASE_NAMES, Phase
from viz_sim.performance.coefficients import Coefficients, GlobalValues
from viz_sim.physics.jit import record_view
from viz_sim.physics.lateral import tan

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
    fuel: bool = True  # False: the paper's constant mass (``fuel: false``)
    wind_n: float = 0.0  # m/s, the wind blows toward north
    wind_e: float = 0.0
    #: a WeatherGrid (wind and dT_ISA per aircraft from a file; ``dt_isa`` is then added to the field's)
    weather: object = None


@dataclass(frozen=True)
class FleetSetup:
    """Per-aircraft constants, gathered once when the fleet is built."""

    rep: np.ndarray  # int, replication index
    ac_id: np.ndarray  # int, global aircraft id (index into callsigns/types)
    type_idx: np.ndarray  # int, index into the scenario's type list
    coef: Coefficients  # BADA coefficients, one row per aircraft
    mass: np.ndarray  # kg, at spawn (the state's mass falls from it)
    spawn_t: np.ndarray  # s
    leave_t: np.ndarray  # s: out of the traffic from then on (frozen, as landed); inf: never
    app_rwy: np.ndarray  # runway index it is cleared to when its route ends (-1: none), as float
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
    leg_lat: np.ndarray  # rad, the start of the leg to wp_next: the waypoint passed before it (NaN: none,
    leg_lon: np.ndarray  # rad  direct to wp_next, as after a spawn or a direct-to)
    rwy: np.ndarray  # int, runway index for approach (-1: none)
    # fuel (BADA 3.9): the mass falls by the flow burnt (``fuel: false``: it is kept)
    mass: np.ndarray  # kg
    fuel_flow: np.ndarray  # kg/s, burnt over the step that ended here (at spawn: the first step's)
    fuel_burnt: np.ndarray  # kg since spawn
    # the air of the step that ended here (at spawn: of the first step), at its start position
    wind_n: np.ndarray  # m/s, toward north
    wind_e: np.ndarray  # m/s, toward east
    dt_isa: np.ndarray  # K, the temperature's deviation from the standard atmosphere
    # derived each step, kept for the sinks
    hdg_true: np.ndarray
    tas: np.ndarray
    gs: np.ndarray
    track_true: np.ndarray

    @cached_property  # (a state never changes: replace() makes a new one)
    def active(self) -> np.ndarray:
        """Flying aircraft: spawned and not landed (the separation check uses these)."""
        return self.spawned & (self.phase != LANDED)

    def replace(self, **changes) -> FleetState:
        """A new state with ``changes`` (field arrays). If this state has its records, the new one
        remembers them and the fields changed: its own packing (:meth:`records`) is then a byte copy
        of them and the changed fields written over it (a command changes a few fields of a few
        aircraft: numpy copies a structured array field by field, 16x slower than its bytes)."""
        new = replace(self, **changes)
        rec = self.__dict__.get("_records")
        if rec is not None:
            source = (rec, frozenset(changes))
        else:
            source = self.__dict__.get("_source")
            if source is not None:  # (a chain of replaces: the first one's records, every change since)
                source = (source[0], source[1] | frozenset(changes))
        if source is not None and source[0].shape[0] == len(new.lat):
            object.__setattr__(new, "_source", source)
        return new

    def take(self, index) -> FleetState:
        index = np.asarray(index)
        return FleetState(**{
            f.name: (getattr(self, f.name) if f.name == "t" else getattr(self, f.name)[index])
            for f in fields(self)
        })

    def packed_from(self) -> np.ndarray | None:
        """The records this state's packing (:meth:`records`) starts from: those of the state it was
        made from by :meth:`replace` (a chain of them), its fields not changed since; None if none."""
        source = self.__dict__.get("_source")
        return None if source is None else source[0]

    def records(self) -> np.ndarray:
        """The state as the step kernel takes it: one structured array, a record per aircraft with
        these fields (:data:`STATE_DTYPE`). A state the step returned is its own records (its fields
        are views of them); any other is packed on the first call."""
        rec = self.__dict__.get("_records")
        if rec is not None:
            return rec
        source = self.__dict__.get("_source")
        if source is None or not source[0].flags.c_contiguous:
            rec = records(STATE_DTYPE, len(self.lat), zero=False)
            for k in STATE_DTYPE.names:
                rec[k] = getattr(self, k)
        else:  # (the fields not changed since those records are theirs: a state never changes)
            old, changed = source
            rec = copy_records(old)
            for k in changed & _FIELD_NAMES:
                rec[k] = getattr(self, k)
        # (kept: a state never changes, and the step and the observers that read records then share one
        # packing; its fields stay the arrays they were, not views of it)
        object.__setattr__(self, "_records", rec)
        return rec

    @classmethod
    def from_records(cls, t: float, rec: np.ndarray, packed_from: np.ndarray | None = None,
                     changed: frozenset = frozenset()) -> FleetState:
        """The state whose fields are views of ``rec`` (what the step wrote), each made when first
        read (:meth:`__getattr__`): a step's state is read mostly through its records (the kernel,
        the tallies, the wake check), and 36 views made every step were 25 us of a small fleet's
        step, a tenth of it. ``packed_from``: the records ``rec`` are a copy of, the fields
        ``changed`` since (:meth:`packed_from`, :meth:`holds`; the commands')."""
        state = object.__new__(cls)
        object.__setattr__(state, "t", t)
        object.__setattr__(state, "_records", rec)  # (replace() makes a new state, without it)
        if packed_from is not None:
            object.__setattr__(state, "_source", (packed_from, frozenset(changed)))
        return state

    def holds(self, other: FleetState, names) -> bool:
        """Whether this state's fields ``names`` are ``other``'s, known without reading them: the
        same arrays, or this state made from other's records (:meth:`replace`,
        :meth:`from_records`) with none of them changed since."""
        if self is other:
            return True
        source, rec = self.__dict__.get("_source"), other.__dict__.get("_records")
        if source is not None and rec is not None and source[0] is rec:
            return source[1].isdisjoint(names)
        return all(getattr(self, k) is getattr(other, k) for k in names)

    def __getattr__(self, name: str):
        """A field of a state made by :meth:`from_records` not read yet: its view of the records
        (then kept, as a field is). Called only where ordinary lookup fails."""
        rec = self.__dict__.get("_records") if name in _FIELD_NAMES else None
        if rec is None:
            raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")
        view = rec.view(np.ndarray)[name]  # (ndarray's C path, not recarray's Python one)
        object.__setattr__(self, name, view)
        return view


_INT8 = ("phase", "vsrc", "config", "lat_mode")
_BOOL = ("spawned", "vv_cmd_set", "spd_cmd_mach")
_INT64 = ("wp_next", "wp_end", "rwy")
#: one aircraft's record in the step (:meth:`FleetState.records`): the state's fields, SI
STATE_DTYPE = np.dtype([(f.name, np.int8 if f.name in _INT8 else np.bool_ if f.name in _BOOL
                         else np.int64 if f.name in _INT64 else np.float64)
                        for f in fields(FleetState) if f.name != "t"], align=True)


_FIELD_NAMES = frozenset(STATE_DTYPE.names)


def records(dtype, n: int, zero: bool = True) -> np.ndarray:
    """``n`` records of ``dtype`` as compiled code takes them (:func:`viz_sim.physics.jit.record_view`:
    plain, or a recarray under ``NUMBA_DISABLE_JIT``); compiled code reads ``a[i].field``, Python
    ``a["field"]``. ``zero=False``: uninitialised, for outputs the step writes whole."""
    return record_view((np.zeros if zero else np.empty)(n, dtype=dtype))


def copy_records(rec: np.ndarray) -> np.ndarray:
    """A copy of the contiguous records ``rec``, byte for byte (numpy copies a structured array
    field by field, and without its padding: 131 against 9 us for 1,000 state records, 623 against
    29 us for 5,000)."""
    out = records(rec.dtype, rec.shape[0], zero=False)
    out.view(np.uint8)[:] = rec.view(np.uint8)
    return out


def _table(dtype, n, **columns) -> np.ndarray:
    out = records(dtype, n)
    for k, v in columns.items():
        out[k] = v
    return out


#: per-aircraft constants of :class:`FleetSetup` the step reads (``mass``: at spawn), plus the
#: step's dT_ISA (K), the aircraft's row of the step's coefficient table (``co_row``) and the
#: tangents of its nominal banks (the route guidance's turn radius)
AIRCRAFT_DTYPE = np.dtype([(k, np.float64) for k in ("mass", "spawn_t", "leave_t", "app_rwy", "bank_nom",
                                                     "bank_nom_low", "roll_rate", "av_cmd", "acc_long", "dt_isa")]
                          + [("co_row", np.int64), ("tan_bank_nom", np.float64), ("tan_bank_nom_low", np.float64)],
                          align=True)
#: a waypoint of the flat route table (rad, m, m/s; NaN: no constraint)
ROUTE_DTYPE = np.dtype([("lat", np.float64), ("lon", np.float64), ("alt", np.float64), ("ias", np.float64),
                        # constants of the geometry, which the guidance read instead of computing them
                        # each step (:func:`viz_sim.sim.guidance.route_constants`): the bearing to the next
                        # row and, of the leg from the row before, the cosine and sine of its start's
                        # latitude and its initial bearing
                        ("brg_next", np.float64), ("leg_c1", np.float64), ("leg_s1", np.float64),
                        ("leg_b12", np.float64)], align=True)
#: a runway (rad, m; ``mode``: guidance.APPROACH_GLIDE_PATH or APPROACH_DIRECT)
RUNWAY_DTYPE = np.dtype([("lat", np.float64), ("lon", np.float64), ("elev", np.float64),
                         ("course_true", np.float64), ("course_mag", np.float64), ("glide", np.float64),
                         ("mode", np.int64),
                         # constants (:func:`viz_sim.sim.guidance.runway_constants`): the WGS-84 radii
                         # and cos of the threshold's latitude, sin and cos of the true course, tan of the glide
                         ("m", np.float64), ("n", np.float64), ("cos_lat", np.float64), ("sin_crs", np.float64),
                         ("cos_crs", np.float64), ("tan_glide", np.float64)], align=True)


def aircraft_table(setup: FleetSetup, dt_isa, co_row) -> np.ndarray:
    """``co_row``: each aircraft's row of the coefficient table the step is given
    (:func:`distinct_rows`)."""
    return _table(AIRCRAFT_DTYPE, len(setup), mass=setup.mass, spawn_t=setup.spawn_t, leave_t=setup.leave_t,
                  app_rwy=setup.app_rwy,
                  bank_nom=setup.bank_nom,
                  bank_nom_low=setup.bank_nom_low, roll_rate=setup.roll_rate, av_cmd=setup.av_cmd,
                  acc_long=setup.acc_long, dt_isa=np.asarray(dt_isa, dtype=float),
                  co_row=co_row, tan_bank_nom=tan(setup.bank_nom), tan_bank_nom_low=tan(setup.bank_nom_low))


def distinct_rows(table: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The distinct records of ``table`` (byte for byte) and each record's row among them:
    ``(rows, index)`` with ``rows[index]`` equal to ``table``. The coefficient table has a row per
    aircraft, and a Monte Carlo chunk of 250 replications of 20 flights holds 5,000 rows (2.2 MB) of
    ten types: the step reads ten rows that stay in cache instead."""
    raw = np.ascontiguousarray(table).view(np.dtype((np.void, table.dtype.itemsize)))
    _u, first, index = np.unique(raw, return_index=True, return_inverse=True)
    return record_view(np.ascontiguousarray(table[first])), np.ascontiguousarray(index.ravel(), dtype=np.int64)


def route_table(setup: FleetSetup) -> np.ndarray:
    from viz_sim.sim.guidance import route_constants

    return route_constants(_table(ROUTE_DTYPE, len(setup.wp_lat), lat=setup.wp_lat, lon=setup.wp_lon,
                                  alt=setup.wp_alt, ias=setup.wp_ias))


def runway_table(setup: FleetSetup) -> np.ndarray:
    from viz_sim.sim.guidance import runway_constants

    return runway_constants(_table(RUNWAY_DTYPE, len(setup.rwy_lat), lat=setup.rwy_lat, lon=setup.rwy_lon,
                                   elev=setup.rwy_elev, course_true=setup.rwy_course_true,
                                   course_mag=setup.rwy_course_mag, glide=setup.rwy_glide, mode=setup.rwy_mode))
