"""Reading a weather file (ERA5 or GFS on pressure levels, netCDF or GRIB) for a scenario.

The file is opened lazily with xarray (the netCDF4 engine, or cfgrib for GRIB) and only the part a
scenario needs is loaded: its region (:class:`WeatherNeed`), the times bracketing its window and
the levels bracketing the pressures its flights fly at. Variables ``u``, ``v`` (m/s) and ``t``
(K) on pressure levels, with ERA5's names (``valid_time`` or ``time``, ``pressure_level`` or
``level``, ``latitude``, ``longitude``) or GFS's as cfgrib gives them (``isobaricInhPa``, a
``time`` and a forecast ``step`` whose ``valid_time`` is the time axis); dimensions in any order,
latitudes either way, longitudes in 0..360 or -180..180. Anything else is one
:class:`~viz_sim.errors.VizSimError` naming the file and the variable or coordinate: a missing
variable, units other than m/s and K, a field that does not cover the region, times or levels the
flights need, NaNs where they are needed.
"""

from __future__ import annotations

import datetime as _dt
import logging
from dataclasses import dataclass

import numpy as np

from viz_sim.errors import VizSimError
from viz_sim.physics.atmosphere import pressure_altitude_of_s
from viz_sim.physics.weather import DT, U, V, WeatherGrid, std_temperature_at_pressure
from viz_sim.units import FT

LAT_NAMES = ("latitude", "lat")
LON_NAMES = ("longitude", "lon")
LEVEL_NAMES = ("pressure_level", "isobaricInhPa", "level", "plev", "lev")
VARIABLES = {"u": "east wind", "v": "north wind", "t": "temperature"}
WIND_UNITS = frozenset({"m s**-1", "m s-1", "m/s", "m s^-1", "m.s-1", "ms-1", "m s**(-1)", "meter second-1",
                        "meters/second", "metre/second", "meter/second"})
TEMPERATURE_UNITS = frozenset({"K", "kelvin", "Kelvin", "degK", "deg_K"})
LEVEL_UNITS_PA = {"hPa": 100.0, "millibars": 100.0, "millibar": 100.0, "mbar": 100.0, "mb": 100.0, "Pa": 1.0}
#: the file must cover the scenario's points (flights, routes, fixes, runways) by this much
MARGIN_DEG = 0.5
#: below the lowest level (higher pressure) its values are held this far: ERA5 and GFS stop at
#: 1000 hPa (pressure altitude 364 ft), flights take off and land below it
HOLD_BELOW_PA = 5000.0
#: a temperature outside this is not in K (a file in deg C with a wrong units attribute, say)
TEMPERATURE_RANGE_K = (150.0, 350.0)
MAGIC = {b"GRIB": "grib", b"CDF\x01": "netcdf", b"CDF\x02": "netcdf", b"CDF\x05": "netcdf",
         b"\x89HDF": "netcdf"}


@dataclass(frozen=True)
class WeatherNeed:
    """What a scenario needs of a weather file (deg, Pa, UTC)."""

    box: tuple[float, float, float, float]  # lat_min, lat_max, lon_min, lon_max: must be covered
    reach: tuple[float, float, float, float]  # loaded as far as the file goes (where flights can get to)
    start: _dt.datetime
    end: _dt.datetime
    p_top_pa: float  # the lowest pressure (highest altitude) flown
    p_bottom_pa: float  # the highest pressure (lowest altitude)


def _fmt_time(t) -> str:
    return str(np.datetime_as_string(np.datetime64(t, "s"), unit="m")) + "Z"


def _hpa(p) -> str:
    return f"{p / 100.0:.0f} hPa"


def _fl(p) -> str:
    return f"{pressure_altitude_of_s(float(p)) / FT:,.0f} ft"


def engine_of(path, engine: str) -> str:
    """``netcdf`` or ``grib``: as given, or (``auto``) from the file's first bytes."""
    if engine != "auto":
        return engine
    try:
        with open(path, "rb") as f:
            head = f.read(8)
    except OSError as e:
        raise VizSimError(f"cannot read the weather file: {e.strerror}", file=str(path)) from None
    for magic, kind in MAGIC.items():
        if head.startswith(magic):
            return kind
    raise VizSimError(f"not a netCDF or GRIB file (it starts with {head[:4]!r}); give weather.engine if it is one",
                      file=str(path))


def _open(path, kind):
    import xarray as xr

    try:
        if kind == "grib":
            logging.getLogger("cfgrib").setLevel(logging.ERROR)
            # (indexpath "": no .idx file written beside the user's file; pressure levels only: a GFS
            # file holds many level types, which cfgrib cannot put in one dataset)
            return xr.open_dataset(path, engine="cfgrib", decode_timedelta=True,
                                   backend_kwargs={"indexpath": "", "filter_by_keys": {"typeOfLevel": "isobaricInhPa"}})
        return xr.open_dataset(path, engine="netcdf4", decode_timedelta=True)
    except Exception as e:  # (each backend has its own exception types; the message is the user's answer)
        what = str(e).strip().splitlines()[0] if str(e).strip() else type(e).__name__
        raise VizSimError(f"cannot read it as {'GRIB' if kind == 'grib' else 'netCDF'}: {what}",
                          file=str(path)) from None


def _name(ds, names, what, path) -> str:
    for n in names:
        if n in ds.coords or n in ds.dims:
            return n
    raise VizSimError(f"no {what} coordinate (expected one of {', '.join(names)})", file=str(path),
                      field=names[0])


def _grid_step(values, name, path, modulo: float | None = None) -> float:
    """The step of a regular grid's coordinate values; with ``modulo`` (longitudes: 360) taken round
    the circle, where one larger gap is allowed (a regional grid's east edge coming round to its west
    edge: a region that crosses the 0/360 or -180/180 cut of its convention has its gap elsewhere)."""
    if values.size < 2:
        raise VizSimError(f"one {name} value only; need a grid of at least 2 x 2 points", file=str(path), field=name)
    d = np.diff(np.sort(values if modulo is None else np.mod(values, modulo)))
    step = float(np.median(d))
    uneven = ~np.isclose(d, step, rtol=1e-5, atol=1e-6)
    gaps = 0 if modulo is None else 1
    if step <= 0 or uneven.sum() > gaps or (uneven.any() and d[uneven][0] < step):
        raise VizSimError(f"not evenly spaced (steps {d.min():g} to {d.max():g} deg); expected a regular grid",
                          file=str(path), field=name)
    return step


def _time_axis(ds, var, path):
    """``(dimension or None, datetime64[ns] values)`` of the variable's time axis."""
    for name in ("valid_time", "time"):
        c = ds.coords.get(name)
        if c is None:
            continue
        if c.ndim == 1 and c.dims[0] in var.dims:
            return c.dims[0], np.asarray(c.values)
        if c.ndim == 0 and not any(d in var.dims for d in ("time", "step", "valid_time")):
            return None, np.asarray([c.values])
        if c.ndim > 1:
            raise VizSimError(f"two time axes ({', '.join(c.dims)}); expected one: analyses at several times, "
                              "or one forecast at several steps", file=str(path), field=name)
    raise VizSimError("no time coordinate (expected valid_time or time)", file=str(path), field="time")


def read_weather(spec, need: WeatherNeed) -> WeatherGrid:
    """The part of ``spec.file`` that ``need`` asks for, as a :class:`WeatherGrid` (its ``source``
    says what was read, for summary.json)."""
    path = str(spec.file)
    kind = engine_of(path, spec.engine)
    ds = _open(path, kind)
    try:
        return _read(ds, path, kind, need)
    finally:
        ds.close()


def _read(ds, path, kind, need: WeatherNeed) -> WeatherGrid:
    def fail(msg, fld=None):
        return VizSimError(msg, file=path, field=fld)

    missing = [k for k in VARIABLES if k not in ds.data_vars]
    if missing:
        have = ", ".join(sorted(map(str, ds.data_vars))) or "none"
        raise fail(f"no variable {' or '.join(missing)} ({', '.join(VARIABLES[k] for k in missing)}); "
                   f"the file has: {have}", missing[0])
    for k, ok, want in (("u", WIND_UNITS, "m s**-1"), ("v", WIND_UNITS, "m s**-1"), ("t", TEMPERATURE_UNITS, "K")):
        unit = ds[k].attrs.get("units")
        if unit is None or str(unit).strip() not in ok:
            raise fail(f"units {unit!r}; expected {want}", k)
    lat_n = _name(ds, LAT_NAMES, "latitude", path)
    lon_n = _name(ds, LON_NAMES, "longitude", path)
    lev_n = _name(ds, LEVEL_NAMES, "pressure-level", path)
    var = ds["t"]
    t_dim, times = _time_axis(ds, var, path)
    for k in VARIABLES:
        extra = [d for d in ds[k].dims if d not in (t_dim, lat_n, lon_n, lev_n) and ds.sizes[d] > 1]
        if extra:
            raise fail(f"an unexpected dimension {extra[0]} of size {ds.sizes[extra[0]]} (ensemble members, "
                       "several experiments?); expected time, pressure level, latitude and longitude", k)
        if lev_n not in ds[k].dims:
            raise fail(f"no pressure-level dimension ({lev_n} is a single level); the flights need several", k)
    if not np.issubdtype(times.dtype, np.datetime64):
        raise fail("times that are not dates (could not decode them)", t_dim or "time")
    lev_unit = ds[lev_n].attrs.get("units")
    if lev_unit not in LEVEL_UNITS_PA:
        raise fail(f"units {lev_unit!r}; expected hPa (or Pa)", lev_n)
    p_file = np.asarray(ds[lev_n].values, dtype=float).reshape(-1) * LEVEL_UNITS_PA[lev_unit]
    lat_file = np.asarray(ds[lat_n].values, dtype=float).reshape(-1)
    lon_file = np.asarray(ds[lon_n].values, dtype=float).reshape(-1)

    # -- latitude: ascending, regular, covering the box
    lat_sorted = np.sort(lat_file)
    dlat = _grid_step(lat_file, lat_n, path)
    b_lat0, b_lat1, b_lon0, b_lon1 = need.box
    if b_lat0 < lat_sorted[0] - 1e-9 or b_lat1 > lat_sorted[-1] + 1e-9:
        raise fail(f"covers {lat_sorted[0]:g} to {lat_sorted[-1]:g} deg; the scenario needs {b_lat0:.2f} to "
                   f"{b_lat1:.2f} deg (its flights, routes, fixes and runways, plus {MARGIN_DEG:g} deg)", lat_n)
    r_lat0, r_lat1, r_lon0, r_lon1 = need.reach
    lat_keep = np.flatnonzero((lat_file >= min(r_lat0, b_lat0) - dlat) & (lat_file <= max(r_lat1, b_lat1) + dlat))

    # -- longitude, taken modulo 360 east of the box's west edge less a cell
    lon_sorted = np.sort(lon_file)
    dlon = _grid_step(lon_file, lon_n, path, modulo=360.0)
    west = min(r_lon0, b_lon0) - dlon
    rel = np.mod(lon_file - west, 360.0)
    span = max(r_lon1, b_lon1) + dlon - west
    lon_keep = np.flatnonzero(rel <= span + 1e-9)
    if lon_keep.size < 2:
        raise fail(f"covers {lon_sorted[0]:g} to {lon_sorted[-1]:g} deg east; the scenario needs {b_lon0:.2f} to "
                   f"{b_lon1:.2f} deg", lon_n)
    order = np.argsort(rel[lon_keep], kind="stable")
    lon_sel = lon_keep[order]
    rel_sel = rel[lon_sel]
    d = np.diff(rel_sel)
    if not np.allclose(d, dlon, rtol=1e-5, atol=1e-6):
        raise fail(f"does not cover {b_lon0:.2f} to {b_lon1:.2f} deg in one piece (a gap of {d.max():g} deg)", lon_n)
    first = float(lon_file[lon_sel[0]])  # (the file's own value, shifted by whole turns: the same grid in
    lon0 = first - 360.0 * round((first - (west + rel_sel[0])) / 360.0)  # any longitude convention, bit for bit)
    lon_end = lon0 + (rel_sel.size - 1) * dlon
    if b_lon0 < lon0 - 1e-9 or b_lon1 > lon_end + 1e-9:
        raise fail(f"covers {lon0:g} to {lon_end:g} deg here; the scenario needs {b_lon0:.2f} to {b_lon1:.2f} deg "
                   f"(its flights, routes, fixes and runways, plus {MARGIN_DEG:g} deg)", lon_n)

    # -- levels bracketing the pressures flown
    p_sorted = np.sort(p_file)
    if p_sorted.size < 2:
        raise fail("one pressure level; the flights need several", lev_n)
    if need.p_top_pa < p_sorted[0] * (1 - 1e-9) or need.p_bottom_pa > p_sorted[-1] + HOLD_BELOW_PA:
        raise fail(f"levels {_hpa(p_sorted[-1])} to {_hpa(p_sorted[0])}; the flights need {_hpa(need.p_bottom_pa)} "
                   f"to {_hpa(need.p_top_pa)} (pressure altitudes {_fl(need.p_bottom_pa)} to {_fl(need.p_top_pa)}; "
                   f"the lowest level is held {_hpa(HOLD_BELOW_PA)} below it)", lev_n)
    k0 = max(int(np.searchsorted(p_sorted, need.p_top_pa, side="right")) - 1, 0)
    k1 = min(int(np.searchsorted(p_sorted, need.p_bottom_pa, side="left")), p_sorted.size - 1)
    p_need = p_sorted[k0:k1 + 1]
    lev_sel = np.flatnonzero(np.isin(p_file, p_need))

    # -- times bracketing the window
    t_sorted = np.sort(times.astype("datetime64[ns]"))
    t0 = np.datetime64(need.start.astimezone(_dt.UTC).replace(tzinfo=None), "ns")
    t1 = np.datetime64(need.end.astimezone(_dt.UTC).replace(tzinfo=None), "ns")
    if t0 < t_sorted[0] or t1 > t_sorted[-1]:
        have = _fmt_time(t_sorted[0]) + ("" if t_sorted.size == 1 else f" to {_fmt_time(t_sorted[-1])}")
        raise fail(f"times {have}; the scenario runs {_fmt_time(t0)} to {_fmt_time(t1)}", t_dim or "time")
    j0 = max(int(np.searchsorted(t_sorted, t0, side="right")) - 1, 0)
    j1 = min(int(np.searchsorted(t_sorted, t1, side="left")), t_sorted.size - 1)
    t_need = t_sorted[j0:j1 + 1]
    t_file = times.astype("datetime64[ns]")
    t_sel = np.flatnonzero(np.isin(t_file, t_need))

    # -- load just that, as (time, level, lat, lon) in ascending order
    out = np.empty((t_need.size, p_need.size, lat_keep.size, lon_sel.size, 3))
    lat_order = np.argsort(lat_file[lat_keep], kind="stable")
    lat_vals = lat_file[lat_keep][lat_order]
    lev_order = np.argsort(p_file[lev_sel], kind="stable")
    t_order = np.argsort(t_file[t_sel], kind="stable")
    lon_sorted_idx = np.sort(lon_sel)
    lon_back = np.searchsorted(lon_sorted_idx, lon_sel)  # file-order positions of the east-going order
    for c, k in ((U, "u"), (V, "v"), (DT, "t")):
        a = ds[k]
        index = {lat_n: lat_keep, lon_n: lon_sorted_idx, lev_n: lev_sel}
        if t_dim is not None:
            index[t_dim] = t_sel
        dims = ([t_dim] if t_dim is not None else []) + [lev_n, lat_n, lon_n]
        a = a.isel(index).squeeze([x for x in a.dims if x not in dims], drop=True)  # (size-1 extras only)
        vals = np.asarray(a.transpose(*dims).values, dtype=np.float64)
        if t_dim is None:
            vals = vals[None]
        vals = vals[t_order][:, lev_order][:, :, lat_order][:, :, :, lon_back]
        bad = ~np.isfinite(vals)
        if bad.any():
            it, ik, ii, ij = (int(x[0]) for x in np.nonzero(bad))
            raise fail(f"{int(bad.sum()):,} NaN values where the scenario needs it, the first at "
                       f"{_fmt_time(t_need[it])}, {_hpa(p_need[ik])}, {lat_vals[ii]:g} N "
                       f"{lon0 + ij * dlon:g} E", k)
        out[..., c] = vals
    lo, hi = float(out[..., DT].min()), float(out[..., DT].max())
    if lo < TEMPERATURE_RANGE_K[0] or hi > TEMPERATURE_RANGE_K[1]:
        raise fail(f"values {lo:.1f} to {hi:.1f} are not air temperatures in K (units say K)", "t")
    out[..., DT] -= std_temperature_at_pressure(p_need)[None, :, None, None]
    t_s = (t_need - t0) / np.timedelta64(1, "s")
    source = {
        "file": path, "engine": kind,
        "times_utc": [_fmt_time(t_need[0]), _fmt_time(t_need[-1])], "n_times": int(t_need.size),
        "levels_hpa": [round(float(p) / 100.0, 3) for p in p_need],
        "lat_deg": [float(lat_vals[0]), float(lat_vals[-1])], "lon_deg": [float(lon0), float(lon_end)],
        "grid_deg": [abs(dlat), dlon],
        "file_times_utc": [_fmt_time(t_sorted[0]), _fmt_time(t_sorted[-1])],
        "file_levels_hpa": [float(p_sorted[0]) / 100.0, float(p_sorted[-1]) / 100.0],
    }
    grid = WeatherGrid(t_s=np.asarray(t_s, float), p_pa=p_need, lat0_deg=float(lat_vals[0]), dlat_deg=abs(dlat),
                       n_lat=int(lat_vals.size), lon0_deg=float(lon0), dlon_deg=dlon, n_lon=int(lon_sel.size),
                       data=out, hold_below_pa=HOLD_BELOW_PA, source=source)
    source["loaded_mb"] = round(grid.nbytes / 1e6, 3)
    return grid
