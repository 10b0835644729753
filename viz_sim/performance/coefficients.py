"""Per-type BADA 3 coefficients gathered into arrays, so physics does ``coef.x`` on all aircraft.

Build one :class:`Coefficients` for the types in use with :func:`gather`, then index it per aircraft
with :meth:`Coefficients.take` (a gather, once per fleet, never a lookup per aircraft per step).
GPF values that the physics needs are converted to SI once in :class:`GlobalValues`.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from viz_sim import units
from viz_sim.performance.codes import AP, CONFIGS, CR, ENGINE_CODES, IC, JET, LD, PISTON, TO, TURBOPROP
from viz_sim.performance.model import AircraftModel
from viz_sim.physics.airspeed import crossover_altitude
from viz_sim.physics.jit import record_view

__all__ = ["AP", "CR", "IC", "JET", "LD", "PISTON", "TO", "TURBOPROP", "CONFIG_INDEX", "Coefficients",
           "GlobalValues", "GLOB_DTYPE", "COEF_DTYPE", "gather"]
CONFIG_INDEX = {name: i for i, name in enumerate(CONFIGS)}


#: the GPF values compiled code reads (SI), one record; see :class:`GlobalValues`
GLOB_DTYPE = np.dtype([("h_max_to", np.float64), ("h_max_ic", np.float64), ("h_max_app", np.float64),
                       ("h_max_ld", np.float64), ("c_v_min", np.float64), ("c_v_min_to", np.float64),
                       ("v_dcl", np.float64, (8,)), ("v_ddes", np.float64, (7,))], align=True)


@dataclass(frozen=True)
class GlobalValues:
    """The BADA 3 GPF values used by the performance model, in SI (file: ft, kt, ft/s^2)."""

    h_max_to_m: float
    h_max_ic_m: float
    h_max_app_m: float
    h_max_ld_m: float
    c_v_min: float
    c_v_min_to: float
    v_dcl_ms: tuple[float, ...]  # V_cl_1..V_cl_8 speed increments
    v_ddes_ms: tuple[float, ...]  # V_des_1..V_des_7
    c_red: tuple[float, float, float]  # reduced climb power per engine code (jet, turbo, piston)
    acc_long_max_ms2: float
    bank_nom_to_ld_rad: float
    bank_nom_rad: float

    @classmethod
    def from_gpf(cls, gpf) -> GlobalValues:
        """Read the values from a parsed GPF (:class:`viz_sim.performance.bada3.GlobalParameters`)."""
        ft, kt = units.FT, units.KT
        return cls(
            h_max_to_m=gpf.get("H_max_to", phase="to") * ft,
            h_max_ic_m=gpf.get("H_max_ic", phase="ic") * ft,
            h_max_app_m=gpf.get("H_max_app", phase="app") * ft,
            h_max_ld_m=gpf.get("H_max_ld", phase="lnd") * ft,
            c_v_min=gpf.get("C_v_min", phase="cl"),
            c_v_min_to=gpf.get("C_v_min_to", phase="to"),
            v_dcl_ms=tuple(
                gpf.get(f"V_cl_{i}", engine="jet" if i <= 5 else "turbo", phase="cl") * kt
                for i in range(1, 9)
            ),
            v_ddes_ms=tuple(
                gpf.get(f"V_des_{i}", engine="jet" if i <= 4 else "piston", phase="des") * kt
                for i in range(1, 8)
            ),
            c_red=(
                gpf.get("C_red_jet", engine="jet", phase="cl"),
                gpf.get("C_red_turbo", engine="turbo", phase="cl"),
                gpf.get("C_red_piston", engine="piston", phase="cl"),
            ),
            acc_long_max_ms2=gpf.get("acc_long_max", phase="cr") * units.FPS2,
            bank_nom_to_ld_rad=gpf.get("ang_bank_nom", phase="to") * units.DEG,
            bank_nom_rad=gpf.get("ang_bank_nom", phase="cr") * units.DEG,
        )

    def table(self) -> np.ndarray:
        """The values compiled code reads, as a one-record array (``gv = table[0]``; ``gv.c_v_min``,
        ``gv.v_dcl[k]``)."""
        rec = record_view(np.zeros(1, dtype=GLOB_DTYPE))
        rec[0] = (self.h_max_to_m, self.h_max_ic_m, self.h_max_app_m, self.h_max_ld_m, self.c_v_min,
                  self.c_v_min_to, self.v_dcl_ms, self.v_ddes_ms)
        return rec


@dataclass(frozen=True)
class Coefficients:
    """Struct of arrays, one element per type (or per aircraft after :meth:`take`)."""

    engine: np.ndarray  # ENGINE_CODES
    mass_ref: np.ndarray
    mass_min: np.ndarray
    mass_max: np.ndarray
    mass_grad: np.ndarray
    vmo: np.ndarray
    mmo: np.ndarray
    hmo: np.ndarray
    hmax: np.ndarray
    temp_grad: np.ndarray
    wing_area: np.ndarray
    vstall: np.ndarray  # (n, 5) in CONFIGS order, at the reference mass
    cd0: np.ndarray  # (n, 5); LD includes the gear-down increment
    cd2: np.ndarray  # (n, 5)
    ctc1: np.ndarray
    ctc2: np.ndarray
    ctc3: np.ndarray
    ctc4: np.ndarray
    ctc5: np.ndarray
    ctdes_low: np.ndarray
    ctdes_high: np.ndarray
    hp_des: np.ndarray  # raised to H_max_app where AP/LD data exist (BADA 3.7-9 note)
    ctdes_app: np.ndarray
    ctdes_ld: np.ndarray
    v_cl1: np.ndarray
    v_cl2: np.ndarray
    m_cl: np.ndarray
    v_cr1: np.ndarray
    v_cr2: np.ndarray
    m_cr: np.ndarray
    m_des: np.ndarray
    v_des2: np.ndarray
    v_des1: np.ndarray
    c_red: np.ndarray
    # fuel (BADA 3.9): cf1 in the file's unit (jet kg/(min kN), turboprop kg/(min kN kt), piston
    # kg/min), cf2 kt, cf3 kg/min, cf4 m (the file's ft), cfcr dimensionless
    cf1: np.ndarray
    cf2: np.ndarray
    cf3: np.ndarray
    cf4: np.ndarray
    cfcr: np.ndarray
    non_clean: np.ndarray  # 1 where the model has approach and landing data (else those fly clean)
    # derived once per type: the crossover altitudes of the climb, cruise and descent schedules (m)
    h_x_cl: np.ndarray
    h_x_cr: np.ndarray
    h_x_des: np.ndarray

    def table(self) -> np.ndarray:
        """The same values as one structured array, a record per aircraft with these fields: the form
        compiled code takes (``co[i].ctc1``, ``co[i].cd0[config]``). One array, not a tuple of them:
        a function of one aircraft then receives a single argument, however many fields there are."""
        out = record_view(np.zeros(len(self), dtype=COEF_DTYPE))
        for f in fields(self):
            out[f.name] = getattr(self, f.name)
        return out

    def take(self, index) -> Coefficients:
        """Gather rows: ``coef.take(type_index)`` gives one row per aircraft."""
        index = np.asarray(index, dtype=np.intp)
        return Coefficients(**{f.name: getattr(self, f.name)[index] for f in fields(self)})

    def __len__(self) -> int:
        return len(self.engine)


def gather(models: list[AircraftModel], glob: GlobalValues, schedule: str = "AV") -> Coefficients:
    """Stack the models' coefficients (with the APF line ``schedule``) into arrays.

    BADA 3 user manual 3.6: where a model has no approach or landing data (CD0 = 0), the clean
    polar is used; the landing polar's CD0 includes the gear-down increment (Eq. 3.6-3).
    """
    cols: dict[str, list] = {f.name: [] for f in fields(Coefficients)}
    for m in models:
        s = m.schedules.get(schedule) or next(iter(m.schedules.values()))
        cr = m.configs["CR"]
        vst, cd0, cd2 = [], [], []
        for name in CONFIGS:
            c = m.configs.get(name, cr)
            missing = c.cd0 == 0.0 or c.cd2 == 0.0
            vst.append(c.vstall_ms if c.vstall_ms > 0 else cr.vstall_ms)
            cd0.append(cr.cd0 if missing else c.cd0 + (m.cd0_gear if name == "LD" else 0.0))
            cd2.append(cr.cd2 if missing else c.cd2)
        has_non_clean = all(m.configs[c].cd0 > 0 for c in ("AP", "LD")) and m.cd0_gear > 0
        hp_des = max(m.hp_des_m, glob.h_max_app_m) if has_non_clean else m.hp_des_m
        engine = ENGINE_CODES[m.engine_type]
        row = dict(
            engine=engine, mass_ref=m.mass_ref_kg, mass_min=m.mass_min_kg,
            mass_max=m.mass_max_kg, mass_grad=m.mass_grad_m, vmo=m.vmo_ms, mmo=m.mmo,
            hmo=m.hmo_m, hmax=m.hmax_m, temp_grad=m.temp_grad_m_per_k,
            wing_area=m.wing_area_m2, vstall=vst, cd0=cd0, cd2=cd2, ctc1=m.ctc1,
            ctc2=m.ctc2_m, ctc3=m.ctc3, ctc4=m.ctc4_k, ctc5=m.ctc5_per_k,
            ctdes_low=m.ctdes_low, ctdes_high=m.ctdes_high, hp_des=hp_des,
            ctdes_app=m.ctdes_app, ctdes_ld=m.ctdes_ld,
            v_cl1=s.v_cl1_ms, v_cl2=s.v_cl2_ms, m_cl=s.m_cl, v_cr1=s.v_cr1_ms,
            v_cr2=s.v_cr2_ms, m_cr=s.m_cr, m_des=s.m_des, v_des2=s.v_des2_ms,
            v_des1=s.v_des1_ms, c_red=glob.c_red[engine],
            cf1=m.cf1, cf2=m.cf2_kt, cf3=m.cf3_kg_min, cf4=m.cf4_ft * units.FT, cfcr=m.cfcr,
            non_clean=1.0 if has_non_clean else 0.0,
        )
        for k, v in row.items():
            cols[k].append(v)
    arrays = {k: np.asarray(v, dtype=np.int8 if k == "engine" else float) for k, v in cols.items()
              if not k.startswith("h_x_")}
    for name, cas, mach in (("cl", "v_cl2", "m_cl"), ("cr", "v_cr2", "m_cr"), ("des", "v_des2", "m_des")):
        arrays[f"h_x_{name}"] = crossover_altitude(arrays[cas], arrays[mach]).reshape(-1)
    return Coefficients(**arrays)


#: the record of one aircraft in :meth:`Coefficients.table`: the dataclass's fields, (5,) for the
#: per-configuration ones
COEF_DTYPE = np.dtype([(f.name, np.int64 if f.name == "engine" else np.float64,
                        (len(CONFIGS),) if f.name in ("vstall", "cd0", "cd2") else ())
                       for f in fields(Coefficients)], align=True)
