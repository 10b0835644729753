"""One aircraft's climb or descent integrated at fixed dt, as the paper's Figures 3-5 show it.

The vertical state advances by the paper's Eq. 12, ``dh = Vv dt + a_v dt^2 / 2``, with Vv and a_v
from the BADA model (:mod:`viz_sim.performance.vertical`) at the current altitude. The speed is a
constant IAS (the paper flies 200 kt) or the APF schedule (CAS below the crossover, Mach above).
Mass is held constant (the paper does not burn fuel).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import units
from ..errors import VizSimError
from ..tas_model import check_model
from .coefficients import CONFIG_INDEX, GlobalValues, gather
from .configuration import CLIMB, DESCENT, max_altitude
from .model import AircraftModel
from .schedule import scheduled_speed
from .vertical import vertical

CONFIG_NAMES = tuple(CONFIG_INDEX)
MAX_STEPS = 6 * 3600  # a profile longer than six hours means the aircraft cannot climb/descend


@dataclass(frozen=True)
class Profile:
    """Time series of one integrated profile, SI units; ``config`` holds CONFIGS names."""

    t: np.ndarray
    h: np.ndarray
    vv: np.ndarray
    av: np.ndarray
    cas: np.ndarray
    tas: np.ndarray
    mach: np.ndarray
    thrust: np.ndarray
    drag: np.ndarray
    config: np.ndarray
    ceiling: float


def fly_profile(
    model: AircraftModel,
    glob: GlobalValues,
    phase: str,
    ias: float | None = None,
    dt_isa: float = 0.0,
    mass: float | None = None,
    tas_model: str = "bada",
    dt: float = 1.0,
    v_min_fpm: float = 0.0,
) -> Profile:
    """Integrate a climb from 0 to the ceiling, or a descent from the ceiling to 0 (pressure altitude).

    ``ias`` (m/s) holds a constant IAS (= CAS); None follows the APF schedule. The climb ends at the
    ceiling (BADA 3.5-4 maximum altitude for the mass and dT_ISA) or where Vv falls to ``v_min_fpm``.
    """
    check_model(tas_model)
    if phase not in ("climb", "descent"):
        raise VizSimError(f"expected 'climb' or 'descent', got {phase!r}", field="phase")
    coef = gather([model], glob)
    m = np.array([model.mass_ref_kg if mass is None else float(mass)])
    if not (model.mass_min_kg <= m[0] <= model.mass_max_kg):
        raise VizSimError(
            f"expected a mass between {model.mass_min_kg:.0f} and {model.mass_max_kg:.0f} kg for "
            f"{model.code}, got {m[0]:.0f}",
            field="mass",
        )
    ceiling = float(max_altitude(coef, m, dt_isa)[0])
    ph = np.array([CLIMB if phase == "climb" else DESCENT])
    h = 0.0 if phase == "climb" else ceiling
    rows = []
    for i in range(MAX_STEPS):
        if ias is None:
            speed, held = scheduled_speed(coef, glob, ph, np.array([h]), m)
        else:
            speed, held = np.array([ias]), np.array([False])
        v = vertical(coef, glob, ph, np.array([h]), speed, held, m, dt_isa, tas_model)
        vv, av = float(v.vv[0]), float(v.av[0])
        rows.append((i * dt, h, vv, av, v.cas[0], v.tas[0], v.mach[0], v.thrust[0], v.drag[0],
                     int(v.config[0])))
        if phase == "climb":
            if h >= ceiling or vv <= v_min_fpm * units.FPM:
                break
            h = min(h + vv * dt + 0.5 * av * dt * dt, ceiling)
        else:
            if h <= 0.0:
                break
            if vv >= 0.0:
                raise VizSimError(
                    f"{model.code} cannot descend at {h:.0f} m (Vv = {vv:.2f} m/s)", field="phase"
                )
            h = max(h + vv * dt + 0.5 * av * dt * dt, 0.0)
    else:
        raise VizSimError(f"{model.code}: no {phase} end within {MAX_STEPS} steps", field="phase")
    cols = list(zip(*rows, strict=True))
    arr = [np.asarray(c, dtype=float) for c in cols[:9]]
    config = np.asarray([CONFIG_NAMES[c] for c in cols[9]])
    return Profile(*arr, config=config, ceiling=ceiling)
