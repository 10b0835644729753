"""The ``capacity`` job: the analytic error-free arrival capacity of one runway for a fleet mix
(:mod:`viz_sim.airport.capacity`), with the wake separation minima of RECAT-EU, ICAO or a matrix
file (:mod:`viz_sim.airport.separation`).

The mix is given by type (``A320:0.6,B738:0.4``: each type's category from
:func:`viz_sim.airport.categories.categorise`) or by category (``D:0.7,B:0.3``; with a matrix file,
by category only). A category's final approach speed, unless given, is the mix-weighted mean of its
types' threshold speeds; a category given directly takes the mean over the BADA directory's types of
that category. A type's threshold speed is the BADA 4.3 descent schedule at the threshold
(C_v_min V_stall,LD sqrt(m / m_ref) plus the first landing increment, 1.3 V_stall + 5 kt for a jet
with the standard GPF; ``performance/schedule.py:descent_cas_s``) at a landing mass m, the fraction
``mass_fraction`` of the way from the type's least to its greatest mass (DEFAULT_MASS_FRACTION: the
example arrival streams' 0.40-0.44; the reference mass of the open fleet is a take-off mass), the
speed the simulator flies over the runway, as TAS in ISA at sea level, no wind (ground speed = CAS).

With ``--speed-profile schedule`` each type flies down the glide path as the simulator's approach does
(its descent schedule by the path's height, decelerating at acc_long_max:
:mod:`viz_sim.performance.approach_speeds`) and the pair times are the maximum over the common path of
the follower's time to go at the minimum behind the leader less the leader's
(:func:`viz_sim.airport.capacity.pair_times_on_profiles_s`), in place of the classic constant speeds.
"""

from __future__ import annotations

import math

import numpy as np

from viz_sim import units
from viz_sim.airport.capacity import arrival_capacity, arrival_capacity_on_profiles
from viz_sim.airport.categories import categorise
from viz_sim.airport.separation import WakeTable, pair_matrix_m, radar_minimum_nm, runway_occupancy_s, wake_table
from viz_sim.errors import UnknownAircraftError, VizSimError
from viz_sim.performance.approach_speeds import ground_speed_ratio, profile_grid_m
from viz_sim.scenario.fleet import mass_of_fraction
from viz_sim.scenario.schema import MIX_SUM_TOL

WAKE_CHOICES = ("recat_eu", "icao")
DEFAULT_COMMON_PATH_NM = 7.0
#: the landing mass's fraction of [m_min, m_max] for the threshold speeds (module docstring)
DEFAULT_MASS_FRACTION = 0.4
SPEED_PROFILES = ("threshold", "schedule")
SPACINGS = ("distance", "time")
DEFAULT_GLIDE_DEG = 3.0


def parse_pairs(text: str | None, sep: str, field: str, what: str, example: str) -> dict[str, float]:
    """``KEY<sep>NUMBER,KEY<sep>NUMBER,...`` -> ``{KEY: number}`` (keys upper-cased, each once,
    numbers finite and > 0); a one-line VizSimError naming ``field`` otherwise."""
    out: dict[str, float] = {}
    if text is None:
        return out
    for item in str(text).split(","):
        key, s, value = item.strip().partition(sep)
        key = key.strip().upper()
        if not s or not key:
            raise VizSimError(f"expected {what} ({example}), got {item.strip()!r}", field=field)
        try:
            v = float(value)
        except ValueError:
            raise VizSimError(f"the value of {key} is {value.strip()!r}, not a number ({example})",
                              field=field) from None
        if not (math.isfinite(v) and v > 0):
            raise VizSimError(f"the value of {key} is {value.strip()}, not a number > 0", field=field)
        if key in out:
            raise VizSimError(f"{key} listed twice", field=field)
        out[key] = v
    return out


def parse_mix(text: str) -> dict[str, float]:
    """``--mix KEY:FRACTION,...`` (a type or a category); fractions in (0, 1] summing to 1."""
    mix = parse_pairs(text, ":", "--mix", "TYPE:FRACTION,... or CAT:FRACTION,...", "e.g. A320:0.6,B772:0.4")
    if not mix:
        raise VizSimError("the mix is empty", field="--mix")
    if any(f > 1.0 for f in mix.values()):
        raise VizSimError("a fraction above 1", field="--mix")
    total = math.fsum(mix.values())
    if abs(total - 1.0) > MIX_SUM_TOL:
        raise VizSimError(f"the fractions sum to {total:.6g}, not to 1 (within {MIX_SUM_TOL:g})", field="--mix")
    return mix


def threshold_speeds_ms(models, bada, mass_fraction: float = DEFAULT_MASS_FRACTION) -> np.ndarray:
    """Each model's threshold speed (m/s): the BADA descent schedule at 0 ft above the threshold,
    at the landing mass ``mass_fraction`` of [m_min, m_max] (see the module docstring)."""
    from viz_sim.performance.codes import DESCENT
    from viz_sim.performance.schedule import scheduled_speed

    coef, glob, mass = _landing(models, bada, mass_fraction)
    speed, mach = scheduled_speed(coef, glob, DESCENT, 0.0, mass)
    if np.any(mach):  # (never at 0 ft: the crossover is far above)
        raise VizSimError("a threshold speed came out as a Mach number", field="type")
    return np.asarray(speed, dtype=float)


def _landing(models, bada, mass_fraction: float):
    """The models' coefficients, the GPF's global values and each model's landing mass, the
    fraction ``mass_fraction`` of [m_min, m_max]: (coef, glob, mass kg)."""
    from viz_sim.performance.coefficients import GlobalValues, gather

    glob = GlobalValues.from_gpf(bada.gpf)
    coef = gather(list(models), glob)
    return coef, glob, mass_of_fraction(np.asarray(coef.mass_min), np.asarray(coef.mass_max), mass_fraction)


def _fleet(bada_dir):
    from viz_sim.performance.bada3 import load_bada_dir

    return load_bada_dir(bada_dir)


def _category(bada, code: str, table: WakeTable):
    try:
        m = bada.resolve(code)
    except UnknownAircraftError as exc:
        raise VizSimError(f"{exc.message} (a --mix entry is a type of the BADA directory or a category of "
                          f"{table.name}: {', '.join(table.categories)})", field="--mix") from None
    cats = categorise(code, m.wake, mtow_kg=m.mass_max_kg, span_m=m.span_m, open_fleet=bada.source == "open fleet")
    return m, getattr(cats, table.scheme), cats.recat_eu_source


def capacity(mix_text: str, *, wake: str = "recat_eu", common_path_nm: float = DEFAULT_COMMON_PATH_NM,
             speeds_kt: str | None = None, rot_s: str | None = None, mrs_nm: float | None = None,
             bada_dir=None, mass_fraction: float = DEFAULT_MASS_FRACTION, speed_profile: str = "threshold",
             glide_deg: float = DEFAULT_GLIDE_DEG, headwind_kt: float = 0.0, spacing: str = "distance") -> dict:
    """The arrival capacity of one runway for ``mix_text`` (``--mix``); returns the report as plain
    data (what ``--json`` prints): categories, mix, speeds, ROT, separations, pair times, E[T],
    landings per hour.

    ``speed_profile``: ``threshold`` (the classic model: each category at its threshold speed along
    the whole common path) or ``schedule`` (each type down a ``glide_deg`` glide path at its BADA
    descent schedule, :mod:`viz_sim.performance.approach_speeds`; a category's profile the
    fraction-weighted mean of its types' times to go; a category given ``--speeds-kt`` at that speed).
    ``headwind_kt`` along the final: the speeds are airspeeds, the times on the ground; ``spacing``:
    ``distance`` (the minima as distances) or ``time`` (time-based separation: each minimum the
    time it takes at the follower's airspeed, :func:`viz_sim.airport.capacity.pair_times_s`)."""
    if speed_profile not in SPEED_PROFILES:
        raise VizSimError(f"expected one of {', '.join(SPEED_PROFILES)}, got {speed_profile!r}",
                          field="--speed-profile")
    if not (0.0 < glide_deg < 10.0):
        raise VizSimError(f"expected a glide path angle in (0, 10) deg, got {glide_deg}", field="--glide-deg")
    if spacing not in SPACINGS:
        raise VizSimError(f"expected one of {', '.join(SPACINGS)}, got {spacing!r}", field="--spacing")
    if not math.isfinite(headwind_kt):
        raise VizSimError(f"expected a headwind in kt, got {headwind_kt}", field="--headwind-kt")
    w = float(units.kt_to_ms(headwind_kt))
    if not (0.0 <= mass_fraction <= 1.0):
        raise VizSimError(f"expected a mass fraction in 0 .. 1, got {mass_fraction}", field="--mass-fraction")
    table = wake_table(wake)
    mix = parse_mix(mix_text)
    speeds_given = parse_pairs(speeds_kt, "=", "--speeds-kt", "CAT=KT,...", "e.g. D=140,B=150")
    rot_given = parse_pairs(rot_s, "=", "--rot-s", "CAT=S,...", "e.g. D=48,B=55")
    for field, given in (("--speeds-kt", speeds_given), ("--rot-s", rot_given)):
        for key in given:
            if key not in table.categories:
                raise VizSimError(f"{key!r} is not a category of {table.name} ({', '.join(table.categories)})",
                                  field=field)
    mrs = radar_minimum_nm() if mrs_nm is None else float(mrs_nm)
    if not (math.isfinite(mrs) and mrs > 0):
        raise VizSimError(f"expected a radar minimum > 0 NM, got {mrs_nm}", field="--mrs-nm")

    n = len(table.categories)
    frac = np.zeros(n)
    type_rows, type_cats, speed_sum = [], [], np.zeros(n)
    direct = set()
    bada = None
    for key, f in mix.items():
        if key in table.categories:
            frac[table.index(key)] += f
            direct.add(key)
            continue
        if table.scheme is None:
            raise VizSimError(f"{key!r} is not a category of {table.name} ({', '.join(table.categories)}); with a "
                              "matrix file the mix is given by category", field="--mix")
        bada = bada or _fleet(bada_dir)
        model, cat, source = _category(bada, key, table)
        i = int(table.index(cat))
        frac[i] += f
        type_rows.append(dict(type=key, model=model.code, category=cat, category_source=source, fraction=f))
        type_cats.append((i, model))
    if type_rows:
        v = threshold_speeds_ms([m for _, m in type_cats], bada, mass_fraction)
        for row, (i, _), vi in zip(type_rows, type_cats, v, strict=True):
            row["threshold_speed_kt"] = float(units.ms_to_kt(vi))
            speed_sum[i] += row["fraction"] * vi

    present = [i for i in range(n) if frac[i] > 0]
    cats = [table.categories[i] for i in present]
    speeds, speed_source = [], {}
    fleet_means = None
    # (per category: the models whose speed profiles make its own, with their weights)
    members: dict[str, list] = {}
    for (i, model), row in zip(type_cats, type_rows, strict=True):
        members.setdefault(table.categories[i], []).append((model, row["fraction"]))
    for i, c in zip(present, cats, strict=True):
        if c in speeds_given:
            speeds.append(float(units.kt_to_ms(speeds_given[c])))
            speed_source[c] = "given"
        elif c not in direct and speed_sum[i] > 0:
            speeds.append(speed_sum[i] / frac[i])
            speed_source[c] = "mix-weighted threshold speed of its types"
        else:
            if table.scheme is None:
                raise VizSimError(f"no final approach speed for category {c}: give --speeds-kt {c}=KT",
                                  field="--speeds-kt")
            if fleet_means is None:
                bada = bada or _fleet(bada_dir)
                fleet_means = _fleet_means(bada, table, mass_fraction)
            if c not in fleet_means:
                raise VizSimError(f"no type of category {c} in the BADA directory: give --speeds-kt {c}=KT",
                                  field="--speeds-kt")
            speeds.append(fleet_means[c][0])
            speed_source[c] = f"mean threshold speed of the directory's {len(fleet_means[c][1])} type(s) of {c}"
            members[c] = [(m, 1.0) for m in fleet_means[c][1]]
    rot = runway_occupancy_s(table, rot_given)[present]
    sep_m = pair_matrix_m(table, mrs)[np.ix_(present, present)]
    p = frac[present]
    p = p / p.sum()
    gamma_m = float(units.nm_to_m(common_path_nm))
    if min(speeds) <= w:
        raise VizSimError(f"a headwind of {headwind_kt:g} kt stops a category flying {units.ms_to_kt(min(speeds)):.0f} "
                          "kt", field="--headwind-kt")
    time_based = spacing == "time"
    if speed_profile == "schedule":
        grid = profile_grid_m(gamma_m + float(sep_m.max()))
        to_go = np.empty((len(cats), grid.size))
        ratio = np.empty_like(to_go)
        for k, c in enumerate(cats):
            if c in speeds_given:
                to_go[k] = grid / (speeds[k] - w)
                ratio[k] = ground_speed_ratio(speeds[k], w)
                continue
            models, weights = zip(*members[c], strict=True)
            wt = np.asarray(weights) / math.fsum(weights)
            tt, rr = schedule_time_to_go_s(models, bada, mass_fraction, grid, glide_deg, headwind_ms=w)
            to_go[k], ratio[k] = wt @ tt, wt @ rr
            speed_source[c] += f", down the {glide_deg:g} deg glide path at its BADA descent schedule"
        result = arrival_capacity_on_profiles(sep_m, to_go, grid, p, gamma_m, rot, ratio=ratio if time_based else None)
    else:
        v = np.asarray(speeds)
        result = arrival_capacity(sep_m, v - w, p, gamma_m, rot, ratio=ground_speed_ratio(v, w) if time_based else None)
    return dict(
        wake=table.name, wake_file=table.file, common_path_nm=float(common_path_nm), mrs_nm=mrs,
        mass_fraction=float(mass_fraction), speed_profile=speed_profile, headwind_kt=float(headwind_kt),
        spacing=spacing,
        glide_deg=float(glide_deg) if speed_profile == "schedule" else None,
        categories=cats, mix={c: float(x) for c, x in zip(cats, p, strict=True)}, types=type_rows,
        speeds_kt={c: float(units.ms_to_kt(v)) for c, v in zip(cats, speeds, strict=True)},
        speed_source=speed_source,
        rot_s={c: (None if math.isnan(r) else float(r)) for c, r in zip(cats, rot, strict=True)},
        separation_nm=[[float(x) for x in row] for row in units.m_to_nm(sep_m)],
        pair_times_s=[[float(x) for x in row] for row in result.pair_times_s],
        rot_bound=[[bool(x) for x in row] for row in result.rot_bound],
        expected_interarrival_s=result.expected_interarrival_s,
        landings_per_hour=result.landings_per_hour,
    )


def schedule_time_to_go_s(models, bada, mass_fraction: float, grid_m, glide_deg: float,
                          headwind_ms: float | None = None):
    """Each model's time to go (s), (n, g), from the distances ``grid_m`` down a ``glide_deg`` glide
    path to a sea-level threshold at its BADA descent schedule, ISA, at the landing mass
    ``mass_fraction`` of [m_min, m_max] (:mod:`viz_sim.performance.approach_speeds`); with
    ``headwind_ms`` (along the final), in that wind, and with each one's GS / TAS (n, g)."""
    from viz_sim.performance.approach_speeds import path_time_to_go_s
    from viz_sim.sim.guidance import glide_path_height

    coef, glob, mass = _landing(models, bada, mass_fraction)
    height = glide_path_height(grid_m, math.radians(glide_deg))
    if headwind_ms is None:
        return path_time_to_go_s(coef, glob, mass, grid_m, height)
    return path_time_to_go_s(coef, glob, mass, grid_m, height, headwind_ms=headwind_ms, ratio=True)


def _fleet_means(bada, table: WakeTable, mass_fraction: float) -> dict[str, tuple[float, list]]:
    """Per category of ``table``: the mean threshold speed (m/s) of the directory's models in it,
    and those models."""
    models, cats = [], []
    for stem, m in sorted(bada.models.items()):
        models.append(m)
        cats.append(_category(bada, stem, table)[1])
    v = threshold_speeds_ms(models, bada, mass_fraction)
    out = {}
    for c in set(cats):
        sel = [x for x, k in zip(v, cats, strict=True) if k == c]
        out[c] = (float(np.mean(sel)), [m for m, k in zip(models, cats, strict=True) if k == c])
    return out


def report_lines(r: dict) -> list[str]:
    """The report as text lines (what ``viz-sim capacity`` prints)."""
    cats = r["categories"]
    lines = [f"Arrival capacity of one runway, error-free: {r['wake']} separations, common approach path "
             f"{r['common_path_nm']:g} NM, radar minimum {r['mrs_nm']:g} NM"]
    if r.get("headwind_kt") or r.get("spacing") == "time":
        lines.append(f"headwind {r['headwind_kt']:g} kt along the final (speeds below are airspeeds), "
                     + ("time-based separation: each minimum the time it takes at the follower's airspeed"
                        if r["spacing"] == "time" else "distance-based separation"))
    if r.get("speed_profile") == "schedule":
        lines.append(f"speeds: each type's BADA descent schedule down the {r['glide_deg']:g} deg glide path "
                     "(the threshold speed below)")
    if r["types"]:
        lines.append("types: " + ", ".join(f"{t['type']} {t['fraction']:g} ({t['category']}, "
                                           f"{t['threshold_speed_kt']:.0f} kt)" for t in r["types"]))
    lines.append(f"{'category':<10}{'fraction':>9}{'speed_kt':>10}{'rot_s':>7}  speed from")
    for c in cats:
        rot = r["rot_s"][c]
        lines.append(f"{c:<10}{r['mix'][c]:>9.3f}{r['speeds_kt'][c]:>10.1f}"
                     f"{'-' if rot is None else f'{rot:g}':>7}  {r['speed_source'][c]}")
    width = max(8, max(len(c) for c in cats) + 2)
    lines.append("pair times T_ij, s (leader rows, follower columns; * runway occupancy bound):")
    lines.append(" " * 8 + "".join(f"{c:>{width}}" for c in cats))
    for c, row, bound in zip(cats, r["pair_times_s"], r["rot_bound"], strict=True):
        lines.append(f"{c:<8}" + "".join(f"{t:>{width - 1}.1f}{'*' if b else ' '}" for t, b in zip(row, bound,
                                                                                                    strict=True)))
    lines.append(f"mean inter-arrival time: {r['expected_interarrival_s']:.1f} s")
    lines.append(f"landings per hour: {r['landings_per_hour']:.1f}")
    return lines
