"""BADA 3 fuel flow (user manual section 3.9): compiled functions of one aircraft (``co``: a
coefficient table, ``i``: its row) and their array forms. Flows in kg/s; thrust in N, TAS in m/s,
pressure altitude in m. The coefficients keep BADA's units (see :class:`Coefficients`).
"""

from __future__ import annotations

from viz_sim import units
from viz_sim.performance.codes import AP, CLIMB, CRUISE, LD, PISTON, TURBOPROP
from viz_sim.physics.jit import jit, per_aircraft

KG_MIN = 1.0 / 60.0  # kg/s per kg/min
#: kg of CO2 per kg of jet fuel burnt (ICAO Carbon Emissions Calculator Methodology, v13: 3.16)
CO2_PER_KG_FUEL = 3.16


def co2_kg(fuel_kg):
    """CO2 emitted by burning ``fuel_kg`` of jet fuel (kg; numbers or arrays)."""
    return CO2_PER_KG_FUEL * fuel_kg


@jit(inline="always")
def nominal_flow_s(co, i, tas, thrust):
    """Nominal fuel flow (BADA 3.9-1..3.9-3), kg/s: jets ``eta T`` with the thrust-specific
    consumption ``eta = Cf1 (1 + V_kt/Cf2)`` kg/(min kN); turboprops ``eta = Cf1 (1 - V_kt/Cf2)
    (V_kt/1000)``; pistons ``Cf1`` kg/min whatever the thrust."""
    v_kt = tas / units.KT
    engine = co[i].engine
    if engine == PISTON:
        return co[i].cf1 * KG_MIN
    if engine == TURBOPROP:
        eta = co[i].cf1 * (1.0 - v_kt / co[i].cf2) * (v_kt / 1000.0)
    else:
        eta = co[i].cf1 * (1.0 + v_kt / co[i].cf2)
    return eta * (max(thrust, 0.0) / 1000.0) * KG_MIN


@jit(inline="always")
def minimum_flow_s(co, i, h):
    """Minimum (idle descent) fuel flow (BADA 3.9-4, 3.9-5), kg/s: ``Cf3 (1 - Hp/Cf4)`` for jets and
    turboprops (never below 0), ``Cf3`` for pistons."""
    if co[i].engine == PISTON:
        return co[i].cf3 * KG_MIN
    return max(co[i].cf3 * (1.0 - h / co[i].cf4), 0.0) * KG_MIN


@jit(inline="always")
def fuel_flow_s(co, i, phase, config, h, tas, thrust):
    """Fuel flow of the phase (BADA 3.9-6..3.9-8), kg/s, at the thrust the aircraft flies.

    Climb: the nominal flow (at least the minimum). Cruise (thrust = drag): the nominal flow times
    Cfcr (a piston's Cf1 Cfcr). Descent and approach: the minimum (idle) flow in the clean
    configuration; in the approach and landing configurations the larger of nominal and minimum (a
    model without approach and landing data flies those clean, BADA 3.6, and burns as clean)."""
    if phase == CLIMB:
        return max(nominal_flow_s(co, i, tas, thrust), minimum_flow_s(co, i, h))
    if phase == CRUISE:
        return nominal_flow_s(co, i, tas, thrust) * co[i].cfcr
    if (config == AP or config == LD) and co[i].non_clean > 0.0:
        return max(nominal_flow_s(co, i, tas, thrust), minimum_flow_s(co, i, h))
    return minimum_flow_s(co, i, h)


# array forms: f(coef, *arrays), one element per row of coef
fuel_flow = per_aircraft(fuel_flow_s)

__all__ = ["CO2_PER_KG_FUEL", "co2_kg", "fuel_flow", "fuel_flow_s", "minimum_flow_s", "nominal_flow_s"]
