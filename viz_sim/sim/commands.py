"""Time-tagged pilot/controller commands as one sorted table, applied vectorised when due.

Kinds: a magnetic heading (rad), an IAS (m/s), a cleared altitude (m), a Vv (m/s, kinematic source
until the cleared altitude is reached), a direct-to (a waypoint index of the aircraft's own block),
an approach (a runway index), a true heading (rad: made magnetic with the declination the aircraft
flew its last step with, ``hdg_true - hdg_mag``, as a pilot reads the variation where they are) and
a Mach number. Several commands due in one step are applied in table order.
"""

from __future__ import annotations

from bisect import bisect_right
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from viz_sim.physics.geodesy import TWO_PI, mod_s
from viz_sim.physics.jit import jit
from viz_sim.sim.state import (
    APPROACH,
    CLIMB,
    CRUISE,
    DESCENT,
    HDG,
    KINEMATIC,
    LANDED,
    LOC,
    ROUTE,
    FleetState,
    copy_records,
)

HEADING, IAS, ALTITUDE, VV, DIRECT_TO, APPROACH_CMD, HEADING_TRUE, MACH = range(8)


@dataclass(frozen=True)
class CommandTable:
    """Commands sorted by time: ``t`` (s), aircraft index ``ac``, ``kind``, ``value``, and for a
    direct-to the end of the leg sequence ``value2`` (the route end, or the waypoint + 1)."""

    t: np.ndarray
    ac: np.ndarray
    kind: np.ndarray
    value: np.ndarray
    value2: np.ndarray

    @classmethod
    def build(cls, t, ac, kind, value, value2=None) -> CommandTable:
        t = np.asarray(t, dtype=float)
        order = np.argsort(t, kind="stable")
        value2 = np.zeros(len(t)) if value2 is None else np.asarray(value2, dtype=float)
        return cls(t[order], np.asarray(ac, dtype=np.intp)[order],
                   np.asarray(kind, dtype=np.int8)[order], np.asarray(value, dtype=float)[order],
                   value2[order])

    @cached_property
    def _t_list(self) -> list:
        return self.t.tolist()

    def due(self, t0: float, t1: float) -> slice:
        """Commands with t0 < t <= t1 (``searchsorted(t, .., "right")``, by ``bisect`` on the times as
        a list: asked every step, 0.4 us against 2.6 us for two ``np.searchsorted`` calls)."""
        t = self._t_list
        return slice(bisect_right(t, t0), bisect_right(t, t1))


#: the fields a command may change (:func:`apply_s`)
CHANGED = frozenset(("hdg_cmd", "lat_mode", "spd_cmd", "spd_cmd_mach", "alt_cmd", "vv_cmd", "vv_cmd_set", "phase",
                     "vsrc", "wp_next", "wp_end", "rwy", "leg_lat", "leg_lon"))


def apply(state: FleetState, table: CommandTable, t0: float, t1: float) -> FleetState:
    """Apply the commands due in (t0, t1]; returns a new state (no change if none are due): a byte
    copy of the state's records with the commands written over it (:func:`apply_s`), which
    remembers the records it was copied from and the fields a command may have changed
    (:meth:`FleetState.packed_from`, :meth:`FleetState.holds`)."""
    s = table.due(t0, t1)
    if s.start == s.stop:
        return state
    # (the 14 fields copied one by one into numpy arrays and packed back into records took 0.5 ms a
    # step with commands in a Monte Carlo chunk of 5,000 slots)
    src = state.records()
    out = copy_records(src)
    apply_s(out, s.start, s.stop, table.ac, table.kind, table.value, table.value2)
    return FleetState.from_records(state.t, out, packed_from=src, changed=CHANGED)


@jit
def apply_s(rec, lo, hi, ac, kind, value, value2):
    """The table's commands ``lo .. hi - 1`` (its columns ``ac``, ``kind``, ``value``, ``value2``)
    applied to the records ``rec`` (:data:`STATE_DTYPE`) in place, in table order; a landed aircraft
    takes none."""
    for q in range(lo, hi):
        a, k, val = ac[q], kind[q], value[q]
        phase = rec[a].phase
        if phase == LANDED:
            continue
        if k == HEADING:
            rec[a].hdg_cmd, rec[a].lat_mode = val, HDG
        elif k == HEADING_TRUE:
            decl = rec[a].hdg_true - rec[a].hdg_mag
            rec[a].hdg_cmd, rec[a].lat_mode = mod_s(val - decl, TWO_PI), HDG
        elif k == IAS:
            rec[a].spd_cmd, rec[a].spd_cmd_mach = val, False
        elif k == MACH:
            rec[a].spd_cmd, rec[a].spd_cmd_mach = val, True
        elif k == ALTITUDE:
            # (a new clearance is flown at the phase's own rate, unless a rate comes with it: the
            # build puts that VV entry after this one)
            rec[a].alt_cmd, rec[a].vv_cmd_set = val, False
            if phase == CLIMB or phase == CRUISE or phase == DESCENT:
                rec[a].phase = CLIMB if val > rec[a].h else DESCENT
        elif k == VV:
            rec[a].vv_cmd, rec[a].vv_cmd_set, rec[a].vsrc = val, True, KINEMATIC
            if phase == CLIMB or phase == CRUISE or phase == DESCENT:
                rec[a].phase = CLIMB if val > 0 else DESCENT
        elif k == DIRECT_TO:
            rec[a].wp_next, rec[a].wp_end, rec[a].lat_mode = int(val), int(value2[q]), ROUTE
            rec[a].leg_lat = rec[a].leg_lon = np.nan  # (direct to it: no leg)
        elif k == APPROACH_CMD:
            rec[a].rwy, rec[a].lat_mode = int(val), LOC
            rec[a].phase, rec[a].vsrc, rec[a].vv_cmd_set = APPROACH, KINEMATIC, False
