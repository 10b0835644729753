"""The ``replay`` job: recorded flights in Rerun (``real/``), with the separation alerts computed on
them, and, with ``--fly`` or ``--scenario``, their simulated twins (``sim/``) and the errors
between the two.

The real flights are sampled on the scenario's clock (1 s), linearly between reports (the track
along the shorter turn); a flight is shown from its first report to its last. The twins are the
scenario's flights of the same callsign (``tracks-to-scenario``'s, made on the fly with ``--fly``).
Errors, at every second both fly: the twin's cross-track error (its distance from the real
flight's path) and along-track error (the path distance it is ahead), as
:mod:`viz_sim.scenario.track_error` defines them, and the altitude, ground speed and vertical rate
differences (twin minus real).
"""

from __future__ import annotations

import math
from pathlib import Path
from types import SimpleNamespace

import numpy as np

from viz_sim import units
from viz_sim.errors import VizSimError
from viz_sim.io.atomic import atomic_path, atomic_text
from viz_sim.io.rerun_out import Recording, RecordTo
from viz_sim.io.tracks import read_tracks
from viz_sim.jobs.common import output_dir, progress_bar
from viz_sim.scenario.from_tracks import MIN_GS_KT
from viz_sim.scenario.observed import clearances, levels, plane, trend
from viz_sim.scenario.track_error import path_errors
from viz_sim.sim.state import CRUISE, LANDED, STATE_DTYPE, FleetState

REAL_RGB = (150, 150, 150)
ERROR_COLUMNS = ("callsign", "t_s", "along_track_m", "cross_track_m", "alt_err_ft", "gs_err_kt", "vv_err_fpm")
CLIMB_FROM_FT = 5000.0  # the time to climb is from crossing this upward ...
CLIMB_LEVEL_TOL_FT = 100.0  # ... to within this of the first level held after it
FLIGHT_ERROR_COLUMNS = ("callsign", "type", "duration_s", "alt_rmse_5min_ft", "alt_rmse_10min_ft",
                        "time_to_climb_err_s", "cross_track_rmse_m", "time_error_last_s", "notes")


class RealTraffic:
    """Recorded flights on one clock: :meth:`state` is a FleetState of all of them at a time (s from
    ``t0``, Unix), :meth:`sample` one flight at many times."""

    def __init__(self, tracks, t0: float):
        self.tracks, self.t0 = tracks, float(t0)
        n = len(tracks)
        self.n = n
        lens = np.array([trk.t.size for trk in tracks])
        self.off = np.concatenate([[0], np.cumsum(lens)])
        self.t = np.concatenate([trk.t - t0 for trk in tracks])
        self.first, self.last = self.t[self.off[:-1]], self.t[self.off[1:] - 1]
        self.span = float(self.last.max() - min(self.first.min(), 0.0)) + 10.0
        self.key = np.repeat(np.arange(n), lens) * self.span + self.t  # sorted: flights in order, times up
        cat = {k: np.concatenate([getattr(trk, k) for trk in tracks]) for k in
               ("lat_deg", "lon_deg", "alt_m", "gs_ms", "track_rad", "vr_ms")}
        self.lat, self.lon = np.radians(cat["lat_deg"]), np.radians(cat["lon_deg"])
        self.h, self.gs, self.trk, self.vr = cat["alt_m"], cat["gs_ms"], cat["track_rad"], cat["vr_ms"]
        self._zero = {f: np.zeros(n, dtype=STATE_DTYPE[f]) for f in STATE_DTYPE.names}
        self._nan = np.full(n, np.nan)
        self.ptr = self.off[:-1].copy()  # per flight: the report at or before the last time asked
        self._last_t = -np.inf
        first = self.off[:-1]
        self._buf = [self.lat[first].copy(), self.lon[first].copy(), self.h[first].copy(), self.gs[first].copy(),
                     self.trk[first].copy(), self.vr[first].copy()]

    def _interp(self, flight, t_s):
        """Indices j and weights w of times ``t_s`` within ``flight``'s reports (arrays alike)."""
        lo, hi = self.off[flight], self.off[flight + 1] - 2
        j = np.searchsorted(self.key, flight * self.span + t_s, side="right") - 1
        j = np.clip(j, lo, np.maximum(hi, lo))
        j1 = np.minimum(j + 1, self.off[flight + 1] - 1)
        dt = self.t[j1] - self.t[j]
        w = np.clip(np.where(dt > 0, (t_s - self.t[j]) / np.where(dt > 0, dt, 1.0), 0.0), 0.0, 1.0)
        return j, j1, w

    def _at(self, j, j1, w):
        def lin(a):
            return a[j] + w * (a[j1] - a[j])

        dlon = np.mod(self.lon[j1] - self.lon[j] + np.pi, 2 * np.pi) - np.pi
        dtrk = np.mod(self.trk[j1] - self.trk[j] + np.pi, 2 * np.pi) - np.pi
        return (lin(self.lat), np.mod(self.lon[j] + w * dlon + np.pi, 2 * np.pi) - np.pi, lin(self.h), lin(self.gs),
                np.mod(self.trk[j] + w * dtrk, 2 * np.pi), lin(self.vr))

    def state(self, t_s: float) -> FleetState:
        """All flights at ``t_s`` (s from t0). Times that go forward (a replay) walk each flying
        flight's report pointer on, a step or two at a time; only the flights in the air are
        interpolated (a day's traffic has a few in ten at a time)."""
        if t_s < self._last_t:  # (backwards: start again)
            self.ptr = self.off[:-1].copy()
        self._last_t = t_s
        act = np.flatnonzero((t_s >= self.first - 1e-9) & (t_s <= self.last + 1e-9))
        if act.size:
            j, end = self.ptr[act], self.off[act + 1] - 2  # (j .. j + 1 brackets t_s; j <= end)
            for _ in range(8):
                step = (j < end) & (self.t[np.minimum(j + 1, end + 1)] <= t_s)
                if not step.any():
                    break
                j = j + step
            else:  # (a long way on: search)
                j = np.clip(np.searchsorted(self.key, act * self.span + t_s, side="right") - 1, self.off[act],
                            np.maximum(end, self.off[act]))
            self.ptr[act] = j
            j1 = np.minimum(j + 1, self.off[act + 1] - 1)
            dt = self.t[j1] - self.t[j]
            w = np.clip(np.where(dt > 0, (t_s - self.t[j]) / np.where(dt > 0, dt, 1.0), 0.0), 0.0, 1.0)
            for buf, val in zip(self._buf, self._at(j, j1, w), strict=True):
                buf[act] = val
        lat, lon, h, gs, trk, vr = (b.copy() for b in self._buf)
        seen = t_s >= self.first - 1e-9
        gone = t_s > self.last + 1e-9
        return FleetState(t=float(t_s), **{**self._zero, "lat": lat, "lon": lon, "h": h, "vv": vr, "gs": gs,
                                           "tas": gs, "ias": self._nan, "track_true": trk, "hdg_true": trk,
                                           "hdg_mag": trk, "spawned": seen,
                                           "phase": np.where(gone, LANDED, CRUISE).astype(np.int8),
                                           "mass": self._nan, "fuel_flow": self._nan, "fuel_burnt": self._nan})

    def sample(self, flight: int, t_s):
        """(lat rad, lon rad, h m, gs m/s, track rad, vr m/s) of one flight at times ``t_s``."""
        t_s = np.asarray(t_s, dtype=float)
        j, j1, w = self._interp(np.full(t_s.shape, flight), t_s)
        return self._at(j, j1, w)


class TwinLog:
    """A run observer: each step's position, altitude, ground speed and Vv of the twins flying.

    Only the flying twins are kept (a day's twins fly an hour or two each: every twin every
    step would be 6 x steps x aircraft floats, 41 GB for 10,000 flights at 1 s)."""

    def __init__(self):
        self.t, self.idx, self.rows = [], [], []
        self._by = None

    def __call__(self, st, monitor=None):
        if self._by is not None:
            raise RuntimeError("TwinLog: a step logged after the log was read")
        on = np.flatnonzero(st.active).astype(np.int32)
        self.t.append(st.t)
        self.idx.append(on)
        self.rows.append(np.stack([st.lat[on], st.lon[on], st.h[on], st.gs[on], st.vv[on]]))

    def _index(self):
        """The kept rows sorted by twin (stable: by step within a twin), with each twin's offsets."""
        if self._by is None:
            t = np.asarray(self.t, dtype=float)
            n_per = np.fromiter((i.size for i in self.idx), np.int64, len(self.idx))
            step = np.repeat(np.arange(t.size), n_per)
            ac = np.concatenate(self.idx) if self.idx else np.zeros(0, np.int32)
            order = np.argsort(ac, kind="stable")
            vals = np.concatenate(self.rows, axis=1)[:, order] if self.rows else np.zeros((5, 0))
            self.idx, self.rows = [], []  # (the sorted copy replaces the per-step lists)
            self._by = (t, ac[order], t[step[order]], vals)
        return self._by

    def twin(self, k: int):
        """Twin k's flying steps: times (s) and its (5, n) columns lat, lon (rad), h (m), gs (m/s), Vv (m/s)."""
        _t, ac, t_of, vals = self._index()
        a, b = np.searchsorted(ac, [k, k + 1])
        return t_of[a:b], vals[:, a:b]


def real_fleet(scn, tracks, types, setup=None):
    """What the Rerun recorder needs of a 'simulation', for the real flights."""
    n = len(tracks)
    su = SimpleNamespace(rep=np.zeros(n, np.int64), ac_id=np.arange(n),
                         spawn_t=np.zeros(n), **{k: getattr(setup, k) if setup is not None else np.zeros(0)
                                                 for k in ("rwy_lat", "rwy_lon", "rwy_elev", "rwy_course_true")})
    return SimpleNamespace(scenario=scn, setup=su, config=SimpleNamespace(dt=scn.dt_s, fuel=False), n_per_rep=n,
                           n_reps=1, callsigns=tuple(trk.flight_id for trk in tracks), types=tuple(types))


def flight_errors(real: RealTraffic, r: int, t_twin, twin_cols):
    """Per second both fly: the error columns (:data:`ERROR_COLUMNS` after the callsign) of a twin
    of real flight r, as arrays; ``t_twin, twin_cols`` are :meth:`TwinLog.twin`'s."""
    keep = (t_twin >= real.first[r] - 1e-9) & (t_twin <= real.last[r] + 1e-9)
    t = t_twin[keep]
    if t.size == 0:
        return None
    s_lat, s_lon, s_h, s_gs, s_vv = twin_cols[:, keep]
    lat, lon, h, gs, trk, vr = real.sample(r, t)
    a, b = real.off[r], real.off[r + 1]
    ref_lat, ref_lon = np.degrees(real.lat[a:b]), np.degrees(real.lon[a:b])
    proj = plane(ref_lat[0], ref_lon[0])
    rx, ry = proj(ref_lon, ref_lat)
    sx, sy = proj(np.degrees(s_lon), np.degrees(s_lat))
    cross, along = path_errors(real.t[a:b], rx, ry, t, sx, sy)
    return {"t_s": t, "along_track_m": along, "cross_track_m": cross,
            "alt_err_ft": (s_h - h) / units.FT, "gs_err_kt": (s_gs - gs) / units.KT,
            "vv_err_fpm": (s_vv - vr) / units.FPM, "_sim_h": s_h, "_real_gs": gs}


def _rmse(x):
    x = np.asarray(x, dtype=float)
    return float(np.sqrt(np.mean(x * x))) if x.size else math.nan


def _crossing_up(t, h, level_m):
    """The first time the altitude crosses ``level_m`` upward (NaN if it does not)."""
    up = np.flatnonzero((h[1:] >= level_m) & (h[:-1] < level_m))
    return float(t[up[0] + 1]) if up.size else math.nan


def _reached(t, h, level_m, after):
    """The first time at or after ``after`` within CLIMB_LEVEL_TOL_FT of ``level_m`` (NaN if never)."""
    at = np.flatnonzero((t >= after) & (np.abs(h - level_m) <= CLIMB_LEVEL_TOL_FT * units.FT))
    return float(t[at[0]]) if at.size else math.nan


def time_to_climb(t_real, h_real, t_sim, h_sim) -> tuple[float, str]:
    """``(error_s, note)``: the twin's time from crossing 5,000 ft upward to the level the real
    flight first held after it crossed (within 100 ft), less the real flight's; NaN and why not
    (the note) where there is no such climb or the twin does not fly it while the real one is seen."""
    from_m = CLIMB_FROM_FT * units.FT
    t5 = _crossing_up(t_real, h_real, from_m)
    if math.isnan(t5):
        return math.nan, "no time to climb: the real flight does not climb through 5,000 ft"
    after = [lv for lv in levels(t_real, h_real) if lv[0] >= t5 and lv[2] > from_m]
    if not after:
        return math.nan, "no time to climb: the real flight holds no level after it climbs through 5,000 ft"
    level = after[0][2]
    real = _reached(t_real, h_real, level, t5) - t5
    s5 = _crossing_up(t_sim, h_sim, from_m)
    if math.isnan(s5):
        return math.nan, "no time to climb: the twin does not climb through 5,000 ft while the real flight is seen"
    sim = _reached(t_sim, h_sim, level, s5) - s5
    if math.isnan(sim):
        return math.nan, f"no time to climb: the twin does not reach {level / units.FT:.0f} ft while the real is seen"
    return sim - real, ""


def flight_summary(trk, code, e) -> dict:
    """One row of errors.csv (:data:`FLIGHT_ERROR_COLUMNS`)."""
    t_real = trk.t - trk.t[0]  # (s from the first report, as e["_t_rel"])
    starts = [c[0] - trk.t[0] for c in clearances(trk.t, trk.alt_m)]
    if trend(trk.t, trk.alt_m) != "cruise":
        starts = [0.0, *starts]
    rm = {}
    for mins in (5, 10):
        sel = np.zeros(e["t_s"].size, bool)
        for s in starts:
            sel |= (e["_t_rel"] >= s) & (e["_t_rel"] < s + 60.0 * mins)
        rm[mins] = _rmse(e["alt_err_ft"][sel]) if sel.any() else math.nan
    ttc, note = time_to_climb(t_real, trk.alt_m, e["_t_rel"], e["_sim_h"])
    return {"callsign": trk.flight_id, "type": code, "duration_s": float(trk.t[-1] - trk.t[0]),
            "alt_rmse_5min_ft": rm[5], "alt_rmse_10min_ft": rm[10], "time_to_climb_err_s": ttc,
            "cross_track_rmse_m": _rmse(e["cross_track_m"]),
            "time_error_last_s": _time_error_last(e), "notes": note}


def _time_error_last(e) -> float:
    """The twin's lead (s, > 0 ahead) at the last second both fly with the real flight airborne
    (ground speed >= 100 kt): the along-track error over the real ground speed."""
    air = np.flatnonzero(e["_real_gs"] >= MIN_GS_KT * units.KT)
    if air.size == 0:
        return math.nan
    k = air[-1]
    return float(e["along_track_m"][k] / e["_real_gs"][k])


def replay(tracks_path, *, scenario=None, fly=False, save=None, out_dir=None, types=(), runways=(), bada_dir=None,
           dt_s: float = 1.0, progress=True, echo=print, weather=None, view=None) -> dict:
    """Record the real flights (and, with ``fly`` or ``scenario``, their twins) to ``save`` (an
    .rrd) and, with ``out_dir``, write errors.parquet and errors.csv. Returns counts and errors.
    ``dt_s``: the clock of a replay without twins (with them: the scenario's). ``weather``: a
    weather file the twins fly through (``--weather``); ``view``: the recording's look (RecordTo's
    fields; ``follow`` tracks a twin, or a real flight without twins)."""
    from viz_sim.performance.bada3 import default_bada_dir, load_bada_dir
    from viz_sim.scenario.from_tracks import make_scenario, parse_types, type_counts
    from viz_sim.scenario.loader import load_scenario_text, load_scenario_with_bada, weather_spec, with_weather
    from viz_sim.sim.build import build
    from viz_sim.sim.loop import run

    if save is not None and Path(save).suffix != ".rrd":
        raise VizSimError(f"expected a path ending in .rrd, got {save}", field="--save")
    twins = fly or scenario is not None
    if weather is not None and not twins:
        raise VizSimError("the weather is for the twins: give --fly or --scenario with it", field="--weather")
    ts = read_tracks(tracks_path)  # (bad input: an error before anything is made)
    out = output_dir(out_dir) if out_dir is not None else None
    if not twins:
        return _replay_real(ts, tracks_path, save, out, types, runways, bada_dir, dt_s, progress, echo, view or {})
    if scenario is None:
        bada = load_bada_dir(bada_dir if bada_dir is not None else default_bada_dir())
        bar = progress_bar(len(ts.tracks), progress, "flights", unit="flight")
        text, made = make_scenario(ts, bada, types=types, runways=runways, echo=echo, bar=bar,
                                   weather=None if weather is None else weather_spec(weather))
        if bar is not None:
            bar.close()
        scn = load_scenario_text(text, f"{Path(tracks_path).name} (made on the fly)", bada)
        echo(f"the scenario made on the fly: {made['flights']} flights; types: "
             f"{type_counts(made['types'], made['skipped_no_type'])} without a known type, "
             f"{made['skipped_never_airborne']} never airborne; {ts.summary()}")
    else:
        scn, bada = load_scenario_with_bada(scenario, bada_dir)
    scn = with_weather(scn, weather)
    tracks = ts.tracks
    codes, kinds = real_types(tracks, parse_types(types, bada), bada)
    if scenario is not None:
        echo(f"the real flights' types: {type_counts(kinds['types'], kinds['untyped'], 'unknown')}")
    else:
        kinds = {"types": made["types"], "skipped_no_type": made["skipped_no_type"]}
    t0 = scn.start.timestamp()
    real = RealTraffic(tracks, t0)
    sim = build(scn, bada)
    duration = max(scn.duration_s, float(real.last.max()))
    steps = int(math.ceil(duration / scn.dt_s))
    stem = Path(tracks_path).name.split(".")[0]
    target = Path(save) if save is not None else (out / f"{stem}-replay.rrd" if out else None)
    recording = None
    view = view or {}
    if target is not None:
        from viz_sim.io.rerun_layout import blueprint
        from viz_sim.io.rerun_sink import RerunRecorder, traffic_frame

        recording = Recording(sim, RecordTo(save=target, **view), echo=echo, recording_name=f"replay: {scn.name}",
                              layout=lambda frame: blueprint(frame, duration, view.get("follow"), ("real", "sim"),
                                                             errors=True))
    def work():
        fleet = real_fleet(scn, tracks, codes, sim.setup)
        bar = progress_bar(steps + 1, progress, f"{Path(tracks_path).name} [real]")
        # (the real flights without data blocks: each would lie on its twin's; hovering names it)
        report = {"flights": len(tracks), **kinds, **fly_real(real, fleet, scn, steps, scn.dt_s, recording, bar,
                                                     {**view, "follow": None, "labels": "none"})}
        log = TwinLog()
        observers = [log]
        if recording is not None:
            # (the views open on the real and the twin traffic: the labels' declutter at that scale)
            observers.append(RerunRecorder(sim, recording.rec, prefix="sim", ground=False,
                                           frame=_frame(real, scn).union(traffic_frame(sim)),
                                           **recording.to.recorder_options()))
        bar = progress_bar(int(round(scn.duration_s / scn.dt_s)), progress, f"{Path(tracks_path).name} [sim]")
        res = run(sim, observers=observers, progress=bar)
        if bar is not None:
            bar.close()
        if recording is not None:
            observers[1].finish(res.events)
            recording.reframe(report.pop("_frame").union(observers[1].frame))
        report.update(_errors(real, tracks, codes, sim, log, out, recording))
        return report

    return _recorded(recording, target, work)


def _recorded(recording, target, work) -> dict:
    """``work()``'s report, the recording closed after it (its path in the report), or removed if
    it fails."""
    try:
        report = work()
    except BaseException:
        if recording is not None:
            recording.abort()
        raise
    if recording is not None:
        recording.close()
        report["recording"] = str(target)
    return report


def fly_real(real, fleet, scn, steps: int, dt_s: float, recording, bar, view=None) -> dict:
    """The real flights' states at 0, dt_s, ... steps dt_s: the separation monitor sees each (and
    the recorder, under ``real/``, grey, looking as ``view`` says); returns the counts of losses and
    predicted conflicts (and, recorded, ``_frame``: the box they flew in)."""
    from viz_sim.io.datablock import TRANSITION_FT
    from viz_sim.io.rerun_sink import RerunRecorder
    from viz_sim.separation.monitor import SeparationMonitor

    monitor = SeparationMonitor(scn.separation, fleet.setup.rep, fleet.setup.ac_id, 1, True)
    # (altitude and vertical rate only: av, fuel and mass are not in the reports)
    view = view or {}
    rec = None
    if recording is not None:
        rec = RerunRecorder(fleet, recording.rec, prefix="real", colour=REAL_RGB, plots=("altitude", "vv"),
                            labels=view.get("labels", "full"), colour_by=view.get("colour_by", "type"),
                            plot_mode=view.get("plots", "auto"), follow=view.get("follow"),
                            transition_ft=view.get("transition_ft", TRANSITION_FT),
                            frame=_frame(real, scn))
    for k in range(steps + 1):
        st = real.state(k * dt_s)
        monitor.observe(st, None)
        if rec is not None:
            rec(st, monitor)
        if bar is not None:
            bar.update(1)
    if bar is not None:
        bar.close()
    events = monitor.finish()
    if rec is not None:
        rec.finish(events)
    return {"real_losses_of_separation": int(np.count_nonzero(events["kind"] == "los")),
            "real_predicted_conflicts": int(np.count_nonzero(events["kind"] == "predicted")),
            **({"_frame": rec.frame} if rec is not None else {})}


def display_scenario(ts, runways, dt_s: float):
    """A scenario of no flights that holds what a recording of the real ones shows: their time
    window and centre, the given runways (``NAME=LAT,LON,ELEV_FT,COURSE_MAG``), default separation
    minima; and the runway table the recorder draws (true courses by the WMM)."""
    import datetime as dt

    from viz_sim.physics.magnetic import decimal_year, declination_deg
    from viz_sim.scenario.from_tracks import check_model_date, parse_runway
    from viz_sim.scenario.schema import DEFAULTS, GeoPoint, Runway, Scenario, Separation
    from viz_sim.scenario.stochastic import StochasticSpec

    t0 = float(np.floor(min(trk.t[0] for trk in ts.tracks)))
    t1 = float(max(trk.t[-1] for trk in ts.tracks))
    check_model_date(t0, ts.file)
    start = dt.datetime.fromtimestamp(t0, dt.UTC)
    rw = {}
    for text in runways:
        name, (la, lo, el, crs) = parse_runway(text)
        rw[name] = Runway(name, GeoPoint(la, lo), el * units.FT, np.radians(crs), np.radians(3.0), 0)
    scn = Scenario(name=f"Tracks of {Path(ts.file).name}", file=ts.file, start=start, duration_s=t1 - t0 + dt_s,
                   dt_s=dt_s, origin=GeoPoint(float(np.mean([k.lat_deg[0] for k in ts.tracks])),
                                              float(np.mean([k.lon_deg[0] for k in ts.tracks]))),
                   dt_isa_k=0.0, wind=None,
                   separation=Separation(DEFAULTS["horizontal_nm"] * units.NM, DEFAULTS["vertical_ft"] * units.FT,
                                         DEFAULTS["lookahead_s"]),
                   vertical_model="bada", tas_model="bada", fuel=False, bada_dir=None, seed=0, runways=rw, fixes={},
                   flights=(), fleet=None, stochastic=StochasticSpec())
    lat = np.array([r.threshold.lat_deg for r in rw.values()])
    lon = np.array([r.threshold.lon_deg for r in rw.values()])
    decl = declination_deg(lat, lon, 0.0, decimal_year(start)) if rw else np.zeros(0)
    setup = SimpleNamespace(rwy_lat=np.radians(lat), rwy_lon=np.radians(lon),
                            rwy_elev=np.array([r.elevation_m for r in rw.values()]),
                            rwy_course_true=np.mod(np.array([r.course_mag_rad for r in rw.values()])
                                                   + np.radians(decl), 2 * np.pi))
    return scn, setup


def real_types(tracks, rules, bada, fallback=lambda trk: "unknown") -> tuple[list[str], dict]:
    """Each real flight's type (the ``--type`` rules' or its typecode,
    :func:`~viz_sim.scenario.from_tracks.type_choice`; else ``fallback(track)``) and the counts:
    ``types`` per way chosen (:data:`~viz_sim.scenario.from_tracks.TYPE_SOURCES`), ``untyped`` none."""
    from viz_sim.scenario.from_tracks import TYPE_SOURCES, type_choice

    counts, codes, untyped = dict.fromkeys(TYPE_SOURCES, 0), [], 0
    for trk in tracks:
        code, source, _note = type_choice(trk, rules, bada)
        if code is None:
            untyped += 1
            code = fallback(trk)
        else:
            counts[source] += 1
        codes.append(code)
    return codes, {"types": counts, "untyped": untyped}


def _replay_real(ts, tracks_path, save, out, types, runways, bada_dir, dt_s, progress, echo, view) -> dict:
    """The real flights alone (no twins, no scenario built): every flight shown, its type from
    the --type rules or the typecode (the typecode as read, or 'unknown', if none gives a known
    type); the counts echoed and in the report."""
    from viz_sim.io.rerun_layout import blueprint
    from viz_sim.performance.bada3 import default_bada_dir, load_bada_dir
    from viz_sim.scenario.from_tracks import parse_types, type_counts

    if not ts.tracks:
        raise VizSimError("no flight in the track table", file=ts.file)
    bada = load_bada_dir(bada_dir if bada_dir is not None else default_bada_dir())
    codes, kinds = real_types(ts.tracks, parse_types(types, bada), bada, lambda trk: trk.typecode or "unknown")
    echo(f"the real flights' types: {type_counts(kinds['types'], kinds['untyped'], 'unknown')}")
    scn, rwy = display_scenario(ts, runways, dt_s)
    real = RealTraffic(ts.tracks, scn.start.timestamp())
    fleet = real_fleet(scn, ts.tracks, codes, rwy)
    steps = int(math.ceil((float(real.last.max())) / dt_s))
    stem = Path(tracks_path).name.split(".")[0]
    target = Path(save) if save is not None else (out / f"{stem}-replay.rrd" if out else None)
    recording = Recording(fleet, RecordTo(save=target, **view), echo=echo, recording_name=f"replay: {scn.name}",
                          layout=lambda frame: blueprint(frame, steps * dt_s, view.get("follow"), ("real",))) \
        if target else None
    bar = progress_bar(steps + 1, progress, f"{Path(tracks_path).name} [real]")

    def work():
        report = {"flights": len(ts.tracks), **kinds, **fly_real(real, fleet, scn, steps, dt_s, recording, bar,
                                                                 view)}
        if recording is not None:
            recording.reframe(report.pop("_frame"))
        return report

    return _recorded(recording, target, work)


def _frame(real, scn):
    """The box the real flights' reports cover (a sample of them is plenty for the views)."""
    from viz_sim.io.rerun_layout import Frame
    from viz_sim.physics.geodesy import enu

    every = max(real.lat.size // 200_000, 1)
    e, n, _ = enu(real.lat[::every], real.lon[::every], 0.0, np.radians(scn.origin.lat_deg),
                  np.radians(scn.origin.lon_deg), 0.0)
    return Frame.of_points(e, n)


def _errors(real, tracks, codes, sim, log, out, recording) -> dict:
    by_cs = {trk.flight_id: r for r, trk in enumerate(tracks)}
    rows, per = [], []
    for k, cs in enumerate(sim.callsigns):
        r = by_cs.get(cs)
        if r is None:
            continue
        e = flight_errors(real, r, *log.twin(k))
        if e is None:
            continue
        e["_t_rel"] = e["t_s"] - (tracks[r].t[0] - real.t0)
        per.append(flight_summary(tracks[r], codes[r], e))
        rows.append((cs, e))
    if recording is not None:
        import rerun as rr

        from viz_sim.io.rerun_sink import TIMELINE

        for cs, e in rows:
            for name in ("alt_err_ft", "cross_track_m", "along_track_m"):
                recording.rec.send_columns(f"errors/{name}/{cs}", indexes=[rr.TimeColumn(TIMELINE, duration=e["t_s"])],
                                           columns=rr.Scalars.columns(scalars=e[name]))
    if out is not None:
        _write_errors(out, rows, per)
    return {"twins_compared": len(per), "errors": per}


def _write_errors(out, rows, per) -> None:
    import csv

    import pyarrow as pa
    import pyarrow.parquet as pq

    cat = {c: np.concatenate([e[c] for _cs, e in rows]) if rows else np.zeros(0) for c in ERROR_COLUMNS[1:]}
    cat["callsign"] = np.concatenate([[cs] * e["t_s"].size for cs, e in rows]) if rows else np.zeros(0, str)
    table = pa.table({c: cat[c] for c in ERROR_COLUMNS})
    with atomic_path(out / "errors.parquet", suffix=".parquet") as tmp:
        pq.write_table(table, tmp)
    with atomic_text(out / "errors.csv") as fh:
        w = csv.writer(fh)
        w.writerow(FLIGHT_ERROR_COLUMNS)
        for p in per:
            w.writerow([("" if isinstance(p[c], float) and not math.isfinite(p[c]) else
                         f"{p[c]:.3f}" if isinstance(p[c], float) else p[c]) for c in FLIGHT_ERROR_COLUMNS])


__all__ = ["ERROR_COLUMNS", "FLIGHT_ERROR_COLUMNS", "RealTraffic", "replay"]
