"""Make ``jet_stream.nc``: a GENERATED weather field (not ERA5 or GFS data) in ERA5's layout, for
the example scenario ``scenarios/jet_stream.yaml``: :mod:`viz_sim.io.weather_files`' analytic jet
stream over central Europe, 42-58 N, 2 W-18 E at 0.5 deg, 12 pressure levels, hourly 11:00-14:00 UTC
on 2026-06-01.

    python scenarios/weather/generate.py [OUT.nc] [--grib OUT.grib2]

``--grib`` also writes the same values as GRIB2.
"""

from __future__ import annotations

import argparse
import datetime as dt
from pathlib import Path

import numpy as np

from viz_sim.io.weather_files import jet_stream_dataset, write_grib, write_netcdf

START = dt.datetime(2026, 6, 1, 11, 0, tzinfo=dt.UTC)
HOURS = 4  # 11:00 to 14:00 UTC
LAT = np.arange(58.0, 41.99, -0.5)  # north to south, as ERA5
LON = np.arange(-2.0, 18.01, 0.5)
LEVELS_HPA = (1000, 925, 850, 700, 600, 500, 400, 300, 250, 200, 150, 100)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out", nargs="?", default=str(Path(__file__).with_name("jet_stream.nc")))
    ap.add_argument("--grib", help="also write the field as GRIB2 to this file")
    a = ap.parse_args()
    ds = jet_stream_dataset(LAT, LON, LEVELS_HPA, START, HOURS)
    write_netcdf(ds, a.out)
    print(f"wrote {a.out}")
    if a.grib:
        write_grib(ds, a.grib)
        print(f"wrote {a.grib}")


if __name__ == "__main__":
    main()
