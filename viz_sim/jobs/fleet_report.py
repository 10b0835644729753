"""The ``fleet-report`` job: each type's climb and descent flown by the BADA model and held against
WRAP's ADS-B statistics, segment by segment (:mod:`viz_sim.performance.segments`).

Climbs go from 0 ft to the ceiling, descents from WRAP's mean cruise altitude (or the ceiling, if
lower) to 0 ft, on the APF speed schedule in ISA (:func:`viz_sim.performance.profile.fly_profiles`),
at the reference, minimum and maximum mass. Segment edges are WRAP's mean altitudes; a segment's
rate is the altitude it spans over the time taken, as WRAP measures it. The final approach's speed
is the descent's time-mean CAS below 1,000 ft against WRAP's ``fa_va_avg`` (:data:`SPEED_SEGMENTS`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from viz_sim import units
from viz_sim.errors import VizSimError
from viz_sim.io.wrap import WrapType, wrap_type
from viz_sim.performance.bada3 import BadaDirectory
from viz_sim.performance.coefficients import GlobalValues, gather
from viz_sim.performance.configuration import max_altitude
from viz_sim.performance.profile import Profile, fly_profiles
from viz_sim.performance.segments import (
    CLIMB_SEGMENTS,
    DESCENT_SEGMENTS,
    band_means,
    band_rates,
    crossing_times,
    piecewise_time,
    reached_fraction,
)

MASS_CASES = ("ref", "min", "max")
TIME_BAND_FT = (5000.0, 25000.0)  # the climb and descent time reported
#: segments whose mean CAS is held against WRAP's mean airspeed there: segment -> WrapType.speeds key
SPEED_SEGMENTS = {"descent_final": "final_approach"}


@dataclass
class TypeReport:
    """One type: its segment rows, the summary figures and the profiles the picture draws."""

    code: str
    wrap: WrapType
    masses_kg: dict[str, float]
    rows: list[dict]
    speed_rows: list[dict]
    summary: dict
    climbs: dict[str, Profile] = field(repr=False)
    descents: dict[str, Profile] = field(repr=False)
    climb_edges: np.ndarray = field(repr=False)
    descent_edges: np.ndarray = field(repr=False)


def select_types(bada: BadaDirectory, types=None) -> list[tuple[str, str, WrapType]]:
    """``(code, model stem, WRAP statistics)`` of the requested types (default: every model with WRAP
    data). An unknown code, or a requested one without WRAP data, is a VizSimError."""
    if types:
        out = []
        for code in types:
            model = bada.resolve(code)  # (an unknown code: one line with the closest codes)
            w = wrap_type(code)
            if w is None:
                raise VizSimError(f"WRAP has no statistics for {code!r} (nor an OpenAP synonym of it)",
                                  field="--types")
            out.append((code.upper(), model.code, w))
        return out
    out = []
    for stem in sorted(bada.models):
        w = wrap_type(stem.rstrip("_"))
        if w is not None:
            out.append((stem.rstrip("_"), stem, w))
    if not out:
        raise VizSimError("no type of this BADA directory has WRAP statistics", file=str(bada.path),
                          field="--types")
    return out


def fleet_report(bada: BadaDirectory, types=None) -> list[TypeReport]:
    """Fly and compare every selected type (all at once, per mass case)."""
    chosen = select_types(bada, types)
    glob = GlobalValues.from_gpf(bada.gpf)
    models = [bada.models[stem] for _, stem, _ in chosen]
    edges = [w.segment_edges() for _, _, w in chosen]
    mass = {case: [getattr(m, f"mass_{case}_kg") for m in models] for case in MASS_CASES}
    climbs = {case: fly_profiles(models, glob, "climb", masses=mass[case]) for case in MASS_CASES}
    tops = [float(e[1][0]) for e in edges]
    descents = {case: fly_profiles(models, glob, "descent", masses=mass[case], h_tops=tops) for case in MASS_CASES}
    coef = gather(models, glob)
    tab = coef.table()
    h_max = max_altitude(coef, np.array(mass["ref"]), 0.0)
    reports = []
    for j, (code, _stem, w) in enumerate(chosen):
        e_cl, e_de = edges[j]
        rates = {case: np.concatenate([band_rates(climbs[case][j].t, climbs[case][j].h, e_cl),
                                       band_rates(descents[case][j].t, descents[case][j].h, e_de)])
                 for case in MASS_CASES}
        reach = np.concatenate([reached_fraction(climbs["ref"][j].h, e_cl),
                                reached_fraction(descents["ref"][j].h, e_de)])
        rows = []
        for k, seg in enumerate(CLIMB_SEGMENTS + DESCENT_SEGMENTS):
            viz = {case: float(rates[case][k]) for case in MASS_CASES}
            rows.append(dict(type=code, wrap_type=w.source, segment=seg,
                             **_against_wrap(viz, w.rates[seg], _fpm, "fpm", "viz_fpm"),
                             reached=_round(float(reach[k]), 3)))
        speed_rows = _speed_rows(code, w, {c: descents[c][j] for c in MASS_CASES}, e_de)
        reports.append(TypeReport(
            code=code, wrap=w, masses_kg={c: float(mass[c][j]) for c in MASS_CASES}, rows=rows,
            speed_rows=speed_rows,
            summary=_summary(code, w, climbs["ref"][j], descents["ref"][j], e_cl, e_de,
                             float(tab["h_x_cl"][j]), float(tab["h_x_des"][j]), float(h_max[j]),
                             {c: float(mass[c][j]) for c in MASS_CASES}),
            climbs={c: climbs[c][j] for c in MASS_CASES}, descents={c: descents[c][j] for c in MASS_CASES},
            climb_edges=e_cl, descent_edges=e_de,
        ))
    return reports


def _speed_rows(code, w: WrapType, descents: dict[str, Profile], e_de) -> list[dict]:
    """The mean CAS of each of :data:`SPEED_SEGMENTS` (the descent's time-mean, ISA, APF schedule, at
    each mass) against WRAP's mean airspeed there and its 95 % range (kt)."""
    k_of = {seg: k for k, seg in enumerate(DESCENT_SEGMENTS)}
    means = {c: band_means(p.t, p.h, p.cas, e_de) for c, p in descents.items()}
    rows = []
    for seg, var in SPEED_SEGMENTS.items():
        viz = {c: float(means[c][k_of[seg]]) for c in MASS_CASES}
        rows.append(dict(type=code, wrap_type=w.source, segment=seg,
                         **_against_wrap(viz, w.speeds[var], _kt, "kt", "viz_cas_kt")))
    return rows


def _against_wrap(viz: dict, st, fmt, unit: str, value_key: str) -> dict:
    """One row's cells against a WRAP statistic ``st``: the model's value at m_ref (``value_key``),
    WRAP's mean and 95 % range, the difference (%), inside that range at m_ref and at every mass
    (``viz``: per MASS_CASES, SI), the values at m_min and m_max; ``fmt`` rounds to ``unit``."""
    lo, hi = sorted((st.lo, st.hi))

    def inside(x):
        return bool(np.isfinite(x) and lo <= x <= hi)

    return {value_key: fmt(viz["ref"]), f"wrap_mean_{unit}": fmt(st.mean), f"wrap_lo_{unit}": fmt(lo),
            f"wrap_hi_{unit}": fmt(hi),
            "diff_pct": _round(100.0 * (viz["ref"] / st.mean - 1.0)) if np.isfinite(viz["ref"]) else None,
            "inside": inside(viz["ref"]), f"viz_min_mass_{unit}": fmt(viz["min"]),
            f"viz_max_mass_{unit}": fmt(viz["max"]), "inside_all_masses": all(inside(v) for v in viz.values())}


def _summary(code, w: WrapType, climb: Profile, descent: Profile, e_cl, e_de, h_x_cl, h_x_des, h_max, masses):
    """Crossover and cruise altitudes, and the 5,000 <-> 25,000 ft times, viz-sim beside WRAP."""
    a = w.altitudes
    lo_m, hi_m = (x * units.FT for x in TIME_BAND_FT)
    t_up = crossing_times(climb.t, climb.h, [lo_m, hi_m])
    t_down = crossing_times(descent.t, descent.h, [hi_m, lo_m])
    rates = w.rates
    wrap_up = piecewise_time(e_cl, [rates[s].mean for s in CLIMB_SEGMENTS], lo_m, hi_m)
    wrap_down = piecewise_time(e_de, [rates[s].mean for s in DESCENT_SEGMENTS], hi_m, lo_m)
    reached = float(climb.h[-1])
    cr_init, cr_max = a["cruise_init"], a["cruise_max"]
    return dict(
        type=code, wrap_type=w.source, **{f"mass_{c}_kg": round(v) for c, v in masses.items()},
        climb_crossover_ft=_ft(h_x_cl), wrap_climb_crossover_ft=_ft(a["climb_crossover"].mean),
        descent_crossover_ft=_ft(h_x_des), wrap_descent_crossover_ft=_ft(a["descent_crossover"].mean),
        max_altitude_ft=_ft(h_max), climb_reached_ft=_ft(reached),
        wrap_cruise_init_ft=_ft(cr_init.mean), wrap_cruise_init_lo_ft=_ft(cr_init.lo),
        wrap_cruise_max_ft=_ft(cr_max.mean), wrap_cruise_max_hi_ft=_ft(cr_max.hi),
        reaches_cruise=bool(reached >= cr_init.mean - 1.0), below_max_cruise=bool(reached <= cr_max.hi + 1.0),
        climb_5k_25k_s=_round(float(t_up[1] - t_up[0]), 0), wrap_climb_5k_25k_s=_round(wrap_up, 0),
        descent_25k_5k_s=_round(float(t_down[1] - t_down[0]), 0), wrap_descent_25k_5k_s=_round(wrap_down, 0),
        descent_top_ft=_ft(descent.h[0]),
    )


def _round(x, nd=1):
    return None if x is None or not np.isfinite(x) else round(float(x), nd)


def _fpm(x):
    return _round(float(units.ms_to_fpm(x)), 0)


def _kt(x):
    return _round(float(units.ms_to_kt(x)), 1)


def _ft(x):
    return _round(float(units.m_to_ft(x)), 0)


def rows_of(reports: list[TypeReport]) -> list[dict]:
    """Every segment row, type by type."""
    return [r for rep in reports for r in rep.rows]


def speed_rows_of(reports: list[TypeReport]) -> list[dict]:
    """Every segment-speed row (:data:`SPEED_SEGMENTS`), type by type."""
    return [r for rep in reports for r in rep.speed_rows]


def summaries_of(reports: list[TypeReport]) -> list[dict]:
    """Every type's summary."""
    return [rep.summary for rep in reports]


def range_table(reports: list[TypeReport]) -> list[dict]:
    """Per segment over all types: the range of the % difference and the count outside WRAP's 95% range
    (at the reference mass and at any mass)."""
    out = []
    for seg in CLIMB_SEGMENTS + DESCENT_SEGMENTS:
        rows = [r for r in rows_of(reports) if r["segment"] == seg]
        diffs = [r["diff_pct"] for r in rows if r["diff_pct"] is not None]
        out.append(dict(segment=seg, types=len(rows), diff_min_pct=min(diffs, default=None),
                        diff_max_pct=max(diffs, default=None),
                        outside=sum(not r["inside"] for r in rows),
                        outside_any_mass=sum(not r["inside_all_masses"] for r in rows)))
    return out


def write_figure(reports: list[TypeReport], title: str, target) -> None:
    """The report's picture (:func:`viz_sim.io.plots.fleet_figure`): one panel per type."""
    from viz_sim.io.plots import fleet_figure

    panels = []
    for rep in reports:
        curves = []
        for case in MASS_CASES:
            for prof in (rep.climbs[case], rep.descents[case]):
                curves.append((units.m_to_ft(prof.h), units.ms_to_fpm(prof.vv), case))
        bands = []
        edges = list(zip(rep.climb_edges[:-1], rep.climb_edges[1:], strict=True))
        edges += list(zip(rep.descent_edges[1:], rep.descent_edges[:-1], strict=True))
        for (a, b), row in zip(edges, rep.rows, strict=True):
            bands.append((float(units.m_to_ft(a)), float(units.m_to_ft(b)), row["wrap_lo_fpm"], row["wrap_hi_fpm"],
                          row["wrap_mean_fpm"], row["viz_fpm"]))
        src = "" if rep.wrap.source == rep.code else f" (WRAP {rep.wrap.source})"
        panels.append(dict(title=f"{rep.code}{src}, {rep.masses_kg['ref'] / 1000:.1f} t", curves=curves,
                           bands=bands))
    fleet_figure(panels, title, target)


__all__ = ["write_figure", "MASS_CASES", "SPEED_SEGMENTS", "TypeReport", "fleet_report", "range_table", "rows_of",
           "select_types", "speed_rows_of", "summaries_of"]
