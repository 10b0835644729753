"""The integer codes shared by the performance model and the simulation: flight phases, BADA 3
aerodynamic configurations and engine types. IntEnums for Python code; the plain int aliases are
what compiled code compares against (and what the state's int8 columns hold)."""

from __future__ import annotations

from enum import IntEnum


class Phase(IntEnum):
    """Flight phase (the paper: climbing, cruising, descending, approaching, landed)."""

    CLIMB = 0
    CRUISE = 1
    DESCENT = 2
    APPROACH = 3
    LANDED = 4


class Config(IntEnum):
    """BADA 3 aerodynamic configuration, in the order of the OPF's configuration block."""

    CR = 0
    IC = 1
    TO = 2
    AP = 3
    LD = 4


class Engine(IntEnum):
    JET = 0
    TURBOPROP = 1
    PISTON = 2


CLIMB, CRUISE, DESCENT, APPROACH, LANDED = (int(p) for p in Phase)
CR, IC, TO, AP, LD = (int(c) for c in Config)
JET, TURBOPROP, PISTON = (int(e) for e in Engine)
PHASE_NAMES = tuple(p.name.lower() for p in Phase)
CONFIGS = tuple(c.name for c in Config)
ENGINE_CODES = {"Jet": JET, "Turboprop": TURBOPROP, "Piston": PISTON}
