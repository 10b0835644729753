"""Fleet mixes: ``NAME=TYPE:FRACTION,...`` (the ``--mix`` of ``compare`` and ``montecarlo``) and the
scenario's ``fleet`` re-drawn under one.

The generator (:func:`~viz_sim.scenario.fleet.expand_fleet`) draws the type permutation first and
everything else (spawn times, positions, altitudes, headings) after it from the same stream, so a
scenario re-drawn under several mixes flies the same traffic sample: only the types, and what
follows from them (scheduled speeds, masses, performance), differ. Written flights are kept; a
scenario of written flights only has their types reassigned by the same allocation instead
(:func:`retyped_flights`).
"""

from __future__ import annotations

import dataclasses
import math
import re

import numpy as np

from viz_sim import units
from viz_sim.errors import VizSimError
from viz_sim.scenario.envelope import OVER, written_altitudes, written_speeds
from viz_sim.scenario.fleet import draw_types, expand_fleet, mass_of_fraction, schedule_ias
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
    """The scenario flown under ``mix`` (``((TYPE, fraction), ...)``); every type must be known to
    ``bada``.

    With a ``fleet`` block, the fleet is re-drawn under the mix (same count, seed, window and
    geometry: the same traffic sample with other types) and the written flights are kept. With
    written flights only, their types are reassigned (:func:`retyped_flights`).
    """
    for code, _ in mix:
        try:
            bada.resolve(code)
        except VizSimError as exc:
            raise VizSimError(f"in the mix {mix_label(mix)}: {exc.message}", field="--mix") from None
    if scn.fleet is None:
        return dataclasses.replace(scn, flights=retyped_flights(scn, bada, mix))
    spec = dataclasses.replace(scn.fleet, mix=tuple(mix))
    written = tuple(f for f in scn.flights if not f.generated)
    generated = expand_fleet(spec, fixes=scn.fixes, runways=scn.runways, bada=bada, dt_isa_k=scn.dt_isa_k)
    return dataclasses.replace(scn, flights=written + generated, fleet=spec)


def retyped_flights(scn, bada, mix: Mix) -> tuple:
    """The scenario's written flights with their types drawn from ``mix`` as the fleet generator
    draws them (the exact largest-remainder allocation, shuffled by ``PCG64(seed)``'s first
    permutation, in file order). Everything else of each flight is kept, except what depends on
    its type: the mass keeps its place in the type's range (``mass_fraction``, a written
    ``mass_kg`` as its fraction of the old type's range; the reference mass stays the reference
    mass), and an ``ias_kt: schedule`` is the new type's schedule. A written IAS above the new
    type's VMO, or an altitude above its maximum operating altitude, is a VizSimError naming the
    flight and the field."""
    flights = scn.flights
    codes = [c for c, _ in mix]
    pick = draw_types([f for _, f in mix], len(flights), np.random.Generator(np.random.PCG64(scn.seed)))
    new_models = [bada.resolve(c) for c in codes]
    out = []
    for i, (f, k) in enumerate(zip(flights, pick, strict=True)):
        old, new = bada.resolve(f.type), new_models[k]
        frac = f.mass_fraction
        if frac is None and f.mass_kg is not None and f.mass_kg != old.mass_ref_kg:
            frac = (f.mass_kg - old.mass_min_kg) / (old.mass_max_kg - old.mass_min_kg)
        mass = new.mass_ref_kg if frac is None else mass_of_fraction(new.mass_min_kg, new.mass_max_kg, frac)
        ias = float(schedule_ias(bada, [new], [f.phase], [f.alt_m], [mass], scn.dt_isa_k)[0]) \
            if f.ias_schedule else f.ias_ms
        g = dataclasses.replace(f, type=codes[k], bada_code=new.code, mass_kg=float(mass), mass_fraction=frac,
                                ias_ms=ias)
        _check_envelope(scn, g, i, new, mix)
        out.append(g)
    return tuple(out)


def _check_envelope(scn, f, i, model, mix) -> None:
    """A written speed or altitude the new type cannot fly: one line naming the flight and field."""
    def bad(field, what, limit):
        return VizSimError(f"under the mix {mix_label(mix)}, {f.callsign} is a {f.type} (BADA {model.code}), "
                           f"whose {limit}; expected {what} within it (give the flight another speed or "
                           f"altitude, or leave that type out of the mix)", file=scn.file, line=f.line,
                           field=f"flights[{i}].{field}")

    vmo_kt, hmo_ft = model.vmo_ms / units.KT, model.hmo_m / units.FT
    for field, v in written_speeds(f):
        if v > model.vmo_ms * OVER:
            raise bad(field, f"an IAS of {v / units.KT:.0f} kt", f"VMO is {vmo_kt:.0f} kt")
    for field, v in written_altitudes(f):
        if v > model.hmo_m * OVER:
            raise bad(field, f"an altitude of {v / units.FT:.0f} ft", f"maximum operating altitude is "
                      f"{hmo_ft:.0f} ft")


__all__ = ["Mix", "mix_label", "named_mixes", "parse_mix", "retyped_flights", "scenario_with_mix"]
