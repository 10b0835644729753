"""A flight's written speeds and altitudes against its type's BADA envelope (VMO, MMO, maximum
operating altitude): what the fleet mixes refuse, and what a plain run warns about.

What the simulator does with a speed above the envelope: the target CAS of every phase is capped
at V_MO (:func:`viz_sim.sim.guidance.speed_target_s`), so a flight written faster than its V_MO
starts at that IAS and slows to V_MO at BADA's longitudinal acceleration limit, and a commanded
IAS above it is flown at V_MO. A Mach above M_MO is flown as commanded (only the CAS is capped).
"""

from __future__ import annotations

from viz_sim import units

#: a written value this far above a limit is past it (not a rounding of the limit itself)
OVER = 1.0 + 1e-9


def written_speeds(f) -> list[tuple[str, float]]:
    """``[(field, IAS m/s)]``: the flight's initial IAS, route speed constraints and IAS commands."""
    speeds = [("ias_kt", f.ias_ms)] + [(f"route[{j}].ias_kt", w.ias_ms) for j, w in enumerate(f.route)] + \
        [(f"commands[{j}].ias_kt", c.ias_ms) for j, c in enumerate(f.commands)]
    return [(k, v) for k, v in speeds if v is not None]


def written_altitudes(f) -> list[tuple[str, float]]:
    """``[(field, altitude m)]``: the flight's initial and cleared altitudes, route constraints and
    altitude commands."""
    alts = [("position.alt_ft", f.alt_m), ("cleared_alt_ft", f.cleared_alt_m)] + \
        [(f"route[{j}].alt_ft", w.alt_m) for j, w in enumerate(f.route)] + \
        [(f"commands[{j}].alt_ft", c.alt_m) for j, c in enumerate(f.commands)]
    return [(k, v) for k, v in alts if v is not None]


def envelope_warnings(scn, bada) -> list[str]:
    """One warning per flight with a written speed beyond its type's envelope (the first such
    field), saying what the simulator flies instead."""
    out = []
    for i, f in enumerate(scn.flights):
        model = bada.resolve(f.type)
        vmo_kt = model.vmo_ms / units.KT
        where = f"{scn.file}:{f.line}: flights[{i}]" if f.line else f"{scn.file}: flights[{i}]"
        fast = [(k, v) for k, v in written_speeds(f) if v > model.vmo_ms * OVER]
        mach = [(f"commands[{j}].mach", c.mach) for j, c in enumerate(f.commands)
                if c.mach is not None and c.mach > model.mmo * OVER]
        if fast:
            k, v = fast[0]
            more = f" (and {len(fast) - 1} more)" if len(fast) > 1 else ""
            out.append(f"warning: {where}.{k}: {f.callsign} ({f.type}) at {v / units.KT:.0f} kt IAS is above its "
                       f"V_MO of {vmo_kt:.0f} kt{more}: flown at V_MO")
        elif mach:
            k, v = mach[0]
            out.append(f"warning: {where}.{k}: {f.callsign} ({f.type}) at Mach {v:.3f} is above its M_MO of "
                       f"{model.mmo:.3f}: flown as commanded (only the CAS is capped, at V_MO)")
    return out


__all__ = ["OVER", "envelope_warnings", "written_altitudes", "written_speeds"]
