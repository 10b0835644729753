"""Scenario files: a YAML description of a mixed fleet, loaded into typed SI objects.

See SCHEMA.md (also :func:`schema_text`) for every field, unit, default and range.
"""

from viz_sim.scenario.fleet import expand_fleet
from viz_sim.scenario.loader import load_scenario, load_scenario_text, load_scenario_with_bada
from viz_sim.scenario.schema import (
    COMMAND_KINDS,
    PHASES,
    Command,
    Fix,
    FleetSpec,
    Flight,
    GeoPoint,
    Region,
    Runway,
    Scenario,
    Separation,
    Waypoint,
    Wind,
    schema_text,
)

__all__ = [
    "COMMAND_KINDS", "PHASES", "Command", "FleetSpec", "Fix", "Flight", "GeoPoint", "Region", "Runway",
    "Scenario", "Separation", "Waypoint", "Wind", "expand_fleet", "load_scenario", "load_scenario_text",
    "load_scenario_with_bada", "schema_text",
]
