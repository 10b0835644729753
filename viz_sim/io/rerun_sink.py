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
  distances, time of minimum; a wake infringement names follower and leader and its wake minimum),
  and a warning when a flight reaches its minimum mass: the same events as ``alerts.csv``.
* ``summary``: a Markdown document of the scenario (name, fleet mix, settings), with the fuel and
  CO2 totals per type once the run has ended.
"""

from __future__ import annotations

import colorsys
import datetime as _dt
import math
from collections import Counter

import numpy as np
import rerun as rr

from viz_sim import units
from viz_sim.errors import VizSimError
from viz_sim.io.datablock import TRANSITION_FT, data_blocks, declutter, level_text, priority
from viz_sim.io.extent import traffic_en, traffic_extent_m
from viz_sim.io.ground import ground_provenance
from viz_sim.io.rerun_context import log_context
from viz_sim.io.rerun_layout import TIMELINE, UTC_TIMELINE, Frame
from viz_sim.io.tables import alert_rows
from viz_sim.performance.fuel import co2_kg
from viz_sim.physics.geodesy import enu
from viz_sim.sim.guidance import along_track_wind
from viz_sim.sim.state import LANDED, PHASE_NAMES

#: the alert log's words for each event kind
ALERT_WHAT = {"los": "loss of separation", "predicted": "predicted conflict", "wake": "wake infringement"}
LOS_RGBA = (230, 30, 30, 255)
PREDICTED_RGBA = (255, 150, 0, 255)
ZONE_ALPHA = 60  # the protected zones' opacity (of 255): a see-through fill with its rims drawn
#: distinct, colour-blind-friendly type colours (Okabe-Ito, then Tableau), cycled by type
PALETTE = [(0, 114, 178), (0, 158, 115), (204, 121, 167), (86, 180, 233), (240, 228, 66),
           (148, 103, 189), (140, 86, 75), (127, 127, 127), (188, 189, 34), (23, 190, 207)]
#: the time-series plots under plots/ (converted in :meth:`flush`); "tailwind": the wind along the
#: track, kt (negative: a headwind)
PLOTS = ("altitude", "vv", "av", "fuel_flow", "mass", "tailwind")
#: ``--plots auto``: one series per aircraft up to this many aircraft in the recording, above it
#: per type the median and the 5-95 % band (a legend of hundreds of series is unreadable, and the
#: plots were most of a large recording)
PLOT_AIRCRAFT_MAX = 100
#: ``--colour-by altitude``: matplotlib's turbo over 0 ft .. ALT_COLOUR_TOP_FT
ALT_COLOUR_TOP_FT = 40000.0
#: the flight strips list at most this many aircraft (alerts first, then the lowest), and above
#: STRIPS_EVERY_N aircraft they are written every STRIPS_EVERY_S instead of every recorded step
STRIPS_MAX_ROWS, STRIPS_EVERY_N, STRIPS_EVERY_S = 60, 200, 10.0
#: a chunk is sent when it holds this many aircraft-steps (memory stays bounded for large fleets)
CHUNK_ROWS = 2_000_000
#: a wind arrow is the way the air moves in a time that draws a 100 kt wind a tenth of the traffic
#: area's half-width long (rounded to whole minutes)
WIND_ARROW_FRACTION, WIND_ARROW_REF_MS = 0.1, 100.0 * units.KT
WIND_RGBA = (90, 170, 255, 200)
#: an arrival manager's planned holds and dog-legs (the paths its delays are flown on)
HOLD_RGBA, DOGLEG_RGBA = (255, 200, 60, 160), (80, 220, 200, 160)
DROP_ALPHA = 110  # the drop lines' opacity
COARSE_PX, COARSE_SPEED_MS = 2.0, 250.0  # (see RerunRecorder.coarse_every)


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


def summary_markdown(sim, state=None, sel=None, colour_by: str = "type",
                     transition_ft: float = TRANSITION_FT) -> str:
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
             "* fuel: " + ("burnt, the mass falls" if scn.fuel else "constant mass (`fuel: false`)"),
             "", "## Reading the picture", "",
             "* data block: `callsign type / level trend speed`: `BAW12 A320 / 085↓ 210` is FL085 descending at 210 kt "
             f"ground speed (`A045`: 4,500 ft, at or below the {transition_ft:,.0f} ft transition altitude)",
             "* where labels would overlap, the aircraft in alert, else the lowest, keeps its label and shows "
             "`+k` for the k it hides; hover or click an aircraft for its type, phase, mass, fuel flow and Vv",
             "* colour: " + ("the aircraft's type (red: loss of separation, orange: predicted conflict)"
                             if colour_by == "type" else
                             f"altitude, matplotlib's turbo from 0 ft (dark blue) to {ALT_COLOUR_TOP_FT:,.0f} ft "
                             "(red); alerts red and orange"),
             "* under the aircraft: drop lines to the ground; translucent cylinders: the protected zones "
             "(horizontal minimum's radius, vertical minimum's half-height) of the aircraft in alert; orange "
             "dots joined: where a predicted conflict's pair will be at its closest approach",
             f"* ground: {ground_provenance()}; range rings every 10 NM about the origin; runways with their "
             "extended centrelines, a tick every NM"]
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


def traffic_frame(sim) -> Frame:
    """The box the cameras open on before anything has flown: where the scenario's flights start,
    their waypoints, the fixes and the runways with their finals."""
    e, n = traffic_en(sim, finals=False)  # (a final's far end is often empty: the box the traffic fills)
    return Frame.of_points(e, n)


def label_box_m(frame: Frame) -> tuple[float, float]:
    """A data block's box on the ground (m) at the default plan camera on ``frame``: the declutter's scale."""
    from viz_sim.io.datablock import LABEL_H_PX, LABEL_W_PX

    mpp = frame.m_per_px()
    return LABEL_W_PX * mpp, LABEL_H_PX * mpp


def altitude_colours(alt_ft) -> np.ndarray:
    """RGBA (uint8) of altitudes on matplotlib's turbo colour map, 0 ft to ALT_COLOUR_TOP_FT."""
    from matplotlib import colormaps

    x = np.clip(np.asarray(alt_ft, dtype=float) / ALT_COLOUR_TOP_FT, 0.0, 1.0)
    return (colormaps["turbo"](x) * 255.0).round().astype(np.uint8)


def row_percentiles(vals, qs) -> np.ndarray:
    """Per row of ``vals`` (T, m) the percentiles ``qs`` of its finite values (numpy's default
    linear interpolation, as ``np.nanpercentile``), NaN for a row without any: (T, len(qs))."""
    v = np.sort(np.asarray(vals, dtype=np.float64), axis=1)  # (NaN sorts last)
    k = np.isfinite(v).sum(axis=1)
    out = np.full((v.shape[0], len(qs)), np.nan)
    ok = k > 0
    rows = np.flatnonzero(ok)
    for c, q in enumerate(qs):
        x = (k[ok] - 1) * (q / 100.0)
        lo = np.floor(x).astype(np.int64)
        hi = np.minimum(lo + 1, k[ok] - 1)
        out[ok, c] = v[rows, lo] + (v[rows, hi] - v[rows, lo]) * (x - lo)
    return out.astype(np.float32)


def _any_columns(counts, **fields) -> list:
    """Rerun component columns of named values (what the viewer shows on hovering an instance),
    ``counts[r]`` of them at row r: built as arrow list arrays in one go (``rr.AnyValues.columns``
    converts element by element)."""
    import pyarrow as pa

    offsets = np.concatenate([[0], np.cumsum(counts)]).astype(np.int32)
    return [rr.ComponentColumn(name, _ArrowBatch(name, v if isinstance(v, pa.Array) else pa.array(v)),
                               offsets=offsets) for name, v in fields.items()]


def segments_column(a, b, counts):
    """LineStrips3D's strips as a column of two-point strips from ``a`` to ``b`` ((k, 3) each),
    ``counts[r]`` of them at row r, built as one arrow array (Rerun's converter loops per strip)."""
    import pyarrow as pa

    k = a.shape[0]
    pts = np.stack([a, b], axis=1).astype(np.float32).reshape(-1)
    point = pa.list_(pa.field("item", pa.float32(), nullable=False), 3)
    inner = pa.FixedSizeListArray.from_arrays(pa.array(pts), type=point)
    strips = pa.ListArray.from_arrays(pa.array(np.arange(0, 2 * k + 1, 2, dtype=np.int32)), inner,
                                      type=pa.list_(pa.field("item", point, nullable=False)))
    offsets = np.concatenate([[0], np.cumsum(counts)]).astype(np.int32)
    return rr.ComponentColumn(rr.LineStrips3D.descriptor_strips(),
                              _ArrowBatch(rr.LineStrips3D.descriptor_strips(), strips), offsets=offsets)


class _ArrowBatch:
    """An arrow array as a Rerun component batch (no conversion on the way)."""

    def __init__(self, name, array):
        self.descriptor = rr.ComponentDescriptor(name) if isinstance(name, str) else name
        self.array = array

    def component_descriptor(self):
        return self.descriptor

    def as_arrow_array(self):
        return self.array


def _cells(values, fmt: str) -> list[str]:
    """Table cells of numbers, a dash where there is none (NaN: a real flight's IAS or fuel)."""
    return [fmt.format(v) if math.isfinite(v) else "—" for v in np.asarray(values, dtype=float).tolist()]


class RerunRecorder:
    """A run observer: ``recorder(state, monitor)`` each step, then :meth:`finish`.

    ``rec``: the :class:`rerun.RecordingStream` (its sinks: a file, a viewer, ...). ``every``:
    record every K-th step. ``rep``: the replication recorded (a run has one). ``prefix``: the
    entities go under it (``real``, ``sim``: a replay); ``colour``: one colour for every aircraft
    instead of the type colours; ``plots``: which of :data:`PLOTS` to draw. ``labels``: the data
    blocks (``full``, ``callsign``, ``none``); ``colour_by``: ``type`` or ``altitude``;
    ``plot_mode``: ``auto``, ``aircraft`` or ``types`` (:data:`PLOT_AIRCRAFT_MAX`); ``follow``: a
    callsign the follow view tracks;
    ``transition_ft``: the data blocks' transition altitude; ``ground``: draw the Natural Earth layer;
    ``frame``: the box the traffic is expected in (default: the scenario's, :func:`traffic_frame`).
    :attr:`frame` is the box the recorded aircraft flew in (for :meth:`Recording.reframe`).
    """

    def __init__(self, sim, rec: rr.RecordingStream, *, every: int = 1, chunk_s: float = 300.0,
                 vz_scale: float = 1.0, trail_s: float = 10.0, rep: int = 0, prefix: str = "",
                 colour: tuple[int, int, int] | None = None, plots: tuple[str, ...] = PLOTS,
                 labels: str = "full", colour_by: str = "type", plot_mode: str = "auto",
                 follow: str | None = None, transition_ft: float = TRANSITION_FT, ground: bool = True,
                 frame: Frame | None = None):
        if not vz_scale > 0:
            raise ValueError(f"vz_scale must be positive, got {vz_scale}")
        self.sim, self.rec = sim, rec
        self.p = f"{prefix.strip('/')}/" if prefix else ""  # every entity under it (replay: real/, sim/)
        cfg = getattr(sim, "config", None)  # (a replay's real fleet knows no wind)
        #: wind arrows at the aircraft (a weather file or a uniform wind)
        self.wind = getattr(cfg, "weather", None) is not None or getattr(cfg, "wind_n", 0.0) != 0.0 \
            or getattr(cfg, "wind_e", 0.0) != 0.0
        #: (in calm air the tailwind is 0 everywhere: no plot of it)
        self.plots = tuple(q for q in plots if q != "tailwind" or self.wind)
        self.arrow_s = wind_arrow_s(traffic_extent_m(sim)) if self.wind else 0.0
        self.every = max(int(every), 1)
        self.chunk_s, self.vz_scale = float(chunk_s), float(vz_scale)
        self.dt_rec = sim.config.dt * self.every
        self.trail_every = max(int(round(trail_s / self.dt_rec)), 1)
        self.sel = np.flatnonzero(np.asarray(sim.setup.rep) == rep)
        contiguous = self.sel.size and self.sel[-1] - self.sel[0] + 1 == self.sel.size
        #: how a state's arrays are cut to the recorded aircraft (a slice copies least)
        self._cut = slice(int(self.sel[0]), int(self.sel[-1]) + 1) if contiguous else self.sel
        n = sim.n_per_rep
        local = np.asarray(sim.setup.ac_id)[self.sel] % n
        self.callsigns = [sim.callsigns[k] for k in local]
        self.types = [sim.types[k] for k in local]
        m = len(self.callsigns)
        self.pos_of = np.full(len(sim.setup.rep), -1)
        self.pos_of[self.sel] = np.arange(self.sel.size)
        colours = type_colours(self.types) if colour is None else {t: colour for t in self.types}
        self.rgba = np.array([(*colours[t], 255) for t in self.types], dtype=np.uint8).reshape(-1, 4)
        self.label_mode, self.colour_by, self.transition_ft = labels, colour_by, float(transition_ft)
        self.head = np.array([f"{c} {t}" if labels == "full" else c
                              for c, t in zip(self.callsigns, self.types, strict=True)], dtype=object)
        self.type_arr = np.array(self.types, dtype=object)
        self.callsign_arr = np.array(self.callsigns, dtype=object)
        self.groups = {t: np.flatnonzero(self.type_arr == t) for t in sorted(set(self.types))}
        self.per_aircraft = plot_mode == "aircraft" or (plot_mode == "auto" and m <= PLOT_AIRCRAFT_MAX)
        self.follow = None
        if follow is not None:
            if follow not in self.callsigns:
                near = ", ".join(sorted(self.callsigns)[:8]) + (", ..." if m > 8 else "")
                raise VizSimError(f"no flight with callsign {follow!r}; expected one of {near}", field="--follow")
            self.follow = self.callsigns.index(follow)
        sep = sim.scenario.separation
        self.h_sep, self.v_sep = float(sep.horizontal_m), float(sep.vertical_m)
        o = sim.scenario.origin
        self.lat0, self.lon0 = np.radians(o.lat_deg), np.radians(o.lon_deg)
        self.t0 = sim.scenario.start
        self.frame0 = frame if frame is not None else traffic_frame(sim)
        mpp = self.frame0.m_per_px()
        self.label_box = label_box_m(self.frame0)
        self.strips_every = 1 if m <= STRIPS_EVERY_N else max(int(round(STRIPS_EVERY_S / self.dt_rec)), 1)
        #: the drop lines, the map's points and the declutter decisions are renewed every
        #: coarse_every-th recorded step: as often as an airliner (250 m/s) moves COARSE_PX pixels
        #: at the default plan camera (every step in a terminal area; every ~15 s over a continent)
        self.coarse_every = max(int(COARSE_PX * mpp / (COARSE_SPEED_MS * self.dt_rec)), 1)
        self._hidden_last = np.zeros(m, np.int64)
        #: recorded steps per chunk: chunk_s of simulated time, at most CHUNK_ROWS aircraft-steps
        self._cap = max(min(int(self.chunk_s / self.dt_rec) + 1, CHUNK_ROWS // max(m, 1)), 1)
        #: the aircraft's class ids (their index here): hovering one shows its class, "callsign type"
        self.classes = m <= np.iinfo(np.uint16).max
        self.k = 0
        self.n_steps = 0
        self._mark = 0
        self.last = None
        self._seen = [np.inf, -np.inf, np.inf, -np.inf, 0.0]  # e0, e1, n0, n1, top of what was recorded
        self._logged = set()  # (kind, callsign_a, callsign_b, start_s, end_s) sent
        self._reset()
        self._static(colours, ground)

    @staticmethod
    def phase_dict(codes):
        """Phase codes as an arrow dictionary array of their names (one byte per aircraft-step)."""
        import pyarrow as pa

        return pa.DictionaryArray.from_arrays(pa.array(np.asarray(codes, dtype=np.int8)), pa.array(PHASE_NAMES))

    @property
    def frame(self) -> Frame:
        """The box the recorded aircraft flew in, with the runways (before anything was recorded:
        the scenario's)."""
        e0, e1, n0, n1, top = self._seen
        if not np.isfinite(e0):
            return self.frame0
        seen = Frame(e0, e1, n0, n1, top)
        su = self.sim.setup
        if getattr(su, "rwy_lat", None) is not None and np.size(su.rwy_lat):  # (and the runways)
            e, n, _ = enu(np.asarray(su.rwy_lat, float), np.asarray(su.rwy_lon, float), 0.0, self.lat0, self.lon0, 0.0)
            seen = seen.union(Frame.of_points(e, n, min_half_m=0.0))
        return seen

    # ------------------------------------------------------------------ static content
    def _static(self, colours, ground) -> None:
        rec, sim, p = self.rec, self.sim, self.p
        rec.log(p + "summary", rr.TextDocument(summary_markdown(sim, colour_by=self.colour_by,
                                                                transition_ft=self.transition_ft),
                                               media_type=rr.MediaType.MARKDOWN), static=True)
        # (--labels none hides the annotation classes' labels too, which show where a point has none)
        rec.log(p + "world/aircraft", rr.Points3D.from_fields(radii=rr.Radius.ui_points(5.0),
                                                              show_labels=self.label_mode != "none"), static=True)
        if self.classes:
            rec.log(p + "world/aircraft", rr.AnnotationContext([
                rr.ClassDescription(info=rr.AnnotationInfo(id=k, label=f"{c} {t}", color=tuple(self.rgba[k, :3])))
                for k, (c, t) in enumerate(zip(self.callsigns, self.types, strict=True))]), static=True)
        rec.log(p + "world/trails", rr.Points3D.from_fields(radii=rr.Radius.ui_points(1.5)), static=True)
        rec.log(p + "world/drop", rr.LineStrips3D.from_fields(radii=rr.Radius.ui_points(0.6)), static=True)
        rec.log(p + "map/aircraft", rr.GeoPoints.from_fields(radii=rr.Radius.ui_points(5.0)), static=True)
        rec.log(p + "map/trails", rr.GeoPoints.from_fields(radii=rr.Radius.ui_points(1.5)), static=True)
        if self.follow is not None:
            rec.log(p + "world/follow", rr.Points3D.from_fields(radii=rr.Radius.ui_points(9.0),  # (a ring about it)
                                                                colors=(255, 255, 255, 70)), static=True)
        if self.wind:
            rec.log(p + "world/wind", rr.Arrows3D.from_fields(colors=WIND_RGBA, radii=rr.Radius.ui_points(1.5)),
                    static=True)
        for kind, rgba in (("los", LOS_RGBA), ("predicted", PREDICTED_RGBA)):
            rec.log(p + f"world/alerts/{kind}",
                    rr.LineStrips3D.from_fields(colors=rgba, radii=rr.Radius.ui_points(2.0)), static=True)
            rec.log(p + f"world/alerts/zones/{kind}",
                    rr.Cylinders3D.from_fields(colors=(*rgba[:3], ZONE_ALPHA),
                                               fill_mode="transparentfillmajorwireframe",
                                               line_radii=rr.Radius.ui_points(0.8)), static=True)
        rec.log(p + "world/alerts/cpa", rr.LineStrips3D.from_fields(colors=PREDICTED_RGBA,
                                                                   radii=rr.Radius.ui_points(1.5)), static=True)
        rec.log(p + "world/alerts/cpa/points", rr.Points3D.from_fields(colors=PREDICTED_RGBA,
                                                                      radii=rr.Radius.ui_points(3.5)), static=True)
        for plot in self.plots:
            for t, idx in self.groups.items():
                if self.per_aircraft:
                    shades = [_shade(colours[t], k, idx.size) for k in range(idx.size)]
                    lines = rr.SeriesLines(names=[self.callsigns[k] for k in idx], colors=shades)
                else:  # the median, and the 5 and 95 % percentiles thinner
                    c = colours[t]
                    lines = rr.SeriesLines(names=[f"{t} median", f"{t} 5 %", f"{t} 95 %"],
                                           colors=[c, _shade(c, 0, 2), _shade(c, 1, 2)], widths=[2.0, 0.75, 0.75])
                rec.log(p + f"plots/{plot}/{t}", lines, static=True)
        log_context(rec, p, sim, self.frame0, self.vz_scale, ground=ground)

    # ------------------------------------------------------------------ per step
    _FIELDS = ("lat", "lon", "h", "vv", "gs", "track_true", "ias", "hdg_mag", "phase", "mass", "fuel_flow",
               "fuel_burnt")

    def _reset(self) -> None:
        """A new chunk: lists for the alert pairs, and (made at the chunk's first step, from its
        state's dtypes) one (rows, aircraft) array per field, filled a row per recorded step. Each
        chunk has arrays of its own: what was sent may still be read by the recording stream."""
        self.b = {k: [] for k in ("los", "predicted", "t_cpa")}
        self._row = 0

    def _buffers(self, st, fields) -> None:
        cap, m = self._cap, self.sel.size
        self.b["t"] = np.empty(cap)
        self.b["active"] = np.empty((cap, m), bool)
        for k in fields:
            self.b[k] = np.empty((cap, m), getattr(st, k).dtype)

    def __call__(self, state, monitor=None) -> None:
        self.last = state
        if self.k % self.every == 0:
            self._add(state, monitor)
        self.k += 1

    def _add(self, st, monitor) -> None:
        """Keep this step's raw arrays (converted a chunk at a time in :meth:`flush`)."""
        sel, b_, r = self._cut, self.b, self._row
        fields = self._FIELDS + (("av",) if "av" in self.plots else ()) + \
            (("wind_n", "wind_e") if self.wind or "tailwind" in self.plots else ())
        if r == 0:
            self._buffers(st, fields)
        for kind in ("los", "predicted"):
            pairs = getattr(monitor, f"now_{kind}", None) if monitor is not None else None
            if pairs is None or pairs[0].size == 0:
                b_[kind].append(np.zeros((0, 2), np.int64))
                if kind == "predicted":
                    b_["t_cpa"].append(np.zeros(0))
                continue
            i, j = self.pos_of[pairs[0]], self.pos_of[pairs[1]]
            ok = (i >= 0) & (j >= 0)
            b_[kind].append(np.column_stack([i[ok], j[ok]]))
            if kind == "predicted":
                t_cpa = getattr(monitor, "now_predicted_t_cpa", None)
                b_["t_cpa"].append(np.asarray(t_cpa)[ok] if t_cpa is not None and len(t_cpa) == ok.size
                                   else np.full(int(ok.sum()), st.t))
        b_["t"][r] = st.t
        np.logical_and(st.spawned[sel], st.phase[sel] != LANDED, out=b_["active"][r])
        for k in fields:
            b_[k][r] = getattr(st, k)[sel]
        self.n_steps += 1
        self._row = r + 1
        if self._row == self._cap or st.t - b_["t"][0] >= self.chunk_s:
            self.flush(monitor)

    # ------------------------------------------------------------------ sending
    def _times(self, t):
        t = np.asarray(t, dtype=np.float64)
        utc = np.datetime64(self.t0.astimezone(_dt.UTC).replace(tzinfo=None), "ns") + \
            (t * 1e9).astype("timedelta64[ns]")
        return [rr.TimeColumn(TIMELINE, duration=t), rr.TimeColumn(UTC_TIMELINE, timestamp=utc)]

    def flush(self, monitor=None) -> None:
        """Send the buffered steps (and the alerts closed so far) to the recording."""
        b_, r = self.b, self._row
        if r:
            self._send_chunk({k: (v if isinstance(v, list) else v[:r]) for k, v in b_.items()})
            self._reset()
        if monitor is not None:
            ev, self._mark = monitor.emitted_since(self._mark)
            self._alerts(ev)

    def _send_chunk(self, b_) -> None:
        rec, p = self.rec, self.p
        t = b_["t"]
        act = b_["active"]  # (T, m)
        arr = {k: b_[k] for k in self._FIELDS}
        lat, lon, h = arr["lat"], arr["lon"], arr["h"]
        steps = np.arange(self.n_steps - t.size, self.n_steps)  # the global recorded-step count
        coarse = steps % self.coarse_every == 0
        # positions of the flying aircraft only (everything below reads those; a day's replay
        # has a few in ten of its flights in the air at a time)
        fly = np.nonzero(act)
        e, n, _ = enu(lat[fly], lon[fly], 0.0, self.lat0, self.lon0, 0.0)
        xyz = np.zeros((*act.shape, 3), np.float32)  # (T, m, 3)
        xyz[fly] = np.column_stack([e, n, h[fly] * self.vz_scale])
        if e.size:
            s = self._seen
            s[:] = [min(s[0], e.min()), max(s[1], e.max()), min(s[2], n.min()), max(s[3], n.max()),
                    max(s[4], float(h[fly].max()) * self.vz_scale)]
        status = np.zeros(act.shape, np.int8)  # 1 predicted conflict, 2 loss of separation
        pairs = {}
        for kind, code in (("predicted", 1), ("los", 2)):
            rows = np.repeat(np.arange(t.size), [q.shape[0] for q in b_[kind]])
            ij = np.concatenate(b_[kind]) if rows.size else np.zeros((0, 2), np.int64)
            live = act[rows, ij[:, 0]] & act[rows, ij[:, 1]] if rows.size else np.zeros(0, bool)
            extra = np.concatenate(b_["t_cpa"])[live] if kind == "predicted" and rows.size else np.zeros(0)
            rows, ij = rows[live], ij[live]
            for c in (0, 1):
                np.maximum.at(status, (rows, ij[:, c]), code)
            pairs[kind] = (rows, ij, extra)
        counts = act.sum(axis=1)
        rr_, cc = np.nonzero(act)  # row-major: each row's active aircraft in order
        pos = xyz[rr_, cc]
        h_f = h[rr_, cc]
        st_ = status[rr_, cc]
        rgba = self.rgba[cc].copy() if self.colour_by == "type" else altitude_colours(units.m_to_ft(h_f))
        rgba[st_ == 1] = PREDICTED_RGBA
        rgba[st_ == 2] = LOS_RGBA
        times = self._times(t)
        vv_f = arr["vv"][rr_, cc]
        cols = rr.Points3D.columns(positions=pos, colors=rgba, class_ids=cc.astype(np.uint16) if self.classes
                                   else None).partition(counts)
        if self.label_mode != "none":
            # (the views open on where the traffic flew: a box that grows as it flies beyond the scenario's)
            self.label_box = label_box_m(self.frame0.union(self.frame))
            cols = [*cols, *rr.Points3D.columns(labels=self._labels(act, coarse, st_, pos, h_f, vv_f, rr_, cc,
                                                                    arr["gs"][rr_, cc])).partition(counts)]
        # what hovering an aircraft shows besides its class (callsign and type)
        hover = _any_columns(counts, phase=self.phase_dict(arr["phase"][rr_, cc]),
                             vv_fpm=np.round(units.ms_to_fpm(vv_f)).astype(np.float32),
                             mass_kg=np.round(arr["mass"][rr_, cc]).astype(np.float32),
                             fuel_flow_kg_s=arr["fuel_flow"][rr_, cc].astype(np.float32))
        rec.send_columns(p + "world/aircraft", indexes=times, columns=[*cols, *hover])
        self._coarse(t, coarse, act, xyz, status, lat, lon, h)
        if self.follow is not None:
            f = act[:, self.follow]
            rec.send_columns(p + "world/follow", indexes=times,
                             columns=rr.Points3D.columns(positions=xyz[f, self.follow]).partition(f.astype(np.int64)))
        self._trails(t, act, xyz, lat, lon, h)
        self._alert_marks(t, times, pairs, xyz, arr, act)
        self._strips(t, act, status, arr)
        if self.wind:  # arrows from each flying aircraft, the way its air moves (east, north)
            w_e, w_n = b_["wind_e"][rr_, cc], b_["wind_n"][rr_, cc]
            vec = np.column_stack([w_e, w_n, np.zeros_like(w_e)]).astype(np.float32) * self.arrow_s
            rec.send_columns(p + "world/wind", indexes=times,
                             columns=rr.Arrows3D.columns(origins=pos, vectors=vec).partition(counts))
        self._plots(times, act, h, arr, b_)

    def _coarse(self, t, coarse, act, xyz, status, lat, lon, h) -> None:
        """The drop lines (aircraft to ground) and the map's points, every coarse_every-th step."""
        cr = np.flatnonzero(coarse)
        if not cr.size:
            return
        c_act = act[cr]
        c_rr, c_cc = np.nonzero(c_act)
        c_pos = xyz[cr][c_rr, c_cc]
        c_counts = c_act.sum(axis=1)
        c_times = self._times(t[cr])
        ground = c_pos.copy()
        ground[:, 2] = 0.0
        colour = (self.rgba[c_cc] if self.colour_by == "type" else
                  altitude_colours(units.m_to_ft(h[cr][c_rr, c_cc]))).copy()
        colour[:, 3] = DROP_ALPHA
        self.rec.send_columns(self.p + "world/drop", indexes=c_times,
                              columns=[segments_column(c_pos, ground, c_counts),
                                       *rr.LineStrips3D.columns(colors=colour).partition(c_counts)])
        c_status = status[cr][c_rr, c_cc]
        colour[:, 3] = 255
        colour[c_status == 1] = PREDICTED_RGBA
        colour[c_status == 2] = LOS_RGBA
        lat_lon = np.column_stack([np.degrees(lat[cr][c_rr, c_cc]), np.degrees(lon[cr][c_rr, c_cc])])
        self.rec.send_columns(self.p + "map/aircraft", indexes=c_times,
                              columns=rr.GeoPoints.columns(positions=lat_lon, colors=colour).partition(c_counts))

    def _labels(self, act, coarse, st_, pos, h_f, vv_f, rr_, cc, gs_f):
        """The data blocks of the flying aircraft (row-major, as ``rr_, cc``): the declutter rule
        decided every coarse_every-th recorded step (and held between, per aircraft), the text of
        the shown ones made every step."""
        import pyarrow as pa

        T, m = act.shape
        dec = coarse[rr_]
        held = np.zeros((T + 1, m), np.int64)  # row 0: what the previous chunk decided last
        held[0] = self._hidden_last
        if dec.any():
            d_counts = np.bincount(rr_[dec], minlength=T)[coarse]
            held[rr_[dec] + 1, cc[dec]] = declutter(pos[dec, 0], pos[dec, 1], priority(st_[dec], h_f[dec]),
                                                    d_counts, self.label_box)
        src = np.maximum.accumulate(np.where(np.concatenate([[True], coarse]), np.arange(T + 1), 0))
        hidden = held[src[rr_ + 1], cc]  # (each row's last decided row)
        self._hidden_last = held[src[-1]]
        show = np.flatnonzero(hidden >= 0)
        text = data_blocks(self.head[cc[show]], h_f[show], vv_f[show], gs_f[show], self.label_mode,
                           self.transition_ft, hidden[show])
        where = np.full(rr_.size, show.size, dtype=np.int64)  # a hidden label: the "" after the shown ones
        where[show] = np.arange(show.size)
        return pa.array([*text, ""], type=pa.string()).take(pa.array(where))

    def _trails(self, t, act, xyz, lat, lon, h) -> None:
        """Every trail_every-th recorded step, on the global step count so chunks agree."""
        steps = np.arange(self.n_steps - t.size, self.n_steps)
        tr = np.flatnonzero(steps % self.trail_every == 0)
        if not tr.size:
            return
        tact = act[tr]
        tr_, tcc = np.nonzero(tact)
        base = self.rgba[tcc] if self.colour_by == "type" else altitude_colours(units.m_to_ft(h[tr][tr_, tcc]))
        trgba = (base * np.array([1, 1, 1, 0.6])).astype(np.uint8)
        ttimes = self._times(t[tr])
        tc = tact.sum(axis=1)
        self.rec.send_columns(self.p + "world/trails", indexes=ttimes,
                              columns=rr.Points3D.columns(positions=xyz[tr][tr_, tcc], colors=trgba).partition(tc))
        lat_lon = np.column_stack([np.degrees(lat[tr][tr_, tcc]), np.degrees(lon[tr][tr_, tcc])])
        self.rec.send_columns(self.p + "map/trails", indexes=ttimes,
                              columns=rr.GeoPoints.columns(positions=lat_lon, colors=trgba).partition(tc))

    def _alert_marks(self, t, times, pairs, xyz, arr, act) -> None:
        """While a pair is in a loss of separation or a predicted conflict: a line between the two,
        the protected zone about each (a cylinder of the horizontal minimum's radius and the vertical
        minimum's half-height) and, for a predicted conflict, the closest-approach points of the
        state-based prediction (each aircraft on its current ground velocity and Vv) joined."""
        rec, p = self.rec, self.p
        for kind in ("los", "predicted"):
            rows, ij, t_cpa = pairs[kind]
            n_seg = np.bincount(rows, minlength=t.size)
            rec.send_columns(p + f"world/alerts/{kind}", indexes=times,  # (n, 2, 3): rerun's numpy path
                             columns=[segments_column(xyz[rows, ij[:, 0]], xyz[rows, ij[:, 1]], n_seg)])
            # one zone per aircraft in the row (an aircraft in two pairs has one)
            key = np.unique(np.concatenate([rows * act.shape[1] + ij[:, 0], rows * act.shape[1] + ij[:, 1]]))
            zr, zc = np.divmod(key, act.shape[1])
            centres = xyz[zr, zc]
            n_z = zr.size
            rec.send_columns(p + f"world/alerts/zones/{kind}", indexes=times, columns=rr.Cylinders3D.columns(
                centers=centres, radii=np.full(n_z, self.h_sep, np.float32),
                lengths=np.full(n_z, 2.0 * self.v_sep * self.vz_scale, np.float32)
            ).partition(np.bincount(zr, minlength=t.size)))
            if kind == "predicted":
                ahead = np.maximum(t_cpa - t[rows], 0.0)

                a, b = (self._at_cpa(arr, rows, ij[:, c], ahead) for c in (0, 1))
                rec.send_columns(p + "world/alerts/cpa", indexes=times,
                                 columns=[segments_column(a, b, n_seg)])
                rec.send_columns(p + "world/alerts/cpa/points", indexes=times,
                                 columns=rr.Points3D.columns(positions=np.stack([a, b], axis=1).reshape(-1, 3)
                                                             ).partition(2 * n_seg))

    def _at_cpa(self, arr, rows, cols, ahead):
        """Where the aircraft (rows, cols) will be ``ahead`` seconds on, on their current track,
        ground speed and Vv (the state-based prediction's straight lines), in the local frame: the
        track flown on the WGS-84 geodesic (pyproj), as the ground point's north differs from the
        frame's by the meridians' convergence (0.5 deg 50 km east of London's origin)."""
        from viz_sim.io.rerun_context import WGS84

        lat, lon = np.degrees(arr["lat"][rows, cols]), np.degrees(arr["lon"][rows, cols])
        lon2, lat2, _ = WGS84.fwd(lon, lat, np.degrees(arr["track_true"][rows, cols]), arr["gs"][rows, cols] * ahead)
        e, n, _ = enu(np.radians(np.asarray(lat2, float)), np.radians(np.asarray(lon2, float)), 0.0, self.lat0,
                      self.lon0, 0.0)
        z = (arr["h"][rows, cols] + arr["vv"][rows, cols] * ahead) * self.vz_scale
        return np.column_stack([np.atleast_1d(e), np.atleast_1d(n), z]).astype(np.float32)

    def _strips(self, t, act, status, arr) -> None:
        """The flight strips: a table of the flying aircraft at each recorded step (every
        STRIPS_EVERY_S above STRIPS_EVERY_N aircraft), alerts first, then by callsign."""
        steps = np.arange(self.n_steps - t.size, self.n_steps)
        rows = np.flatnonzero(steps % self.strips_every == 0)
        if not rows.size:
            return
        texts = []
        # (the alert beside the callsign: a narrow pane cuts the table's right-hand columns)
        head = ("| callsign | alert | type | phase | FL | IAS kt | Vv ft/min | HDG | fuel kg |\n"
                "|---|---|---|---|--:|--:|--:|--:|--:|")
        for r in rows:
            idx = np.flatnonzero(act[r])
            order = np.lexsort((self.callsign_arr[idx].astype(str), -status[r, idx]))
            idx = idx[order]
            more = max(idx.size - STRIPS_MAX_ROWS, 0)
            idx = idx[:STRIPS_MAX_ROWS]
            lvl = level_text(units.m_to_ft(arr["h"][r, idx]), self.transition_ft)
            ias = _cells(units.ms_to_kt(arr["ias"][r, idx]), "{:.0f}")
            vv = _cells(np.rint(units.ms_to_fpm(arr["vv"][r, idx]) / 10.0) * 10.0, "{:+.0f}")
            hdg = _cells((np.rint(np.degrees(arr["hdg_mag"][r, idx])) + 359.0) % 360.0 + 1.0, "{:03.0f}")
            fuel = _cells(arr["fuel_burnt"][r, idx], "{:,.0f}")
            mark = np.array(["", "conflict", "**LOS**"], dtype=object)[status[r, idx]]
            body = [f"| {self.callsign_arr[k]} | {mk} | {self.type_arr[k]} | {PHASE_NAMES[arr['phase'][r, k]]} | "
                    f"{lv} | {s_} | {v} | {hd} | {fu} |"
                    for k, mk, lv, s_, v, hd, fu in zip(idx, mark, lvl, ias, vv, hdg, fuel, strict=True)]
            tail = [f"\n… and {more} more" if more else ""]
            texts.append(f"**t = {t[r]:g} s**: {int(act[r].sum())} flying\n\n" + "\n".join([head, *body]) + tail[0])
        self.rec.send_columns(self.p + "strips", indexes=self._times(t[rows]),
                              columns=rr.TextDocument.columns(text=texts,
                                                              media_type=[rr.MediaType.MARKDOWN] * len(texts)))

    def _plots(self, times, act, h, arr, b_) -> None:
        nan = np.float32(np.nan)
        convert = {"altitude": lambda: units.m_to_ft(h), "vv": lambda: units.ms_to_fpm(arr["vv"]),
                   "av": lambda: units.ms2_to_fpm_s(b_["av"]),
                   "fuel_flow": lambda: arr["fuel_flow"], "mass": lambda: arr["mass"],
                   "tailwind": lambda: units.ms_to_kt(along_track_wind(
                       b_["wind_n"], b_["wind_e"], arr["track_true"]))}
        T = act.shape[0]
        for plot in self.plots:
            vals = np.where(act, convert[plot](), nan).astype(np.float32)  # (T, m); NaN: not flying
            for typ, g in self.groups.items():
                if self.per_aircraft:
                    col, k = vals[:, g].reshape(-1), g.size
                else:  # median, 5 %, 95 % of the type's flying aircraft (NaN when none flies)
                    col, k = row_percentiles(vals[:, g], (50.0, 5.0, 95.0)).reshape(-1), 3
                self.rec.send_columns(self.p + f"plots/{plot}/{typ}", indexes=times,
                                      columns=rr.Scalars.columns(scalars=col).partition(np.full(T, k)))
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
            what = ALERT_WHAT.get(r.kind, r.kind)
            pair = f"{r.callsign_a} / {r.callsign_b}"
            need = ""
            if r.kind == "wake":  # (leader / follower, and the wake minimum it infringed)
                need = f"; {r.callsign_b} behind {r.callsign_a}, wake minimum {r.required_nm:g} NM"
            t += [r.start_s, r.end_s]
            text += [f"{what} {pair} starts{need}",
                     f"{what} {pair} ends after {r.end_s - r.start_s:g} s: min {r.min_h_nm:.2f} NM / "
                     f"{r.min_v_ft:.0f} ft at t = {r.t_min_s:g} s{need}"]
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
            self.rec.log(self.p + "summary", rr.TextDocument(summary_markdown(self.sim, self.last, self.sel,
                                                                              self.colour_by, self.transition_ft),
                                                    media_type=rr.MediaType.MARKDOWN), static=True)


def log_arrival_sequence(rec, scn, rows: list[dict]) -> None:
    """An arrival manager's sequence in the recording: the queue as a Markdown table
    (``arrivals/sequence``, the "Arrival sequence" tab) and, on the timeline, each slot and each
    flown landing in the alert log (``alerts/arrivals``). ``rows``: per flight in landing order,
    callsign, category, eta_s, slot_s, landed_s, delay_s, delay_speed_s, delay_path_s, delay_hold_s,
    hold_laps (s from the start; the run's landings, NaN where none)."""

    def s(x):
        return "-" if not np.isfinite(x) else f"{round(x):d}"

    lines = ["# Arrival sequence", "", f"`{scn.file}`: {len(rows)} arrivals, first come first served by "
             "their estimates; delay absorbed by speed, then a dog-leg, then holding (README, Arrival management).",
             "", "| # | callsign | cat | ETA s | slot s | landed s | delay s | speed s | dog-leg s | hold s (laps) |",
             "|---:|---|---|---:|---:|---:|---:|---:|---:|---:|"]
    t, text, level = [], [], []
    for k, r in enumerate(rows, 1):
        lines.append(f"| {k} | {r['callsign']} | {r['category']} | {s(r['eta_s'])} | {s(r['slot_s'])} | "
                     f"{s(r['landed_s'])} | {s(r['delay_s'])} | {s(r['delay_speed_s'])} | {s(r['delay_path_s'])} | "
                     f"{s(r['delay_hold_s'])} ({r['hold_laps']}) |")
        t.append(r["slot_s"])
        text.append(f"slot {k}: {r['callsign']} ({r['category']}), {r['slot_s'] - r['eta_s']:.0f} s after its estimate")
        level.append("DEBUG")
        if np.isfinite(r["landed_s"]):
            t.append(r["landed_s"])
            text.append(f"landed {k}: {r['callsign']}, {r['landed_s'] - r['slot_s']:+.1f} s from its slot")
            level.append("INFO")
    rec.log("arrivals/sequence", rr.TextDocument("\n".join(lines), media_type=rr.MediaType.MARKDOWN), static=True)
    order = np.argsort(np.asarray(t, dtype=float), kind="stable")
    rec.send_columns("alerts/arrivals", indexes=[rr.TimeColumn(TIMELINE, duration=np.asarray(t, float)[order])],
                     columns=rr.TextLog.columns(text=np.asarray(text)[order], level=np.asarray(level)[order]))


def delay_paths(scn, plan) -> dict[str, list[np.ndarray]]:
    """The paths an arrival manager's plan flies its delays on: ``"holds"`` (one lap of each hold,
    from its fix, level at its stack level) and ``"doglegs"`` (from the entry, or the hold's exit
    point X, by its corners S1, S2, R to the merge point, descending to the cleared altitude); each a list of
    (k, 3) arrays of lat_deg, lon_deg, alt_m."""
    from viz_sim.sim.arrival_manager import DOGLEG_CORNERS, hold_waypoints

    by_cs = {f.callsign: f for f in scn.flights}
    out = {"holds": [], "doglegs": []}
    for j, cs in enumerate(plan.callsign):
        f = by_cs[cs]
        laps = int(plan.hold_laps[j])
        wps = f.route
        n_hold = hold_waypoints(laps)
        level = f.cleared_alt_m if laps and f.cleared_alt_m is not None else f.alt_m
        if laps:
            out["holds"].append(np.array([(f.lat_deg, f.lon_deg, level)] + [(w.lat_deg, w.lon_deg, level)
                                                                           for w in wps[:4]]))
        k = len(DOGLEG_CORNERS) + 1  # (its corners and M)
        if plan.offset_m[j] > 1.0 and len(wps) >= n_hold + k:
            start = (wps[n_hold - 1].lat_deg, wps[n_hold - 1].lon_deg) if laps else (f.lat_deg, f.lon_deg)
            low = next((w.alt_m for w in wps[n_hold:] if w.alt_m is not None), f.cleared_alt_m)
            alts = np.linspace(level, level if low is None else low, k + 1)
            pts = [start] + [(w.lat_deg, w.lon_deg) for w in wps[n_hold:n_hold + k]]
            out["doglegs"].append(np.array([(*q, a) for q, a in zip(pts, alts, strict=True)]))
    return out


def log_delay_paths(rec, scn, plan, vz_scale: float = 1.0, prefix: str = "") -> None:
    """The plan's holds and dog-legs (:func:`delay_paths`) as static lines in the 3D and plan views
    (``world/arrivals/...``, in the recorder's frame: east, north from the scenario's origin, height
    times ``vz_scale``) and on the map (``map/arrivals/...``)."""
    p = f"{prefix.strip('/')}/" if prefix else ""
    lat0, lon0 = np.radians(scn.origin.lat_deg), np.radians(scn.origin.lon_deg)
    for kind, rgba in (("holds", HOLD_RGBA), ("doglegs", DOGLEG_RGBA)):
        paths = delay_paths(scn, plan)[kind]
        if not paths:
            continue
        strips = []
        for a in paths:
            e, n, _ = enu(np.radians(a[:, 0]), np.radians(a[:, 1]), 0.0, lat0, lon0, 0.0)
            strips.append(np.column_stack([e, n, a[:, 2] * vz_scale]))
        rec.log(p + f"world/arrivals/{kind}", rr.LineStrips3D(strips, colors=rgba, radii=rr.Radius.ui_points(1.2)),
                static=True)
        rec.log(p + f"map/arrivals/{kind}", rr.GeoLineStrings(lat_lon=[a[:, :2] for a in paths], colors=rgba,
                                                             radii=rr.Radius.ui_points(1.5)), static=True)
