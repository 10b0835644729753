"""One aircraft's climb or descent integrated at fixed dt, as the paper's Figures 3-5 show it.

The vertical state advances by the paper's Eq. 12, ``dh = Vv dt + a_v dt^2 / 2``, with Vv and a_v
from the BADA model (:mod:`viz_sim.performance.vertical`) at the current altitude. The speed is a
constant IAS (the paper flies 200 kt) or the APF schedule (CAS below the crossover, Mach above).
On the schedule the CAS follows its target as the simulator's step moves it: where the schedule
steps (BADA's low-altitude increments, 250 kt to V_cl2 at FL100) the speed change takes its share
of the excess power (:func:`viz_sim.performance.energy_share.speed_change_s`) and Vv drops meanwhile.
Mass is held constant, as in BADA's performance tables (PTF); the step burns fuel.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from viz_sim import units
from viz_sim.errors import VizSimError
from viz_sim.performance.codes import CLIMB, DESCENT
from viz_sim.performance.coefficients import CONFIG_INDEX, GlobalValues, gather
from viz_sim.performance.configuration import max_altitude
from viz_sim.performance.energy_share import speed_change
from viz_sim.performance.fuel import fuel_flow
from viz_sim.performance.model import AircraftModel
from viz_sim.performance.schedule import scheduled_cas
from viz_sim.performance.vertical import vertical
from viz_sim.physics.atmosphere import geometric_factor
from viz_sim.physics.tas_model import check_model, tas_per_cas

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
    mass: float = float("nan")  # kg, constant along the profile
    fuel_flow: np.ndarray | None = None  # kg/s, BADA 3.9 at the thrust flown

    @property
    def fuel_burnt(self) -> np.ndarray:
        """Fuel burnt since the start, kg (the flow integrated by the trapezoid rule)."""
        ff = self.fuel_flow
        return np.concatenate([[0.0], np.cumsum(0.5 * (ff[1:] + ff[:-1]) * np.diff(self.t))])


def fly_profile(
    model: AircraftModel,
    glob: GlobalValues,
    phase: str,
    ias: float | None = None,
    dt_isa: float = 0.0,
    mass: float | None = None,
    tas_model: str = "bada",
    dt: float = 1.0,
    v_min_fpm: float = 300.0,
) -> Profile:
    """One aircraft's profile: :func:`fly_profiles` with a single model."""
    return fly_profiles([model], glob, phase, ias, dt_isa, [mass], tas_model, dt, v_min_fpm)[0]


def fly_profiles(
    models: list[AircraftModel],
    glob: GlobalValues,
    phase: str,
    ias: float | None = None,
    dt_isa: float = 0.0,
    masses: list[float | None] | None = None,
    tas_model: str = "bada",
    dt: float = 1.0,
    v_min_fpm: float = 300.0,
    h_tops: list[float | None] | None = None,
) -> list[Profile]:
    """Integrate climbs from 0 to the ceiling, or descents from the ceiling to 0, all aircraft at once.

    ``h_tops`` (m, one per model; None: the ceiling) ends a climb or starts a descent lower than
    the ceiling (e.g. at a cruise altitude).
    ``ias`` (m/s) holds a constant IAS (= CAS); None follows the APF schedule. A climb ends at the
    ceiling (BADA 3.5-4 maximum altitude for the mass and dT_ISA) or where Vv has fallen to
    ``v_min_fpm``: thrust-limited, Vv only approaches zero asymptotically, and 300 ft/min is BADA's
    residual rate of climb that defines a jet's maximum altitude. Each step is one
    vectorised call over the aircraft still flying.
    """
    check_model(tas_model)
    if phase not in ("climb", "descent"):
        raise VizSimError(f"expected 'climb' or 'descent', got {phase!r}", field="phase")
    n = len(models)
    masses = [None] * n if masses is None else list(masses)
    m = np.array([mod.mass_ref_kg if x is None else float(x) for mod, x in zip(models, masses, strict=True)])
    for mod, x in zip(models, m, strict=True):
        if not (mod.mass_min_kg <= x <= mod.mass_max_kg):
            raise VizSimError(
                f"expected a mass between {mod.mass_min_kg:.0f} and {mod.mass_max_kg:.0f} kg for "
                f"{mod.code}, got {x:.0f}",
                field="mass",
            )
    coef = gather(list(models), glob)
    ceiling = max_altitude(coef, m, dt_isa)
    if h_tops is not None:
        top = np.array([np.inf if x is None else float(x) for x in h_tops])
        ceiling = np.minimum(ceiling, top)
    ph = np.full(n, CLIMB if phase == "climb" else DESCENT)
    h = np.zeros(n) if phase == "climb" else ceiling.copy()
    flying = np.ones(n, bool)
    out = {k: np.full((MAX_STEPS, n), np.nan) for k in ("h", "vv", "av", "cas", "tas", "mach",
                                                         "thrust", "drag", "config", "fuel_flow")}
    steps = np.zeros(n, dtype=int)
    acc = glob.acc_long_max_ms2
    mach = coef.m_cl if phase == "climb" else coef.m_des  # (the Mach the schedule holds above its crossover)
    cas = None
    for i in range(MAX_STEPS):
        if ias is None:
            # the schedule's CAS (a Mach's CAS above the crossover) is a target: the CAS moves to it
            # as the step moves it, taking its share of the excess power (BADA 3.2, energy share)
            target_held, target = scheduled_cas(coef, glob, ph, h, m, dt_isa)
            cas = target.copy() if cas is None else cas
            dcas = target - cas
            held = target_held & (np.abs(dcas) <= acc * dt)
            speed = np.where(held, mach, cas)
        else:
            speed, held, dcas = np.full(n, float(ias)), np.zeros(n, bool), np.zeros(n)
        v = vertical(coef, glob, ph, h, speed, held, m, dt_isa, tas_model)
        if ias is None:
            a_cas, vv = speed_change(v.vv, v.f_mach, geometric_factor(h, dt_isa), v.tas,
                                     tas_per_cas(np.where(held, v.cas, cas), h, dt_isa, tas_model), dcas, dt,
                                     acc, ~held)
            changing = a_cas != 0.0
            vv_steady = v.vv  # (the end of climb is BADA's residual rate at constant speed)
            v = v._replace(vv=vv, av=np.where(changing, 0.0, v.av))
            cas = np.where(held, v.cas, cas + a_cas * dt)
        else:
            vv_steady = v.vv
        for k, val in (("h", h), ("vv", v.vv), ("av", v.av), ("cas", v.cas), ("tas", v.tas),
                       ("mach", v.mach), ("thrust", v.thrust), ("drag", v.drag),
                       ("fuel_flow", fuel_flow(coef, ph, v.config, h, v.tas, v.thrust)),
                       ("config", v.config)):
            out[k][i, flying] = val[flying]
        steps[flying] = i + 1
        if phase == "climb":
            flying &= (h < ceiling) & (vv_steady > v_min_fpm * units.FPM)
            h_next = np.minimum(h + v.vv * dt + 0.5 * v.av * dt * dt, ceiling)
        else:
            stuck = flying & (h > 0.0) & (v.vv >= 0.0)
            if stuck.any():
                j = int(np.argmax(stuck))
                raise VizSimError(f"{models[j].code} cannot descend at {h[j]:.0f} m "
                                  f"(Vv = {v.vv[j]:.2f} m/s)", field="phase")
            flying &= h > 0.0
            h_next = np.maximum(h + v.vv * dt + 0.5 * v.av * dt * dt, 0.0)
        if not flying.any():
            break
        h = np.where(flying, h_next, h)
    else:
        j = int(np.argmax(flying))
        raise VizSimError(f"{models[j].code}: no {phase} end within {MAX_STEPS} steps", field="phase")
    profiles = []
    for j in range(n):
        k = steps[j]
        col = {key: out[key][:k, j] for key in out}
        profiles.append(Profile(
            t=np.arange(k) * dt, h=col["h"], vv=col["vv"], av=col["av"], cas=col["cas"],
            tas=col["tas"], mach=col["mach"], thrust=col["thrust"], drag=col["drag"],
            mass=float(m[j]), fuel_flow=col["fuel_flow"],
            config=np.asarray(CONFIG_NAMES)[col["config"].astype(int)], ceiling=float(ceiling[j]),
        ))
    return profiles
