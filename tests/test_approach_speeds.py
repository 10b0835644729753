"""The speeds down a final approach (viz_sim/performance/approach_speeds.py): a deceleration at the
longitudinal acceleration limit against its closed form, and the time to go against the simulator's
own step flying the glide path (the path the analytic capacity's speed profiles stand for)."""

from __future__ import annotations

import numpy as np
import pytest
from test_stepper import FT, GEOD, KT, LANDED, NM, declination_deg, fly, header

from viz_sim.performance.approach_speeds import final_approach_cas, time_to_go_s
from viz_sim.performance.bada3 import load_bada_dir
from viz_sim.performance.coefficients import GlobalValues, gather
from viz_sim.sim.guidance import glide_path_height


@pytest.fixture(scope="module")
def fleet():
    bada = load_bada_dir()
    glob = GlobalValues.from_gpf(bada.gpf)
    models = [bada.resolve("A320"), bada.resolve("B772")]
    coef = gather(models, glob)
    return bada, glob, coef, np.asarray(coef.mass_min) + 0.4 * (np.asarray(coef.mass_max) - np.asarray(coef.mass_min))


@pytest.mark.parametrize("headwind_kt", [0.0, 35.0])
def test_a_step_down_in_speed_is_a_constant_deceleration(fleet, headwind_kt):
    """Level at the threshold's height out to 15 km, at 2,500 ft beyond: the schedule's 2,000-3,000 ft
    speed v_hi drops to the threshold speed v_lo at 15 km, reached at acc_long_max a in
    (v_hi - v_lo) / a, over (v_hi^2 - v_lo^2) / (2 a) - w (v_hi - v_lo) / a of ground in a headwind
    w (at sea level TAS = CAS); the time to go from 15 km is that plus the rest at v_lo - w on the
    ground (closed form, to 0.2 s)."""
    _, glob, coef, mass = fleet
    w = headwind_kt * KT
    grid = np.arange(0.0, 20000.0 + 1.0, 5.0)
    height = np.where(grid <= 15000.0, 0.0, 2500.0 * FT)
    cas = final_approach_cas(coef, glob, mass, grid, height, headwind_ms=w)
    t = time_to_go_s(grid, height, cas, headwind_ms=w)
    a = glob.acc_long_max_ms2
    k15 = int(np.flatnonzero(grid == 15000.0)[0])
    for j in range(2):
        v_hi, v_lo = cas[j, -1], cas[j, 0]
        assert 30 * KT < v_hi - v_lo < 60 * KT  # (BADA's increments: +50 kt against +5 kt)
        d = (v_hi**2 - v_lo**2) / (2 * a) - w * (v_hi - v_lo) / a
        assert t[j, k15] == pytest.approx((v_hi - v_lo) / a + (15000.0 - d) / (v_lo - w), abs=0.2)
        # the speed never rises inbound, and is the threshold speed once the deceleration is over
        assert np.all(np.diff(cas[j]) >= -1e-9)
        assert np.allclose(cas[j, grid < 15000.0 - d - 50.0], v_lo)


def test_the_time_to_go_is_what_the_step_flies_down_the_glide_path(fleet):
    """An A320 and a B772 on the extended centreline 12 NM out, on the 3 deg glide path at the
    schedule's speed there, cleared for the approach: the simulator's step (lateral and vertical
    guidance, the speed law, the TAS of the atmosphere, WGS-84 positions measured with pyproj) takes
    within 0.5 % (and 1 s) of the analytic time to go from 12, 8, 5 and 2 NM to the threshold."""
    bada, glob, coef, mass = fleet
    grid = np.arange(0.0, 12.5 * NM, 10.0)
    height = glide_path_height(grid, np.radians(3.0))
    cas = final_approach_cas(coef, glob, mass, grid, height)
    t_model = time_to_go_s(grid, height, cas)
    lat_t, lon_t, course_mag = 50.0, 5.0, 270.0
    course_true = course_mag + declination_deg(lat_t, lon_t, 0.0)
    lon0, lat0, _ = GEOD.fwd(lon_t, lat_t, course_true + 180.0, 12.0 * NM)
    k12 = int(np.searchsorted(grid, 12.0 * NM))
    rwy = (f"runways:\n  27:\n    threshold: {{lat_deg: {lat_t}, lon_deg: {lon_t}}}\n    elevation_ft: 0\n"
           f"    course_mag_deg: {course_mag}\n    glide_deg: 3.0\n")
    text = header(600, rwy)
    for k, code in enumerate(("A320", "B772")):
        text += (f"  - callsign: F{k}\n    type: {code}\n    phase: descent\n"
                 f"    position: {{lat_deg: {lat0}, lon_deg: {lon0}, alt_ft: {height[k12] / FT:.0f}}}\n"
                 f"    heading_mag_deg: {course_mag}\n    ias_kt: {cas[k, k12] / KT:.1f}\n"
                 f"    mass_kg: {mass[k]:.0f}\n    commands:\n      - {{t_s: 0, approach: '27'}}\n")
    _, _, r = fly(bada, text)
    for j in range(2):
        n = int(np.flatnonzero(r["phase"][:, j] == LANDED)[0])
        _, _, dist = GEOD.inv(np.full(n, lon_t), np.full(n, lat_t), np.degrees(r["lon"][:n, j]),
                              np.degrees(r["lat"][:n, j]))
        # (the threshold crossing between the last step before it and the first after)
        t_land = r["t"][n - 1] + dist[n - 1] / (dist[n - 2] - dist[n - 1]) * (r["t"][n - 1] - r["t"][n - 2])
        for x_nm in (12.0, 8.0, 5.0, 2.0):
            t_at = float(np.interp(-x_nm * NM, -dist, r["t"][:n]))
            flown = t_land - t_at
            model = float(np.interp(x_nm * NM, grid, t_model[j]))
            assert flown == pytest.approx(model, rel=0.005, abs=1.0), (j, x_nm, flown, model)
