"""The viewer's layout (Rerun blueprints) and where its cameras open.

Framing: the 3D and plan views open on the traffic's box (:class:`Frame`: east/north metres in the
recording's local frame). Rerun's 3D eye has a 55 deg vertical field of view (measured: a 100 km
square seen from 100 km fills 681 of 700 px), so from a height D a view shows 2 D tan(27.5 deg)
north-south and that times the view's aspect east-west. The plan eye sits straight above the box's
centre at the height where the box fills :data:`FILL` of the binding dimension of a view of aspect
:data:`VIEW_ASPECT` (the spatial views' shape in the default layout); the 3D eye looks at the same
centre from the south-south-west, :data:`ELEVATION_DEG` above the horizon, as far away.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import rerun.blueprint as rrb

TIMELINE = "sim_time"
UTC_TIMELINE = "utc"
TRAIL_WINDOW_S = 600.0  # trails show the last 10 minutes
VIEW_3D, VIEW_PLAN, VIEW_MAP, VIEW_FOLLOW = "3D airspace", "Plan (top-down)", "Map", "Follow"
VIEW_ALT, VIEW_VV, VIEW_AV, VIEW_ALERTS = "Altitude (ft)", "Vv (ft/min)", "av (ft/min/s)", "Alerts"
VIEW_FUEL, VIEW_MASS, VIEW_WIND = "Fuel flow (kg/s)", "Mass (kg)", "Tailwind (kt)"
VIEW_STRIPS, VIEW_SCENARIO, VIEW_ARRIVALS = "Flight strips", "Scenario", "Arrival sequence"
#: the time-series tabs: (name, plot under plots/)
PLOT_VIEWS = ((VIEW_ALT, "altitude"), (VIEW_VV, "vv"), (VIEW_AV, "av"), (VIEW_FUEL, "fuel_flow"),
              (VIEW_MASS, "mass"), (VIEW_WIND, "tailwind"))
TAN_HALF_FOV = math.tan(math.radians(55.0) / 2.0)
VIEW_ASPECT = 1.3
FILL = 0.8
ELEVATION_DEG, AZIMUTH_DEG = 32.0, 200.0  # the 3D eye: from the south-south-west, 32 deg up
OBLIQUE_DISTANCE = 0.95  # the 3D eye's distance to the box's centre, in plan heights
#: the plan view's height in pixels in the default 1600 x 1000 window (measured: its snapshot is
#: 653 x 500), which sets the labels' size in metres
VIEW_HEIGHT_PX = 500.0
BACKGROUND = (14, 20, 30)  # a radar screen's dark blue-grey


@dataclass(frozen=True)
class Frame:
    """The traffic's box in the local east/north frame (m) and its top (m, as drawn)."""

    e0: float
    e1: float
    n0: float
    n1: float
    top_m: float = 0.0

    @classmethod
    def of_points(cls, e, n, min_half_m: float = 5000.0) -> Frame:
        e, n = np.asarray(e, dtype=float), np.asarray(n, dtype=float)
        if e.size == 0:
            return cls(-min_half_m, min_half_m, -min_half_m, min_half_m, 0.0)
        ce, cn = 0.5 * (e.min() + e.max()), 0.5 * (n.min() + n.max())
        he, hn = max(0.5 * np.ptp(e), min_half_m), max(0.5 * np.ptp(n), min_half_m)
        return cls(ce - he, ce + he, cn - hn, cn + hn)

    def union(self, other: Frame) -> Frame:
        return Frame(min(self.e0, other.e0), max(self.e1, other.e1), min(self.n0, other.n0),
                     max(self.n1, other.n1), max(self.top_m, other.top_m))

    @property
    def centre(self) -> tuple[float, float]:
        return 0.5 * (self.e0 + self.e1), 0.5 * (self.n0 + self.n1)

    @property
    def half(self) -> tuple[float, float]:
        return 0.5 * (self.e1 - self.e0), 0.5 * (self.n1 - self.n0)

    def plan_height_m(self) -> float:
        """The plan eye's height: the box fills FILL of the binding side of the view."""
        he, hn = self.half
        return max(he / (TAN_HALF_FOV * VIEW_ASPECT), hn / TAN_HALF_FOV) / FILL + self.top_m

    def m_per_px(self) -> float:
        """Metres per pixel on the ground at the default plan camera (a 1600 x 1000 window)."""
        return 2.0 * self.plan_height_m() * TAN_HALF_FOV / VIEW_HEIGHT_PX

    def plan_eye(self) -> rrb.EyeControls3D:
        ce, cn = self.centre
        return rrb.EyeControls3D(position=(ce, cn, self.plan_height_m()), look_target=(ce, cn, 0.0),
                                 eye_up=(0.0, 1.0, 0.0))

    def oblique_eye(self) -> rrb.EyeControls3D:
        ce, cn = self.centre
        d = OBLIQUE_DISTANCE * self.plan_height_m()
        el, az = math.radians(ELEVATION_DEG), math.radians(AZIMUTH_DEG)
        return rrb.EyeControls3D(position=(ce + d * math.cos(el) * math.sin(az), cn + d * math.cos(el) * math.cos(az),
                                           d * math.sin(el)),
                                 look_target=(ce, cn, 0.0), eye_up=(0.0, 0.0, 1.0))


def _trail():
    return rrb.VisibleTimeRange(TIMELINE, start=rrb.TimeRangeBoundary.cursor_relative(seconds=-TRAIL_WINDOW_S),
                                end=rrb.TimeRangeBoundary.cursor_relative(seconds=0.0))


def _whole(duration_s):
    return rrb.TimeAxis(view_range=rrb.TimeRange(start=rrb.TimeRangeBoundary.absolute(seconds=0.0),
                                                 end=rrb.TimeRangeBoundary.absolute(seconds=float(duration_s))))


def _spatial(frame: Frame, prefixes, follow: str | None):
    """The 3D, plan, map (and follow) views over the ``<prefix>/world`` entities of each prefix."""
    if prefixes == ("",):
        origin, world, maps = "/world", None, None
        trails = {"world/trails": _trail()}
        map_over, map_origin = {"map/trails": _trail()}, "/map"
    else:
        origin = "/"
        world = [f"/{p}/world/**" for p in prefixes]
        maps = [f"/{p}/map/**" for p in prefixes]
        trails = {f"{p}/world/trails": _trail() for p in prefixes}
        map_over, map_origin = {f"{p}/map/trails": _trail() for p in prefixes}, "/"
    kw = {} if world is None else {"contents": world}
    look = dict(background=BACKGROUND, line_grid=rrb.archetypes.LineGrid3D(visible=False), overrides=trails)
    views = [rrb.Spatial3DView(name=VIEW_3D, origin=origin, eye_controls=frame.oblique_eye(), **look, **kw),
             rrb.Spatial3DView(name=VIEW_PLAN, origin=origin, eye_controls=frame.plan_eye(), **look, **kw)]
    if follow is not None:
        p = prefixes[-1]
        target = f"/{p + '/' if p else ''}world/follow"
        d = 0.15 * frame.plan_height_m()
        views.append(rrb.Spatial3DView(
            name=f"{VIEW_FOLLOW} {follow}", origin=origin, **look, **kw,
            eye_controls=rrb.EyeControls3D(position=(-0.3 * d, -0.9 * d, 0.4 * d), look_target=(0.0, 0.0, 0.0),
                                           eye_up=(0.0, 0.0, 1.0), tracking_entity=target)))
    views.append(rrb.MapView(name=VIEW_MAP, origin=map_origin, overrides=map_over,
                             **({} if maps is None else {"contents": maps})))
    return rrb.Tabs(*views)


def blueprint(frame: Frame, duration_s: float, follow: str | None = None, prefixes=("",),
              errors: bool = False, arrivals: bool = False) -> rrb.Blueprint:
    """The default layout: the 3D, plan and map views in tabs above the alert log; the plots in
    tabs above the flight strips and the scenario; the time panel on ``sim_time``. ``prefixes``:
    several recorders' entities (``<prefix>/world/...``: a replay's real/ and sim/) shown together;
    ``errors``: a tab of the replay's per-flight errors; ``arrivals``: a tab of the arrival
    manager's sequence."""
    def under(path):
        return {} if prefixes == ("",) else {"contents": [f"/{p}/{path}/**" for p in prefixes]}

    plots = [rrb.TimeSeriesView(name=name, origin=f"/plots/{plot}" if prefixes == ("",) else "/",
                                axis_x=_whole(duration_s), **under(f"plots/{plot}")) for name, plot in PLOT_VIEWS]
    if errors:
        plots.append(rrb.TimeSeriesView(name="Errors", origin="/errors", axis_x=_whole(duration_s)))
    last = f"/{prefixes[-1]}/" if prefixes != ("",) else "/"  # (a replay's strips: the twins', else the real)
    alerts = rrb.TextLogView(name=VIEW_ALERTS, origin="/alerts") if prefixes == ("",) else \
        rrb.TextLogView(name=VIEW_ALERTS, origin="/", contents=[f"/{p}/alerts" for p in prefixes])
    summary = f"/{prefixes[0]}/summary" if prefixes[0] else "/summary"
    docs = rrb.Tabs(rrb.TextDocumentView(name=VIEW_STRIPS, origin=f"{last}strips"),
                    rrb.TextDocumentView(name=VIEW_SCENARIO, origin=summary),
                    *([rrb.TextDocumentView(name=VIEW_ARRIVALS, origin="/arrivals/sequence")] if arrivals else []))
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Vertical(_spatial(frame, prefixes, follow), alerts, row_shares=[3, 1]),
            rrb.Vertical(rrb.Tabs(*plots), docs, row_shares=[1, 1]),
            column_shares=[3, 2],
        ),
        rrb.TimePanel(timeline=TIMELINE),
        collapse_panels=False,
    )
