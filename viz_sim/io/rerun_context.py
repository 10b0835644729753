"""What the views show under the traffic, logged once (static): the ground (Natural Earth
coastlines, borders, lakes and rivers: :mod:`viz_sim.io.ground`), range rings about the scenario's
origin, the runways with their extended centrelines and 1 NM ticks, and the fixes. All of it lies in
the recorder's local east-north frame about the origin (``physics.geodesy.enu``), at height 0 (a
runway at its elevation), so a coastline point and an aircraft over it coincide in plan."""

from __future__ import annotations

import numpy as np
import rerun as rr
from pyproj import Geod

from viz_sim import units
from viz_sim.io.ground import LAYERS, MAX_HALF_WIDTH_M, ground_lines, range_rings
from viz_sim.physics.geodesy import enu

WGS84 = Geod(ellps="WGS84")
#: how each ground layer is drawn: colour and line width (ui points)
GROUND_STYLE = {"coastline": ((120, 170, 160), 1.2), "border": ((175, 155, 105), 1.0),
                "lake": ((70, 120, 180), 0.8), "river": ((60, 105, 165), 0.8)}
#: range rings every 10 NM (a terminal area); wider areas get the first step giving at most MAX_RINGS
RING_STEPS_NM, MAX_RINGS = (10.0, 50.0, 100.0, 500.0), 12
RING_RGB = (70, 82, 100)
RUNWAY_LENGTH_M = 3000.0  # drawn length of every runway (the scenario gives thresholds only)
FINAL_NM = 10.0  # the extended centreline's drawn length, with a tick every NM
TICK_NM, TICK_LONG_NM = 0.25, 0.5  # half-lengths of the 1 NM ticks and of every 5th
#: the ground is clipped to a square about the origin this much larger than the traffic's box, and
#: no smaller than 100 NM (a terminal area's surroundings: London's TMA reaches the Kent coast)
GROUND_MARGIN, GROUND_MIN_NM = 2.0, 100.0


def log_context(rec, prefix: str, sim, frame, vz_scale: float = 1.0, ground: bool = True) -> None:
    """Log the ground, range rings, runways and fixes under ``<prefix>world/`` (static)."""
    scn = sim.scenario
    reach = min(max(GROUND_MARGIN * max(abs(frame.e0), abs(frame.e1), abs(frame.n0), abs(frame.n1)),
                    GROUND_MIN_NM * units.NM), MAX_HALF_WIDTH_M)
    if ground:
        lines = ground_lines(scn.origin.lat_deg, scn.origin.lon_deg, reach)
        for layer in LAYERS:
            strips = lines.get(layer, [])
            if not strips:
                continue
            rgb, width = GROUND_STYLE[layer]
            rec.log(prefix + f"world/ground/{layer}",
                    rr.LineStrips3D([np.column_stack([s, np.zeros(len(s))]) for s in strips], colors=rgb,
                                    radii=rr.Radius.ui_points(width)), static=True)
    far = float(np.hypot(max(abs(frame.e0), abs(frame.e1)), max(abs(frame.n0), abs(frame.n1))))
    step = next((k for k in RING_STEPS_NM if far / (k * units.NM) <= MAX_RINGS), RING_STEPS_NM[-1]) * units.NM
    rings = range_rings(step, np.ceil(far / step) * step)
    if rings:
        rec.log(prefix + "world/rings", rr.LineStrips3D([np.column_stack([r, np.zeros(len(r))]) for r in rings],
                                                        colors=RING_RGB, radii=rr.Radius.ui_points(0.8)), static=True)
        radii = np.array([np.hypot(*r[0]) for r in rings])
        rec.log(prefix + "world/rings/labels",
                rr.Points3D(np.column_stack([np.zeros_like(radii), radii, np.zeros_like(radii)]),
                            labels=[f"{units.m_to_nm(r):.0f} NM" for r in radii], colors=RING_RGB,
                            radii=rr.Radius.ui_points(1.0)), static=True)
    _runways(rec, prefix, sim, vz_scale)
    _fixes(rec, prefix, sim)


def _local(lat0, lon0, lat_deg, lon_deg):
    e, n, _ = enu(np.radians(np.asarray(lat_deg, dtype=float)), np.radians(np.asarray(lon_deg, dtype=float)), 0.0,
                  lat0, lon0, 0.0)
    return np.column_stack([e, n])


def _runways(rec, prefix, sim, vz_scale) -> None:
    """Each runway as a 3 km bar from its threshold, its extended centreline out to FINAL_NM with a
    tick across it every NM (a longer one every 5 NM), the points on the WGS-84 geodesic."""
    scn, su = sim.scenario, sim.setup
    if not scn.runways:
        return
    o = scn.origin
    lat0, lon0 = np.radians(o.lat_deg), np.radians(o.lon_deg)
    lat, lon = np.degrees(np.asarray(su.rwy_lat, dtype=float)), np.degrees(np.asarray(su.rwy_lon, dtype=float))
    crs = np.degrees(np.asarray(su.rwy_course_true, dtype=float))
    z = np.asarray(su.rwy_elev, dtype=float) * vz_scale

    def along(d_m, off_m=0.0):  # d_m along each course from its threshold, then off_m to its right
        lo, la, _ = WGS84.fwd(lon, lat, crs, np.full(lat.shape, d_m))
        if off_m:
            lo, la, _ = WGS84.fwd(lo, la, crs + 90.0, np.full(lat.shape, off_m))
        return _local(lat0, lon0, la, lo)

    def xyz(en):
        return np.column_stack([en, z])

    p0 = xyz(_local(lat0, lon0, lat, lon))
    rec.log(prefix + "world/runways", rr.LineStrips3D(np.stack([p0, xyz(along(RUNWAY_LENGTH_M))], axis=1),
                                                      labels=list(scn.runways), colors=(235, 235, 235),
                                                      radii=rr.Radius.ui_points(3.0)), static=True)
    rec.log(prefix + "world/runways/final", rr.LineStrips3D(np.stack([xyz(along(-FINAL_NM * units.NM)), p0], axis=1),
                                                            colors=(150, 150, 150), radii=rr.Radius.ui_points(1.0)),
            static=True)
    ticks = []
    for k in range(1, int(FINAL_NM) + 1):
        half = (TICK_LONG_NM if k % 5 == 0 else TICK_NM) * units.NM
        d = -k * units.NM
        ticks.append(np.stack([xyz(along(d, -half)), xyz(along(d, half))], axis=1))
    rec.log(prefix + "world/runways/ticks", rr.LineStrips3D(np.concatenate(ticks), colors=(150, 150, 150),
                                                            radii=rr.Radius.ui_points(1.0)), static=True)
    geo = np.stack([np.column_stack([lat, lon]), np.column_stack([lat, lon])], axis=1)
    lo, la, _ = WGS84.fwd(lon, lat, crs, np.full(lat.shape, RUNWAY_LENGTH_M))
    geo[:, 1] = np.column_stack([la, lo])
    rec.log(prefix + "map/runways", rr.GeoLineStrings(lat_lon=geo, colors=(60, 60, 60),
                                                      radii=rr.Radius.ui_points(3.0)), static=True)


def _fixes(rec, prefix, sim) -> None:
    scn = sim.scenario
    if not scn.fixes:
        return
    o = scn.origin
    fx = list(scn.fixes.values())
    la, lo = [f.lat_deg for f in fx], [f.lon_deg for f in fx]
    en = _local(np.radians(o.lat_deg), np.radians(o.lon_deg), la, lo)
    rec.log(prefix + "world/fixes", rr.Points3D(np.column_stack([en, np.zeros(len(fx))]), labels=[f.name for f in fx],
                                                colors=(150, 150, 165), radii=rr.Radius.ui_points(2.5)), static=True)
    rec.log(prefix + "map/fixes", rr.GeoPoints(lat_lon=np.column_stack([la, lo]), colors=(120, 120, 120),
                                               radii=rr.Radius.ui_points(3.0)), static=True)
