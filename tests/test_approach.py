"""The approach's vertical law against geometry: the glide path at the runway's angle (pyproj's
WGS-84 distance to the threshold times tan(glide), not the simulator's own geometry), the paper's
direct glide, and landing exactly on the threshold; and the same waypoints and landings at
dt = 1, 5 and 20 s."""

import numpy as np
import pytest
from test_stepper import FT, GEOD, LANDED, NM, declination_deg, flight, fly, header

from viz_sim.performance.bada3 import load_bada_dir

THR_LAT, THR_LON, ELEV_FT, COURSE_MAG = 50.0, 5.0, 300.0, 270.0


@pytest.fixture(scope="module")
def bada():
    return load_bada_dir()


def approach(bada, alt_ft, dist_nm=12.0, mode=None, glide=3.0, duration=900):
    """One A320 on the extended centreline ``dist_nm`` out at ``alt_ft``, cleared at t = 0."""
    course_true = COURSE_MAG + declination_deg(THR_LAT, THR_LON, 0.0)
    lon0, lat0, _ = GEOD.fwd(THR_LON, THR_LAT, course_true + 180.0, dist_nm * NM)
    rwy = (f"runways:\n  27:\n    threshold: {{lat_deg: {THR_LAT}, lon_deg: {THR_LON}}}\n"
           f"    elevation_ft: {ELEV_FT}\n    course_mag_deg: {COURSE_MAG}\n    glide_deg: {glide}\n"
           + (f"    approach_mode: {mode}\n" if mode else ""))
    text = header(duration, rwy) + flight("L1", lat0, lon0, alt_ft, COURSE_MAG, phase="descent", ias=180,
                                         commands=["{t_s: 0, approach: '27'}"])
    _, _, r = fly(bada, text)
    landed = np.flatnonzero(r["phase"][:, 0] == LANDED)
    assert landed.size, "never landed"
    k = int(landed[0])
    _, _, dist = GEOD.inv(np.full(k + 1, THR_LON), np.full(k + 1, THR_LAT), np.degrees(r["lon"][:k + 1, 0]),
                          np.degrees(r["lat"][:k + 1, 0]))
    h_ft = r["h"][:k + 1, 0] / FT
    path_ft = ELEV_FT + dist * np.tan(np.radians(glide)) / FT
    return r, k, dist, h_ft, path_ft


def _lands_on_threshold(r, k, dist, h_ft):
    assert abs(h_ft[k] - ELEV_FT) <= 3.0
    assert dist[k] <= 30.0
    assert (r["h"][k - 1, 0] - r["h"][k, 0]) <= abs(r["vv"][k - 1, 0]) * 1.0 + 3 * FT  # glided, not snapped


def test_below_the_glide_path_holds_altitude_then_follows_it(bada):
    """Cleared at 2,000 ft 12 NM out (the 3 deg path is at ~4,100 ft there): level until the path
    comes down to it, then on the path (within 30 ft, by pyproj distance) to the threshold."""
    r, k, dist, h_ft, path_ft = approach(bada, 2000.0)
    dev = h_ft - path_ft
    # the capture starts within the path's rate x 20 s of it: 95 m/s x tan(3 deg) x 20 s ~ 330 ft
    far_below = dev < -400.0
    assert far_below[:60].all()
    np.testing.assert_allclose(h_ft[far_below], 2000.0, atol=0.5)
    on = np.flatnonzero(np.abs(dev) < 30.0)
    # the level meets the path 5.3 NM out; the 20 s capture has it within 30 ft of the path ~1 NM later
    assert on.size and dist[on[0]] > 3.5 * NM
    after = slice(on[0] + 30, k)  # after the capture
    assert np.abs(dev[after]).max() < 30.0
    # along the path the descent angle is the runway's: dh/ds = tan(3 deg)
    s = dist[after]
    slope = np.polyfit(s, h_ft[after] * FT, 1)[0]
    assert slope == pytest.approx(np.tan(np.radians(3.0)), rel=0.02)
    _lands_on_threshold(r, k, dist, h_ft)


def test_above_the_glide_path_descends_to_it_first(bada):
    """Cleared 1,500 ft above the path: the deviation falls steadily until it is on the path (at most
    twice the path's rate), well before the last 20 s, then it lands on the threshold."""
    r, k, dist, h_ft, path_ft = approach(bada, 5600.0, dist_nm=12.0)
    dev = h_ft - path_ft
    assert dev[0] > 1400.0
    on = np.flatnonzero(np.abs(dev) < 30.0)
    assert on.size and dist[on[0]] > 2 * NM
    assert np.all(np.diff(dev[:on[0]]) < 0.5)  # no climbing back, no overshoot before the capture
    assert np.abs(dev[on[0]:k - 25]).max() < 30.0
    _lands_on_threshold(r, k, dist, h_ft)


def test_direct_mode_is_the_papers_straight_glide(bada):
    """approach_mode: direct glides from wherever the clearance finds the aircraft straight to the
    threshold: the height falls linearly with the distance from the start to the end."""
    r, k, dist, h_ft, _ = approach(bada, 2000.0, mode="direct")
    line = ELEV_FT + (2000.0 - ELEV_FT) * dist / dist[0]
    assert np.abs(h_ft[5:k] - line[5:k]).max() < 20.0
    _lands_on_threshold(r, k, dist, h_ft)


def test_glide_angle_is_the_runways(bada):
    """A 4.5 deg runway: the path flown is steeper in proportion."""
    r, k, dist, h_ft, path_ft = approach(bada, 2000.0, glide=4.5)
    on = np.flatnonzero(np.abs(h_ft - path_ft) < 30.0)
    after = slice(on[0] + 30, k)
    slope = np.polyfit(dist[after], h_ft[after] * FT, 1)[0]
    assert slope == pytest.approx(np.tan(np.radians(4.5)), rel=0.02)
    _lands_on_threshold(r, k, dist, h_ft)


def test_the_step_size_changes_no_sequencing_or_landing(bada):
    """The arrival stream (routes onto the centreline, approach clearances, glide-path landings) at
    dt = 1, 5 and 20 s: every flight passes the same waypoints in the same order and the same
    flights land (no constant of the step assumes dt = 1 s)."""
    from pathlib import Path

    from viz_sim.scenario.loader import load_scenario_text
    from viz_sim.sim.build import build
    from viz_sim.sim.loop import run

    text = (Path(__file__).resolve().parents[1] / "scenarios" / "arrivals.yaml").read_text()
    seen = {}
    for dt in (1, 5, 20):
        sim = build(load_scenario_text(text.replace("dt_s: 1\n", f"dt_s: {dt}\n"), "a.yaml", bada), bada)
        passed = [[] for _ in range(sim.n_per_rep)]

        def watch(state, monitor, passed=passed):
            for i, w in enumerate(state.wp_next):
                if not passed[i] or passed[i][-1] != w:
                    passed[i].append(int(w))

        res = run(sim, observers=[watch], separation=False)
        seen[dt] = (passed, tuple(res.state.phase == LANDED))
    assert all(seen[1][1])
    for dt in (5, 20):
        assert seen[dt][0] == seen[1][0], dt
        assert seen[dt][1] == seen[1][1], dt
