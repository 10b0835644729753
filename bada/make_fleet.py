"""Generate the viz_sim open fleet: BADA 3 syntax OPF/APF files from OpenAP data.

Run from the repository root with ``python bada/make_fleet.py`` (needs viz_sim installed with
the optional ``fleet`` extra, i.e. ``openap``; ``pybada`` is used for the self-check if installed).

The physics is viz_sim's own (atmosphere, airspeeds, BADA thrust, drag, maximum altitude, reduced
climb power and the total-energy Vv), so the fleet is fitted in the model it is flown with; this
script adds the OpenAP look-ups, the fits, the calibration and the file writing.

The files written here are *not* EUROCONTROL BADA data.  Every coefficient is derived
from OpenAP's open data (GPL-3.0) with the mapping rules and assumptions documented in
the module constants below and in ``bada/README.md``.  The output is deterministic:
reruns produce byte-identical files (the only date is the fixed ``FLEET_DATE``).
"""

from __future__ import annotations

import functools
import math
import multiprocessing
import os
import tempfile
import warnings
from dataclasses import dataclass, field, replace
from importlib.metadata import version
from pathlib import Path

import numpy as np
import openap
from openap import prop
from scipy.optimize import least_squares

from viz_sim.errors import VizSimError
from viz_sim.io.wrap import SPEED_VARIABLES, stat, wrap_type
from viz_sim.performance.bada3 import parse_gpf
from viz_sim.performance.codes import CLIMB, DESCENT
from viz_sim.performance.coefficients import CR, Coefficients, GlobalValues, gather
from viz_sim.performance.drag import drag as bada_drag
from viz_sim.performance.model import AeroConfig, AircraftModel, SpeedSchedule
from viz_sim.performance.profile import fly_profiles
from viz_sim.performance.schedule import scheduled_speed
from viz_sim.performance.segments import CLIMB_SEGMENTS, DESCENT_SEGMENTS, band_rates
from viz_sim.performance.thrust import max_climb
from viz_sim.performance.vertical import energy_rate, vertical
from viz_sim.physics import atmosphere as atm
from viz_sim.physics.airspeed import cas_to_tas, crossover_altitude, mach_to_tas
from viz_sim.units import FPM, FT, KT

warnings.simplefilter("ignore")  # after import: OpenAP warns on every synonym look-up

OUT_DIR = Path(__file__).resolve().parent
OPENAP_VERSION = version("openap")
FLEET_DATE = "Dec 13 2026"  # fixed data date (no run timestamps -> byte-identical reruns)

# ----------------------------------------------------------------------------------
# Type list: every OpenAP aircraft with its own aircraft file that resolves to a
# drag polar, an engine, a fuel model and a WRAP kinematic model (directly or via
# OpenAP's own synonym tables).  Excluded: C550 and GLF6 (business jets whose WRAP
# speed schedule would come from the E190 and exceed their MMO; GLF6 has no VMO).
# ----------------------------------------------------------------------------------
TYPES = [
    "A19N", "A20N", "A21N", "A318", "A319", "A320", "A321", "A332", "A333", "A343",
    "A359", "A388", "B37M", "B38M", "B39M", "B3XM", "B734", "B737", "B738", "B739",
    "B744", "B748", "B752", "B763", "B772", "B773", "B77W", "B788", "B789", "CRJ9",
    "E145", "E170", "E190", "E195", "E75L",
]  # fmt: skip

# Close synonyms (ICAO codes without an OpenAP aircraft file) -> our model.
SYNONYMS = {
    "B733": ("BOEING", "737-300", "B734"),
    "B735": ("BOEING", "737-500", "B734"),
    "B762": ("BOEING", "767-200", "B763"),
    "B77L": ("BOEING", "777-200LR", "B77W"),
    "E290": ("EMBRAER", "E190-E2", "E190"),
    "CRJ2": ("BOMBARDIER", "CRJ-200", "E145"),
    "SU95": ("SUKHOI", "Superjet 100-95", "E170"),
}

# ------------------------------- mapping rules ------------------------------------
MIN_MASS_FACTOR = 1.00  # m_min = 1.00 OEW (an aircraft cannot be lighter than OEW)
PAYLOAD_FACTOR = 0.85  # m_payload = 0.85 (MLW - OEW)  (~ MZFW - OEW)
VMO_SANITY_KT = 400.0  # OpenAP VMO above this is treated as a data error ...
VMO_FALLBACK_KT = 360.0  # ... and replaced by this value (B788/B789 list 515 kt)
CLMAX = {"CR": 1.45, "IC": 1.85, "TO": 2.10, "AP": 2.40, "LD": 2.80}  # AP and LD: ratios only (below)
WRAP_FINAL_CAS = SPEED_VARIABLES["final_approach"]  # WRAP's final approach mean airspeed, as a CAS
FLAP_DEG = {"CR": 0.0, "IC": 5.0, "TO": 10.0, "AP": 20.0, "LD": 35.0}
DCD0 = {"CR": 0.0, "IC": 0.004, "TO": 0.010, "AP": 0.018, "LD": 0.055}
CONFIG_NAME = {"CR": "Clean", "IC": "Flap05", "TO": "Flap10", "AP": "Flap20", "LD": "Flap35"}
CTC4 = 10.0  # K, flat-rating temperature offset (OpenAP has no temperature derating)
CTC5 = 0.0070  # 1/K, thrust lapse with effective temperature
CT_DES_APP = 0.15  # approach descent thrust / max climb: the calibration's start (mean of the DUMMY jets)
CT_DES_LD = 0.35  # landing descent thrust / max climb: the calibration's start (mean of the DUMMY jets)
CL_BUFFET_AT_MMO = 0.80  # buffet: Clbo = CLmax_CR, k = (Clbo - 0.80) / MMO
CEILING_ROC_FPM = 300.0  # BADA jet max altitude criterion (ROCD at max climb thrust)
CF2_BOUNDS_KT = (100.0, 3000.0)  # Cf2 fit bounds (DUMMY jets: 880-1005 kt)
HP_DES_GRID_FT = 500.0  # idle-thrust fit's Hp_des grid (the calibration's starting ratios)
GT_DELTA_K = 20.0  # Gt from max altitude at Ctc4 and Ctc4 + 20 K
MACH_MARGIN = 0.02  # schedule Mach <= MMO - 0.02
CAS_MARGIN_KT = 10.0  # schedule CAS <= VMO - 10 kt
CAS_LIMIT_FL100 = 250.0  # climb/descent CAS below FL100
HEAVY_MTOW_KG = 136000.0  # ICAO wake: H if MTOW >= 136 t, else M
SUPER_TYPES = {"A388"}  # ICAO wake category J (super)
ROCD_BOUNDS = {2: (1500.0, 4500.0), 4: (1000.0, 4000.0)}  # FL100, 290 kt check, ft/min (WRAP-calibrated thrust)
# Typical WRAP flight mass (m_ref): OEW + LOAD_FACTOR x max payload + the trip fuel of WRAP's mean
# stage length (climb + cruise + descent ranges), flown at WRAP's mean cruise altitude and Mach with
# OpenAP's drag and fuel flow, + RESERVE_MIN minutes of cruise fuel flow at the landing mass.
LOAD_FACTOR = 0.82  # IATA, 2019 world passenger load factor 82.6 % (pre-pandemic, WRAP's data years)
RESERVE_MIN = 45.0  # final reserve (30 min) + contingency/alternate, as one figure
STAGE_STEP_KM = 25.0  # trip-fuel integration step
REF_MARGIN = 0.05  # m_ref <= MTOW - 0.05 (MTOW - OEW)
# WRAP calibration (see calibrate_climb / calibrate_descent and bada/README.md)
CLIMB_ANCHORS_FT = (0.0, 16000.0, 32000.0)  # max climb thrust scaled at these altitudes (a quadratic)
CLIMB_ACCEPT_PCT = 8.0  # climb: V_cl1 stays 250 kt if every segment is within this (else steps down)
VCL1_STEP_KT = 10.0
VCL1_MIN_KT = 210.0
CLIMB_REG = 0.05  # weight pulling each anchor's log scale towards OpenAP's thrust (1 = as a segment)
CTDES_BOUNDS = (0.0, 0.95)  # descent thrust / max climb thrust
DESCENT_MIN_FPM = 100.0  # a descent at m_ref must descend at least this fast everywhere ...
DESCENT_MIN_LIGHT_FPM = 100.0  # ... and one at m_min as well (a BADA descent thrust ratio
# does not scale with mass, drag does: an empty aircraft at the same ratio descends much shallower)
HP_DES_SCAN_PCT = 5.0  # descent: scan Hp_des below the crossover when a segment is off by more
HP_DES_STEP_FT = 1000.0
GRID_FT = 20.0  # altitude step of the calibration's quadrature t = int dh / Vv
DESCENT_PRIOR = 0.01  # weight of the pull toward the start ratios: a ratio no WRAP segment constrains
# (the approach configuration when the schedule skips it) stays there instead of drifting to one the
# flown profile's deceleration cannot descend with; 0.01 per unit ratio ~ 0.01 % rate error per 0.01
OUTER_ITERATIONS = 6  # quadrature fit, corrected by the flown profile's rates (speed changes), repeated


# ------------------------------- viz_sim physics -----------------------------------
# Every equation below the OpenAP look-ups is viz_sim's own, so the fleet is fitted in the
# atmosphere and with the thrust, drag and energy model it is flown with: the ISA with dT_ISA
# (viz_sim.physics.atmosphere), CAS/TAS/Mach and the crossover (viz_sim.physics.airspeed), BADA max
# climb thrust, drag, reduced climb power, maximum altitude and the total-energy Vv
# (viz_sim.performance).  They are SI array functions of a Coefficients struct with one row per
# evaluation point; this script keeps BADA's file units (kg, kt, ft, ft/min) and converts at the call.
@functools.cache
def global_values() -> GlobalValues:
    """viz_sim's GPF values (C_red, H_max_*, ...), parsed by viz_sim from the BADA.GPF this script writes."""
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "BADA.GPF"
        path.write_text(gpf_text(), encoding="latin-1")
        return GlobalValues.from_gpf(parse_gpf(path))


@dataclass(frozen=True)
class Airframe:
    """What the fits hold fixed for one type, in the file's units (kg, kt, ft); ``coefficients``
    turns a candidate (thrust and envelope) into viz_sim's model of it."""

    icao: str
    n_eng: int
    masses: dict
    vmo: float
    mmo: float
    max_alt: float
    S: float
    configs: dict  # phase -> (name, vstall kt, cd0, cd2)
    cd0_gear: float
    speeds: dict  # APF schedule: cl/cr (V1, V2, M), des (M, V2, V1)

    def model(self, ct, hmax=0.0, gw=0.0, gt=0.0, ct_des=(0.0, 0.0, 0.0, 0.0, 0.0)) -> AircraftModel:
        """viz_sim's AircraftModel of the candidate: the values the OPF/APF would hold, in SI as
        ``viz_sim.performance.bada3`` reads them.  ``hmax = 0``: no Hmax yet (the ceiling is MaxAlt).
        Fuel and ground values play no part in the physics and are left at 0."""
        (v_cl1, v_cl2, m_cl), (v_cr1, v_cr2, m_cr) = self.speeds["cl"], self.speeds["cr"]
        m_des, v_des2, v_des1 = self.speeds["des"]
        ms = self.masses
        return AircraftModel(
            code=self.icao.ljust(6, "_"), file="", n_engines=self.n_eng, engine_type="Jet", wake="M",
            mass_ref_kg=ms["ref"], mass_min_kg=ms["min"], mass_max_kg=ms["max"], max_payload_kg=ms["payload"],
            mass_grad_m=gw * FT, vmo_ms=self.vmo * KT, mmo=self.mmo, hmo_m=self.max_alt * FT, hmax_m=hmax * FT,
            temp_grad_m_per_k=gt * FT, wing_area_m2=self.S, clbo=0.0, k_buffet=0.0, cm16=0.0,
            configs={ph: AeroConfig(ph, name, vs * KT, cd0, cd2) for ph, (name, vs, cd0, cd2) in self.configs.items()},
            cd0_gear=self.cd0_gear,
            ctc1=ct[0], ctc2_m=ct[1] * FT, ctc3=ct[2] / FT**2, ctc4_k=ct[3], ctc5_per_k=ct[4],
            ctdes_low=ct_des[0], ctdes_high=ct_des[1], hp_des_m=ct_des[2] * FT, ctdes_app=ct_des[3],
            ctdes_ld=ct_des[4], vdes_ref_ms=v_des2 * KT, mdes_ref=m_des,
            cf1=0.0, cf2_kt=0.0, cf3_kg_min=0.0, cf4_ft=0.0, cfcr=0.0, tol_m=0.0, ldl_m=0.0, span_m=0.0, length_m=0.0,
            schedules={"AV": SpeedSchedule("AV", v_cl1 * KT, v_cl2 * KT, m_cl, v_cr1 * KT, v_cr2 * KT, m_cr,
                                           m_des, v_des2 * KT, v_des1 * KT)},
        )

    def coefficients(self, n: int, ct, hmax=0.0, gw=0.0, gt=0.0, ct_des=(0.0,) * 5) -> Coefficients:
        """viz_sim's Coefficients of the candidate, ``n`` identical rows (one per evaluation point)."""
        coef = gather([self.model(ct, hmax, gw, gt, ct_des)], global_values())
        return coef.take(np.zeros(n, dtype=np.intp))


def crossover_ft(cas_kt: float, mach: float) -> float:
    """viz_sim's CAS/Mach crossover altitude, ft."""
    return float(crossover_altitude(cas_kt * KT, mach)) / FT


def schedule_tas(hp_ft, cas_kt: float, mach: float):
    """TAS (kt) on a CAS/Mach schedule (ISA) with the 250 kt limit below FL100: the lower of the two."""
    hp = np.asarray(hp_ft, dtype=float)
    cas = np.where(hp < 10000.0, min(cas_kt, CAS_LIMIT_FL100), cas_kt)
    return np.minimum(cas_to_tas(cas * KT, hp * FT), mach_to_tas(mach, hp * FT)) / KT


def tmax_n(af: Airframe, ct, hp_ft, tas_kt, dT: float = 0.0):
    """viz_sim's BADA max climb thrust (N), temperature correction included."""
    h = np.atleast_1d(np.asarray(hp_ft, dtype=float)) * FT
    v = np.broadcast_to(np.asarray(tas_kt, dtype=float) * KT, h.shape)
    return max_climb(af.coefficients(h.size, ct), h, v, np.zeros_like(h), dT)[0]


def rocd_fpm(af: Airframe, ct, m: float, hp_ft, tas_kt, dT: float = 0.0):
    """viz_sim's total-energy ROCD (ft/min) at max climb thrust, clean polar, energy share factor 1
    (``energy_rate`` with dV/dh = 0: f = 1), and the thrust and drag (N)."""
    h = np.atleast_1d(np.asarray(hp_ft, dtype=float)) * FT
    v = np.broadcast_to(np.asarray(tas_kt, dtype=float) * KT, h.shape)
    zero, mass = np.zeros_like(h), np.full(h.shape, float(m))
    coef = af.coefficients(h.size, ct)
    thrust = max_climb(coef, h, v, zero, dT)[0]
    drag = bada_drag(coef, CR, mass, atm.density(h, dT), v, zero, zero, 0.0)[0]
    vv = energy_rate(thrust, zero, drag, zero, v, zero, zero, mass, atm.geometric_factor(h, dT), zero)[0]
    return vv / FPM, thrust, drag


def profile_vv(af: Airframe, ct, env, ct_des, phase: int, edges_m, mass: float | None = None):
    """viz_sim's BADA Vv (m/s) at ``mass`` (default m_ref), ISA, on the APF schedule with BADA's
    configuration rules (what ``fly_profiles`` flies), on a GRID_FT altitude grid from 0 to the top
    edge: ``(h_m, vv)``."""
    top_ft = float(np.max(edges_m)) / FT
    h = np.unique(np.concatenate([np.arange(0.0, top_ft, GRID_FT), [top_ft], np.asarray(edges_m) / FT])) * FT
    n = h.size
    coef = af.coefficients(n, ct, *env, ct_des=ct_des)
    glob = global_values()
    ph, m = np.full(n, phase), np.full(n, af.masses["ref"] if mass is None else mass)
    speed, held = scheduled_speed(coef, glob, ph, h, m)
    return h, vertical(coef, glob, ph, h, speed, held, m, 0.0).vv


def quadrature_rates(h, vv, edges_m, sign: float):
    """Mean rate (m/s) in each band between ``edges_m``: the band's height over t = int dh / Vv
    (trapezoid rule), the quadrature form of WRAP's segment mean (altitude gained / time). ``sign``:
    +1 climb, -1 descent; a point going the wrong way counts as 0.06 ft/min (the band takes ~forever)."""
    inv = 1.0 / np.maximum(sign * vv, 1e-3 * FPM)
    t = np.concatenate([[0.0], np.cumsum(0.5 * (inv[1:] + inv[:-1]) * np.diff(h))])
    te = np.interp(edges_m, h, t)
    return sign * np.abs(np.diff(edges_m)) / np.maximum(np.abs(np.diff(te)), 1e-9)


def flown_rates(af: Airframe, ct, env, ct_des, phase: str, edges_m):
    """WRAP-segment mean rates (m/s) of viz_sim's ``fly_profiles`` (what the fleet report measures:
    the CAS moving to the schedule with BADA's energy share) for the candidate, at m_ref, ISA."""
    model = af.model(ct, *env, ct_des=ct_des)
    top = float(edges_m[-1] if phase == "climb" else edges_m[0])
    prof = fly_profiles([model], global_values(), phase, h_tops=[top])[0]
    return band_rates(prof.t, prof.h, edges_m)


def quadratic_thrust(ct_base, p):
    """Max climb thrust coefficients (Ctc1, Ctc2 ft, Ctc3 1/ft^2) of the quadratic through the base
    thrust scaled by exp(p) at CLIMB_ANCHORS_FT; None when it does not fall with altitude."""
    hs = np.asarray(CLIMB_ANCHORS_FT)
    t_base = ct_base[0] * (1.0 - hs / ct_base[1] + ct_base[2] * hs**2)
    a, b, c = np.linalg.solve(np.vander(hs, 3, increasing=True), t_base * np.exp(p))
    if b >= 0.0 or a <= 0.0:
        return None
    return [float(a), float(-a / b), float(c / a), CTC4, CTC5]


def with_vcl1(af: Airframe, v_cl1_kt: float) -> Airframe:
    """The airframe with climb CAS V_cl1 (the APF's speed below FL100) set to ``v_cl1_kt``."""
    _, v_cl2, m_cl = af.speeds["cl"]
    return replace(af, speeds={**af.speeds, "cl": (float(v_cl1_kt), v_cl2, m_cl)})


def calibrate_climb(af: Airframe, ct_fit, w, edges_m):
    """Max climb thrust and V_cl1 fitted to WRAP's four climb-segment mean rates at m_ref (README).

    V_cl1 (the APF's CAS below FL100) is 250 kt unless a segment stays more than CLIMB_ACCEPT_PCT off;
    then it comes down in VCL1_STEP_KT steps (to VCL1_MIN_KT) until none does: real departures fly
    their first 10,000 ft slower and level off more than a max-thrust climb at 250 kt, and BADA's
    speed-independent jet thrust has no take-off rating to tell the initial climb from the next
    segment (:func:`fit_climb_thrust_to_wrap`). Returns what that function returns, for the V_cl1 kept,
    with the airframe carrying it."""
    best = None
    for v in np.arange(CAS_LIMIT_FL100, VCL1_MIN_KT - 1.0, -VCL1_STEP_KT):
        af_v = with_vcl1(af, float(v))
        res = fit_climb_thrust_to_wrap(af_v, ct_fit, w, edges_m)
        if best is None or np.max(np.abs(res[3])) < np.max(np.abs(best[1][3])):
            best = (af_v, res)
        if np.max(np.abs(res[3])) <= CLIMB_ACCEPT_PCT / 100.0:
            break
    af_v, (ct, env, notes, err, p) = best
    return ct, af_v, env, notes, err, p


def fit_climb_thrust_to_wrap(af: Airframe, ct_fit, w, edges_m):
    """Max climb thrust fitted to WRAP's four climb-segment mean rates at m_ref, at the airframe's
    speed schedule.

    The thrust is the quadratic BADA form through OpenAP's fitted thrust scaled by exp(p_k) at
    CLIMB_ANCHORS_FT; p minimises sum (rate_k / WRAP mean_k - 1)^2 + CLIMB_REG^2 |p|^2, plus a
    penalty where the climb would stop (Vv < 300 ft/min) below the initial cruise altitude. The rates
    are those of the flown profile (:func:`flown_rates`), reached by a fast quadrature fit corrected
    by the flown/quadrature ratio of the previous solution (the speed changes' share), repeated; the
    envelope (0.8 h_max bounds the reduced climb power) is re-derived from each solution.
    Returns (ct, envelope (Hmax, G_w, G_t), notes, relative errors, p)."""
    target = np.array([w.rates[s].mean for s in CLIMB_SEGMENTS])
    p = np.zeros(len(CLIMB_ANCHORS_FT))
    env, notes, corr = (0.0, 0.0, 0.0), [], np.ones(target.size)
    for _ in range(OUTER_ITERATIONS):
        def resid(x, env=env, corr=corr):
            ct = quadratic_thrust(ct_fit, x)
            if ct is None:
                return np.full(target.size + x.size + 1, 10.0)
            h, vv = profile_vv(af, ct, env, (0.0,) * 5, CLIMB, edges_m)
            stop = np.maximum(CEILING_ROC_FPM * FPM - vv[h <= edges_m[-1]], 0.0).max() / (CEILING_ROC_FPM * FPM)
            return np.concatenate([corr * quadrature_rates(h, vv, edges_m, 1.0) / target - 1.0, CLIMB_REG * x,
                                   [stop]])

        p = least_squares(resid, p, bounds=(-1.0, 1.0), x_scale=0.1, xtol=1e-8).x
        ct = quadratic_thrust(ct_fit, p)
        env, notes = derive_envelope(af, ct, w)
        h, vv = profile_vv(af, ct, env, (0.0,) * 5, CLIMB, edges_m)
        flown = flown_rates(af, ct, env, (0.0,) * 5, "climb", edges_m)
        corr = flown / quadrature_rates(h, vv, edges_m, 1.0)
        corr = np.where(np.isfinite(corr) & (corr > 0.0), corr, 1.0)  # (a band not flown: no correction)
        if np.max(np.abs(flown / target - 1.0 - resid(p)[:target.size])) < 1e-3:
            break
    return ct, env, notes, flown / target - 1.0, p


def calibrate_descent(af: Airframe, ct, env, w, edges_m, x0):
    """Descent thrust ratios (Ctdes_low, Ctdes_high, Ctdes_app, Ctdes_ld) and Hp_des fitted to WRAP's
    four descent-segment mean rates at m_ref. Hp_des starts at WRAP's mean Mach/CAS crossover (the
    Mach segment above it, the CAS segments below); when a segment stays more than HP_DES_SCAN_PCT off,
    Hp_des is also tried lower, every HP_DES_STEP_FT down to the end of the constant-CAS segment (the
    upper CAS descent then shares Ctdes_high) and the one with the least sum of squared errors is
    kept. A candidate that stops descending anywhere (|Vv| < DESCENT_MIN_FPM at m_ref,
    < DESCENT_MIN_LIGHT_FPM at m_min) is penalised. The rates are the flown profile's, by the same
    corrected quadrature as the climb. Returns ([low, high, Hp_des ft, app, ld], relative errors)."""
    target = np.array([w.rates[s].mean for s in DESCENT_SEGMENTS])
    a = w.altitudes
    top = round(a["descent_crossover"].mean / FT, -2)
    bottom = a["descent_cas_end"].mean / FT
    best = None
    for hp_des in np.arange(top, bottom, -HP_DES_STEP_FT):
        x, err = _fit_descent_at(af, ct, env, edges_m, target, float(hp_des), x0)
        if best is None or np.sum(err**2) < np.sum(best[1] ** 2):
            best = ([x[0], x[1], float(hp_des), x[2], x[3]], err)
        if np.max(np.abs(best[1])) < HP_DES_SCAN_PCT / 100.0:
            break
    if not np.all(np.isfinite(best[1])):
        raise VizSimError(f"{af.icao}: no descent thrust ratios found that descend all the way", field="descent")
    return best


def _fit_descent_at(af: Airframe, ct, env, edges_m, target, hp_des: float, x0):
    """:func:`calibrate_descent` at one Hp_des: the ratios and the flown relative errors."""
    def ct_des(x):
        return (x[0], x[1], hp_des, x[2], x[3])

    corr, x = np.ones(target.size), np.clip(x0, *CTDES_BOUNDS)
    x_start = x.copy()
    for _ in range(OUTER_ITERATIONS):
        def resid(x, corr=corr):
            h, vv = profile_vv(af, ct, env, ct_des(x), DESCENT, edges_m)
            _, vv_light = profile_vv(af, ct, env, ct_des(x), DESCENT, edges_m, af.masses["min"])
            slow = (max(0.0, float(vv.max()) / FPM + DESCENT_MIN_FPM)
                    + max(0.0, float(vv_light.max()) / FPM + DESCENT_MIN_LIGHT_FPM)) / 100.0
            prior = DESCENT_PRIOR * (np.asarray(x) - x_start)
            return np.concatenate([corr * quadrature_rates(h, vv, edges_m, -1.0) / target - 1.0, [slow], prior])

        x = least_squares(resid, x, bounds=CTDES_BOUNDS, xtol=1e-8).x
        h, vv = profile_vv(af, ct, env, ct_des(x), DESCENT, edges_m)
        try:
            flown = flown_rates(af, ct, env, ct_des(x), "descent", edges_m)
        except VizSimError:  # (the flown profile stops descending: this Hp_des is no candidate)
            return x, np.full(target.size, np.inf)
        corr = flown / quadrature_rates(h, vv, edges_m, -1.0)
        corr = np.where(np.isfinite(corr) & (corr > 0.0), corr, 1.0)
        if np.max(np.abs(flown / target - 1.0 - resid(x)[:target.size])) < 1e-3:
            break
    return x, flown / target - 1.0


# ------------------------------- data containers ----------------------------------
@dataclass
class FitStats:
    """Relative error statistics of one fit (percent)."""

    rms: float
    max: float

    def __str__(self) -> str:
        return f"{self.rms:5.1f}/{self.max:5.1f}"


def stats(model, target) -> FitStats:
    """RMS and max absolute relative error in percent."""
    rel = (np.asarray(model) - np.asarray(target)) / np.asarray(target)
    return FitStats(100.0 * float(np.sqrt(np.mean(rel**2))), 100.0 * float(np.max(np.abs(rel))))


@dataclass
class Model:
    """All values written to one OPF/APF pair."""

    icao: str
    name: str
    manufacturer: str
    engine: str
    n_eng: int
    wtc: str
    mass: dict
    vmo: float
    mmo: float
    max_alt: float
    hmax: float
    gw: float
    gt: float
    S: float
    clbo: float
    kbuf: float
    configs: dict  # phase -> (name, vstall, cd0, cd2)
    cd0_gear: float
    ct: list
    ct_des: list  # low, high, hp_des, app, ld
    v_des: float
    m_des: float
    cf: list
    cf_des: list
    cf_cr: float
    ground: list  # TOL, LDL, span, length
    apf: dict  # climb/cruise/descent speeds
    notes: list = field(default_factory=list)
    fits: dict = field(default_factory=dict)
    calib_err: list = field(default_factory=list)  # calibration: rate / WRAP mean - 1 per segment
    thrust_scale: list = field(default_factory=list)  # max climb thrust / OpenAP fit at CLIMB_ANCHORS_FT
    ct_fit: list = field(default_factory=list)  # Ctc1..5 of the plain fit to OpenAP's climb thrust
    wrap_src: str = ""
    polar_src: str = ""

    @property
    def stem(self) -> str:
        """Six-character file stem, e.g. A320__."""
        return self.icao.ljust(6, "_")

    @property
    def airframe(self) -> Airframe:
        """The fixed part of this model, for viz_sim's physics (``Airframe.coefficients``)."""
        return Airframe(self.icao, self.n_eng, self.mass, self.vmo, self.mmo, self.max_alt, self.S, self.configs,
                        self.cd0_gear, self.apf)


# ------------------------------- OpenAP -> BADA mapping ---------------------------
def wrap_default(wrap, var: str) -> float:
    """Default (most likely) value of a WRAP variable."""
    return stat(wrap, var).default


def wrap_mean(wrap, var: str) -> float:
    """Mean of WRAP's fitted statistical model of a variable (viz_sim.io.wrap.stat)."""
    return stat(wrap, var).mean


def derive_masses(ac: dict, wrap, fuel) -> dict:
    """Reference (a typical WRAP flight's take-off mass, see LOAD_FACTOR), min and max mass, max
    payload and ``landing``, the same flight's landing mass (m_ref less the trip fuel; kg). The trip
    fuel is OpenAP's cruise fuel flow (``fuel.enroute``) integrated backwards from the landing mass
    over WRAP's mean stage length at WRAP's mean cruise altitude and Mach."""
    oew, mtow, mlw = float(ac["oew"]), float(ac["mtow"]), float(ac["mlw"])
    payload = PAYLOAD_FACTOR * (mlw - oew)
    stage_km = sum(wrap_mean(wrap, v) for v in ("cl_d_range", "cr_d_range", "de_d_range"))
    h_ft = wrap_mean(wrap, "cr_h_mean") * 1000.0 / FT
    tas_kt = float(mach_to_tas(wrap_mean(wrap, "cr_v_mach_mean"), h_ft * FT)) / KT
    m_land = oew + LOAD_FACTOR * payload
    m = m_land + float(fuel.enroute(mass=m_land, tas=tas_kt, alt=h_ft)) * RESERVE_MIN * 60.0
    n = int(math.ceil(stage_km / STAGE_STEP_KM))
    dt_s = stage_km / n * 1000.0 / (tas_kt * KT)
    m_end = m
    for _ in range(n):
        m += float(fuel.enroute(mass=m, tas=tas_kt, alt=h_ft)) * dt_s
    trip_kg = m - m_end
    m_fuel_cap = m_land + float(ac.get("mfc") or np.inf)
    m_top = mtow - REF_MARGIN * (mtow - oew)  # (BADA's G_w needs m_ref < m_max)
    m_ref = min(m, m_top, m_fuel_cap)
    landing = min(m - trip_kg, m_ref)  # (the trip's end: m_land + its reserve)
    return {"ref": m_ref, "min": MIN_MASS_FACTOR * oew, "max": mtow, "payload": payload,
            "stage_km": stage_km, "fuel_kg": m - m_land, "unclipped": m, "landing": landing}


def derive_speeds(wrap, vmo: float, mmo: float, notes: list) -> dict:
    """APF speed schedule (kt CAS / Mach) from WRAP defaults, capped by VMO/MMO."""

    def cas(var):
        v = wrap_default(wrap, var) / KT
        if v > vmo - CAS_MARGIN_KT:
            notes.append(f"{var} {v:.0f} kt capped to VMO-{CAS_MARGIN_KT:.0f}")
            v = vmo - CAS_MARGIN_KT
        return float(round(v))

    def mach(var):
        m = wrap_default(wrap, var)
        if m > mmo - MACH_MARGIN:
            notes.append(f"{var} {m:.2f} capped to MMO-{MACH_MARGIN}")
            m = mmo - MACH_MARGIN
        return round(m, 2)

    v_cl, v_cr, v_des = cas("cl_v_cas_const"), cas("cr_v_cas_mean"), cas("de_v_cas_const")
    return {
        "cl": (v_cl, v_cl, mach("cl_v_mach_const")),
        "cr": (min(CAS_LIMIT_FL100, v_cr), v_cr, mach("cr_v_mach_mean")),
        "des": (mach("de_v_mach_const"), v_des, v_des),  # Mdes, Vdes2 (hi), Vdes1 (lo)
    }


def fit_climb_thrust(thrust, wrap, af: Airframe):
    """Fit Ctc1..3 to OpenAP climb thrust along the climb schedule (ISA)."""
    v_cl, _, m_cl = af.speeds["cl"]
    hp = np.arange(0.0, af.max_alt + 1.0, 500.0)
    tas = schedule_tas(hp, v_cl, m_cl)
    h_cas = wrap_default(wrap, "cl_h_cas_const") * 1000.0 / FT
    h_x = crossover_ft(v_cl, m_cl)
    roc = np.where(
        hp < h_cas,
        wrap_default(wrap, "cl_vs_avg_pre_cas"),
        np.where(hp < h_x, wrap_default(wrap, "cl_vs_avg_cas_const"), wrap_default(wrap, "cl_vs_avg_mach_const")),
    ) / FPM
    target = np.asarray(thrust.climb(tas=tas, alt=hp, roc=roc), dtype=float)
    t0 = target[0]

    def resid(x):
        ct = [x[0] * t0, x[1] * 1e4, x[2] * 1e-10, 0.0, 0.0]
        return tmax_n(af, ct, hp, tas) / target - 1.0

    sol = least_squares(resid, [1.0, 5.0, 1.0], bounds=([0.1, 1.0, -50.0], [10.0, 100.0, 50.0]))
    ct = [sol.x[0] * t0, sol.x[1] * 1e4, sol.x[2] * 1e-10, CTC4, CTC5]
    return ct, stats(tmax_n(af, ct, hp, tas), target), (hp, tas, roc, target)


def fit_descent_thrust(thrust, af: Airframe, ct):
    """Ctdes_low/high: relative least-squares ratios of OpenAP idle thrust to the fitted
    BADA max climb thrust below/above Hp_des, along the descent schedule (ISA).

    Hp_des rule: the altitude (500 ft grid, 5000 ft .. ceiling - 5000 ft) that minimises
    the total squared relative error of the two-level fit.
    """
    m_des, v_des, _ = af.speeds["des"]
    hp = np.arange(0.0, af.max_alt + 1.0, 500.0)
    tas = schedule_tas(hp, v_des, m_des)
    idle = np.asarray(thrust.descent_idle(tas=tas, alt=hp), dtype=float)
    tmax = tmax_n(af, ct, hp, tas)
    r = tmax / idle  # model/target for a unit coefficient

    def level(sel):
        c = float(np.sum(r[sel]) / np.sum(r[sel] ** 2))
        return c, float(np.sum((c * r[sel] - 1.0) ** 2))

    best = None
    for h in np.arange(5000.0, af.max_alt - 5000.0 + 1.0, HP_DES_GRID_FT):
        err = level(hp <= h)[1] + level(hp > h)[1]
        if best is None or err < best[0]:
            best = (err, float(h))
    hp_des = best[1]
    out = {}
    for key, sel in (("low", hp <= hp_des), ("high", hp > hp_des)):
        c = level(sel)[0]
        out[key] = (c, stats(c * tmax[sel], idle[sel]))
    return out, hp_des, (hp, tas, idle)


def fit_fuel(fuel, drag, climb_data, descent_data, speeds, masses, wrap, notes):
    """Cf1/Cf2 on the climb, Cfcr on cruise, Cf3/Cf4 on idle (OpenAP FuelFlow)."""
    _, tas, _, t_cl = climb_data
    ff_cl = np.asarray(fuel.at_thrust(t_cl), dtype=float) * 60.0  # kg/min
    eta_t = ff_cl / (t_cl / 1000.0)

    def resid_eta(x):
        return x[0] * (1.0 + tas / (x[1] * 1000.0)) / eta_t - 1.0

    sol = least_squares(resid_eta, [0.6, 1.0], bounds=([0.01, CF2_BOUNDS_KT[0] / 1000.0],
                                                       [5.0, CF2_BOUNDS_KT[1] / 1000.0]))
    cf1, cf2 = float(sol.x[0]), float(sol.x[1] * 1000.0)
    st_cl = stats(cf1 * (1.0 + tas / cf2) * t_cl / 1000.0, ff_cl)

    # cruise: WRAP cruise altitudes, cruise Mach, three masses, thrust = drag
    m_cr = speeds["cr"][2]
    h_lo, h_hi = (wrap_default(wrap, v) * 1000.0 / FT for v in ("cr_h_init", "cr_h_max"))
    h_cr = np.linspace(min(h_lo, h_hi) - 2000.0, max(h_lo, h_hi), 6)
    oew, mtow = masses["min"], masses["max"]
    ff_o, ff_b = [], []
    for m in (masses["ref"], oew + 0.3 * (mtow - oew), oew + 0.8 * (mtow - oew)):
        v = mach_to_tas(m_cr, h_cr * FT) / KT
        d = np.asarray(drag.clean(mass=m, tas=v, alt=h_cr), dtype=float)
        ff_o.append(np.asarray(fuel.at_thrust(d), dtype=float) * 60.0)
        ff_b.append(cf1 * (1.0 + v / cf2) * d / 1000.0)
    ff_o, ff_b = np.concatenate(ff_o), np.concatenate(ff_b)
    cfcr = float(np.sum(ff_o * ff_b) / np.sum(ff_b**2))
    st_cr = stats(cfcr * ff_b, ff_o)

    # idle: OpenAP fuel flow at OpenAP idle thrust along the descent schedule
    hp_d, _, idle = descent_data
    ff_idle = np.asarray(fuel.at_thrust(idle), dtype=float) * 60.0

    def resid_idle(x):
        return x[0] * (1.0 - hp_d / (x[1] * 1e4)) / ff_idle - 1.0

    sol = least_squares(resid_idle, [ff_idle[0], 10.0], bounds=([1e-3, 1.0], [1e3, 1e3]))
    cf3, cf4 = float(sol.x[0]), float(sol.x[1] * 1e4)
    st_id = stats(cf3 * (1.0 - hp_d / cf4), ff_idle)
    if not CF2_BOUNDS_KT[0] * 1.001 < cf2 < CF2_BOUNDS_KT[1] * 0.999:
        notes.append(f"Cf2 at its bound {cf2:.0f} kt (OpenAP TSFC ~flat in TAS)")
    return [cf1, cf2], [cf3, cf4], cfcr, {"ff_cl": st_cl, "ff_cr": st_cr, "ff_idle": st_id}


def max_altitude_ft(af: Airframe, ct, m, dT, top_ft):
    """Highest Hp (<= top) up to which ROCD >= 300 ft/min holds at max climb thrust on
    the cruise CAS/Mach schedule (Vcr2, Mcr), at ISA + dT; energy share factor 1."""
    hp = np.arange(10000.0, top_ft + 1.0, 50.0)
    _, cas, mach = af.speeds["cr"]
    tas = np.minimum(cas_to_tas(cas * KT, hp * FT, dT), mach_to_tas(mach, hp * FT, dT)) / KT
    roc = rocd_fpm(af, ct, m, hp, tas, dT)[0]
    below = np.nonzero(roc < CEILING_ROC_FPM)[0]
    if below.size == 0:
        return float(top_ft)
    return float(hp[max(below[0] - 1, 0)])


def derive_envelope(af: Airframe, ct, w):
    """Hmax, G_w, G_t from the max climb thrust and WRAP's cruise altitudes (``w``: viz_sim.io.wrap);
    returns ((hmax, gw, gt), notes).

    h(m_ref) = WRAP's mean maximum cruise altitude (the climb at the typical mass tops out where real
    flights cruise), capped at MaxAlt and at the thrust-limited altitude at m_ref. Hmax (MTOW) = the
    thrust-limited altitude at MTOW, raised to WRAP's 2.5 % initial cruise altitude if lower, and
    never above h(m_ref). G_w joins the two; G_t from the thrust-limited altitude at Ctc4 + 20 K."""
    notes = []
    masses, max_alt = af.masses, af.max_alt
    top = max_alt + 8000.0
    h_mtow = max_altitude_ft(af, ct, masses["max"], 0.0, top)
    h_ref_thrust = max_altitude_ft(af, ct, masses["ref"], 0.0, top)
    h_hot = max_altitude_ft(af, ct, masses["max"], CTC4 + GT_DELTA_K, top)
    h_c4 = max_altitude_ft(af, ct, masses["max"], CTC4, top)
    a = w.altitudes
    want_ref = min(a["cruise_max"].mean / FT, max_alt)
    h_ref = min(want_ref, h_ref_thrust)
    if h_ref < want_ref - 1.0:
        notes.append(f"h(m_ref) thrust-limited {h_ref_thrust:.0f} ft < WRAP max cruise {want_ref:.0f} ft")
    floor_mtow = a["cruise_init"].lo / FT
    if h_mtow < floor_mtow:
        notes.append(f"Hmax floor: thrust-limited {h_mtow:.0f} ft < WRAP {floor_mtow:.0f} ft")
    h_mtow = round(min(max(h_mtow, floor_mtow), h_ref), -1)
    gw = max(0.0, (h_ref - h_mtow) / (masses["max"] - masses["ref"]))
    gt = min(0.0, (h_hot - h_c4) / GT_DELTA_K)
    return (h_mtow, gw, gt), notes


def landing_stall_kt(v_final_kt: float, m_ref: float, m_landing: float) -> float:
    """V_stall,LD (KCAS, at m_ref) that makes BADA's final approach fly ``v_final_kt`` at ``m_landing``.

    Below 1,000 ft a jet's descent speed is C_v_min V_stall,LD + V_des,1 (BADA 3 user manual 4.3, with
    V_min = C_v_min V_stall, 3.5-1; the GPF's C_v_min = 1.3, V_des,1 = 5 kt), and V_stall scales with
    sqrt(m / m_ref) (3.5-2). So V_stall,LD(m_ref) = (v_final - V_des,1) / C_v_min sqrt(m_ref / m_landing).
    """
    gv = global_values()
    return (v_final_kt - gv.v_ddes_ms[0] / KT) / gv.c_v_min * math.sqrt(m_ref / m_landing)


def derive_configs(ac: dict, polar: dict, masses: dict, v_final_kt: float) -> dict:
    """Five BADA configurations: stall speed from CLmax, CD0 += stated increments,
    CD2 from OpenAP's flap span-efficiency rule (Obert) at the stated flap angles.

    CR, IC, TO: V_stall = sqrt(2 m_ref g / (rho0 S CLmax)). LD: from WRAP's mean final-approach speed
    ``v_final_kt`` at the typical flight's landing mass (:func:`landing_stall_kt`: a fixed CLmax at
    m_ref, the take-off mass, made the approach 5-11 % slower than real flights). AP keeps the stated
    CLmax ratio to LD, V_stall,AP = V_stall,LD sqrt(CLmax_LD / CLmax_AP), so BADA's change to the
    landing configuration (below V_min,AP + 10 kt, user manual 3.5) comes at the same relative speed."""
    S, span = float(ac["wing"]["area"]), float(ac["wing"]["span"])
    cd0, k = float(polar["clean"]["cd0"]), float(polar["clean"]["k"])
    ar = span**2 / S
    de_per_deg = 0.0046 if ac["engine"]["mount"] == "rear" else 0.0026
    m_ref = masses["ref"]
    vs_ld = landing_stall_kt(v_final_kt, m_ref, masses["landing"])
    out = {}
    for ph in ("CR", "IC", "TO", "AP", "LD"):
        if ph in ("AP", "LD"):
            vs = vs_ld * math.sqrt(CLMAX["LD"] / CLMAX[ph])
        else:
            vs = math.sqrt(2.0 * m_ref * atm.G0 / (atm.RHO0_ISA * S * CLMAX[ph])) / KT
        cd2 = 1.0 / (1.0 / k + math.pi * ar * de_per_deg * FLAP_DEG[ph])
        out[ph] = (CONFIG_NAME[ph], vs, cd0 + DCD0[ph], cd2)
    return out


def build_model(icao: str) -> Model:
    """Map one OpenAP type onto a BADA 3 model and run all fits."""
    code = icao.lower()
    notes: list[str] = []
    ac = prop.aircraft(code)
    drag = openap.Drag(code, use_synonym=True)
    thrust = openap.Thrust(code)
    fuel = openap.FuelFlow(code, use_synonym=True)
    wrap = openap.WRAP(code)
    polar_src = _polar_source(code)

    vmo = float(ac["vmo"])
    if vmo > VMO_SANITY_KT:
        notes.append(f"OpenAP VMO {vmo:.0f} kt implausible -> {VMO_FALLBACK_KT:.0f} kt")
        vmo = VMO_FALLBACK_KT
    mmo = float(ac["mmo"])
    max_alt = round(float(ac["ceiling"]) / FT, -2)
    masses = derive_masses(ac, wrap, fuel)
    if masses["unclipped"] > masses["ref"] + 1.0:
        notes.append(f"typical mass {masses['unclipped'] / 1e3:.1f} t clipped to {masses['ref'] / 1e3:.1f} t")
    S = float(ac["wing"]["area"])
    configs = derive_configs(ac, drag.polar, masses, wrap_mean(wrap, WRAP_FINAL_CAS) / KT)
    speeds = derive_speeds(wrap, vmo, mmo, notes)
    af = Airframe(icao, int(ac["engine"]["number"]), masses, vmo, mmo, max_alt, S, configs,
                  float(drag.polar["gears"]), speeds)

    ct_fit, st_ct, climb_data = fit_climb_thrust(thrust, wrap, af)
    # WRAP calibration: climb thrust to the climb segments, then the descent thrust ratios to the
    # descent segments, at m_ref, on the segment edges the fleet report uses (one definition).
    w = wrap_type(icao)
    e_cl, e_de = w.segment_edges()
    ct, af, (hmax, gw, gt), env_notes, err_cl, p_cl = calibrate_climb(af, ct_fit, w, e_cl)
    speeds = af.speeds
    notes += env_notes
    des_idle, _, descent_data = fit_descent_thrust(thrust, af, ct)
    x0 = [des_idle["low"][0], des_idle["high"][0], CT_DES_APP, CT_DES_LD]
    ct_des, err_de = calibrate_descent(af, ct, (hmax, gw, gt), w, e_de, x0)
    # the fuel model where the aircraft flies: TAS and calibrated max climb thrust along its own climb
    # profile at m_ref (every 10 s)
    prof = fly_profiles([af.model(ct, hmax, gw, gt, ct_des)], global_values(), "climb")[0]
    climb_flown = (prof.h[::10] / FT, prof.tas[::10] / KT, None, prof.thrust[::10])
    cf, cf_des, cf_cr, st_ff = fit_fuel(fuel, drag, climb_flown, descent_data, speeds, masses, wrap, notes)

    clbo = CLMAX["CR"]
    wtc = "J" if code.upper() in SUPER_TYPES else ("H" if ac["mtow"] >= HEAVY_MTOW_KG else "M")
    name = str(ac["aircraft"])
    manufacturer = name.split()[0].upper()
    tol = wrap_default(wrap, "to_d_tof") * 1000.0
    ldl = wrap_default(wrap, "ld_d_brk") * 1000.0
    return Model(
        icao=icao, name=name, manufacturer=manufacturer, engine=str(ac["engine"]["default"]),
        n_eng=int(ac["engine"]["number"]), wtc=wtc, mass=masses, vmo=vmo, mmo=mmo,
        max_alt=max_alt, hmax=hmax, gw=gw, gt=gt, S=S, clbo=clbo,
        kbuf=(clbo - CL_BUFFET_AT_MMO) / mmo, configs=configs,
        cd0_gear=float(drag.polar["gears"]), ct=ct,
        ct_des=ct_des,
        v_des=speeds["des"][1], m_des=speeds["des"][0], cf=cf, cf_des=cf_des, cf_cr=cf_cr,
        ground=[tol, ldl, float(ac["wing"]["span"]), float(ac["fuselage"]["length"])],
        apf=speeds, notes=notes, wrap_src=wrap.ac.upper(), polar_src=polar_src,
        fits={"thr_cl": st_ct, **st_ff},
        calib_err=[*err_cl, *err_de], thrust_scale=[float(x) for x in np.exp(p_cl)], ct_fit=ct_fit,
    )


def _polar_source(code: str) -> str:
    """OpenAP drag-polar file used for ``code`` (itself or its synonym)."""
    base = Path(openap.__file__).parent / "data" / "dragpolar"
    if (base / f"{code}.yml").exists():
        return code.upper()
    syn = dict(line.split(",") for line in (base / "_synonym.csv").read_text().split()[1:])
    return syn[code].upper()


# ------------------------------- BADA text formatting -----------------------------
def efmt(value: float) -> str:
    """BADA E-format: ``.58000E+02``; negatives keep 4 digits: ``-.3885E+02``."""
    if value == 0.0:
        return ".00000E+00"
    nd = 4 if value < 0 else 5
    mant, exp = f"{abs(value):.{nd - 1}E}".split("E")
    return ("-" if value < 0 else "") + "." + mant.replace(".", "") + f"E{int(exp) + 1:+03d}"


def line(text: str, width: int) -> str:
    """Pad ``text`` to ``width`` columns and close it with ``/``."""
    if len(text) > width:
        raise ValueError(f"line too long ({len(text)} > {width}): {text!r}")
    return text.ljust(width) + "/"


def cd_fields(prefix: str, values, prefix_width: int = 4) -> str:
    """A CD line: prefix padded to ``prefix_width`` then 13-column E-format fields."""
    return line(prefix.ljust(prefix_width) + "".join(f"{efmt(v):>13}" for v in values), 70)


def provenance(m: Model | None, width: int) -> list[str]:
    """CC provenance lines common to every generated file."""
    lines = [
        "CC  viz_sim open fleet - generated by bada/make_fleet.py from",
        f"CC  OpenAP {OPENAP_VERSION} data (GPL-3.0). This file: GPL-3.0-or-later.",
        "CC  NOT EUROCONTROL BADA data: BADA 3 syntax only, all values",
        "CC  derived from open data with the rules in bada/README.md.",
        f"CC  Data date: {FLEET_DATE}",
        f"CC  m_ref=typical WRAP flight: OEW+{LOAD_FACTOR}payload+trip fuel",
        f"CC  m_min={MIN_MASS_FACTOR}OEW",
        f"CC  max payload={PAYLOAD_FACTOR}(MLW-OEW)",
        f"CC  CLmax CR/IC/TO={'/'.join(f'{CLMAX[p]:.2f}' for p in ('CR', 'IC', 'TO'))}",
        f"CC  Vstall LD: WRAP {WRAP_FINAL_CAS} at landing mass; AP=LD*{math.sqrt(CLMAX['LD'] / CLMAX['AP']):.2f}",
        "CC  clean polar: OpenAP; thrust/fuel: least-squares fits to OpenAP",
        "CC  Thrust/FuelFlow along WRAP speed schedules (ISA)",
    ]
    if m is not None:
        lines.append(f"CC  OpenAP sources: aircraft {m.icao} polar {m.polar_src} WRAP {m.wrap_src}")
        lines.append("CC  Ctc1-3, Ctdes: calibrated to WRAP segment rates (README)")
    return [line(t, width) for t in lines]


def opf_text(m: Model) -> str:
    """Render the OPF file (BADA 3 layout, 70 columns + '/')."""
    ms = m.mass
    c = m.configs
    title = f"CCCCCCCCCCCCCCCCCCCCCCCCCCCCCC {m.stem}.OPF CCCCCCCCCCCCCCCCCCCCCCCCCCCC/"
    out = [
        title,
        line("CC", 70),
        line("CC               AIRCRAFT PERFORMANCE OPERATIONAL FILE", 70),
        line("CC", 70),
        line("CC", 70),
        line(f"CC      File_name: {m.stem}.OPF", 70),
        line("CC", 70),
        line(f"CC      Creation_date: {FLEET_DATE}", 70),
        line("CC", 70),
        line(f"CC      Modification_date: {FLEET_DATE}", 70),
        line("CC", 70),
        line("CC      viz_sim open fleet model (NOT EUROCONTROL BADA data)", 70),
        line("CC", 70),
        # pyBADA reads the engine name from "with ... engines" on this 14th line
        line(f"CC      Model: {m.name} with {m.engine} engines", 70),
        *provenance(m, 70),
        line("CC", 70),
        "CC====== Actype " + "=" * 54 + "/",
        line(f"CD   {m.stem}         {m.n_eng} engines    Jet                       {m.wtc}", 70),
        line(f"CC  {m.name} with {m.engine} engines".ljust(56) + "wake", 70),
        line("CC", 70),
        "CC====== Mass (t) " + "=" * 52 + "/",
        line("CC    reference      minimum      maximum     max payload  mass grad", 70),
        cd_fields("CD", [ms["ref"] / 1000, ms["min"] / 1000, ms["max"] / 1000, ms["payload"] / 1000, m.gw]),
        "CC====== Flight envelope " + "=" * 45 + "/",
        line("CC     VMO(KCAS)       MMO        Max.Alt       Hmax       temp grad", 70),
        cd_fields("CD", [m.vmo, m.mmo, m.max_alt, m.hmax, m.gt]),
        "CC====== Aerodynamics " + "=" * 48 + "/",
        line("CC Wing Area and Buffet coefficients (SIM)", 70),
        line("CCndrst Surf(m2)     Clbo(M=0)       k          CM16", 70),
        cd_fields("CD 5", [m.S, m.clbo, m.kbuf, 0.0]),
        line("CC   Configuration characteristics", 70),
        line("CC n Phase  Name    Vstall(KCAS)    CD0          CD2        unused", 70),
    ]
    for i, ph in enumerate(("CR", "IC", "TO", "AP", "LD"), start=1):
        name, vs, cd0, cd2 = c[ph]
        out.append(cd_fields(f"CD {i} {ph}   {name}", [vs, cd0, cd2, 0.0], 17))
    out += [
        line("CC   Spoiler", 70),
        line("CD 1      RET", 70),
        cd_fields("CD 2      EXT", [0.0, 0.0], 43),
        line("CC   Gear", 70),
        line("CD 1      UP", 70),
        cd_fields("CD 2      DOWN", [m.cd0_gear, 0.0, 0.0], 30),
        line("CC   Brakes", 70),
        line("CD 1      OFF", 70),
        cd_fields("CD 2      ON", [0.0, 0.0], 43),
        "CC====== Engine Thrust " + "=" * 47 + "/",
        line("CC         Max climb thrust coefficients (SIM)", 70),
        cd_fields("CD", m.ct),
        line("CC     Desc(low)    Desc(high)   Desc level   Desc(app)     Desc(ld)", 70),
        cd_fields("CD", m.ct_des),
        line("CC     Desc CAS     Desc Mach     unused       unused       unused", 70),
        cd_fields("CD", [m.v_des, m.m_des, 0.0, 0.0, 0.0]),
        "CC====== Fuel Consumption " + "=" * 44 + "/",
        line("CC   Thrust Specific Fuel Consumption Coefficients", 70),
        cd_fields("CD", m.cf),
        line("CC   Descent Fuel Flow Coefficients", 70),
        cd_fields("CD", m.cf_des),
        line("CC   Cruise Corr.    unused       unused       unused       unused", 70),
        cd_fields("CD", [m.cf_cr, 0.0, 0.0, 0.0, 0.0]),
        "CC====== Ground " + "=" * 54 + "/",
        line("CC        TOL          LDL        span         length       unused", 70),
        cd_fields("CD", m.ground + [0.0]),
        "CC" + "=" * 68 + "/",
        line("FI", 70),
    ]
    return "\n".join(out) + "\n"


def apf_row(band: str, m: Model) -> str:
    """One LO/AV/HI speed-schedule line of the APF."""
    vcl1, vcl2, mcl = m.apf["cl"]
    vcr1, vcr2, mcr = m.apf["cr"]
    mdes, vdes2, vdes1 = m.apf["des"]

    def mm(x):
        return round(x * 100)

    text = (
        f"CD    100              {band}  {vcl1:3.0f} {vcl2:3.0f} {mm(mcl):2d}          "
        f"{vcr1:3.0f} {vcr2:3.0f} {mm(mcr):2d}  {mm(mdes):2d} {vdes2:3.0f} {vdes1:3.0f}"
        f"            0   0   0  {m.stem}"
    )
    return line(text, 99)


def apf_text(m: Model) -> str:
    """Render the APF file (BADA 3 layout, 99 columns + '/')."""
    sep = "CC===:=======:=======::==::===:===:==:====:==::===:===:==::==:===:===:====:==::===:===:===::======:/"
    lo, hi = m.mass["min"] / 1000, m.mass["max"] / 1000
    out = [
        "C" * 44 + f" {m.stem}.APF " + "C" * 43 + "/",
        line("CC", 99),
        line("CC                 AIRLINES PROCEDURES FILE", 99),
        line("CC", 99),
        line(f"CC      File_name: {m.stem}.APF", 99),
        line("CC", 99),
        line(f"CC      Creation_date: {FLEET_DATE}", 99),
        line("CC", 99),
        line(f"CC      Modification_date: {FLEET_DATE}", 99),
        line("CC", 99),
        *provenance(m, 99),
        line("CC  Speeds: WRAP defaults (climb CAS/Mach, mean cruise CAS/Mach, descent Mach/CAS);"
             " LO=AV=HI", 99),
        line("CC", 99),
        line(f"CC   LO= {lo:06.2f} to ---.--  /  AV= ---.-- to ---.--  /  HI= ---.-- to {hi:06.2f}", 99),
        line("CC", 99),
        "CC" + "=" * 97 + "/",
        line("CC  COM CO    Company name ------climb-------  --cruise--  -----descent------  --approach-  model-", 99),
        line("CC                    mass  lo  hi              lo  hi         hi  lo            (unused)", 99),
        line("CC    version engines  ma  cas cas mc xxxx xx  cas cas mc  mc cas cas xxxx xx  xxx xxx xxx  opf___", 99),
        sep,
        line("CD  *** **    Default Company", 99),
        apf_row("LO", m),
        apf_row("AV", m),
        apf_row("HI", m),
        sep,
        "CC" + "/" * 45 + "THE END" + "/" * 45,
    ]
    return "\n".join(out) + "\n"


def synonym_text(models: list[Model]) -> str:
    """Render SYNONYM.NEW: '*' native models, '-' close synonyms (ICAO codes)."""
    rows = []
    for m in models:
        model = m.name.split(" ", 1)[1] if " " in m.name else m.name
        rows.append((m.icao, "*", m.manufacturer, model[:24], m.stem))
    stems = {m.icao: m.stem for m in models}
    for code, (manu, model, target) in SYNONYMS.items():
        rows.append((code, "-", manu, model, stems[target]))
    out = [
        "C" * 42 + " SYNONYM.NEW " + "C" * 15 + "/",
        line("CC", 70),
        line("CC                BADA SYNONYM FILE", 70),
        line("CC", 70),
        line("CC", 70),
        line("CC      File_name: SYNONYM.NEW", 70),
        line("CC", 70),
        line(f"CC      Creation_date: {FLEET_DATE}", 70),
        line("CC", 70),
        line(f"CC      Modification_date: {FLEET_DATE}", 70),
        line("CC", 70),
        *provenance(None, 70),
        line("CC  '*' = own model file, '-' = close synonym using another model", 70),
        line("CC", 70),
        "CC====== Aircraft List " + "=" * 47 + "/",
        line("CC", 70),
        line("CC   A/C    MANUFACTURER        NAME OR MODEL             FILE   ICAO", 70),
        line("CC   CODE", 70),
        line("CC", 70),
    ]
    for code, mark, manu, model, stem in sorted(rows):
        out.append(line(f"CD {mark} {code:<7}{manu:<20}{model:<25}{stem}  Y", 70))
    out += ["CC " + "=" * 67 + "/", line("FI", 70)]
    return "\n".join(out) + "\n"


# BADA 3 user manual standard global parameters: (comment, name, flight, engine, phase, value)
GPF_ROWS = [
    ("max. long. acc.  [fps2]", "acc_long_max", "civ", "jet,turbo,piston", "to,ic,cl,cr,des,hold,app,lnd", 2.0),
    ("max. norm. acc.  [fps2]", "acc_norm_max", "civ", "jet,turbo,piston", "to,ic,cl,cr,des,hold,app,lnd", 5.0),
    ("nom. bank angle  [deg]", "ang_bank_nom", "civ", "jet,turbo,piston", "to,lnd", 15.0),
    ("nom. bank angle  [deg]", "ang_bank_nom", "civ", "jet,turbo,piston", "ic,cl,cr,des,hold,app", 30.0),
    ("nom. bank angle  [deg]", "ang_bank_nom", "mil", "jet,turbo,piston", "to,ic,cl,cr,des,hold,app,lnd", 50.0),
    ("max. bank angle  [deg]", "ang_bank_max", "civ", "jet,turbo,piston", "to,lnd", 25.0),
    ("max. bank angle  [deg]", "ang_bank_max", "civ", "jet,turbo,piston", "hold", 35.0),
    ("max. bank angle  [deg]", "ang_bank_max", "civ", "jet,turbo,piston", "ic,cl,cr,des,app", 45.0),
    ("max. bank angle  [deg]", "ang_bank_max", "mil", "jet,turbo,piston", "to,ic,cl,cr,des,hold,app,lnd", 70.0),
    ("exp. desc. fact. [-]", "C_des_exp", "civ,mil", "jet,turbo,piston", "des", 1.6),
    ("to thrust factor [-]", "C_th_to", "mil,civ", "jet,turbo,piston", "to", 1.2),
    ("cr thrust factor [-]", "C_th_cr", "mil,civ", "jet,turbo,piston", "cr", 0.95),
    ("max alt for to  [ft]", "H_max_to", "mil,civ", "jet,turbo,piston", "to", 400.0),
    ("max alt for ic  [ft]", "H_max_ic", "mil,civ", "jet,turbo,piston", "ic", 2000.0),
    ("max alt for app  [ft]", "H_max_app", "mil,civ", "jet,turbo,piston", "app", 8000.0),
    ("max alt for ld  [ft]", "H_max_ld", "mil,civ", "jet,turbo,piston", "lnd", 3000.0),
    ("min speed coef.  [-]", "C_v_min", "mil,civ", "jet,turbo,piston", "cr,ic,cl,des,hold,app,lnd", 1.3),
    ("min speed coef.  [-]", "C_v_min_to", "mil,civ", "jet,turbo,piston", "to", 1.2),
    ("spd incr FL < 15 [KCAS]", "V_cl_1", "mil,civ", "jet", "cl", 5.0),
    ("spd incr FL < 30 [KCAS]", "V_cl_2", "mil,civ", "jet", "cl", 10.0),
    ("spd incr FL < 40 [KCAS]", "V_cl_3", "mil,civ", "jet", "cl", 30.0),
    ("spd incr FL < 50 [KCAS]", "V_cl_4", "mil,civ", "jet", "cl", 60.0),
    ("spd incr FL < 60 [KCAS]", "V_cl_5", "mil,civ", "jet", "cl", 80.0),
    ("spd incr FL < 5  [KCAS]", "V_cl_6", "mil,civ", "turbo,piston", "cl", 20.0),
    ("spd incr FL < 10 [KCAS]", "V_cl_7", "mil,civ", "turbo,piston", "cl", 30.0),
    ("spd incr FL < 15 [KCAS]", "V_cl_8", "mil,civ", "turbo,piston", "cl", 35.0),
    ("spd incr FL < 10 [KCAS]", "V_des_1", "mil,civ", "jet,turbo", "des", 5.0),
    ("spd incr FL < 15 [KCAS]", "V_des_2", "mil,civ", "jet,turbo", "des", 10.0),
    ("spd incr FL < 20 [KCAS]", "V_des_3", "mil,civ", "jet,turbo", "des", 20.0),
    ("spd incr FL < 30 [KCAS]", "V_des_4", "mil,civ", "jet,turbo", "des", 50.0),
    ("spd incr FL < 5  [KCAS]", "V_des_5", "mil,civ", "piston", "des", 5.0),
    ("spd incr FL < 10 [KCAS]", "V_des_6", "mil,civ", "piston", "des", 10.0),
    ("spd incr FL < 15 [KCAS]", "V_des_7", "mil,civ", "piston", "des", 20.0),
    ("hold. spd FL < 140 [KCAS]", "V_hold_1", "mil,civ", "jet,turbo,piston", "hold", 230.0),
    ("hold. spd FL < 200 [KCAS]", "V_hold_2", "mil,civ", "jet,turbo,piston", "hold", 240.0),
    ("hold. spd FL < 340 [KCAS]", "V_hold_3", "mil,civ", "jet,turbo,piston", "hold", 265.0),
    ("hold. spd FL > 340 [M]", "V_hold_4", "mil,civ", "jet,turbo,piston", "hold", 0.83),
    ("backtrack spd    [KCAS]", "V_backtrack", "mil,civ", "jet,turbo,piston", "gnd", 35.0),
    ("taxi spd         [KCAS]", "V_taxi", "mil,civ", "jet,turbo,piston", "gnd", 15.0),
    ("apron spd        [KCAS]", "V_apron", "mil,civ", "jet,turbo,piston", "gnd", 10.0),
    ("gate spd         [KCAS]", "V_gate", "mil,civ", "jet,turbo,piston", "gnd", 5.0),
    ("Piston pow. red. [-]", "C_red_piston", "mil,civ", "piston", "ic,cl", 0.0),
    ("Turbo pow. red.  [-]", "C_red_turbo", "mil,civ", "turbo", "ic,cl", 0.25),
    ("Jet power red.   [-]", "C_red_jet", "mil,civ", "jet", "ic,cl", 0.15),
]


def gpf_row(name: str, flight: str, engine: str, phase: str, value: float) -> str:
    """One CD row of BADA.GPF (85 columns + '/')."""
    return f"CD {name:<16}{flight:<8}{engine:<17}{phase:<30}{efmt(value):>10} /"


def gpf_text() -> str:
    """Render BADA.GPF with the standard BADA 3 global parameter values."""
    out = [
        "C" * 44 + " BADA.GPF " + "C" * 31 + "/",
        line("CC", 85),
        line("CC                             GLOBAL PARAMETERS FILE", 85),
        line("CC", 85),
        line("CC", 85),
        line("CC      File_name: BADA.GPF", 85),
        line("CC", 85),
        line(f"CC      Creation_date: {FLEET_DATE}", 85),
        line("CC", 85),
        line(f"CC      Modification_date: {FLEET_DATE}", 85),
        line("CC", 85),
        line("CC  viz_sim open fleet - written by bada/make_fleet.py (GPL-3.0-or-later).", 85),
        line("CC  Standard BADA 3 global parameter values as published in the BADA 3 user", 85),
        line("CC  manual; this file itself is not EUROCONTROL data.", 85),
        line("CC", 85),
        "CC======== Class " + "=" * 68 + "/",
        line("CC", 85),
        line("CC Flight = civ,mil", 85),
        line("CC Engine = jet,turbo,piston", 85),
        line("CC Phase  = to,ic,cl,cr,des,hold,app,lnd,gnd", 85),
        line("CC", 85),
        "CC======== Parameters List " + "=" * 58 + "/",
        line("CC", 85),
        line("CC Name             Unit", 85),
        line("CC Parameter       Flight  Engine           Phase                        Value", 85),
        line("CC", 85),
    ]
    for comment, *row in GPF_ROWS:
        out += [line(f"CC {comment}", 85), gpf_row(*row)]
    out += ["FI" + "=" * 83 + "/", "CC" + "/" * 30 + "  THE END  " + "/" * 43]
    return "\n".join(out) + "\n"


# ------------------------------- self-checks --------------------------------------
DUMMY_NAMES = ["J2M___", "J2H___", "J4H___", "BZJT__", "TP2M__", "GA____"]


def dummy_dir() -> Path | None:
    """pyBADA's DUMMY BADA 3 directory, if pyBADA is installed."""
    try:
        import pyBADA
    except ImportError:
        return None
    d = Path(pyBADA.__file__).parent / "aircraft" / "BADA3" / "DUMMY"
    return d if d.is_dir() else None


def check_layout_against_dummy(ddir: Path) -> None:
    """Re-render the DUMMY J2M model and GPF rows from their parsed values; all CD
    (data) lines must match the DUMMY files byte for byte."""
    from pyBADA.bada3 import Parser

    o = Parser.parseOPF(str(ddir), "J2M___").iloc[0]
    a = Parser.parseAPF(str(ddir), "J2M___").iloc[0]
    ms = o["mass"]
    names = {"CR": "Clean", "IC": "Flap01", "TO": "Flap05", "AP": "Flap15", "LD": "Flap30"}
    m = Model(
        icao="J2M", name="Medium twin jet", manufacturer="", engine="XXX", n_eng=2, wtc="M",
        mass={"ref": ms["reference"], "min": ms["minimum"], "max": ms["maximum"], "payload": ms["max payload"]},
        vmo=o["VMO"], mmo=o["MMO"], max_alt=o["hmo"], hmax=o["Hmax"], gw=o["massGrad"], gt=o["tempGrad"],
        S=o["S"], clbo=o["Clbo"], kbuf=o["k"],
        configs={p: (names[p], o["Vstall"][p], o["CD0"][p], o["CD2"][p]) for p in names},
        cd0_gear=o["CD0"]["GEAR_DOWN"], ct=o["Ct"],
        ct_des=[o["CTdeslow"], o["CTdeshigh"], o["HpDes"], o["CTdesapp"], o["CTdesld"]],
        v_des=280.0, m_des=0.76, cf=o["Cf"], cf_des=o["CfDes"], cf_cr=o["CfCrz"],
        ground=[o["TOL"], o["LDL"], o["span"], o["length"]],
        apf={"cl": (a["V1"]["cl"] / KT, a["V2"]["cl"] / KT, a["M"]["cl"]),
             "cr": (a["V1"]["cr"] / KT, a["V2"]["cr"] / KT, a["M"]["cr"]),
             "des": (a["M"]["des"], a["V2"]["des"] / KT, a["V1"]["des"] / KT)},
    )
    pairs = [
        (opf_text(m), (ddir / "J2M___.OPF").read_text(encoding="latin-1")),
        (apf_text(m), (ddir / "J2M___.APF").read_text(encoding="latin-1")),
        (gpf_text(), (ddir / "BADA.GPF").read_text(encoding="latin-1")),
    ]
    for ours, theirs in pairs:
        cd_ours = [s for s in ours.splitlines() if s.startswith(("CD", "CC===", "CC====", "FI"))]
        cd_theirs = [s for s in theirs.splitlines() if s.startswith(("CD", "CC===", "CC====", "FI"))]
        if cd_ours != cd_theirs:
            for x, y in zip(cd_ours, cd_theirs, strict=False):
                if x != y:
                    print(f"  ours  : {x!r}\n  DUMMY : {y!r}")
            raise SystemExit("layout check against DUMMY failed")
    print("layout: re-rendered DUMMY J2M OPF/APF and GPF data lines match byte for byte")


def dummy_ratios(ddir: Path) -> None:
    """Print the DUMMY models' configuration ratios (cross-check of the assumptions)."""
    from pyBADA.bada3 import Parser

    print("\nDUMMY cross-check: CD0_x/CD0_CR, CD0_gear/CD0_CR, Vstall_x/Vstall_CR, CLmax_x, m_ref rule")
    for n in DUMMY_NAMES[:3]:
        o = Parser.parseOPF(str(ddir), n).iloc[0]
        cd0, vs, ms = o["CD0"], o["Vstall"], o["mass"]
        cl = {p: 2 * ms["reference"] * atm.G0 / (atm.RHO0_ISA * o["S"] * (vs[p] * KT) ** 2) for p in CLMAX}
        frac = (ms["reference"] - ms["minimum"]) / (ms["maximum"] - ms["minimum"])
        print(f"  {n}: CD0 " + " ".join(f"{p}={cd0[p] / cd0['CR']:.2f}" for p in CLMAX)
              + f" gear={cd0['GEAR_DOWN'] / cd0['CR']:.2f} | Vs " + " ".join(f"{vs[p] / vs['CR']:.3f}" for p in CLMAX)
              + " | CLmax " + " ".join(f"{cl[p]:.2f}" for p in CLMAX)
              + f" | (mref-mmin)/(mmax-mmin)={frac:.2f} Ctdes app/ld={o['CTdesapp']:.3f}/{o['CTdesld']:.3f}")


def self_check(models: list[Model]) -> None:
    """Parse every file with pyBADA (and viz_sim's parser if present); ROCD sanity."""
    try:
        from pyBADA.bada3 import Parser
    except ImportError:
        Parser = None
        print("pyBADA not installed: parser self-check skipped")
    ok = True
    if Parser is not None:
        syn = Parser.readSynonym(str(OUT_DIR))
        gpf = Parser.readGPF(str(OUT_DIR))
        assert len(gpf) == len(GPF_ROWS), "GPF row count"
        for m in models:
            o = Parser.parseOPF(str(OUT_DIR), m.stem).iloc[0]
            a = Parser.parseAPF(str(OUT_DIR), m.stem).iloc[0]
            checks = [
                syn.get(m.icao) == m.stem,
                o["ICAO"] == m.icao,
                o["engines"] == m.engine,
                o["numberOfEngines"] == m.n_eng,
                abs(o["MREF"] - m.mass["ref"]) < 0.01 * m.mass["ref"],
                abs(o["Ct"][0] - m.ct[0]) < 1e-3 * m.ct[0],
                abs(a["M"]["cl"] - m.apf["cl"][2]) < 1e-9,
                set(o["HLids"]) == set(CLMAX),
            ]
            if not all(checks):
                ok = False
                print(f"  pyBADA check FAILED for {m.stem}: {checks}")
        for code, (_, _, target) in SYNONYMS.items():
            ok &= syn.get(code) == target.ljust(6, "_")
        print(f"pyBADA: parsed {len(models)} OPF + {len(models)} APF, SYNONYM.NEW "
              f"({len(syn)} entries), BADA.GPF ({len(gpf)} rows): {'OK' if ok else 'FAILED'}")
    from viz_sim.performance.bada3 import load_bada_dir

    loaded = load_bada_dir(str(OUT_DIR))
    codes = [m.icao for m in models] + list(SYNONYMS)
    resolved = [loaded.resolve(code) for code in codes]
    ok &= len(loaded.models) == len(models) and len(resolved) == len(codes)
    print(f"viz_sim load_bada_dir: {len(loaded.models)} models, {len(loaded.synonyms)} "
          f"synonyms, resolved {len(resolved)} codes: {'OK' if ok else 'FAILED'}")
    ok &= check_calibration_with_viz_sim(models, loaded)

    print("\nROCD sanity: FL100, 290 KCAS, m_ref, ISA, max climb thrust (calibrated), clean polar")
    print(f"{'type':5} {'TAS kt':>7} {'T kN':>7} {'D kN':>7} {'CL':>5} {'ROCD fpm':>9}  flag")
    h, tas = 10000.0, float(cas_to_tas(290.0 * KT, 10000.0 * FT)) / KT
    for m in models:
        roc, thrust, drag = (float(x[0]) for x in rocd_fpm(m.airframe, m.ct, m.mass["ref"], h, tas))
        cl = 2 * m.mass["ref"] * atm.G0 / (float(atm.density(h * FT)) * (tas * KT) ** 2 * m.S)
        lo, hi = ROCD_BOUNDS[m.n_eng]
        flag = "" if lo <= roc <= hi else f"OUTLIER (expected {lo:.0f}-{hi:.0f})"
        ok &= not flag
        print(f"{m.icao:5} {tas:7.1f} {thrust / 1e3:7.1f} {drag / 1e3:7.1f} {cl:5.2f} "
              f"{roc:9.0f}  {flag}")
    if not ok:
        raise SystemExit("self-check failed")


README_BEGIN = "<!-- fleet-report:begin (written by bada/make_fleet.py) -->"
README_END = "<!-- fleet-report:end -->"


def check_calibration_with_viz_sim(models: list[Model], loaded) -> bool:
    """Fly the written files with viz_sim's fleet report (the same profiles and segments users get
    from ``viz-sim fleet-report``), compare with the calibration's own figures (unrounded values),
    print the tables, and write them and the picture into bada/README.md and bada/fleet_report.png."""
    from viz_sim.jobs.fleet_report import fleet_report, range_table, write_figure

    reports = fleet_report(loaded, [m.icao for m in models])
    worst = 0.0
    for m, rep in zip(models, reports, strict=True):
        flown = np.array([r["diff_pct"] for r in rep.rows], dtype=float)
        worst = max(worst, float(np.nanmax(np.abs(flown - 100.0 * np.array(m.calib_err)))))
    ok = worst < 2.0  # (5-digit coefficients; the final approach is the most sensitive segment)
    print(f"\nCalibration (unrounded) vs the written files flown by viz-sim fleet-report: max |diff| "
          f"{worst:.2f} percentage points: {'OK' if ok else 'FAILED'}")
    table = report_markdown(reports, range_table(reports))
    print(table)
    write_figure(reports, "viz-sim open fleet against WRAP ADS-B statistics (ISA, APF schedule)",
                 OUT_DIR / "fleet_report.png")
    readme = OUT_DIR / "README.md"
    text = readme.read_text(encoding="utf-8")
    if README_BEGIN in text and README_END in text:
        head, rest = text.split(README_BEGIN, 1)
        tail = rest.split(README_END, 1)[1]
        readme.write_text(f"{head}{README_BEGIN}\n{table}\n{README_END}{tail}", encoding="utf-8")
        print(f"wrote the report table into {readme} and {OUT_DIR / 'fleet_report.png'}")
    return ok


def report_markdown(reports, ranges) -> str:
    """The fleet report as markdown: per type the % difference from WRAP's mean per segment (* outside
    WRAP's 95 % range at m_ref), masses, reached altitude and climb time; then the per-segment ranges."""
    short = ["ic", "pre-CAS", "CAS", "Mach", "Mach", "CAS", "after CAS", "final"]
    head = ("| type | WRAP | m_ref t | " + " | ".join(f"cl {x}" for x in short[:4]) + " | "
            + " | ".join(f"de {x}" for x in short[4:]) + " | reached ft | WRAP cr_init / cr_max97 ft "
            "| 5-25k ft climb s (WRAP) | 25-5k ft descent s (WRAP) |")
    lines = [head, "|" + "---|" * (head.count("|") - 1)]
    for rep in reports:
        s = rep.summary
        cells = [f"{r['diff_pct']:+.1f}{'' if r['inside'] else '*'}" if r["diff_pct"] is not None else "-"
                 for r in rep.rows]
        lines.append(f"| {rep.code} | {rep.wrap.source} | {rep.masses_kg['ref'] / 1e3:.1f} | " + " | ".join(cells)
                     + f" | {s['climb_reached_ft']:.0f}"
                     f" | {s['wrap_cruise_init_ft']:.0f} / {s['wrap_cruise_max_hi_ft']:.0f}"
                     f" | {s['climb_5k_25k_s']:.0f} ({s['wrap_climb_5k_25k_s']:.0f})"
                     f" | {s['descent_25k_5k_s']:.0f} ({s['wrap_descent_25k_5k_s']:.0f}) |")
    lines += ["", "| segment | types | % diff from WRAP mean, min .. max | outside 95 % at m_ref | "
              "outside at m_min or m_max |", "|---|---|---|---|---|"]
    for r in ranges:
        lines.append(f"| {r['segment']} | {r['types']} | {r['diff_min_pct']:+.1f} .. {r['diff_max_pct']:+.1f} | "
                     f"{r['outside']} | {r['outside_any_mass']} |")
    return "\n".join(lines)


def print_fit_table(models: list[Model]) -> None:
    """Table of fit errors: relative RMS / max error in percent per type."""
    print("\nFit errors, relative RMS / max in % (thr_cl: the plain Ctc1-3 fit vs OpenAP climb thrust,")
    print("before the WRAP calibration; ff_cl: Cf1/Cf2 climb fuel flow; ff_cr: Cfcr*nominal vs OpenAP")
    print("cruise fuel flow; ff_idle: Cf3/Cf4 vs OpenAP idle). T/T_OpenAP: the calibrated max climb")
    print("thrust over the plain fit at " + "/".join(f"{h:.0f}" for h in CLIMB_ANCHORS_FT) + " ft")
    keys = ["thr_cl", "ff_cl", "ff_cr", "ff_idle"]
    print(f"| {'type':4} | " + " | ".join(f"{k:>11}" for k in keys) + " | T/T_OpenAP     | m_ref t | stage km "
          "| polar | WRAP | notes")
    print("|------|" + "|".join("-" * 13 for _ in keys)
          + "|----------------|---------|----------|-------|------|------")
    for m in models:
        print(f"| {m.icao:4} | " + " | ".join(f"{m.fits[k]!s:>11}" for k in keys)
              + f" | {'/'.join(f'{x:.2f}' for x in m.thrust_scale):14} | {m.mass['ref'] / 1e3:7.1f} "
              f"| {m.mass['stage_km']:8.0f} | {m.polar_src:5} | {m.wrap_src:4} | {'; '.join(m.notes)}")


def print_model_table(models: list[Model]) -> None:
    """Key generated values per type."""
    print(f"\n{'type':5} {'mref t':>7} {'S m2':>6} {'CD0':>6} {'CD2':>6} {'Vs CR/LD kt':>12} "
          f"{'Ctc1 kN':>8} {'Ctc2':>7} {'Ctc3':>10} {'Hp_des':>7} {'Hmax':>6} {'Gw':>6} {'Gt':>7} "
          f"{'Cf1':>6} {'Cf2':>6} {'Cf3':>6} {'Cf4':>7} {'Cfcr':>5}  APF cl/cr/des")
    for m in models:
        c = m.configs
        print(f"{m.icao:5} {m.mass['ref'] / 1e3:7.1f} {m.S:6.1f} {c['CR'][2]:6.3f} {c['CR'][3]:6.3f} "
              f"{c['CR'][1]:5.0f}/{c['LD'][1]:5.0f} {m.ct[0] / 1e3:8.1f} {m.ct[1]:7.0f} {m.ct[2]:10.3e} "
              f"{m.ct_des[2]:7.0f} {m.hmax:6.0f} {m.gw:6.3f} {m.gt:7.1f} {m.cf[0]:6.3f} {m.cf[1]:6.0f} "
              f"{m.cf_des[0]:6.2f} {m.cf_des[1]:7.0f} {m.cf_cr:5.3f}  "
              f"{m.apf['cl'][1]:.0f}/M{m.apf['cl'][2]:.2f} {m.apf['cr'][1]:.0f}/M{m.apf['cr'][2]:.2f} "
              f"M{m.apf['des'][0]:.2f}/{m.apf['des'][1]:.0f}")


def print_own_ratios(models: list[Model]) -> None:
    """Our configuration ratios, for comparison with the DUMMY cross-check."""
    print("\nOurs: CD0_x/CD0_CR, gear/CD0_CR, CD2_LD/CD2_CR, Vstall_x/Vstall_CR (IC, TO fixed by CLmax: "
          + " ".join(f"{p}={math.sqrt(CLMAX['CR'] / CLMAX[p]):.3f}" for p in ("IC", "TO")) + "; AP, LD from WRAP)")
    for m in models:
        c = m.configs
        cd0 = c["CR"][2]
        print(f"  {m.icao}: " + " ".join(f"{p}={c[p][2] / cd0:.2f}" for p in CLMAX)
              + f" gear={m.cd0_gear / cd0:.2f} CD2_LD/CR={c['LD'][3] / c['CR'][3]:.2f} Vs "
              + " ".join(f"{p}={c[p][1] / c['CR'][1]:.3f}" for p in ("AP", "LD")))


def main() -> None:
    """Build every model, write all files, print tables, self-check."""
    ddir = dummy_dir()
    if ddir is not None:
        check_layout_against_dummy(ddir)
    models = []
    with multiprocessing.get_context("spawn").Pool(min(2, os.cpu_count() or 1)) as pool:
        for m in pool.imap(build_model, TYPES):  # (in TYPES order: the output does not change)
            models.append(m)
            print(f"{m.icao}: m_ref {m.mass['ref'] / 1e3:.1f} t, V_cl1 {m.apf['cl'][0]:.0f} kt, Hp_des "
                  f"{m.ct_des[2]:.0f} ft, segment errors % " + " ".join(f"{100 * e:+.1f}" for e in m.calib_err),
                  flush=True)
    for m in models:
        (OUT_DIR / f"{m.stem}.OPF").write_text(opf_text(m), encoding="latin-1")
        (OUT_DIR / f"{m.stem}.APF").write_text(apf_text(m), encoding="latin-1")
    (OUT_DIR / "SYNONYM.NEW").write_text(synonym_text(models), encoding="latin-1")
    (OUT_DIR / "BADA.GPF").write_text(gpf_text(), encoding="latin-1")
    print(f"wrote {len(models)} OPF/APF pairs, SYNONYM.NEW, BADA.GPF to {OUT_DIR}")
    print_fit_table(models)
    print_model_table(models)
    if ddir is not None:
        dummy_ratios(ddir)
    print_own_ratios(models)
    self_check(models)


if __name__ == "__main__":
    main()
