"""How far a scenario's traffic reaches about its origin: the size the views and their marks are drawn at."""

from __future__ import annotations

import numpy as np

from viz_sim.physics.geodesy import enu


def traffic_extent_m(sim) -> float:
    """Half-width (m) of the area the scenario's flights, runways and fixes cover about its origin."""
    scn = sim.scenario
    lat = [f.lat_deg for f in scn.flights] + [f.lat_deg for f in scn.fixes.values()] + \
        [r.threshold.lat_deg for r in scn.runways.values()]
    lon = [f.lon_deg for f in scn.flights] + [f.lon_deg for f in scn.fixes.values()] + \
        [r.threshold.lon_deg for r in scn.runways.values()]
    if not lat:
        return 50_000.0
    e, n, _ = enu(np.radians(lat), np.radians(lon), 0.0, np.radians(scn.origin.lat_deg),
                  np.radians(scn.origin.lon_deg), 0.0)
    return float(max(np.abs(e).max(), np.abs(n).max(), 10_000.0))
