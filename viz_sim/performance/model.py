"""Typed BADA 3 aircraft model (one OPF + its APF), in SI units.

The parser (:mod:`viz_sim.performance.bada3`) converts BADA's file units (t, kt, ft, ...) with
:mod:`viz_sim.units` into the SI fields below; the thrust coefficients keep BADA's meaning but are
converted so that altitudes are in metres and speeds in m/s (see each field).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from viz_sim.performance.codes import CONFIGS  # noqa: F401 - the OPF block's order, re-exported


@dataclass(frozen=True)
class AeroConfig:
    """One OPF configuration row: BADA 3 user manual section 3.5 (drag) and 3.6 (stall speed)."""

    name: str  # "CR", "IC", "TO", "AP", "LD"
    label: str  # the OPF's own name, e.g. "Clean", "Flap05"
    vstall_ms: float  # stall CAS, m/s
    cd0: float
    cd2: float


@dataclass(frozen=True)
class SpeedSchedule:
    """One APF line (LO, AV or HI mass): BADA 3 user manual section 4 (ARPM), CAS in m/s."""

    mass_class: str  # "LO", "AV", "HI"
    v_cl1_ms: float  # climb CAS below 10,000 ft
    v_cl2_ms: float  # climb CAS above 10,000 ft up to the crossover
    m_cl: float  # climb Mach above the crossover
    v_cr1_ms: float
    v_cr2_ms: float
    m_cr: float
    m_des: float
    v_des2_ms: float  # descent CAS above 10,000 ft (below the crossover)
    v_des1_ms: float  # descent CAS below 10,000 ft


@dataclass(frozen=True)
class AircraftModel:
    """A BADA 3 aircraft model (OPF + APF). SI units: kg, m, m/s, N, K.

    Thrust coefficient conventions (BADA 3 user manual Eq. 3.7-1..3.7-9) with SI altitudes:
    jet ``T = ctc1 * (1 - h/ctc2_m + ctc3_per_m2 * h^2)``; turboprop ``T = ctc1/V_kt*(1-h/ctc2_m)+ctc3``
    (ctc1 stays in kt*N, as in the file, because BADA's turboprop formula uses TAS in kt);
    piston ``T = ctc1*(1-h/ctc2_m) + ctc3/V_kt`` (ctc3 in kt*N).
    """

    code: str  # model file stem, e.g. "J2M___" or "A320__"
    file: str  # path of the OPF file
    n_engines: int
    engine_type: str  # "Jet", "Turboprop" or "Piston"
    wake: str  # "L", "M", "H", "J"
    # masses (BADA 3 section 3.4)
    mass_ref_kg: float
    mass_min_kg: float
    mass_max_kg: float
    max_payload_kg: float
    mass_grad_m: float  # G_w: altitude gain per kg above reference, m/kg (file: ft/kg)
    # flight envelope (section 3.5)
    vmo_ms: float  # CAS
    mmo: float
    hmo_m: float  # maximum operating altitude
    hmax_m: float  # max altitude at MTOW in ISA (h_max in the file)
    temp_grad_m_per_k: float  # G_t (file: ft/K)
    # aerodynamics (section 3.6)
    wing_area_m2: float
    clbo: float
    k_buffet: float
    cm16: float
    configs: dict[str, AeroConfig]
    cd0_gear: float  # landing-gear CD0 increment (the OPF's Gear DOWN row)
    # engine thrust (section 3.7)
    ctc1: float
    ctc2_m: float
    ctc3: float  # jet: 1/m^2; turboprop: N; piston: kt*N
    ctc4_k: float
    ctc5_per_k: float
    ctdes_low: float
    ctdes_high: float
    hp_des_m: float
    ctdes_app: float
    ctdes_ld: float
    vdes_ref_ms: float  # reference descent CAS
    mdes_ref: float
    # fuel (section 3.9), kept in BADA's own units as the file gives them
    cf1: float  # jet: kg/(min*kN); turboprop: kg/(min*kN*kt); piston: kg/min
    cf2_kt: float
    cf3_kg_min: float
    cf4_ft: float
    cfcr: float
    # ground (section 3.10)
    tol_m: float
    ldl_m: float
    span_m: float
    length_m: float
    schedules: dict[str, SpeedSchedule] = field(default_factory=dict)  # "LO", "AV", "HI"
    header: tuple[str, ...] = ()  # the OPF's comment lines before the data (provenance)
