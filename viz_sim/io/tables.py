"""Trajectory Parquet, alerts CSV and summary JSON, each written whole or not at all."""

from __future__ import annotations

import csv
import json
from typing import NamedTuple

import numpy as np

from viz_sim import units
from viz_sim.io.atomic import atomic_path, atomic_text
from viz_sim.physics.atmosphere import temperature
from viz_sim.sim.guidance import along_track_wind
from viz_sim.sim.state import LANDED, PHASE_NAMES, VSRC_NAMES

TRAJECTORY_COLUMNS = ("run", "t_s", "callsign", "type", "lat_deg", "lon_deg", "alt_ft",
                      "hdg_mag_deg", "hdg_true_deg", "track_deg", "ias_kt", "tas_kt", "gs_kt", "bank_deg",
                      "vv_fpm", "av_fpm_s", "phase", "vertical_source", "mass_kg", "fuel_flow_kg_s",
                      "fuel_burnt_kg", "wind_u_kt", "wind_v_kt", "tailwind_kt", "dt_isa_k", "temp_k")


class AlertRow(NamedTuple):
    """One event as a row of ``alerts.csv`` (aviation units): a separation event, or a flight
    reaching BADA's minimum mass (``min_mass``: no second callsign, no distances, start = end). A
    ``wake`` infringement's ``callsign_a`` is the leader, ``callsign_b`` the follower, and
    ``required_nm`` the wake minimum between them (empty for the other kinds)."""

    run: int  # the replication (0 in a plain run)
    kind: str  # "los", "predicted", "wake" or "min_mass"
    callsign_a: str
    callsign_b: str
    start_s: float
    end_s: float
    min_h_nm: float
    min_v_ft: float
    t_min_s: float
    required_nm: float = float("nan")


ALERT_COLUMNS = AlertRow._fields


class TrajectoryWriter:
    """Rows of the spawned aircraft every ``every`` steps (and each aircraft's landing row),
    streamed to Parquet in row groups so memory stays bounded; renamed into place on close."""

    def __init__(self, path, sim, every: int = 1, rows_per_group: int = 500_000):
        import pyarrow as pa  # (here, not at the module's top: a Monte Carlo worker never writes one)

        self.path, self.every, self.rows_per_group = path, max(int(every), 1), rows_per_group
        self.sim = sim
        n = sim.n_per_rep
        self.local = sim.setup.ac_id % n
        self.callsigns = pa.array(sim.callsigns)
        self.types = pa.array(sim.types)
        self.phase_names = pa.array(PHASE_NAMES)
        self.vsrc_names = pa.array(VSRC_NAMES)
        self.landed_done = np.zeros(len(sim.setup), bool)
        self.k = 0
        self.buf: list[dict] = []
        self.n_buf = 0
        self.rows = 0
        self._ctx = atomic_path(path, suffix=".parquet")
        self._tmp = self._ctx.__enter__()
        self._writer = None

    def __call__(self, state, monitor=None) -> None:
        landed_now = (state.phase == LANDED) & ~self.landed_done
        self.landed_done |= landed_now
        if self.k % self.every == 0 or landed_now.any():
            sel = (state.spawned & (state.phase != LANDED)) | landed_now
            if self.k % self.every != 0:
                sel = landed_now
            idx = np.flatnonzero(sel)
            if idx.size:
                self._add(state, idx)
        self.k += 1

    def _add(self, s, idx) -> None:
        cols = {
            "run": self.sim.setup.rep[idx].astype(np.int32),
            "t_s": np.full(idx.size, s.t),
            "callsign": self.local[idx].astype(np.int32),
            "type": self.local[idx].astype(np.int32),
            "lat_deg": np.degrees(s.lat[idx]), "lon_deg": np.degrees(s.lon[idx]),
            "alt_ft": units.m_to_ft(s.h[idx]).astype(np.float32),
            "hdg_mag_deg": np.degrees(s.hdg_mag[idx]).astype(np.float32),
            "hdg_true_deg": np.degrees(s.hdg_true[idx]).astype(np.float32),
            "track_deg": np.degrees(s.track_true[idx]).astype(np.float32),  # true, over the ground
            "ias_kt": units.ms_to_kt(s.ias[idx]).astype(np.float32),
            "tas_kt": units.ms_to_kt(s.tas[idx]).astype(np.float32),
            "gs_kt": units.ms_to_kt(s.gs[idx]).astype(np.float32),
            "bank_deg": np.degrees(s.bank[idx]).astype(np.float32),
            "vv_fpm": units.ms_to_fpm(s.vv[idx]).astype(np.float32),
            "av_fpm_s": units.ms2_to_fpm_s(s.av[idx]).astype(np.float32),
            "phase": s.phase[idx].astype(np.int32),
            "vertical_source": s.vsrc[idx].astype(np.int32),
            # (float64: the mass falls by ~1e-6 of itself a step; float32 would round it away)
            "mass_kg": s.mass[idx], "fuel_flow_kg_s": s.fuel_flow[idx], "fuel_burnt_kg": s.fuel_burnt[idx],
            # the air of the step that ended at the row: wind toward east and north, its component
            # along the track, the deviation from ISA and the model's air temperature at the row's altitude
            "wind_u_kt": units.ms_to_kt(s.wind_e[idx]).astype(np.float32),
            "wind_v_kt": units.ms_to_kt(s.wind_n[idx]).astype(np.float32),
            "tailwind_kt": units.ms_to_kt(along_track_wind(s.wind_n[idx], s.wind_e[idx],
                                                           s.track_true[idx])).astype(np.float32),
            "dt_isa_k": s.dt_isa[idx].astype(np.float32),
            "temp_k": temperature(s.h[idx], s.dt_isa[idx]).astype(np.float32),
        }
        self.buf.append(cols)
        self.n_buf += idx.size
        if self.n_buf >= self.rows_per_group:
            self._flush()

    def _flush(self) -> None:
        import pyarrow as pa
        import pyarrow.parquet as pq

        if not self.buf:
            return
        cat = {k: np.concatenate([b[k] for b in self.buf]) for k in TRAJECTORY_COLUMNS}
        arrays = []
        for k in TRAJECTORY_COLUMNS:
            if k in ("callsign", "type", "phase", "vertical_source"):
                names = {"callsign": self.callsigns, "type": self.types, "phase": self.phase_names,
                         "vertical_source": self.vsrc_names}[k]
                arrays.append(pa.DictionaryArray.from_arrays(pa.array(cat[k]), names))
            else:
                arrays.append(pa.array(cat[k]))
        table = pa.Table.from_arrays(arrays, names=list(TRAJECTORY_COLUMNS))
        if self._writer is None:
            self._writer = pq.ParquetWriter(str(self._tmp), table.schema, compression="zstd")
        self._writer.write_table(table)
        self.rows += table.num_rows
        self.buf, self.n_buf = [], 0

    def close(self) -> None:
        """Write what is buffered and move the file into place."""
        import pyarrow as pa
        import pyarrow.parquet as pq

        self._flush()
        if self._writer is None:  # no rows at all: still a valid, empty table
            schema = pa.schema([(k, pa.float64()) for k in TRAJECTORY_COLUMNS])
            self._writer = pq.ParquetWriter(str(self._tmp), schema)
        self._writer.close()
        self._ctx.__exit__(None, None, None)

    def abort(self) -> None:
        if self._writer is not None:
            self._writer.close()
        self._ctx.__exit__(RuntimeError, RuntimeError("aborted"), None)


def alert_columns(events, sim) -> dict[str, list]:
    """Events as the columns of ``alerts.csv`` (:data:`ALERT_COLUMNS`, aviation units, plain Python
    values), sorted by run, start time, kind, pair (stably: events equal in all five keep their
    order). Converted as arrays: a Monte Carlo chunk's 11,000 events took 109 ms one at a time."""
    n = sim.n_per_rep
    a, b = np.asarray(events["a"], np.int64), np.asarray(events["b"], np.int64)
    callsigns = np.asarray(list(sim.callsigns) or [""], dtype=str)
    run, kind = a // n, np.asarray(events["kind"], dtype=str)
    cs_a = callsigns[a % n]
    cs_b = np.where(b >= 0, callsigns[np.maximum(b, 0) % n], "")
    start = np.asarray(events["start_s"], np.float64)
    order = np.lexsort((cs_b, cs_a, kind, start, run))  # (the last key first)
    cols = (run, kind, cs_a, cs_b, start, np.asarray(events["end_s"], np.float64),
            np.asarray(events["min_h_m"], np.float64) / units.NM, np.asarray(events["min_v_m"], np.float64) / units.FT,
            np.asarray(events["t_min_s"], np.float64), np.asarray(events["required_m"], np.float64) / units.NM)
    return {k: c[order].tolist() for k, c in zip(ALERT_COLUMNS, cols, strict=True)}


def alert_rows(events, sim) -> list[AlertRow]:
    """:func:`alert_columns` as rows."""
    return list(map(AlertRow._make, zip(*alert_columns(events, sim).values(), strict=True)))


def write_alerts(path, rows: list[AlertRow]) -> None:
    with atomic_text(path) as fh:
        w = csv.writer(fh)
        w.writerow(ALERT_COLUMNS)
        for r in rows:
            w.writerow([r.run, r.kind, r.callsign_a, r.callsign_b, f"{r.start_s:g}", f"{r.end_s:g}",
                        _num(r.min_h_nm, ".4f"), _num(r.min_v_ft, ".1f"), f"{r.t_min_s:g}",
                        _num(r.required_nm, "g")])


def _num(v: float, fmt: str) -> str:
    return format(v, fmt) if np.isfinite(v) else ""


#: columns of flights.csv (aviation units), from :meth:`viz_sim.sim.flights.FlightTally.records`
FLIGHT_COLUMNS = ("callsign", "type", "spawn_s", "end_state", "time_flown_s", "distance_flown_nm", "fuel_kg",
                  "co2_kg", "time_to_cruise_s", "time_to_land_s")
#: flights.csv's columns of an arrival manager's flights (s from the start; empty for the others)
ARRIVAL_COLUMNS = ("sequence", "eta_s", "slot_s", "landed_s", "delay_s", "delay_speed_s", "delay_path_s",
                   "delay_hold_s", "hold_laps")


#: flights.csv's columns of the stabilised-approach gate (``sink_below_gate_m_s`` of the records:
#: the greatest sink rate below 1,000 ft above the threshold, ft/min; and whether it was over the
#: gate's limit), empty for a flight that never got there
GATE_COLUMNS = ("sink_below_1000ft_fpm", "unstable_approach")


def write_flights(path, rec: dict) -> None:
    """flights.csv: one row per flight (the records of a one-replication run), written whole."""
    cols = {**rec, "distance_flown_nm": np.asarray(rec["distance_flown_m"]) / units.NM}
    gate = "sink_below_gate_m_s" in rec
    if gate:
        sink = np.asarray(rec["sink_below_gate_m_s"], dtype=float)
        cols["sink_below_1000ft_fpm"] = units.ms_to_fpm(sink)
        cols["unstable_approach"] = np.where(np.isnan(sink), "", np.where(rec["unstable_approach"], "yes", "no"))
    fmt = {"spawn_s": "g", "time_flown_s": "g", "distance_flown_nm": ".3f", "fuel_kg": ".3f", "co2_kg": ".3f",
           "time_to_cruise_s": "g", "time_to_land_s": "g"}
    with atomic_text(path) as fh:
        w = csv.writer(fh)
        names = FLIGHT_COLUMNS + (GATE_COLUMNS if gate else ()) + (ARRIVAL_COLUMNS if "slot_s" in cols else ())
        fmt.update({k: ".1f" for k in ARRIVAL_COLUMNS})
        fmt["sink_below_1000ft_fpm"] = ".0f"
        fmt.update({"sequence": ".0f", "hold_laps": ".0f"})
        w.writerow(names)
        for i in range(len(cols["callsign"])):
            w.writerow([_num(float(cols[k][i]), fmt[k]) if k in fmt else cols[k][i] for k in names])


def write_json(path, obj) -> None:
    with atomic_text(path, newline="\n") as fh:
        json.dump(obj, fh, indent=2, sort_keys=False)
        fh.write("\n")
