"""BlueSky's argument units read as its ``tools/misc.py`` reads them (``txt2alt``, ``txt2spd``,
``txt2hdg``, ``txt2lat``/``txt2lon``, ``position.islat``), into viz-sim's edge units (ft, kt CAS or a
Mach number, degrees), each checked against viz-sim's range for that quantity (the scenario
loader's), so that a value out of range is an error naming the ``.scn`` line rather than the YAML
written from it."""

from __future__ import annotations

import math

from viz_sim.errors import VizSimError
from viz_sim.scenario.loader import ALT_FT, DT_S_MAX, IAS_KT, MACH_RANGE, SEPARATION_LIMITS, VV_FPM, WIND_KT
from viz_sim.scenario.scn_file import ScnLine


def err(src: ScnLine, cmd: str, what: str) -> VizSimError:
    """The one-line error of a command: its file, line and command name."""
    return VizSimError(what, file=src.file, line=src.line, field=cmd)


def read_alt_ft(txt: str, src: ScnLine, cmd: str) -> float:
    """``FL250`` -> 25000; else a number of feet."""
    t = txt.upper()
    try:
        return 100.0 * int(t[2:]) if t[:2] == "FL" and len(t) >= 4 else float(t)
    except ValueError:
        raise err(src, cmd, f"expected an altitude (FLnnn or ft), got {txt!r}") from None


def read_speed(txt: str, src: ScnLine, cmd: str) -> tuple[str, float]:
    """``("mach", M)`` for 0.1 < x < 1 or a text with an ``M`` (``M.8``, ``M80``), else ``("cas", kt)``."""
    t = txt.upper()
    try:
        v = float(t.replace("M0.", ".").replace("M", ".").replace("..", "."))
    except ValueError:
        raise err(src, cmd, f"expected a speed (kt CAS, or a Mach number), got {txt!r}") from None
    if not math.isfinite(v) or v < 0:
        raise err(src, cmd, f"expected a speed (kt CAS, or a Mach number), got {txt!r}")
    return ("mach", v) if (0.1 < v < 1.0 or "M" in t) else ("cas", v)


def read_heading(txt: str, src: ScnLine, cmd: str) -> tuple[float, bool]:
    """``(degrees, magnetic)``: a number, true unless written with ``M`` (``090M``, ``M090``); ``T`` allowed."""
    t = txt.upper()
    mag = "M" in t
    try:
        v = float(t.replace("T", "").replace("M", ""))
    except ValueError:
        raise err(src, cmd, f"expected a heading in degrees (true, or magnetic with M), got {txt!r}") from None
    if not math.isfinite(v):
        raise err(src, cmd, f"expected a heading in degrees, got {txt!r}")
    return v % 360.0, mag


#: viz-sim's ranges (the scenario loader's), what each quantity is called in an error, and whether
#: the lower bound itself is out
RANGES = {"alt_ft": (*ALT_FT, "an altitude", False), "ias_kt": (*IAS_KT, "an airborne CAS in kt", False),
          "mach": (*MACH_RANGE, "a Mach number", False), "vv_fpm": (*VV_FPM, "a vertical speed in ft/min", False),
          "wind_kt": (*WIND_KT, "a wind speed in kt", False), "dt_s": (0.0, DT_S_MAX, "a time step in s", True),
          **{k: (0.0, hi, what, k != "lookahead_s") for k, (what, hi) in SEPARATION_LIMITS.items()}}


def in_range(key: str, v: float, src: ScnLine, cmd: str, what: str | None = None) -> float:
    """``v`` if it is in viz-sim's range for ``key`` (:data:`RANGES`), else the command's error."""
    lo, hi, name, lo_open = RANGES[key]
    if not (lo < v if lo_open else lo <= v) or not v <= hi:
        raise err(src, cmd, f"expected {what or name} of {'more than ' if lo_open else ''}{lo:g} .. {hi:g} "
                            f"(viz-sim's range), got {v:g}")
    return v


def read_time_s(txt: str, src: ScnLine, cmd: str, what: str) -> float:
    """A time as BlueSky's ``txt2tim`` reads one: ``SS.hh``, ``MM:SS.hh`` or ``HH:MM:SS.hh``."""
    parts = txt.strip().split(":")
    what = f"{what} (SS, MM:SS or HH:MM:SS)"
    if len(parts) > 3 or not all(p.isdigit() for p in parts[:-1] if p):
        raise err(src, cmd, f"expected {what}, got {txt!r}")
    return read_number(parts[-1], src, cmd, what) + sum(60.0 ** k * int(p)
                                                         for k, p in enumerate(reversed(parts[:-1]), start=1) if p)


def read_number(txt: str, src: ScnLine, cmd: str, what: str) -> float:
    try:
        v = float(txt)
    except ValueError:
        raise err(src, cmd, f"expected {what}, got {txt!r}") from None
    if not math.isfinite(v):
        raise err(src, cmd, f"expected {what}, got {txt!r}")
    return v


def read_angle(txt: str, src: ScnLine, cmd: str, lat: bool) -> float:
    """A latitude or longitude: decimal, or ``N52'14'13.5`` degree'minute'second with N/S/E/W."""
    what = "a latitude" if lat else "a longitude"
    try:
        v = float(txt)
    except ValueError:
        v = _dms(txt.upper(), lat)
    if v is None or not math.isfinite(v) or abs(v) > (90.0 if lat else 360.0):
        raise err(src, cmd, f"expected {what} (degrees, or N52'14'13.5 style), got {txt!r}")
    return ((v + 180.0) % 360.0) - 180.0 if not lat and abs(v) > 180.0 else v


def _dms(t: str, lat: bool) -> float | None:
    """``N52'14'13.5``, ``W002'30'``, ``S12``: degrees, minutes, seconds; None if not that."""
    neg = ("S" in t) if lat else ("W" in t)
    body = t.replace("N", "").replace("S", "").replace("E", "").replace("W", "")
    neg = neg or body.startswith("-")
    body = body.lstrip("+-").replace('"', "'").replace("\u00b0", "'")
    try:
        parts = [float(p) for p in body.split("'") if p != ""]
    except ValueError:
        return None
    if not parts or len(parts) > 3:
        return None
    return sum(p / 60.0 ** k for k, p in enumerate(parts)) * (-1.0 if neg else 1.0)


def is_lat(txt: str) -> bool:
    """Whether a word is a latitude (so a position takes two words), as BlueSky's ``islat``: a
    number once signs, quotes, points and one leading N or S are taken out (``N52'14'13.5``,
    ``52'12'51``, ``-12.5``)."""
    t = txt.upper().strip().strip("-").strip("+").strip(",").replace('"', "").replace("'", "").replace(".", "")
    t = t.replace("\u00b0", "")
    if len(t) > 1 and t[0] in ("N", "S"):
        t = t[1:]
    try:
        float(t)
    except ValueError:
        return False
    return True
