"""WRAP's real-flight statistics of one aircraft type, read from OpenAP (``pip install 'viz-sim[fleet]'``).

WRAP (Sun, Ellerbroek and Hoekstra, Transportation Research Part C 98, 2019) fits a distribution to
each kinematic parameter of ADS-B flights (OpenSky data; ``openap/data/wrap/``, GPL-3.0). The mean
and the central 95% range of a parameter come from its fitted scipy.stats distribution (the file's
own min/max are 5th/95th percentiles). Values are returned in SI units (WRAP stores km and m/s).
"""

from __future__ import annotations

from dataclasses import dataclass

from viz_sim.errors import VizSimError
from viz_sim.performance.segments import CLIMB_SEGMENTS, DESCENT_SEGMENTS, climb_edges, descent_edges

#: WRAP variable of each segment's mean vertical rate (m/s)
RATE_VARIABLES = dict(zip(CLIMB_SEGMENTS + DESCENT_SEGMENTS, (
    "ic_vs_avg", "cl_vs_avg_pre_cas", "cl_vs_avg_cas_const", "cl_vs_avg_mach_const",
    "de_vs_avg_mach_const", "de_vs_avg_cas_const", "de_vs_avg_after_cas", "fa_vs_avg"), strict=True))
#: WRAP altitude variables (km) the report and the fleet calibration use
ALTITUDE_VARIABLES = {
    "climb_cas_start": "cl_h_cas_const", "climb_crossover": "cl_h_mach_const",
    "cruise_init": "cr_h_init", "cruise_mean": "cr_h_mean", "cruise_max": "cr_h_max",
    "descent_crossover": "de_h_mach_const", "descent_cas_end": "de_h_cas_const",
}
#: WRAP speed variables (m/s or Mach)
SPEED_VARIABLES = {
    "climb_cas": "cl_v_cas_const", "climb_mach": "cl_v_mach_const", "cruise_cas": "cr_v_cas_mean",
    "cruise_mach": "cr_v_mach_mean", "descent_mach": "de_v_mach_const", "descent_cas": "de_v_cas_const",
    "final_approach": "fa_va_avg",  # the final approach's mean airspeed (below 1,000 ft, ~ its CAS)
}
INSTALL_HINT = "pip install 'viz-sim[fleet]'"


@dataclass(frozen=True)
class Stat:
    """One WRAP parameter: ``default`` (the file's most likely value), the fitted distribution's
    ``mean`` and its 2.5% and 97.5% quantiles ``lo``/``hi``, all SI."""

    default: float
    mean: float
    lo: float
    hi: float


@dataclass(frozen=True)
class WrapType:
    """WRAP's statistics of one type: ``code`` the requested type, ``source`` the WRAP file used
    (the type itself or OpenAP's synonym); ``rates`` per segment (m/s), ``altitudes`` (m), ``speeds``."""

    code: str
    source: str
    rates: dict[str, Stat]
    altitudes: dict[str, Stat]
    speeds: dict[str, Stat]

    def segment_edges(self):
        """The climb and descent segment edges (m), from WRAP's mean altitudes: ``(climb, descent)``
        (:func:`viz_sim.performance.segments.climb_edges`, :func:`~viz_sim.performance.segments.descent_edges`)."""
        a = self.altitudes
        return (climb_edges(a["climb_cas_start"].mean, a["climb_crossover"].mean, a["cruise_init"].mean),
                descent_edges(a["cruise_mean"].mean, a["descent_crossover"].mean, a["descent_cas_end"].mean))


def _openap():
    try:
        import openap
    except ImportError as exc:
        raise VizSimError(f"WRAP statistics need OpenAP: {INSTALL_HINT}", field="openap") from exc
    return openap


def stat(wrap, var: str, scale: float = 1.0) -> Stat:
    """One variable of an ``openap.WRAP`` object as a :class:`Stat`, times ``scale`` (e.g. km -> m)."""
    import scipy.stats as sps

    v = wrap._get_var(var)
    dist = getattr(sps, v["statmodel"])(*v["statmodel_params"])
    lo, hi = dist.ppf([0.025, 0.975])
    return Stat(float(v["default"]) * scale, float(dist.mean()) * scale, float(lo) * scale, float(hi) * scale)


def wrap_type(code: str) -> WrapType | None:
    """WRAP's statistics of ICAO type ``code`` (OpenAP's synonyms allowed), or None when WRAP has none."""
    openap = _openap()
    try:
        wrap = openap.WRAP(ac=code, use_synonym=True)
    except ValueError:
        return None
    return WrapType(
        code=code.upper(), source=wrap.ac.upper(),
        rates={seg: stat(wrap, var) for seg, var in RATE_VARIABLES.items()},
        altitudes={k: stat(wrap, var, 1000.0) for k, var in ALTITUDE_VARIABLES.items()},
        speeds={k: stat(wrap, var) for k, var in SPEED_VARIABLES.items()},
    )


def has_openap() -> bool:
    """True when OpenAP is importable."""
    try:
        _openap()
    except VizSimError:
        return False
    return True
