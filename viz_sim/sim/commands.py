"""Time-tagged pilot/controller commands as one sorted table, applied vectorised when due.

Kinds: a magnetic heading (rad), an IAS (m/s), a cleared altitude (m), a Vv (m/s, kinematic source
until the cleared altitude is reached), a direct-to (a waypoint index of the aircraft's own block),
an approach (a runway index), a true heading (rad: made magnetic with the declination the aircraft
flew its last step with, ``hdg_true - hdg_mag``, as a pilot reads the variation where they are) and
a Mach number. Several commands due in one step are applied in table order.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from viz_sim.sim.state import APPROACH, CLIMB, CRUISE, DESCENT, HDG, KINEMATIC, LOC, ROUTE, FleetState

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

    def due(self, t0: float, t1: float) -> slice:
        """Commands with t0 < t <= t1."""
        return slice(int(np.searchsorted(self.t, t0, "right")),
                     int(np.searchsorted(self.t, t1, "right")))


def apply(state: FleetState, table: CommandTable, t0: float, t1: float) -> FleetState:
    """Apply the commands due in (t0, t1]; returns a new state (no change if none are due)."""
    s = table.due(t0, t1)
    if s.start == s.stop:
        return state
    ch = {k: getattr(state, k).copy() for k in (
        "hdg_cmd", "lat_mode", "spd_cmd", "spd_cmd_mach", "alt_cmd", "vv_cmd", "vv_cmd_set",
        "phase", "vsrc", "wp_next", "wp_end", "rwy", "leg_lat", "leg_lon")}
    for i in range(s.start, s.stop):  # loop over due commands (events), not over aircraft
        a, kind, val = table.ac[i], table.kind[i], table.value[i]
        if ch["phase"][a] == 4:  # landed
            continue
        if kind == HEADING:
            ch["hdg_cmd"][a], ch["lat_mode"][a] = val, HDG
        elif kind == HEADING_TRUE:
            decl = state.hdg_true[a] - state.hdg_mag[a]
            ch["hdg_cmd"][a], ch["lat_mode"][a] = np.mod(val - decl, 2 * np.pi), HDG
        elif kind == IAS:
            ch["spd_cmd"][a], ch["spd_cmd_mach"][a] = val, False
        elif kind == MACH:
            ch["spd_cmd"][a], ch["spd_cmd_mach"][a] = val, True
        elif kind == ALTITUDE:
            # (a new clearance is flown at the phase's own rate, unless a rate comes with it: the
            # build puts that VV entry after this one)
            ch["alt_cmd"][a], ch["vv_cmd_set"][a] = val, False
            if ch["phase"][a] in (CLIMB, CRUISE, DESCENT):
                up = val > state.h[a]
                ch["phase"][a] = CLIMB if up else DESCENT
        elif kind == VV:
            ch["vv_cmd"][a], ch["vv_cmd_set"][a], ch["vsrc"][a] = val, True, KINEMATIC
            if ch["phase"][a] in (CLIMB, CRUISE, DESCENT):
                ch["phase"][a] = CLIMB if val > 0 else DESCENT
        elif kind == DIRECT_TO:
            ch["wp_next"][a], ch["wp_end"][a], ch["lat_mode"][a] = int(val), int(table.value2[i]), ROUTE
            ch["leg_lat"][a] = ch["leg_lon"][a] = np.nan  # (direct to it: no leg)
        elif kind == APPROACH_CMD:
            ch["rwy"][a], ch["lat_mode"][a] = int(val), LOC
            ch["phase"][a], ch["vsrc"][a], ch["vv_cmd_set"][a] = APPROACH, KINEMATIC, False
    return state.replace(**ch)
