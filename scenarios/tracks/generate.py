"""Make ``generated.csv.gz``: GENERATED tracks (not recorded flights) in the traffic / OpenSky
column convention, for the replay example and the tests.

Vertical profiles and speeds come from OpenAP's ``FlightGenerator`` (drawn from WRAP's statistics
of real ADS-B flights, noise off); the horizontal path is laid out here with pyproj's WGS-84
geodesics: a straight leg, one constant-radius turn (25 deg of bank at the ground speed), another
straight leg. Nothing of viz-sim's own model or geodesy is used, so the tracks are an independent
reference for it.

    python scenarios/tracks/generate.py [OUT.csv.gz]
"""

from __future__ import annotations

import datetime as dt
import sys
from pathlib import Path

import numpy as np

KT, FT, G0 = 1852.0 / 3600.0, 0.3048, 9.80665
START = dt.datetime(2026, 6, 1, 10, 0, 0, tzinfo=dt.UTC)
#: (callsign, icao24, type, OpenAP phase, start s, lat, lon, course deg, turn at km, turn deg, keep s)
FLIGHTS = (
    ("GEN101", "4ca001", "A320", "climb", 0, 51.30, -0.60, 250.0, 25.0, 60.0, 1500),
    ("GEN202", "4ca002", "B738", "cruise", 60, 51.10, -2.40, 80.0, 120.0, -30.0, 1500),
    ("GEN303", "4ca003", "A321", "descent", 120, 52.20, -1.20, 160.0, 60.0, -45.0, 1800),
    ("GEN404", "4ca004", "E190", "climb", 300, 51.60, -1.00, 10.0, 40.0, 90.0, 1500),
)


def path(lat0, lon0, course_deg, s_m, v_ms, turn_at_m, turn_deg, bank_deg=25.0):
    """Positions and tracks along the distance flown ``s_m``: straight, a turn of ``turn_deg`` at
    ``turn_at_m`` at the radius of ``bank_deg`` at each point's ground speed, straight again
    (pyproj geodesic steps between successive points)."""
    from pyproj import Geod

    geod = Geod(ellps="WGS84")
    lat, lon = np.empty(s_m.size), np.empty(s_m.size)
    trk = np.empty(s_m.size)
    la, lo, c = lat0, lon0, course_deg
    turned = 0.0
    lat[0], lon[0], trk[0] = la, lo, c
    for k in range(1, s_m.size):
        ds = s_m[k] - s_m[k - 1]
        if s_m[k] > turn_at_m and abs(turned) < abs(turn_deg):
            radius = max(v_ms[k], 50.0) ** 2 / (G0 * np.tan(np.radians(bank_deg)))
            d = np.degrees(ds / radius) * np.sign(turn_deg)
            if abs(turned + d) > abs(turn_deg):
                d = turn_deg - turned
            mid = c + 0.5 * d  # (the chord of the arc step, at its middle course)
            lo, la, _ = geod.fwd(lo, la, mid, ds)
            c, turned = c + d, turned + d
        else:
            lo, la, _ = geod.fwd(lo, la, c, ds)
        lat[k], lon[k], trk[k] = la, lo, c % 360.0
    return lat, lon, trk


def generated(dt_s: float = 5.0):
    """The rows of the track table (a dict of columns)."""
    from openap.gen import FlightGenerator

    cols = {k: [] for k in ("timestamp", "icao24", "callsign", "typecode", "latitude", "longitude", "altitude",
                            "groundspeed", "track", "vertical_rate")}
    for cs, icao, typ, phase, t_start, lat0, lon0, crs, turn_km, turn_deg, keep_s in FLIGHTS:
        gen = FlightGenerator(ac=typ.lower())
        df = getattr(gen, phase)(dt=dt_s, random=False)
        df = df[df["groundspeed"] > 100.0] if phase == "climb" else df  # (airborne: from the rotation)
        df = df[df["t"] - df["t"].iloc[0] <= keep_s]
        t = df["t"].to_numpy(float) - df["t"].iloc[0]
        s = df["s"].to_numpy(float) - df["s"].iloc[0]
        v = df["groundspeed"].to_numpy(float) * KT
        lat, lon, trk = path(lat0, lon0, crs, s, v, turn_km * 1000.0, turn_deg)
        for k in range(t.size):
            cols["timestamp"].append((START + dt.timedelta(seconds=float(t_start + t[k]))).isoformat()
                                     .replace("+00:00", "Z"))
        n = t.size
        cols["icao24"] += [icao] * n
        cols["callsign"] += [cs] * n
        cols["typecode"] += [typ] * n
        cols["latitude"] += list(np.round(lat, 6))
        cols["longitude"] += list(np.round(lon, 6))
        cols["altitude"] += list(np.round(df["altitude"].to_numpy(float), 1))
        cols["groundspeed"] += list(np.round(df["groundspeed"].to_numpy(float), 2))
        cols["track"] += list(np.round(trk, 3))
        cols["vertical_rate"] += list(np.round(df["vertical_rate"].to_numpy(float), 1))
    return cols


def write(target) -> Path:
    import pyarrow as pa
    import pyarrow.csv as pcsv

    target = Path(target)
    table = pa.table(generated())
    with pa.CompressedOutputStream(str(target), "gzip") as out:
        pcsv.write_csv(table, out)
    return target


if __name__ == "__main__":
    print(write(sys.argv[1] if len(sys.argv) > 1 else Path(__file__).with_name("generated.csv.gz")))
