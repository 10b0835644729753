"""Deterministic random mixed-fleet generator: a :class:`FleetSpec` -> ordinary :class:`Flight` objects.

Given the same spec (and seed) the output is identical on every platform: numpy's
``Generator(PCG64(seed))``, drawn in this fixed order (see SCHEMA.md, "fleet"):

1. the type of each flight: the mix is allocated exactly by largest remainder (Hamilton):
   ``floor(fraction * count)`` each, the leftover flights to the largest fractional parts (ties: file
   order); the resulting list is shuffled with ``rng.permutation``;
2. spawn times, uniform in ``spawn_window_s``;
3. positions: region -> latitude then longitude, each uniform in degrees; entry_fixes -> a uniform
   choice of fix (``rng.integers``);
4. altitudes, uniform in ``alt_ft``;
5. IAS, uniform in ``ias_kt`` (only when a range is given);
6. magnetic headings, uniform in ``heading.heading_mag_deg`` (only when a range is given);
7. mass fractions, uniform in ``mass_fraction`` (only when a range is given).

Flights are then ordered by spawn time (stable) and named ``<prefix><n>``, n = 1.. zero-padded to
at least three digits.
"""

from __future__ import annotations

import functools

import numpy as np

from viz_sim.scenario.schema import DEFAULTS, Command, Fix, FleetSpec, Flight, Runway, Waypoint
from viz_sim.units import DEG, FPM_S


@functools.cache
def wgs84():
    """The WGS-84 ellipsoid's geodesics (PROJ's implementation of Karney's algorithms), made at
    first use: importing pyproj is some 60 ms of every start, and a Monte Carlo worker flying
    scenarios without a generated fleet never needs it."""
    from pyproj import Geod

    return Geod(ellps="WGS84")


_DEFAULT_ROLL_RATE_DEG_S = DEFAULTS["roll_rate_deg_s"]
_DEFAULT_AV_CMD_FPM_S = DEFAULTS["av_cmd_fpm_s"]


def allocate(fractions, count: int) -> np.ndarray:
    """Largest-remainder allocation of ``count`` items to ``fractions`` (sum 1); ties go to the first."""
    f = np.asarray(fractions, dtype=float)
    quota = f / f.sum() * count
    base = np.floor(quota).astype(np.int64)
    left = count - int(base.sum())
    order = sorted(range(len(f)), key=lambda i: (-(quota[i] - base[i]), i))
    for i in order[:left]:
        base[i] += 1
    return base


def mass_of_fraction(mass_min, mass_max, fraction):
    """The mass at ``fraction`` of a type's BADA range (0 = minimum, 1 = maximum mass); kg, numbers
    or arrays."""
    return mass_min + fraction * (mass_max - mass_min)


def draw_types(fractions, count: int, rng) -> np.ndarray:
    """The type index of each of ``count`` flights: the exact allocation (:func:`allocate`)
    shuffled by ``rng.permutation``, the generator's first draw."""
    return rng.permutation(np.repeat(np.arange(len(fractions)), allocate(fractions, count)))


def initial_bearing_rad(lat1_deg, lon1_deg, lat2_deg, lon2_deg) -> np.ndarray:
    """Initial true bearing of the WGS-84 geodesic from point 1 to point 2 (pyproj ``Geod.inv``'s
    forward azimuth), radians in [0, 2 pi); the arguments broadcast against each other."""
    lat1, lon1, lat2, lon2 = np.broadcast_arrays(*(np.asarray(a, dtype=float) for a in
                                                   (lat1_deg, lon1_deg, lat2_deg, lon2_deg)))
    az12, _az21, _dist = wgs84().inv(lon1.ravel(), lat1.ravel(), lon2.ravel(), lat2.ravel())
    return np.mod(np.radians(np.asarray(az12, dtype=float)), 2 * np.pi).reshape(lat1.shape)


def schedule_ias(bada, models, phases, alt_m, mass_kg, dt_isa_k: float = 0.0) -> np.ndarray:
    """BADA APF (AV line) schedule CAS in m/s for each flight; above the crossover the CAS of the
    scheduled Mach. ``approach`` uses the descent schedule."""
    from viz_sim.performance.codes import CLIMB, CRUISE, DESCENT
    from viz_sim.performance.coefficients import GlobalValues, gather
    from viz_sim.performance.schedule import scheduled_cas

    glob = GlobalValues.from_gpf(bada.gpf)
    stems = sorted({m.code for m in models})
    by_stem = {m.code: m for m in models}
    coef = gather([by_stem[s] for s in stems], glob).take([stems.index(m.code) for m in models])
    code = np.array([{"climb": CLIMB, "descent": DESCENT, "approach": DESCENT}.get(p, CRUISE) for p in phases])
    h = np.asarray(alt_m, dtype=float)
    return scheduled_cas(coef, glob, code, h, np.asarray(mass_kg, dtype=float), dt_isa_k)[1]


def expand_fleet(spec: FleetSpec, *, fixes: dict[str, Fix], runways: dict[str, Runway], bada=None,
                 dt_isa_k: float = 0.0) -> tuple[Flight, ...]:
    """The spec's ``count`` flights (``generated=True``), ordered by spawn time."""
    n = spec.count
    rng = np.random.Generator(np.random.PCG64(spec.seed))
    codes = [c for c, _ in spec.mix]
    type_idx = draw_types([f for _, f in spec.mix], n, rng)
    spawn = rng.uniform(spec.spawn_window_s[0], spec.spawn_window_s[1], n)
    fix_names: list[str | None]
    if spec.region is not None:
        g = spec.region
        lat = rng.uniform(g.lat_min_deg, g.lat_max_deg, n)
        lon = rng.uniform(g.lon_min_deg, g.lon_max_deg, n)
        fix_names = [None] * n
    else:
        pick = rng.integers(0, len(spec.entry_fixes), n)
        fix_names = [spec.entry_fixes[i] for i in pick]
        lat = np.array([fixes[f].lat_deg for f in fix_names])
        lon = np.array([fixes[f].lon_deg for f in fix_names])
    alt = rng.uniform(spec.alt_range_m[0], spec.alt_range_m[1], n)
    ias = rng.uniform(*spec.ias_range_ms, n) if spec.ias_range_ms is not None else None
    hdg_mag = None
    if spec.heading_range_mag_rad is not None:
        hdg_mag = np.mod(rng.uniform(*spec.heading_range_mag_rad, n), 2 * np.pi)
    mfrac = rng.uniform(*spec.mass_fraction_range, n) if spec.mass_fraction_range is not None else None

    hdg_true = None
    commands: tuple[Command, ...] = ()
    target = None
    if spec.toward is not None:
        target = fixes[spec.toward]
        target = (target.lat_deg, target.lon_deg)
    elif spec.approach is not None:
        th = runways[spec.approach].threshold
        target = (th.lat_deg, th.lon_deg)
    if target is not None:
        hdg_true = initial_bearing_rad(lat, lon, target[0], target[1])

    models = [bada.resolve(c) for c in codes] if bada is not None else None
    mass = None
    if models is not None:
        per = [models[i] for i in type_idx]
        mn = np.array([m.mass_min_kg for m in per])
        mx = np.array([m.mass_max_kg for m in per])
        ref = np.array([m.mass_ref_kg for m in per])
        mass = ref if mfrac is None else mass_of_fraction(mn, mx, mfrac)
        if ias is None:
            ias = schedule_ias(bada, per, [spec.phase] * n, alt, mass, dt_isa_k)

    route = tuple(Waypoint(fixes[f].lat_deg, fixes[f].lon_deg, f, None, None, spec.line) for f in spec.route)
    width = max(3, len(str(n)))
    order = np.argsort(spawn, kind="stable")
    out = []
    for k, i in enumerate(order, start=1):
        t = float(spawn[i])
        if spec.toward is not None:
            commands = (Command(t, "direct_to", fix=spec.toward, line=spec.line),)
        elif spec.approach is not None:
            commands = (Command(t, "approach", runway=spec.approach, line=spec.line),)
        out.append(Flight(
            callsign=f"{spec.callsign_prefix}{k:0{width}d}",
            type=codes[type_idx[i]],
            bada_code=None if models is None else models[type_idx[i]].code,
            phase=spec.phase,
            lat_deg=float(lat[i]), lon_deg=float(lon[i]), position_fix=fix_names[i],
            alt_m=float(alt[i]),
            heading_mag_rad=None if hdg_mag is None else float(hdg_mag[i]),
            heading_true_rad=None if hdg_true is None else float(hdg_true[i]),
            ias_ms=None if ias is None else float(ias[i]),
            mass_kg=None if mass is None else float(mass[i]),
            mass_fraction=None if mfrac is None else float(mfrac[i]),
            spawn_s=t, route=route, cleared_alt_m=None, commands=commands, bank_nom_rad=None,
            roll_rate_rad_s=_DEFAULT_ROLL_RATE_DEG_S * DEG,
            av_cmd_ms2=_DEFAULT_AV_CMD_FPM_S * FPM_S,
            generated=True, line=spec.line, ias_schedule=spec.ias_range_ms is None,
        ))
    return tuple(out)


__all__ = ["allocate", "draw_types", "expand_fleet", "initial_bearing_rad", "mass_of_fraction", "schedule_ias"]
