"""Fleet mixes: ``NAME=TYPE:FRACTION,...`` (the ``--mix`` of ``compare`` and ``montecarlo``) and the
scenario's ``fleet`` re-drawn under one.

The generator (:func:`~viz_sim.scenario.fleet.expand_fleet`) draws the type permutation first and
everything else (spawn times, positions, altitudes, headings) after it from the same stream, so a
scenario re-drawn under several mixes flies the same traffic sample: only the types, and what
follows from them (scheduled speeds, masses, performance), differ. Written flights are kept.
"""

from __future__ import annotations

import dataclasses
import math
import re

from viz_sim.errors import VizSimError
from viz_sim.scenario.fleet import expand_fleet
from viz_sim.scenario.schema import MIX_SUM_TOL

_NAME = re.compile(r"[^\s=,:]+")
_EXAMPLE = "e.g. jets=A320:0.6,B738:0.4"

Mix = tuple[tuple[str, float], ...]


def parse_mix(text: str) -> tuple[str, Mix]:
    """``NAME=TYPE:FRACTION,TYPE:FRACTION,...`` -> ``(name, ((TYPE, fraction), ...))``.

    Types are upper-cased; each fraction is > 0 and <= 1, a type appears once, and the fractions
    sum to 1 within :data:`~viz_sim.scenario.schema.MIX_SUM_TOL` (as a ``fleet`` block's ``mix``).
    Anything else raises a one-line VizSimError (``--mix``).
    """
    def bad(why: str) -> VizSimError:
        return VizSimError(f"expected NAME=TYPE:FRACTION,TYPE:FRACTION,... ({_EXAMPLE}); {why}", field="--mix")

    name, sep, body = str(text).partition("=")
    name = name.strip()
    if not sep or not _NAME.fullmatch(name):
        raise bad(f"got {text!r}: no NAME= before the mix" if not sep else
                  f"got the name {name!r} (a name is one word without '=', ',' or ':')")
    if not body.strip():
        raise bad(f"mix {name!r} lists no TYPE:FRACTION")
    mix: list[tuple[str, float]] = []
    for item in body.split(","):
        code, colon, frac_text = item.strip().partition(":")
        code = code.strip().upper()
        if not colon or not code or any(c.isspace() for c in code):
            raise bad(f"mix {name!r}: got {item.strip()!r}, not TYPE:FRACTION")
        try:
            frac = float(frac_text)
        except ValueError:
            raise bad(f"mix {name!r}: the fraction of {code} is {frac_text.strip()!r}, not a number") from None
        if not (math.isfinite(frac) and 0.0 < frac <= 1.0):
            raise bad(f"mix {name!r}: the fraction of {code} is {frac_text.strip()}, not in (0, 1]")
        if code in (c for c, _ in mix):
            raise bad(f"mix {name!r}: type {code} listed twice")
        mix.append((code, frac))
    total = math.fsum(f for _, f in mix)
    if abs(total - 1.0) > MIX_SUM_TOL:
        raise bad(f"mix {name!r}: the fractions sum to {total:.6g}, not to 1 (within {MIX_SUM_TOL:g})")
    return name, tuple(mix)


def mix_label(mix: Mix) -> str:
    """``((A320, 0.6), (B738, 0.4))`` -> ``"A320:0.6 B738:0.4"``."""
    return " ".join(f"{code}:{frac:g}" for code, frac in mix)


def named_mixes(mixes) -> list[tuple[str, Mix]]:
    """Parse ``NAME=...`` strings (or take ``(name, mix)`` pairs); at least one, names unique."""
    out = [parse_mix(m if isinstance(m, str) else f"{m[0]}=" + ",".join(f"{c}:{f!r}" for c, f in m[1]))
           for m in mixes]
    if not out:
        raise VizSimError(f"expected at least one --mix NAME=TYPE:FRACTION,... ({_EXAMPLE})", field="--mix")
    seen: set[str] = set()
    for name, _ in out:
        if name in seen:
            raise VizSimError(f"mix name {name!r} given twice; each --mix needs its own name", field="--mix")
        seen.add(name)
    return out


def scenario_with_mix(scn, bada, mix: Mix):
    """The scenario with its ``fleet`` re-drawn under ``mix`` (``((TYPE, fraction), ...)``).

    Same count, seed, window and geometry, so the same traffic sample with other types. The
    written flights are kept; every type must be known to ``bada``.
    """
    if scn.fleet is None:
        raise VizSimError("expected a fleet block (a random fleet to re-draw under each mix); this "
                          "scenario has written flights only", file=scn.file, field="fleet")
    for code, _ in mix:
        try:
            bada.resolve(code)
        except VizSimError as exc:
            raise VizSimError(f"in the mix {mix_label(mix)}: {exc.message}", field="--mix") from None
    spec = dataclasses.replace(scn.fleet, mix=tuple(mix))
    written = tuple(f for f in scn.flights if not f.generated)
    generated = expand_fleet(spec, fixes=scn.fixes, runways=scn.runways, bada=bada, dt_isa_k=scn.dt_isa_k)
    return dataclasses.replace(scn, flights=written + generated, fleet=spec)


__all__ = ["Mix", "mix_label", "named_mixes", "parse_mix", "scenario_with_mix"]
