"""Recorded tracks in the traffic / OpenSky column convention: read, checked, cleaned and split
into flights (SI inside).

A track table is Parquet or CSV (``.gz`` too), one row per position report, with the columns
:data:`REQUIRED` (``timestamp`` UTC as ISO 8601 or Unix seconds; ``altitude`` barometric ft,
``groundspeed`` kt, ``track`` deg true, ``vertical_rate`` ft/min) and optionally :data:`OPTIONAL`.
Extra columns are ignored. A flight is one (icao24, callsign) whose reports are no more than
:data:`GAP_S` apart; a longer gap starts a new flight.

Bad input is a :class:`~viz_sim.errors.VizSimError` naming the file, the row (1 = the first data
row) and the column: a missing column, an unparseable time, a latitude or longitude out of range,
time that does not increase within a flight, or positions missing on two or more reports in a row.
Isolated defects, as real ADS-B has, are dropped and counted instead: a report without a position
or altitude between two with one, and spikes (an altitude 1,500 ft off both neighbours at over
8,000 ft/min each way, or a position that implies twice the neighbours' speed and over 900 kt).
"""

from __future__ import annotations

import datetime
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from viz_sim import units
from viz_sim.errors import VizSimError

REQUIRED = ("timestamp", "icao24", "callsign", "latitude", "longitude", "altitude", "groundspeed", "track",
            "vertical_rate")
OPTIONAL = ("typecode", "geoaltitude")
GAP_S = 600.0  # s: a longer gap between two reports starts a new flight
SPIKE_ALT_FT = 1500.0
SPIKE_VR_FPM = 8000.0
SPIKE_GS_KT = 900.0


@dataclass(frozen=True)
class Track:
    """One recorded flight, SI: times in s (Unix), positions in deg, altitude m (barometric)."""

    flight_id: str  # the callsign (icao24 where it has none), suffixed _2, _3 ... when seen again
    icao24: str
    callsign: str
    typecode: str | None
    t: np.ndarray
    lat_deg: np.ndarray
    lon_deg: np.ndarray
    alt_m: np.ndarray
    gs_ms: np.ndarray
    track_rad: np.ndarray  # true
    vr_ms: np.ndarray
    rows: np.ndarray  # the file's data row of each report (1 = the first)


@dataclass(frozen=True)
class TrackSet:
    file: str
    tracks: list[Track]
    rows: int  # data rows read (in the time window)
    dropped_gaps: int  # reports without a position or altitude, dropped
    dropped_spikes: int  # altitude or position spikes, dropped


def _err(file, msg, row=None, column=None) -> VizSimError:
    return VizSimError(msg + (f" (row {row})" if row is not None else ""), file=str(file), field=column)


def _read_table(path: Path):
    import pyarrow as pa
    import pyarrow.csv as pcsv
    import pyarrow.parquet as pq

    name = path.name.lower()
    try:
        if name.endswith((".parquet", ".pq")):
            return pq.read_table(path)
        if name.endswith((".csv", ".csv.gz", ".gz")):
            # every column as read (types decided here): icao24 like "3c6444" must stay text
            opts = pcsv.ConvertOptions(column_types={"icao24": pa.string(), "callsign": pa.string(),
                                                     "typecode": pa.string()}, strings_can_be_null=True)
            return pcsv.read_csv(path, convert_options=opts)
    except (OSError, pa.ArrowInvalid) as exc:
        raise _err(path, f"cannot read the track table: {str(exc).splitlines()[0]}") from None
    raise _err(path, "expected a track table ending in .parquet, .csv or .csv.gz")


def _times(path, col) -> np.ndarray:
    """Unix seconds (float) of a timestamp column: numbers, timestamps, or ISO 8601 text (UTC where
    no zone is given)."""
    import pyarrow as pa

    typ = col.type
    if pa.types.is_timestamp(typ):
        ns = col.cast(pa.timestamp("ns", tz=typ.tz)).cast(pa.int64())
        return np.asarray(ns.to_numpy(zero_copy_only=False), dtype=float) * 1e-9
    if pa.types.is_integer(typ) or pa.types.is_floating(typ):
        return np.asarray(col.cast(pa.float64()).to_numpy(zero_copy_only=False), dtype=float)
    text = col.cast(pa.string())
    for target in (pa.timestamp("ns", tz="UTC"), pa.timestamp("ns")):
        try:
            return np.asarray(text.cast(target).cast(pa.int64()).to_numpy(zero_copy_only=False), dtype=float) * 1e-9
        except pa.ArrowInvalid:
            continue
    for i, s in enumerate(text.to_pylist()):  # the first row that does not parse, for the message
        try:
            pa.array([s]).cast(pa.timestamp("ns", tz="UTC"))
        except pa.ArrowInvalid:
            try:
                pa.array([s]).cast(pa.timestamp("ns"))
            except pa.ArrowInvalid:
                raise _err(path, f"expected a UTC time (ISO 8601 or Unix seconds), got {s!r}", i + 1,
                           "timestamp") from None
    raise _err(path, "unparseable times", None, "timestamp")


def _floats(table, name) -> np.ndarray:
    import pyarrow as pa

    col = table.column(name)
    try:
        return np.asarray(col.cast(pa.float64()).to_numpy(zero_copy_only=False), dtype=float)
    except (pa.ArrowInvalid, pa.ArrowNotImplementedError):
        return None


def read_tracks(path, t_from: float | None = None, t_to: float | None = None) -> TrackSet:
    """The flights of a track table (see the module docstring), reports within [t_from, t_to]
    (Unix s) only."""
    path = Path(path)
    if not path.is_file():
        raise _err(path, "no such track file")
    table = _read_table(path)
    missing = [c for c in REQUIRED if c not in table.column_names]
    if missing:
        raise _err(path, f"missing column {missing[0]!r} (expected {', '.join(REQUIRED)})", None, missing[0])
    n = table.num_rows
    if n == 0:
        raise _err(path, "no rows")
    t = _times(path, table.column("timestamp"))
    bad_t = np.flatnonzero(~np.isfinite(t))
    if bad_t.size:
        raise _err(path, "expected a UTC time (ISO 8601 or Unix seconds), got nothing", int(bad_t[0]) + 1, "timestamp")
    cols = {}
    for c in ("latitude", "longitude", "altitude", "groundspeed", "track", "vertical_rate"):
        v = _floats(table, c)
        if v is None:
            raise _err(path, "expected numbers", None, c)
        cols[c] = v
    for c, lim in (("latitude", 90.0), ("longitude", 180.0)):
        out = np.flatnonzero(np.abs(cols[c]) > lim)
        if out.size:
            raise _err(path, f"expected a {c} within +-{lim:g} deg, got {cols[c][out[0]]:g}", int(out[0]) + 1, c)
    ids, names = _flight_keys(table)
    tc_idx, tc_names = _codes(table)
    keep = np.ones(n, bool)
    if t_from is not None:
        keep &= t >= t_from
    if t_to is not None:
        keep &= t <= t_to
    rows = np.flatnonzero(keep)
    inv = ids[rows]
    order = np.argsort(inv, kind="stable")  # each flight's reports in file order
    bounds = np.flatnonzero(np.diff(inv[order])) + 1
    tracks, gaps, spikes = [], 0, 0
    seen: dict[str, int] = {}
    for grp in np.split(order, bounds) if rows.size else []:
        r = rows[grp]
        icao, cs = names[ids[r[0]]]
        dt = np.diff(t[r])
        back = np.flatnonzero(dt <= 0.0)
        if back.size:
            raise _err(path, f"time does not increase within the flight {icao}/{cs or '-'}", int(r[back[0] + 1]) + 1,
                       "timestamp")
        codes = [tc_names[c] for c in np.unique(tc_idx[r]) if c >= 0 and tc_names[c]]
        for piece in np.split(r, np.flatnonzero(dt > GAP_S) + 1):
            trk, g, s = _clean(path, piece, t, cols, icao, cs, codes[0] if codes else None, seen)
            gaps += g
            spikes += s
            if trk is not None:
                tracks.append(trk)
    tracks.sort(key=lambda k: (k.t[0], k.flight_id))
    return TrackSet(str(path), tracks, int(rows.size), gaps, spikes)


def _flight_keys(table):
    """Per row the index of its (icao24, callsign), and the pairs: pyarrow's dictionary encoding
    (no Python string per row: millions of rows)."""
    import pyarrow as pa
    import pyarrow.compute as pc

    icao = pc.fill_null(table.column("icao24").cast(pa.string()), "")
    cs = pc.utf8_trim_whitespace(pc.fill_null(table.column("callsign").cast(pa.string()), ""))
    enc = pc.binary_join_element_wise(icao, cs, "\x1f").combine_chunks().dictionary_encode()
    return (np.asarray(enc.indices.to_numpy(zero_copy_only=False), dtype=np.int64),
            [tuple(k.split("\x1f", 1)) for k in enc.dictionary.to_pylist()])


def _codes(table):
    """Per row the index of its typecode (-1: none) and the codes, upper-cased."""
    import pyarrow as pa
    import pyarrow.compute as pc

    if "typecode" not in table.column_names:
        return np.full(table.num_rows, -1, np.int64), []
    tc = pc.utf8_upper(pc.utf8_trim_whitespace(table.column("typecode").cast(pa.string())))
    enc = tc.combine_chunks().dictionary_encode()
    idx = enc.indices.fill_null(-1) if enc.indices.null_count else enc.indices
    return np.asarray(idx.to_numpy(zero_copy_only=False), dtype=np.int64), enc.dictionary.to_pylist()


def _clean(path, r, t, cols, icao, cs, typecode, seen):
    """One flight's reports ``r`` (file rows): isolated missing reports and spikes dropped."""
    lat, lon, alt = cols["latitude"][r], cols["longitude"][r], cols["altitude"][r]
    missing = ~(np.isfinite(lat) & np.isfinite(lon) & np.isfinite(alt))
    run = missing[1:] & missing[:-1]
    if run.any():
        k = int(np.flatnonzero(run)[0])
        col = "latitude" if not np.isfinite(lat[k]) else "longitude" if not np.isfinite(lon[k]) else "altitude"
        raise _err(path, f"no position on two reports in a row of {icao}/{cs or '-'}", int(r[k]) + 1, col)
    gaps = int(missing.sum())
    r = r[~missing]
    spikes = 0
    if r.size >= 3:
        tt = t[r]
        a = cols["altitude"][r]
        la, lo = np.radians(cols["latitude"][r]), np.radians(cols["longitude"][r])
        d_prev = np.abs(a[1:-1] - a[:-2])
        d_next = np.abs(a[1:-1] - a[2:])
        vr_prev = d_prev / np.maximum(tt[1:-1] - tt[:-2], 1e-3) * 60.0
        vr_next = d_next / np.maximum(tt[2:] - tt[1:-1], 1e-3) * 60.0
        alt_spike = ((d_prev > SPIKE_ALT_FT) & (d_next > SPIKE_ALT_FT) & (vr_prev > SPIKE_VR_FPM)
                     & (vr_next > SPIKE_VR_FPM) & (np.sign(a[1:-1] - a[:-2]) == np.sign(a[1:-1] - a[2:])))

        coslat = np.cos(la)

        def dist(i, j):  # (a spike test: the local flat-earth distance is plenty)
            dlon = np.mod(lo[j] - lo[i] + np.pi, 2 * np.pi) - np.pi
            return 6371e3 * np.hypot(la[j] - la[i], dlon * coslat[i])

        i = np.arange(1, r.size - 1)
        via = dist(i - 1, i) + dist(i, i + 1)
        direct = dist(i - 1, i + 1)
        speed = via / np.maximum(tt[2:] - tt[:-2], 1e-3)
        pos_spike = (via > 2.0 * direct + 1000.0) & (speed > SPIKE_GS_KT * units.KT)
        bad = np.zeros(r.size, bool)
        bad[1:-1] = alt_spike | pos_spike
        spikes = int(bad.sum())
        r = r[~bad]
    if r.size < 2:
        return None, gaps, spikes
    callsign, code = cs, icao
    base = callsign or code
    seen[base] = seen.get(base, 0) + 1
    fid = base if seen[base] == 1 else f"{base}_{seen[base]}"

    def f(c, scale=1.0):
        v = cols[c][r] * scale
        return np.where(np.isfinite(v), v, 0.0) if c in ("groundspeed", "track", "vertical_rate") else v

    return Track(flight_id=fid, icao24=code, callsign=callsign, typecode=typecode, t=t[r],
                 lat_deg=cols["latitude"][r], lon_deg=cols["longitude"][r], alt_m=cols["altitude"][r] * units.FT,
                 gs_ms=f("groundspeed", units.KT), track_rad=np.radians(f("track")),
                 vr_ms=f("vertical_rate", units.FPM), rows=r + 1), gaps, spikes


def trajectories_to_tracks(trajectories, start, target, icao24_of=None) -> None:
    """A viz-sim ``trajectories.parquet`` (replication 0) as a track table in this convention
    (Parquet, written whole): ``start`` the scenario's start (an aware datetime), barometric
    altitude = pressure altitude, ground speed and track from the state, typecode the type.
    ``icao24_of``: callsign -> icao24 (default: a made-up hex code per flight)."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    from viz_sim.io.atomic import atomic_path

    tr = pq.read_table(trajectories).to_pandas()
    tr = tr[(tr["run"] == 0) & (tr["phase"].astype(str) != "landed")]
    cs = tr["callsign"].astype(str).to_numpy()
    names = sorted(set(cs))
    codes = icao24_of or {c: f"{0xa00000 + k:06x}" for k, c in enumerate(names)}
    t0 = np.datetime64(start.astimezone(datetime.UTC).replace(tzinfo=None), "ns")
    times = t0 + (tr["t_s"].to_numpy() * 1e9).astype("timedelta64[ns]")
    table = pa.table({
        "timestamp": pa.array(times, type=pa.timestamp("ns", tz="UTC")),
        "icao24": [codes[c] for c in cs], "callsign": cs,
        "latitude": tr["lat_deg"].to_numpy(float), "longitude": tr["lon_deg"].to_numpy(float),
        "altitude": tr["alt_ft"].to_numpy(float), "groundspeed": tr["gs_kt"].to_numpy(float),
        "track": tr["track_deg"].to_numpy(float),
        "vertical_rate": tr["vv_fpm"].to_numpy(float), "typecode": tr["type"].astype(str).to_numpy(),
    })
    with atomic_path(target, suffix=".parquet") as tmp:
        pq.write_table(table, tmp)


__all__ = ["GAP_S", "OPTIONAL", "REQUIRED", "Track", "TrackSet", "read_tracks", "trajectories_to_tracks"]
