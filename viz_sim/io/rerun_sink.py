"""The Rerun recording of a run: a sink that consumes the states (and the separation monitor) and
writes them to a Rerun recording stream, column by column, in chunks of simulated time.

The simulation core never imports this module. ``rr.log`` per aircraft per step costs ~60 us a call
(some 19 minutes for 1,000 aircraft over an hour), so the sink buffers ``chunk_s`` of simulated
time and sends each entity's rows in one ``rr.send_columns`` call on the ``sim_time`` timeline
(a duration, seconds since the scenario start) and the ``utc`` timeline (the scenario clock).
Memory stays bounded by one chunk however long the run.

Entities (units at this edge: ft, ft/min, ft/min/s; the 3D frame in metres):

* ``world/aircraft``: points in a local east-north frame about the scenario origin, with the
  pressure altitude (times ``vz_scale``) as height (a flat-earth display: the curvature drop of
  ~0.8 km at 100 km is left out so levels look level), labelled "callsign type", coloured by type
  and red (loss of separation) or orange (predicted conflict) while in one;
  ``world/trails`` the same every ``trail_s`` (the views show the last ``TRAIL_WINDOW_S``);
  ``world/runways``, ``world/fixes`` static; ``world/alerts/los`` and ``world/alerts/predicted``
  a line between the two aircraft of each event while it lasts (a row without it clears it).
* ``world/wind`` (a weather file or a uniform wind): an arrow at each flying aircraft, the way its
  air moves in :func:`wind_arrow_s`.
* ``map/...``: the same as geo points (the map view renders without tiles when offline).
* ``plots/altitude/<TYPE>``, ``plots/vv/<TYPE>``, ``plots/av/<TYPE>``, ``plots/fuel_flow/<TYPE>``
  (kg/s), ``plots/mass/<TYPE>`` (kg), ``plots/tailwind/<TYPE>`` (kt): one series per aircraft
  (named by callsign; NaN while not flying), grouped by type so a type or, in the legend, an
  aircraft can be ticked on and off.
* ``alerts``: a text log, a warning at each event's start and an info at its end (pair, minimum
  distances, time of minimum), and a warning when a flight reaches its minimum mass: the same
  events as ``alerts.csv``.
* ``summary``: a Markdown document of the scenario (name, fleet mix, settings), with the fuel and
  CO2 totals per type once the run has ended.
"""

from __future__ import annotations

import colorsys
import datetime as _dt
from collections import Counter

import numpy as np
import rerun as rr
import rerun.blueprint as rrb
from pyproj import Geod

from viz_sim import units
from viz_sim.io.extent import traffic_extent_m
from viz_sim.io.tables import alert_rows
from viz_sim.performance.fuel import co2_kg
from viz_sim.physics.geodesy import enu
from viz_sim.sim.guidance import along_track_wind
from viz_sim.sim.state import LANDED

TIMELINE = "sim_time"
UTC_TIMELINE = "utc"
LOS_RGBA = (230, 30, 30, 255)
PREDICTED_RGBA = (255, 150, 0, 255)
TRAIL_WINDOW_S = 600.0  # trails show the last 10 minutes
#: distinct, colour-blind-friendly type colours (Okabe-Ito, then Tableau), cycled by type
PALETTE = [(0, 114, 178), (0, 158, 115), (204, 121, 167), (86, 180, 233), (240, 228, 66),
           (148, 103, 189), (140, 86, 75), (127, 127, 127), (188, 189, 34), (23, 190, 207)]
VIEW_3D, VIEW_PLAN, VIEW_MAP = "3D airspace", "Plan (top-down)", "Map"
VIEW_ALT, VIEW_VV, VIEW_AV, VIEW_ALERTS = "Altitude (ft)", "Vv (ft/min)", "av (ft/min/s)", "Alerts"
VIEW_FUEL, VIEW_MASS, VIEW_WIND = "Fuel flow (kg/s)", "Mass (kg)", "Tailwind (kt)"
#: the time-series plots under plots/ (converted in :meth:`flush`); "tailwind": the wind along the
#: track, kt (negative: a headwind)
PLOTS = ("altitude", "vv", "av", "fuel_flow", "mass", "tailwind")
#: a wind arrow is the way the air moves in a time that draws a 100 kt wind a tenth of the traffic
#: area's half-width long (rounded to whole minutes)
WIND_ARROW_FRACTION, WIND_ARROW_REF_MS = 0.1, 100.0 * units.KT
WIND_RGBA = (90, 170, 255, 200)
RUNWAY_LENGTH_M = 3000.0  # drawn length of every runway (the scenario gives thresholds only)
FINAL_NM = 10.0  # drawn length of the final approach course
WGS84 = Geod(ellps="WGS84")


def wind_arrow_s(extent_m: float) -> float:
    """The time (s, whole minutes) whose air travel the wind arrows draw (see WIND_ARROW_FRACTION)."""
    return 60.0 * max(round(WIND_ARROW_FRACTION * extent_m / WIND_ARROW_REF_MS / 60.0), 1)


def type_colours(types) -> dict[str, tuple[int, int, int]]:
    """One colour per aircraft type, in sorted type order."""
    return {t: PALETTE[k % len(PALETTE)] for k, t in enumerate(sorted(set(types)))}


def _shade(rgb, k, n):
    """Aircraft k of n of one type: its type's hue, lightness spread so the series differ."""
    h, lum, s = colorsys.rgb_to_hls(*(c / 255.0 for c in rgb))
    l2 = min(max(lum + (0.25 * (k / max(n - 1, 1)) - 0.125 if n > 1 else 0.0), 0.15), 0.85)
    return tuple(int(round(255 * c)) for c in colorsys.hls_to_rgb(h, l2, s))


def blueprint(extent_m: float, duration_s: float) -> rrb.Blueprint:
    """The default layout: 3D, plan and map views in tabs beside the plots in tabs, the alert log
    below, the summary, and the time panel on ``sim_time``. ``extent_m``: half-width of the
    traffic area (sets the eyes); ``duration_s``: the plots' time axis spans the whole run."""
    trail = rrb.VisibleTimeRange(TIMELINE, start=rrb.TimeRangeBoundary.cursor_relative(seconds=-TRAIL_WINDOW_S),
                                 end=rrb.TimeRangeBoundary.cursor_relative(seconds=0.0))
    eye_h = 3.0 * max(extent_m, 1000.0) + 13000.0  # the traffic area in view, above FL430
    eye_3d = 1.0 * max(extent_m, 1000.0)  # oblique, from the south-west
    whole = rrb.TimeAxis(view_range=rrb.TimeRange(start=rrb.TimeRangeBoundary.absolute(seconds=0.0),
                                                  end=rrb.TimeRangeBoundary.absolute(seconds=float(duration_s))))
    spatial = rrb.Tabs(
        rrb.Spatial3DView(name=VIEW_3D, origin="/world", overrides={"world/trails": trail},
                          eye_controls=rrb.EyeControls3D(position=(-0.45 * eye_3d, -0.85 * eye_3d, 0.4 * eye_3d),
                                                         look_target=(0.0, 0.0, 0.0), eye_up=(0.0, 0.0, 1.0))),
        rrb.Spatial3DView(name=VIEW_PLAN, origin="/world", overrides={"world/trails": trail},
                          eye_controls=rrb.EyeControls3D(position=(0.0, 0.0, eye_h), look_target=(0.0, 0.0, 0.0),
                                                         eye_up=(0.0, 1.0, 0.0))),
        rrb.MapView(name=VIEW_MAP, origin="/map", overrides={"map/trails": trail}),
    )
    plots = rrb.Tabs(
        rrb.TimeSeriesView(name=VIEW_ALT, origin="/plots/altitude", axis_x=whole),
        rrb.TimeSeriesView(name=VIEW_VV, origin="/plots/vv", axis_x=whole),
        rrb.TimeSeriesView(name=VIEW_AV, origin="/plots/av", axis_x=whole),
        rrb.TimeSeriesView(name=VIEW_FUEL, origin="/plots/fuel_flow", axis_x=whole),
        rrb.TimeSeriesView(name=VIEW_MASS, origin="/plots/mass", axis_x=whole),
        rrb.TimeSeriesView(name=VIEW_WIND, origin="/plots/tailwind", axis_x=whole),
    )
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Vertical(spatial, rrb.TextLogView(name=VIEW_ALERTS, origin="/alerts"), row_shares=[3, 1]),
            rrb.Vertical(plots, rrb.TextDocumentView(name="Scenario", origin="/summary"), row_shares=[3, 1]),
            column_shares=[3, 2],
        ),
        rrb.TimePanel(timeline=TIMELINE),
        collapse_panels=False,
    )


def replay_blueprint(extent_m: float, duration_s: float, prefixes=("real", "sim")) -> rrb.Blueprint:
    """:func:`blueprint`'s layout over several recorders' entities (``<prefix>/world/...``), the
    flights of each prefix together in every view, and a tab of the per-flight errors."""
    trail = rrb.VisibleTimeRange(TIMELINE, start=rrb.TimeRangeBoundary.cursor_relative(seconds=-TRAIL_WINDOW_S),
                                 end=rrb.TimeRangeBoundary.cursor_relative(seconds=0.0))
    whole = rrb.TimeAxis(view_range=rrb.TimeRange(start=rrb.TimeRangeBoundary.absolute(seconds=0.0),
                                                  end=rrb.TimeRangeBoundary.absolute(seconds=float(duration_s))))
    eye_h = 3.0 * max(extent_m, 1000.0) + 13000.0

    def under(path):
        return [f"/{p}/{path}/**" for p in prefixes]

    spatial = rrb.Tabs(
        rrb.Spatial3DView(name=VIEW_3D, origin="/", contents=under("world"),
                          overrides={f"{p}/world/trails": trail for p in prefixes}),
        rrb.Spatial3DView(name=VIEW_PLAN, origin="/", contents=under("world"),
                          overrides={f"{p}/world/trails": trail for p in prefixes},
                          eye_controls=rrb.EyeControls3D(position=(0.0, 0.0, eye_h), look_target=(0.0, 0.0, 0.0),
                                                         eye_up=(0.0, 1.0, 0.0))),
        rrb.MapView(name=VIEW_MAP, origin="/", contents=under("map"),
                    overrides={f"{p}/map/trails": trail for p in prefixes}),
    )
    plots = rrb.Tabs(*(rrb.TimeSeriesView(name=name, origin="/", contents=under(f"plots/{plot}"), axis_x=whole)
                       for name, plot in ((VIEW_ALT, "altitude"), (VIEW_VV, "vv"), (VIEW_AV, "av"),
                                          (VIEW_FUEL, "fuel_flow"), (VIEW_MASS, "mass"),
                                          (VIEW_WIND, "tailwind"))),
                     rrb.TimeSeriesView(name="Errors", origin="/errors", axis_x=whole))
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Vertical(spatial, rrb.TextLogView(name=VIEW_ALERTS, origin="/",
                                                  contents=[f"/{p}/alerts" for p in prefixes]), row_shares=[3, 1]),
            rrb.Vertical(plots, rrb.TextDocumentView(name="Scenario", origin=f"/{prefixes[0]}/summary"),
                         row_shares=[3, 1]),
            column_shares=[3, 2],
        ),
        rrb.TimePanel(timeline=TIMELINE),
        collapse_panels=False,
    )


def _wind_text(sim) -> str:
    scn, wx = sim.scenario, getattr(sim.config, "weather", None)
    arrows = f"; the arrows at the aircraft: where the air goes in {wind_arrow_s(traffic_extent_m(sim)) / 60:.0f} min"
    if wx is not None:
        src = wx.source or {}
        lv = src.get("levels_hpa", [])
        return (f"and temperature from `{src.get('file')}` ({src.get('engine')}): "
                f"{src.get('times_utc', ['?', '?'])[0]} to {src.get('times_utc', ['?', '?'])[-1]}, "
                f"{len(lv)} levels {max(lv, default=0):g} to {min(lv, default=0):g} hPa, "
                f"{src.get('grid_deg', [0])[0]:g} deg grid" + arrows)
    if scn.wind is None:
        return "calm"
    return (f"from {np.degrees(scn.wind.direction_true_rad):.0f} deg true at "
            f"{units.ms_to_kt(scn.wind.speed_ms):.0f} kt" + arrows)


def summary_markdown(sim, state=None, sel=None) -> str:
    """The scenario as a short Markdown document; with the final ``state``, the fuel and CO2 of its
    aircraft ``sel`` (default: replication 0)."""
    scn = sim.scenario
    mix = Counter(sim.types)
    n = sim.n_per_rep
    sep = scn.separation
    lines = [f"# {scn.name}", "", f"`{scn.file}`", "",
             f"* start {scn.start.isoformat()}, {scn.duration_s:g} s at dt {scn.dt_s:g} s",
             f"* {n} flights: " + ", ".join(f"{t} {c} ({100.0 * c / n:.0f} %)" for t, c in sorted(mix.items())),
             f"* separation {units.m_to_nm(sep.horizontal_m):g} NM / {units.m_to_ft(sep.vertical_m):g} ft, "
             f"look-ahead {sep.lookahead_s:g} s",
             f"* vertical model `{scn.vertical_model}`, TAS model `{scn.tas_model}`, "
             f"dT_ISA {scn.dt_isa_k:+g} K",
             "* wind: " + _wind_text(sim),
             f"* runways: {', '.join(scn.runways) or 'none'}; fixes: {', '.join(scn.fixes) or 'none'}",
             "* fuel: " + ("burnt, the mass falls" if scn.fuel else "constant mass (`fuel: false`)")]
    if state is not None:
        sel = np.flatnonzero(np.asarray(sim.setup.rep) == 0) if sel is None else sel
        burnt = np.asarray(state.fuel_burnt)[sel]
        types = np.asarray(sim.types * sim.n_reps)[sel]
        lines += ["", f"## Fuel at t = {state.t:g} s", "", "| type | flights | fuel kg | CO2 kg |",
                  "|---|---:|---:|---:|"]
        for t in sorted(set(sim.types)):
            f = float(burnt[types == t].sum())
            lines.append(f"| {t} | {int((types == t).sum())} | {f:,.0f} | {co2_kg(f):,.0f} |")
        lines.append(f"| all | {n} | {burnt.sum():,.0f} | {co2_kg(float(burnt.sum())):,.0f} |")
    return "\n".join(lines) + "\n"


class RerunRecorder:
    """A run observer: ``recorder(state, monitor)`` each step, then :meth:`finish`.

    ``rec``: the :class:`rerun.RecordingStream` (its sinks: a file, a viewer, ...). ``every``:
    record every K-th step. ``rep``: the replication recorded (a run has one). ``prefix``: the
    entities go under it (``real``, ``sim``: :func:`replay_blueprint`); ``colour``: one colour for
    every aircraft instead of the type colours; ``plots``: which of :data:`PLOTS` to draw.
    """

    def __init__(self, sim, rec: rr.RecordingStream, *, every: int = 1, chunk_s: float = 300.0,
                 vz_scale: float = 1.0, trail_s: float = 10.0, rep: int = 0, prefix: str = "",
                 colour: tuple[int, int, int] | None = None, plots: tuple[str, ...] = PLOTS):
        if not vz_scale > 0:
            raise ValueError(f"vz_scale must be positive, got {vz_scale}")
        self.sim, self.rec = sim, rec
        self.p = f"{prefix.strip('/')}/" if prefix else ""  # every entity under it (replay: real/, sim/)
        self.plots = tuple(plots)
        cfg = getattr(sim, "config", None)  # (a replay's real fleet knows no wind)
        #: wind arrows at the aircraft (a weather file or a uniform wind)
        self.wind = getattr(cfg, "weather", None) is not None or getattr(cfg, "wind_n", 0.0) != 0.0 \
            or getattr(cfg, "wind_e", 0.0) != 0.0
        self.arrow_s = wind_arrow_s(traffic_extent_m(sim)) if self.wind else 0.0
        self.every = max(int(every), 1)
        self.chunk_s, self.vz_scale = float(chunk_s), float(vz_scale)
        self.trail_every = max(int(round(trail_s / (sim.config.dt * self.every))), 1)
        self.sel = np.flatnonzero(np.asarray(sim.setup.rep) == rep)
        n = sim.n_per_rep
        local = np.asarray(sim.setup.ac_id)[self.sel] % n
        self.callsigns = [sim.callsigns[k] for k in local]
        self.types = [sim.types[k] for k in local]
        self.pos_of = np.full(len(sim.setup.rep), -1)
        self.pos_of[self.sel] = np.arange(self.sel.size)
        colours = type_colours(self.types) if colour is None else {t: colour for t in self.types}
        self.rgba = np.array([(*colours[t], 255) for t in self.types], dtype=np.uint8)
        self.labels = np.array([f"{c} {t}" for c, t in zip(self.callsigns, self.types, strict=True)])
        self.groups = {t: np.flatnonzero(np.array(self.types) == t) for t in sorted(set(self.types))}
        o = sim.scenario.origin
        self.lat0, self.lon0 = np.radians(o.lat_deg), np.radians(o.lon_deg)
        self.t0 = sim.scenario.start
        self.k = 0
        self.n_steps = 0
        self._mark = 0
        self.last = None
        self._logged = set()  # (kind, callsign_a, callsign_b, start_s, end_s) sent
        self._reset()
        self._static(colours)

    # ------------------------------------------------------------------ static content
    def _static(self, colours) -> None:
        rec, sim = self.rec, self.sim
        rec.log(self.p + "summary", rr.TextDocument(summary_markdown(sim), media_type=rr.MediaType.MARKDOWN),
                static=True)
        rec.log(self.p + "world/aircraft", rr.Points3D.from_fields(radii=rr.Radius.ui_points(5.0), show_labels=True),
                static=True)
        rec.log(self.p + "world/trails", rr.Points3D.from_fields(radii=rr.Radius.ui_points(1.5)), static=True)
        rec.log(self.p + "map/aircraft", rr.GeoPoints.from_fields(radii=rr.Radius.ui_points(5.0)), static=True)
        rec.log(self.p + "map/trails", rr.GeoPoints.from_fields(radii=rr.Radius.ui_points(1.5)), static=True)
        if self.wind:
            rec.log(self.p + "world/wind", rr.Arrows3D.from_fields(colors=WIND_RGBA, radii=rr.Radius.ui_points(1.5)),
                    static=True)
        for kind, rgba in (("los", LOS_RGBA), ("predicted", PREDICTED_RGBA)):
            rec.log(self.p + f"world/alerts/{kind}",
                    rr.LineStrips3D.from_fields(colors=rgba, radii=rr.Radius.ui_points(2.0)), static=True)
        for plot in self.plots:
            for t, idx in self.groups.items():
                shades = [_shade(colours[t], k, idx.size) for k in range(idx.size)]
                rec.log(self.p + f"plots/{plot}/{t}",
                        rr.SeriesLines(names=[self.callsigns[k] for k in idx], colors=shades), static=True)
        self._runways_and_fixes()

    def _runways_and_fixes(self) -> None:
        rec, scn, su = self.rec, self.sim.scenario, self.sim.setup
        if scn.runways:
            lat, lon = np.asarray(su.rwy_lat, dtype=float), np.asarray(su.rwy_lon, dtype=float)
            z, crs = np.asarray(su.rwy_elev) * self.vz_scale, np.asarray(su.rwy_course_true, dtype=float)

            def along(d_m):  # the points d_m along each runway's course (the WGS-84 geodesic) from its threshold
                lon2, lat2, _ = WGS84.fwd(np.degrees(lon), np.degrees(lat), np.degrees(crs), np.full(lat.shape, d_m))
                return np.radians(np.asarray(lat2, dtype=float)), np.radians(np.asarray(lon2, dtype=float))

            def local(la, lo):
                e, n, _ = enu(la, lo, 0.0, self.lat0, self.lon0, 0.0)
                return np.column_stack([e, n, z])

            end, outer = along(RUNWAY_LENGTH_M), along(-FINAL_NM * units.NM)
            p0 = local(lat, lon)
            names = list(scn.runways)
            rec.log(self.p + "world/runways", rr.LineStrips3D(np.stack([p0, local(*end)], axis=1), labels=names,
                                                     colors=(230, 230, 230), radii=rr.Radius.ui_points(3.0)),
                    static=True)
            rec.log(self.p + "world/runways/final", rr.LineStrips3D(np.stack([local(*outer), p0], axis=1),
                                                           colors=(120, 120, 120), radii=rr.Radius.ui_points(1.0)),
                    static=True)
            geo = np.degrees(np.stack([np.column_stack([lat, lon]), np.column_stack(end)], axis=1))
            rec.log(self.p + "map/runways", rr.GeoLineStrings(lat_lon=geo, colors=(60, 60, 60),
                                                     radii=rr.Radius.ui_points(3.0)), static=True)
        if scn.fixes:
            fx = list(scn.fixes.values())
            flat = np.radians([f.lat_deg for f in fx])
            flon = np.radians([f.lon_deg for f in fx])
            e, n, _ = enu(flat, flon, 0.0, self.lat0, self.lon0, 0.0)
            rec.log(self.p + "world/fixes", rr.Points3D(np.column_stack([e, n, np.zeros_like(e)]),
                                               labels=[f.name for f in fx], colors=(170, 170, 170),
                                               radii=rr.Radius.ui_points(3.0)), static=True)
            rec.log(self.p + "map/fixes", rr.GeoPoints(lat_lon=np.column_stack([[f.lat_deg for f in fx],
                                                                       [f.lon_deg for f in fx]]),
                                              colors=(120, 120, 120), radii=rr.Radius.ui_points(3.0)),
                    static=True)

    # ------------------------------------------------------------------ per step
    def _reset(self) -> None:
        self.b = {k: [] for k in ("t", "active", "lat", "lon", "h", "vv", "av", "fuel_flow", "mass", "los",
                                  "predicted", "wind_n", "wind_e", "track_true")}

    def __call__(self, state, monitor=None) -> None:
        self.last = state
        if self.k % self.every == 0:
            self._add(state, monitor)
        self.k += 1

    def _add(self, st, monitor) -> None:
        """Keep this step's raw arrays (converted a chunk at a time in :meth:`flush`)."""
        sel, b_ = self.sel, self.b
        active = st.spawned[sel] & (st.phase[sel] != LANDED)
        for kind in ("los", "predicted"):
            pairs = getattr(monitor, f"now_{kind}", None) if monitor is not None else None
            if pairs is None or pairs[0].size == 0:
                b_[kind].append(np.zeros((0, 2), np.int64))
                continue
            i, j = self.pos_of[pairs[0]], self.pos_of[pairs[1]]
            ok = (i >= 0) & (j >= 0)
            b_[kind].append(np.column_stack([i[ok], j[ok]]))
        b_["t"].append(st.t)
        b_["active"].append(active)
        for k in ("lat", "lon", "h", "vv", "av", "fuel_flow", "mass"):
            if k in ("lat", "lon", "h") or k in self.plots:  # (a plot's name is its state field, but altitude's)
                b_[k].append(getattr(st, k)[sel])
        if self.wind or "tailwind" in self.plots:
            for k in ("wind_n", "wind_e", "track_true"):
                b_[k].append(getattr(st, k)[sel])
        self.n_steps += 1
        if st.t - b_["t"][0] >= self.chunk_s:
            self.flush(monitor)

    # ------------------------------------------------------------------ sending
    def _times(self, t):
        t = np.asarray(t, dtype=np.float64)
        utc = np.datetime64(self.t0.astimezone(_dt.UTC).replace(tzinfo=None), "ns") + \
            (t * 1e9).astype("timedelta64[ns]")
        return [rr.TimeColumn(TIMELINE, duration=t), rr.TimeColumn(UTC_TIMELINE, timestamp=utc)]

    def flush(self, monitor=None) -> None:
        """Send the buffered steps (and the alerts closed so far) to the recording."""
        b_, rec = self.b, self.rec
        if b_["t"]:
            t = np.asarray(b_["t"])
            act = np.array(b_["active"])  # (T, m)
            lat, lon, h = (np.array(b_[k]) for k in ("lat", "lon", "h"))
            # positions of the flying aircraft only (everything below reads those; a day's replay
            # has a few in ten of its flights in the air at a time)
            fly = np.nonzero(act)
            e, n, _ = enu(lat[fly], lon[fly], 0.0, self.lat0, self.lon0, 0.0)
            xyz = np.zeros((*act.shape, 3), np.float32)  # (T, m, 3)
            xyz[fly] = np.column_stack([e, n, h[fly] * self.vz_scale])
            lat_lon = np.zeros((*act.shape, 2))
            lat_lon[fly] = np.column_stack([np.degrees(lat[fly]), np.degrees(lon[fly])])
            status = np.zeros(act.shape, np.int8)  # 1 predicted conflict, 2 loss of separation
            segs = {}
            for kind, code in (("predicted", 1), ("los", 2)):
                rows = np.repeat(np.arange(t.size), [p.shape[0] for p in b_[kind]])
                ij = np.concatenate(b_[kind]) if rows.size else np.zeros((0, 2), np.int64)
                live = act[rows, ij[:, 0]] & act[rows, ij[:, 1]] if rows.size else np.zeros(0, bool)
                rows, ij = rows[live], ij[live]
                for c in (0, 1):
                    np.maximum.at(status, (rows, ij[:, c]), code)
                segs[kind] = (np.stack([xyz[rows, ij[:, 0]], xyz[rows, ij[:, 1]]], axis=1),
                              np.bincount(rows, minlength=t.size))
            counts = act.sum(axis=1)
            rr_, cc = np.nonzero(act)  # row-major: each row's active aircraft in order
            pos = xyz[rr_, cc]
            rgba = self.rgba[cc].copy()
            st_ = status[rr_, cc]
            rgba[st_ == 1] = PREDICTED_RGBA
            rgba[st_ == 2] = LOS_RGBA
            times = self._times(t)
            rec.send_columns(self.p + "world/aircraft", indexes=times,
                             columns=rr.Points3D.columns(positions=pos, colors=rgba,
                                                         labels=self.labels[cc]).partition(counts))
            rec.send_columns(self.p + "map/aircraft", indexes=times,
                             columns=rr.GeoPoints.columns(positions=lat_lon[rr_, cc], colors=rgba).partition(counts))
            # trails: every trail_every-th recorded step, on the global step count so chunks agree
            steps = np.arange(self.n_steps - t.size, self.n_steps)
            tr = np.flatnonzero(steps % self.trail_every == 0)
            if tr.size:
                tact = act[tr]
                tr_, tcc = np.nonzero(tact)
                trgba = (self.rgba[tcc] * np.array([1, 1, 1, 0.6])).astype(np.uint8)
                ttimes = self._times(t[tr])
                tc = tact.sum(axis=1)
                rec.send_columns(self.p + "world/trails", indexes=ttimes,
                                 columns=rr.Points3D.columns(positions=xyz[tr][tr_, tcc], colors=trgba).partition(tc))
                rec.send_columns(self.p + "map/trails", indexes=ttimes,
                                 columns=rr.GeoPoints.columns(positions=lat_lon[tr][tr_, tcc],
                                                              colors=trgba).partition(tc))
            for kind in ("los", "predicted"):
                strips, n_seg = segs[kind]
                rec.send_columns(self.p + f"world/alerts/{kind}", indexes=times,  # (n, 2, 3): rerun's numpy path
                                 columns=rr.LineStrips3D.columns(strips=strips).partition(n_seg))
            if self.wind:  # arrows from each flying aircraft, the way its air moves (east, north)
                w_e, w_n = np.array(b_["wind_e"])[rr_, cc], np.array(b_["wind_n"])[rr_, cc]
                vec = np.column_stack([w_e, w_n, np.zeros_like(w_e)]).astype(np.float32) * self.arrow_s
                rec.send_columns(self.p + "world/wind", indexes=times,
                                 columns=rr.Arrows3D.columns(origins=pos, vectors=vec).partition(counts))
            nan = np.float32(np.nan)
            convert = {"altitude": lambda: units.m_to_ft(h), "vv": lambda: units.ms_to_fpm(np.array(b_["vv"])),
                       "av": lambda: units.ms2_to_fpm_s(np.array(b_["av"])),
                       "fuel_flow": lambda: np.array(b_["fuel_flow"]), "mass": lambda: np.array(b_["mass"]),
                       "tailwind": lambda: units.ms_to_kt(along_track_wind(
                           np.array(b_["wind_n"]), np.array(b_["wind_e"]), np.array(b_["track_true"])))}
            plots = {p: convert[p]() for p in self.plots}
            for plot, vals in plots.items():
                vals = np.where(act, vals, nan).astype(np.float32)  # (T, m); NaN: not flying
                for typ, g in self.groups.items():
                    rec.send_columns(self.p + f"plots/{plot}/{typ}", indexes=times,
                                     columns=rr.Scalars.columns(scalars=vals[:, g].reshape(-1)).partition(
                                         np.full(t.size, g.size)))
            self._reset()
        if monitor is not None:
            ev, self._mark = monitor.tracker.emitted_since(self._mark)
            self._alerts(ev)

    def _alerts(self, events) -> None:
        """Text-log entries of closed events not logged yet: a warning at the start, an info at
        the end (the rows of ``alerts.csv``, so the two agree)."""
        if not len(events):
            return
        events = events[np.isin(events["a"], np.asarray(self.sim.setup.ac_id)[self.sel])]
        def key(r):
            return r.kind, r.callsign_a, r.callsign_b, r.start_s, r.end_s

        rows = [r for r in alert_rows(events, self.sim) if key(r) not in self._logged]
        if not rows:
            return
        t, text, level = [], [], []
        for r in rows:
            self._logged.add(key(r))
            if r.kind == "min_mass":
                t.append(r.start_s)
                text.append(f"{r.callsign_a} reached its minimum mass (BADA); flies on at that mass")
                level.append("WARN")
                continue
            what = "loss of separation" if r.kind == "los" else "predicted conflict"
            pair = f"{r.callsign_a} / {r.callsign_b}"
            t += [r.start_s, r.end_s]
            text += [f"{what} {pair} starts",
                     f"{what} {pair} ends after {r.end_s - r.start_s:g} s: min {r.min_h_nm:.2f} NM / "
                     f"{r.min_v_ft:.0f} ft at t = {r.t_min_s:g} s"]
            level += ["WARN", "INFO"]
        order = np.argsort(np.asarray(t), kind="stable")
        self.rec.send_columns(self.p + "alerts", indexes=self._times(np.asarray(t)[order]),
                              columns=rr.TextLog.columns(text=np.asarray(text)[order],
                                                         level=np.asarray(level)[order]))

    def finish(self, events=None) -> None:
        """Send what is buffered and the alerts not sent yet (``events``: the run's final events,
        the open ones closed at the end)."""
        self.flush(None)
        if events is not None:
            self._alerts(events)
        if self.last is not None:  # (static again: the last write is the one shown)
            self.rec.log(self.p + "summary", rr.TextDocument(summary_markdown(self.sim, self.last, self.sel),
                                                    media_type=rr.MediaType.MARKDOWN), static=True)
