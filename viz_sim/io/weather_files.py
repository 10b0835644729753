"""GENERATED weather files (not ERA5 or GFS data) in ERA5's layout, netCDF or GRIB2: an analytic
polar-front jet stream, for the example scenario, the bench and the tests.

* the jet's axis meanders about 50 N (1.5 deg, a 24 deg wavelength) and drifts east at 2 deg/h;
* its core is 65 m/s at 250 hPa (a Gaussian in ln p, width 0.45), 3 deg wide (Gaussian in
  latitude), and blows along the axis; a background westerly grows from 0 at the ground to 10 m/s;
* the temperature is the standard atmosphere's plus a front: warmer south of the axis and colder
  north of it below 250 hPa (6 K either way), the other way round above it.

It is not a balanced atmosphere (no thermal-wind or geostrophic constraint); it only has the
shapes a real one has (a jet, a meander, a front, a time dependence), which is what a test of the
interpolation and of flying through weather needs. The netCDF file has ERA5's names (``u``, ``v``,
``t`` on ``valid_time``, ``pressure_level``, ``latitude``, ``longitude``) and units; the GRIB2
file the same values (IEEE 32-bit packing, so both hold the same numbers), as cfgrib reads them.
The standard atmosphere is written out here, not taken from viz-sim's model.
"""

from __future__ import annotations

import datetime as dt

import numpy as np

#: ICAO standard atmosphere (independent of viz-sim's code: the formulas written out here)
T0, P0, LAPSE, R, G, T11, P11 = 288.15, 101325.0, 0.0065, 287.05287, 9.80665, 216.65, 22632.06


def std_temperature(p_pa):
    """ISA temperature at pressure p (K): the troposphere's lapse rate, isothermal above 11 km."""
    return np.where(p_pa > P11, T0 * (p_pa / P0) ** (LAPSE * R / G), T11)


def jet_axis_lat(lon_deg, t_h):
    """Latitude of the jet's axis and its slope d(lat)/d(lon) at longitude lon, t_h hours after the start."""
    k = 2 * np.pi / 24.0
    phase = k * (lon_deg - 8.0 - 2.0 * t_h)
    return 50.0 + 1.5 * np.sin(phase), 1.5 * k * np.cos(phase)


def fields(lat_deg, lon_deg, p_hpa, t_h):
    """``(u, v, t)`` (m/s east, m/s north, K) at broadcastable lat, lon, p (hPa), time (h)."""
    lat_c, slope = jet_axis_lat(lon_deg, t_h)
    x = np.log(p_hpa / 250.0)
    speed = 65.0 * np.exp(-((lat_deg - lat_c) / 3.0) ** 2) * np.exp(-(x / 0.45) ** 2) \
        + 10.0 * (1.0 - p_hpa / 1013.25)
    angle = np.arctan2(slope, np.cos(np.radians(lat_deg)))  # the axis' direction, north of east
    temp = std_temperature(p_hpa * 100.0) - 6.0 * np.tanh((lat_deg - lat_c) / 4.0) * np.tanh(x / 0.35)
    return speed * np.cos(angle), speed * np.sin(angle), temp


def era5_dataset(u, v, t, lat_deg, lon_deg, levels_hpa, times, dtype=np.float32):
    """Fields ``(time, level, lat, lon)`` (m/s, m/s, K) as an xarray Dataset in ERA5's layout."""
    import xarray as xr

    dims = ("valid_time", "pressure_level", "latitude", "longitude")
    attrs = {"u": {"units": "m s**-1", "long_name": "U component of wind"},
             "v": {"units": "m s**-1", "long_name": "V component of wind"},
             "t": {"units": "K", "long_name": "Temperature"}}
    data = {k: (dims, np.asarray(a).astype(dtype), attrs[k]) for k, a in (("u", u), ("v", v), ("t", t))}
    return xr.Dataset(data, coords={
        "valid_time": np.asarray(times, dtype="datetime64[ns]"),
        "pressure_level": ("pressure_level", np.asarray(levels_hpa, dtype=float), {"units": "hPa"}),
        "latitude": ("latitude", np.asarray(lat_deg, dtype=float), {"units": "degrees_north"}),
        "longitude": ("longitude", np.asarray(lon_deg, dtype=float), {"units": "degrees_east"})})


def hourly(start: dt.datetime, hours: int) -> np.ndarray:
    """``hours`` hourly times from ``start`` (UTC), as datetime64[ns]."""
    t0 = np.datetime64(start.astimezone(dt.UTC).replace(tzinfo=None), "ns")
    return np.array([t0 + np.timedelta64(h, "h") for h in range(hours)])


def jet_stream_dataset(lat_deg, lon_deg, levels_hpa, start: dt.datetime, hours: int):
    """:func:`fields` on a grid (latitudes in the order given: ERA5's is north to south), hourly
    from ``start`` for ``hours`` times, as :func:`era5_dataset` (float32), labelled GENERATED."""
    lat, lon, lev = (np.asarray(a, dtype=float) for a in (lat_deg, lon_deg, levels_hpa))
    t_h = np.arange(hours, dtype=float)[:, None, None, None]
    u, v, t = fields(lat[None, None, :, None], lon[None, None, None, :], lev[None, :, None, None], t_h)
    ds = era5_dataset(u, v, t, lat, lon, lev, hourly(start, hours))
    ds.attrs = {"title": "GENERATED analytic jet stream (not ERA5 or GFS data)",
                "source": "viz_sim.io.weather_files (viz-sim)"}
    return ds


def write_netcdf(ds, path) -> None:
    """``ds`` as a compressed netCDF-4 file (the variables' own dtype)."""
    enc = {k: {"zlib": True, "complevel": 6, "shuffle": True} for k in ds.data_vars}
    ds.to_netcdf(path, engine="netcdf4", encoding=enc)


def write_grib(ds, path, forecast: bool = False) -> None:
    """``ds`` (u, v, t on valid_time, pressure_level, latitude north to south, longitude) as GRIB2,
    one message per time, level and variable, IEEE 32-bit values (lossless for float32): analyses
    at each time (ERA5's GRIB), or with ``forecast`` one forecast from the first time at hourly
    steps (a GFS run: cfgrib gives ``time``, ``step`` and ``valid_time``)."""
    import eccodes

    lat, lon = ds["latitude"].values, ds["longitude"].values
    times = ds["valid_time"].values
    with open(path, "wb") as out:
        for it, when in enumerate(times):
            stamp = np.datetime_as_string(times[0] if forecast else when, unit="m")  # YYYY-MM-DDTHH:MM
            step_h = int((when - times[0]) / np.timedelta64(1, "h")) if forecast else 0
            for ik, lev in enumerate(ds["pressure_level"].values):
                for name in ("u", "v", "t"):
                    h = eccodes.codes_grib_new_from_samples("regular_ll_pl_grib2")
                    try:
                        for key, val in (("dataDate", int(stamp[:10].replace("-", ""))),
                                         ("dataTime", int(stamp[11:].replace(":", ""))),
                                         ("stepUnits", 1), ("forecastTime", step_h),
                                         ("typeOfLevel", "isobaricInhPa"), ("level", int(lev)),
                                         ("shortName", name), ("Ni", lon.size), ("Nj", lat.size),
                                         ("latitudeOfFirstGridPointInDegrees", float(lat[0])),
                                         ("longitudeOfFirstGridPointInDegrees", float(lon[0]) % 360.0),
                                         ("latitudeOfLastGridPointInDegrees", float(lat[-1])),
                                         ("longitudeOfLastGridPointInDegrees", float(lon[-1]) % 360.0),
                                         ("iDirectionIncrementInDegrees", float(lon[1] - lon[0])),
                                         ("jDirectionIncrementInDegrees", float(lat[0] - lat[1])),
                                         ("jScansPositively", 0), ("packingType", "grid_ieee"),
                                         ("precision", 1)):
                            (eccodes.codes_set_long if isinstance(val, int) else
                             eccodes.codes_set_double if isinstance(val, float) else
                             eccodes.codes_set_string)(h, key, val)
                        eccodes.codes_set_values(h, ds[name].values[it, ik].astype(np.float64).reshape(-1))
                        eccodes.codes_write(h, out)
                    finally:
                        eccodes.codes_release(h)
