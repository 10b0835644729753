"""How far a scenario's traffic reaches: the size the views and their marks are drawn at, and the
box the cameras open on."""

from __future__ import annotations

import numpy as np

from viz_sim import units
from viz_sim.physics.geodesy import enu

FINAL_NM = 10.0  # a runway's final approach is part of the traffic's area


def _points(sim, finals: bool = True):
    """(lat, lon) radians of where the scenario's traffic goes: the flights' first positions,
    their waypoints, the fixes, the runways' thresholds and (``finals``) the ends of their 10 NM
    finals."""
    scn, su = sim.scenario, sim.setup
    lat = [np.radians(f.lat_deg) for f in scn.flights] + [np.radians(f.lat_deg) for f in scn.fixes.values()]
    lon = [np.radians(f.lon_deg) for f in scn.flights] + [np.radians(f.lon_deg) for f in scn.fixes.values()]
    for name in ("wp_lat", "rwy_lat"):
        a, b = getattr(su, name, None), getattr(su, name.replace("lat", "lon"), None)
        if a is not None and np.size(a):
            ok = np.isfinite(a) & np.isfinite(b)
            lat += list(np.asarray(a, float)[ok])
            lon += list(np.asarray(b, float)[ok])
    crs = getattr(su, "rwy_course_true", None)
    if finals and crs is not None and np.size(crs):
        from pyproj import Geod

        la, lo = np.degrees(np.asarray(su.rwy_lat, float)), np.degrees(np.asarray(su.rwy_lon, float))
        lo2, la2, _ = Geod(ellps="WGS84").fwd(lo, la, np.degrees(np.asarray(crs, float)) + 180.0,
                                             np.full(la.shape, FINAL_NM * units.NM))
        lat += list(np.radians(np.atleast_1d(la2)))
        lon += list(np.radians(np.atleast_1d(lo2)))
    return np.asarray(lat, float), np.asarray(lon, float)


def traffic_en(sim, finals: bool = True):
    """East, north (m) about the scenario's origin of the points of :func:`_points`."""
    lat, lon = _points(sim, finals)
    o = sim.scenario.origin
    e, n, _ = enu(lat, lon, 0.0, np.radians(o.lat_deg), np.radians(o.lon_deg), 0.0)
    return np.atleast_1d(e), np.atleast_1d(n)


def traffic_extent_m(sim) -> float:
    """Half-width (m) of the area the scenario's flights, runways and fixes cover about its origin."""
    e, n = traffic_en(sim)
    if e.size == 0:
        return 50_000.0
    return float(max(np.abs(e).max(), np.abs(n).max(), 10_000.0))
