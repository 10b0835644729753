"""The open fleet's final approach as flown, against real flights: every type with WRAP data, flown
by the simulator's step down the glide path in calm ISA at a typical WRAP flight's landing mass, holds
a mean CAS over the last 2 NM before the threshold (pyproj's WGS-84 distance) within 5 % of WRAP's
mean final-approach airspeed (``fa_va_avg``, OpenAP's WRAP: ADS-B statistics, an independent source).

BADA's law there is C_v_min V_stall,LD + V_des,1 (user manual 4.3): the open fleet's V_stall,LD
carries the speed (``bada/make_fleet.py:landing_stall_kt``). With the old fixed CLmax_LD = 2.80 at
the take-off mass m_ref, the B738 flew 7.6 % and the B744 14 % below WRAP."""

import importlib.util
import sys
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("openap")

from test_stepper import FT, GEOD, KT, LANDED, NM, declination_deg, fly, header  # noqa: E402

from viz_sim.jobs.fleet_report import select_types  # noqa: E402
from viz_sim.performance.bada3 import load_bada_dir  # noqa: E402

THR_LAT, THR_LON, ELEV_FT, COURSE_MAG, GLIDE_DEG = 50.0, 5.0, 100.0, 270.0, 3.0
START_NM, LAST_NM, TOLERANCE = 8.0, 2.0, 0.05
MAKE_FLEET = Path(__file__).resolve().parents[1] / "bada" / "make_fleet.py"


def _make_fleet():
    spec = importlib.util.spec_from_file_location("make_fleet", MAKE_FLEET)
    mod = importlib.util.module_from_spec(spec)
    sys.modules.setdefault("make_fleet", mod)  # (its dataclasses look their module up)
    spec.loader.exec_module(mod)
    return mod


def landing_mass_kg(mf, code: str) -> float:
    """A typical WRAP flight's landing mass (OEW + 0.82 max payload + reserve: m_ref less the trip
    fuel of WRAP's mean stage length), by the open fleet's own mass rule (bada/README.md)."""
    import openap
    from openap import prop

    c = code.lower()
    return mf.derive_masses(prop.aircraft(c), openap.WRAP(c), openap.FuelFlow(c, use_synonym=True))["landing"]


@pytest.fixture(scope="module")
def flown():
    """Every type on the extended centreline 8 NM out, on the glide path at 180 kt, cleared for the
    approach at t = 0; per type: (mean CAS kt over the last 2 NM, WRAP's mean kt)."""
    bada = load_bada_dir()
    chosen = select_types(bada)
    mf = _make_fleet()
    course_true = COURSE_MAG + declination_deg(THR_LAT, THR_LON, 0.0)
    lon0, lat0, _ = GEOD.fwd(THR_LON, THR_LAT, course_true + 180.0, START_NM * NM)
    alt_ft = ELEV_FT + START_NM * NM * np.tan(np.radians(GLIDE_DEG)) / FT
    rwy = (f"runways:\n  27:\n    threshold: {{lat_deg: {THR_LAT}, lon_deg: {THR_LON}}}\n"
           f"    elevation_ft: {ELEV_FT}\n    course_mag_deg: {COURSE_MAG}\n    glide_deg: {GLIDE_DEG}\n")
    text = header(420, rwy)
    for k, (code, _stem, _w) in enumerate(chosen):
        text += (f"  - callsign: F{k:02d}\n    type: {code}\n    phase: descent\n"
                 f"    position: {{lat_deg: {lat0}, lon_deg: {lon0}, alt_ft: {alt_ft:.0f}}}\n"
                 f"    heading_mag_deg: {COURSE_MAG}\n    ias_kt: 180\n"
                 f"    mass_kg: {landing_mass_kg(mf, code):.0f}\n"
                 "    commands:\n      - {t_s: 0, approach: '27'}\n")
    _, _, r = fly(bada, text)
    out = {}
    for j, (code, _stem, w) in enumerate(chosen):
        landed = np.flatnonzero(r["phase"][:, j] == LANDED)
        assert landed.size, f"{code} never landed"
        n = int(landed[0])
        _, _, dist = GEOD.inv(np.full(n, THR_LON), np.full(n, THR_LAT), np.degrees(r["lon"][:n, j]),
                              np.degrees(r["lat"][:n, j]))
        last = dist <= LAST_NM * NM
        assert last.sum() > 20
        out[code] = (float(r["ias"][:n, j][last].mean()) / KT, w.speeds["final_approach"].mean / KT)
    return out


def test_every_type_flies_wraps_final_approach_speed(flown):
    """Each type's mean CAS over the last 2 NM is within 5 % of WRAP's mean final-approach airspeed
    (WRAP's figure is an airspeed near the ground, read as the CAS: at 100 ft in ISA the two differ
    by 0.15 %)."""
    assert len(flown) >= 35
    off = {code: f"{v:.1f} kt vs WRAP {ref:.1f} kt ({100 * (v / ref - 1):+.1f} %)"
           for code, (v, ref) in flown.items() if abs(v / ref - 1.0) > TOLERANCE}
    assert not off, off


def test_the_fleet_is_not_merely_inside_on_average(flown):
    """The fleet's mean difference is small too (the calibration is per type, not one fleet factor)."""
    diffs = np.array([v / ref - 1.0 for v, ref in flown.values()])
    assert abs(diffs.mean()) < 0.02
