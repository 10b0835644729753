"""The stepper (numpy reference and compiled kernel) flown through whole scenarios and checked
against independent computations: circle fits, pyproj geodesics, pygeomag declinations, the
performance core's own profile integrator and plain kinematics."""

import datetime as dt
import re

import numpy as np
import pytest
from pyproj import Geod

from viz_sim.cli import main
from viz_sim.performance.bada3 import load_bada_dir
from viz_sim.performance.coefficients import GlobalValues
from viz_sim.performance.profile import fly_profile
from viz_sim.physics.geodesy import enu
from viz_sim.scenario.loader import load_scenario_text
from viz_sim.sim.build import build
from viz_sim.sim.loop import run
from viz_sim.sim.state import CRUISE, LANDED

pygeomag = pytest.importorskip("pygeomag")

G = 9.80665  # standard gravity, m/s^2
FT, KT, NM, FPM = 0.3048, 1852.0 / 3600.0, 1852.0, 0.3048 / 60.0
GEOD = Geod(ellps="WGS84")
START = dt.datetime(2026, 6, 1, 12, 0, 0, tzinfo=dt.UTC)
FIELDS = ("lat", "lon", "h", "hdg_mag", "hdg_true", "bank", "roll_rate", "tas", "gs", "track_true",
          "phase", "vv", "av", "ias", "config", "active")



@pytest.fixture(scope="module")
def bada():
    return load_bada_dir()


def header(duration_s, extra=""):
    return (f"name: test\nstart: {START.isoformat().replace('+00:00', 'Z')}\n"
            f"duration_s: {duration_s}\ndt_s: 1\norigin: {{lat_deg: 50, lon_deg: 5}}\n{extra}flights:\n")


def flight(callsign, lat, lon, alt_ft, hdg, phase="cruise", ias=250, extra="", commands=()):
    """One flight as YAML text (``extra``: more keys, one per line, no indent)."""
    lines = [f"  - callsign: {callsign}", "    type: A320", f"    phase: {phase}",
             f"    position: {{lat_deg: {lat}, lon_deg: {lon}, alt_ft: {alt_ft}}}",
             f"    heading_mag_deg: {hdg}", f"    ias_kt: {ias}"]
    lines += [f"    {x}" for x in extra.splitlines() if x.strip()]
    if commands:
        lines.append("    commands:")
        lines += [f"      - {c}" for c in commands]
    return "\n".join(lines) + "\n"


def fly(bada, text):
    """Run a scenario; returns (sim, result, record) with record[field] shaped (steps + 1, n)."""
    sim = build(load_scenario_text(text, "test.yaml", bada), bada)
    rec = {k: [] for k in FIELDS}
    times = []

    def collect(state, monitor=None):
        times.append(state.t)
        for k in FIELDS:
            rec[k].append(np.array(getattr(state, k), copy=True))

    result = run(sim, observers=[collect])
    out = {k: np.array(v) for k, v in rec.items()}
    out["t"] = np.array(times)
    return sim, result, out


def wrap180(deg):
    return (np.asarray(deg) + 180.0) % 360.0 - 180.0


def decimal_year(t):
    start = dt.datetime(t.year, 1, 1, tzinfo=dt.UTC)
    return t.year + (t - start).total_seconds() / ((dt.datetime(t.year + 1, 1, 1, tzinfo=dt.UTC)
                                                    - start).total_seconds())


def declination_deg(lat, lon, h_m):
    return pygeomag.GeoMag().calculate(float(lat), float(lon), float(h_m) / 1000.0,
                                       decimal_year(START)).d


def propagate(lat0, lon0, track_deg, gs, h, dt_s=1.0, sub=10):
    """Positions (deg) by pyproj geodesic steps along the given true tracks and ground speeds
    (one value per step), at height h: a ground distance at height h is scaled onto the ellipsoid
    by the radius of curvature in the direction of travel (Euler), R / (R + h)."""
    a, f = 6378137.0, 1.0 / 298.257223563
    e2 = f * (2.0 - f)
    lat, lon = float(lat0), float(lon0)
    lats, lons = [lat], [lon]
    for az, v, hk in zip(track_deg, gs, h, strict=True):
        for _ in range(sub):
            s = np.sin(np.radians(lat))
            w2 = 1.0 - e2 * s * s
            n = a / np.sqrt(w2)
            m = n * (1.0 - e2) / w2
            c = np.radians(az)
            r = 1.0 / (np.cos(c) ** 2 / m + np.sin(c) ** 2 / n)
            lon, lat, _ = GEOD.fwd(lon, lat, az, v * dt_s / sub * r / (r + hk))
        lats.append(lat)
        lons.append(lon)
    return np.array(lats), np.array(lons)


def fit_circle(x, y):
    """Least-squares circle (Kasa): centre and radius."""
    a = np.column_stack([x, y, np.ones_like(x)])
    sol = np.linalg.lstsq(a, x * x + y * y, rcond=None)[0]
    cx, cy = sol[0] / 2.0, sol[1] / 2.0
    return cx, cy, np.sqrt(sol[2] + cx * cx + cy * cy)


# ------------------------------------------------------------------------------------- turns


def test_turn_radius_is_v2_over_g_tan_bank(bada):
    text = header(200) + flight("T1", 50.0, 5.0, 30000, 0, extra="bank_nom_deg: 25",
                                commands=["{t_s: 0, ias_kt: 250}", "{t_s: 5, heading_mag_deg: 180}"])
    _, _, r = fly(bada, text)
    bank = np.degrees(r["bank"][:, 0])
    steady = np.flatnonzero(np.abs(np.abs(bank) - 25.0) < 1e-9)
    assert steady.size > 100  # 180 deg at ~1.3 deg/s
    k = steady[2:-2]  # inside the steady part (both ends of each step at 25 deg)
    assert np.ptp(r["tas"][k, 0]) < 1e-9 and np.ptp(r["h"][k, 0]) < 1e-9
    e, n, _ = enu(r["lat"][k, 0], r["lon"][k, 0], r["h"][k, 0], r["lat"][k[0], 0],
                  r["lon"][k[0], 0], r["h"][k[0], 0])
    _, _, radius = fit_circle(e, n)
    v = r["tas"][k[0], 0]
    expected = v * v / (G * np.tan(np.radians(25.0)))
    assert radius == pytest.approx(expected, rel=5e-3), (radius, expected)


TURNS = [30, 90, 170, -30, -90, -170]  # deg, > 0 right


@pytest.fixture(scope="module")
def turns(bada):
    text = header(260)
    for i, d in enumerate(TURNS):
        text += flight(f"H{i}", 40.0 + i, 0.0, 24000 + 2000 * i, 100,
                       extra="bank_nom_deg: 25",
                       commands=["{t_s: 0, ias_kt: 250}",
                                 f"{{t_s: 10, heading_mag_deg: {(100 + d) % 360}}}"])
    return fly(bada, text)


def test_turn_time_is_plausible(turns):
    _, _, r = turns
    for i, d in enumerate(TURNS):
        err = wrap180(np.degrees(r["hdg_mag"][:, i]) - (100 + d) % 360)  # heading - command
        after = r["t"] > 10
        # the roll-in and roll-out together cost bank / roll rate, the rest is flown at the
        # coordinated rate g tan(bank) / V (small-angle: T = dpsi / omega + phi / p)
        v = r["tas"][0, i]
        omega = np.degrees(G * np.tan(np.radians(25.0)) / v)
        t_ideal = abs(d) / omega + 25.0 / 3.0
        t_reach = r["t"][np.flatnonzero(after & (np.sign(d) * err >= 0))[0]] - 10.0
        assert t_reach == pytest.approx(t_ideal, rel=0.03, abs=4.0), (d, t_reach, t_ideal)


def test_heading_capture_without_overshoot(turns):
    _, _, r = turns
    for i, d in enumerate(TURNS):
        err = wrap180(np.degrees(r["hdg_mag"][:, i]) - (100 + d) % 360)  # heading - command
        beyond = np.sign(d) * err  # > 0: past the command in the turning direction
        assert beyond[r["t"] > 10].max() <= 0.5, (d, beyond.max())


def test_heading_capture_ends_exactly_on_command(turns):
    _, _, r = turns
    for i, d in enumerate(TURNS):
        err = wrap180(np.degrees(r["hdg_mag"][-60:, i]) - (100 + d) % 360)
        assert np.abs(err).max() <= 1e-3, (d, np.abs(err).max())
        assert np.abs(r["bank"][-60:, i]).max() <= 1e-9


def test_roll_rate_respected(bada):
    text = header(120)
    rates = [3, 5, 10]
    for i, p in enumerate(rates):
        text += flight(f"R{i}", 45.0 + i, 0.0, 30000, 0,
                       extra=f"bank_nom_deg: 25\nroll_rate_deg_s: {p}",
                       commands=["{t_s: 0, ias_kt: 250}", "{t_s: 5, heading_mag_deg: 90}"])
    _, _, r = fly(bada, text)
    rate = np.abs(np.diff(r["bank"], axis=0))  # dt = 1 s
    for i, p in enumerate(rates):
        assert rate[:, i].max() <= np.radians(p) + 1e-9
        assert rate[:, i].max() == pytest.approx(np.radians(p), rel=1e-9)  # used, not just bounded
    bank5 = np.degrees(np.abs(r["bank"][:, 1]))
    t_first = r["t"][np.flatnonzero(bank5 >= 25.0 - 1e-9)[0]]
    t_start = r["t"][np.flatnonzero(bank5 > 0)[0] - 1]
    assert t_first - t_start == pytest.approx(25.0 / 5.0, abs=1.0)


# ------------------------------------------------------------------------- magnetic, position


def test_true_heading_is_magnetic_plus_wmm_declination(bada):
    # westbound over the Atlantic: the declination changes by several degrees along the way
    text = header(3600) + flight("M1", 52.0, -8.0, 35000, 270, ias=270)
    _, _, r = fly(bada, text)
    worst = 0.0
    for k in range(0, 3601, 600):
        lat, lon, h = np.degrees(r["lat"][k, 0]), np.degrees(r["lon"][k, 0]), r["h"][k, 0]
        got = wrap180(np.degrees(r["hdg_true"][k, 0] - r["hdg_mag"][k, 0]))
        want = declination_deg(lat, lon, h)
        worst = max(worst, abs(got - want))
        assert got == pytest.approx(want, abs=0.02), (k, lat, lon, got, want)
    assert np.degrees(r["lon"][-1, 0]) < -15.0  # a long flight


def test_position_agrees_with_pyproj_propagation(bada):
    text = header(1200) + flight("P1", 48.0, 2.0, 35000, 60, ias=270)
    _, _, r = fly(bada, text)
    assert np.ptp(r["h"][:, 0]) == 0.0
    lats, lons = propagate(np.degrees(r["lat"][0, 0]), np.degrees(r["lon"][0, 0]),
                           np.degrees(r["track_true"][1:, 0]), r["gs"][1:, 0], r["h"][1:, 0])
    _, _, miss = GEOD.inv(lons[-1], lats[-1], np.degrees(r["lon"][-1, 0]),
                          np.degrees(r["lat"][-1, 0]))
    flown = GEOD.inv(lons[0], lats[0], lons[-1], lats[-1])[2]
    assert flown > 250e3
    assert miss < 5.0, miss


# ------------------------------------------------------------------------------------ approach


def test_approach_lands_on_the_threshold(bada):
    thr_lat, thr_lon, elev_ft = 50.0, 5.0, 300.0
    course_mag = 270.0
    decl = declination_deg(thr_lat, thr_lon, 0.0)
    course_true = course_mag + decl
    # 15 NM out on the extended centreline, heading 30 deg off the final course
    lon0, lat0, _ = GEOD.fwd(thr_lon, thr_lat, course_true + 180.0, 15 * NM)
    rwy = (f"runways:\n  09R:\n    threshold: {{lat_deg: {thr_lat}, lon_deg: {thr_lon}}}\n"
           f"    elevation_ft: {elev_ft}\n    course_mag_deg: {course_mag}\n")
    text = header(900, rwy) + flight("L1", lat0, lon0, 5000, course_mag - 30, phase="descent",
                                     ias=220, commands=["{t_s: 0, approach: 09R}"])
    _, _, r = fly(bada, text)
    landed = np.flatnonzero(r["phase"][:, 0] == LANDED)
    assert landed.size, "never landed"
    k = landed[0]
    assert abs(r["h"][k, 0] / FT - elev_ft) <= 3.0
    # it was gliding down to the runway, not snapped from high up
    assert (r["h"][k - 1, 0] - r["h"][k, 0]) <= abs(r["vv"][k - 1, 0]) * 1.0 + 3 * FT
    _, _, dist = GEOD.inv(thr_lon, thr_lat, np.degrees(r["lon"][k, 0]), np.degrees(r["lat"][k, 0]))
    assert dist <= 30.0, dist
    assert not r["active"][k:, 0].any()
    assert r["active"][:k, 0].all()
    # the last row is the landed state, frozen at the threshold
    assert r["phase"][-1, 0] == LANDED and r["lat"][-1, 0] == r["lat"][k, 0]


# ---------------------------------------------------------------------------------- vertical


def test_climb_vv_equals_profile(bada):
    # (a profile is flown at one mass, as BADA's PTF tables: so is this climb, fuel: false)
    text = header(2400, "fuel: false\n") + flight("C1", 50.0, 5.0, 1000, 90, phase="climb",
                                                  commands=["{t_s: 0, ias_kt: 250}"])
    sim, _, r = fly(bada, text)
    model = bada.resolve("A320")
    prof = fly_profile(model, GlobalValues.from_gpf(bada.gpf), "climb", ias=250 * KT)
    h, vv = r["h"][:, 0], r["vv"][:, 0]
    climbing = (r["phase"][:, 0] == 0) & (h >= prof.h[0]) & (h <= prof.h[-1])
    h, vv = h[climbing], vv[climbing]
    assert h.max() > 30000 * FT
    ref = np.interp(h, prof.h, prof.vv)
    # regime switches: configuration changes, 10,000 ft, and wherever the profile has a kink
    switch = list(prof.h[1:][prof.config[1:] != prof.config[:-1]]) + [10000 * FT]
    slope = np.diff(prof.vv) / np.maximum(np.diff(prof.h), 1e-9)
    kink = np.flatnonzero(np.abs(np.diff(slope)) > 5 * np.median(np.abs(np.diff(slope))) + 1e-6)
    switch += list(prof.h[kink + 1])
    far = np.all(np.abs(h[:, None] - np.asarray(switch)[None, :]) > 300 * FT, axis=1)
    assert far.sum() > 0.6 * far.size
    rel = np.abs(vv[far] / ref[far] - 1.0)
    assert rel.max() <= 5e-3, (rel.max(), h[far][np.argmax(rel)] / FT)


def test_altitude_capture_climb_and_descent(bada):
    text = header(900)
    text += flight("U1", 50.0, 5.0, 5000, 90, phase="climb", ias=250,
                   extra="cleared_alt_ft: 15000")
    text += flight("D1", 52.0, 5.0, 30000, 90, phase="descent", ias=280,
                   extra="cleared_alt_ft: 20000")
    text += flight("V1", 54.0, 5.0, 10000, 90, ias=250,
                   commands=["{t_s: 0, alt_ft: 15000, vv_fpm: 1500}"])
    sim, _, r = fly(bada, text)
    h = r["h"] / FT
    assert h[:, 0].max() - 15000 <= 50 and h[-1, 0] == pytest.approx(15000, abs=1e-6)
    assert 20000 - h[:, 1].min() <= 50 and h[-1, 1] == pytest.approx(20000, abs=1e-6)
    assert h[:, 2].max() - 15000 <= 50 and h[-1, 2] == pytest.approx(15000, abs=1e-6)
    assert (r["phase"][-1] == CRUISE).all()
    # Eq. 11 for the commanded Vv: |av| <= av_cmd, Vv reaches 1500 ft/min, then levels off
    av_cmd = 200 * FPM
    vv = r["vv"][:, 2]
    assert np.abs(r["av"][:, 2]).max() <= av_cmd + 1e-9
    held = np.abs(vv - 1500 * FPM) < 1e-9
    assert held.sum() > 100
    first = np.flatnonzero(held)[0]
    assert first == pytest.approx(1500 * FPM / av_cmd, abs=1.5)  # ~7.5 s at 200 ft/min/s
    assert np.all(np.diff(vv[:first + 1]) >= -1e-12)  # monotone turn up to the command
    level = np.flatnonzero(r["phase"][:, 2] == CRUISE)[0]
    assert np.all(vv[level:] == 0.0)
    assert np.all(np.diff(vv[np.flatnonzero(held)[-1]:level]) <= 1e-12)  # vertical roll-out


def test_altitude_capture_vv_changes_at_most_av_cmd(bada):
    text = header(900)
    text += flight("U1", 50.0, 5.0, 5000, 90, phase="climb", ias=250, extra="cleared_alt_ft: 15000")
    text += flight("D1", 52.0, 5.0, 30000, 90, phase="descent", ias=280,
                   extra="cleared_alt_ft: 20000")
    text += flight("V1", 54.0, 5.0, 10000, 90, ias=250,
                   commands=["{t_s: 0, alt_ft: 15000, vv_fpm: 1500}"])
    _, _, r = fly(bada, text)
    for i in range(3):
        level = np.flatnonzero(r["phase"][:, i] == CRUISE)[0]
        jump = np.abs(np.diff(r["vv"][level - 20:level + 1, i]))  # the level-off, into cruise
        assert jump.max() <= 200 * FPM + 1e-9, (i, jump.max() / FPM)


def test_a_new_clearance_after_a_commanded_rate_is_flown(bada):
    """A commanded Vv is not a trap. R1 at its cleared 10,000 ft is told to descend at 2,000 ft/min
    (away from its clearance: not flown, it stays at or returns to 10,000 ft), then cleared to
    4,000 ft with no rate: it descends there at BADA's rate, the vertical model's Vv at its altitude
    and speed. R2, told to descend at 2,000 ft/min to 4,000 ft and re-cleared to 3,000 ft on the
    way, flies the new clearance at BADA's rate too (a level clearance cancels a rate given
    before). Before, both were left level short of their clearances for good (the capture's 0 ft/min
    had replaced the command)."""
    from viz_sim.performance.codes import DESCENT
    from viz_sim.performance.vertical import vertical

    text = header(900)
    text += flight("R1", 50.0, 5.0, 10000, 90, phase="descent", ias=250, extra="cleared_alt_ft: 10000",
                   commands=["{t_s: 0, vv_fpm: -2000}", "{t_s: 100, alt_ft: 4000}"])
    text += flight("R2", 52.0, 5.0, 10000, 90, phase="descent", ias=250,
                   commands=["{t_s: 0, alt_ft: 4000, vv_fpm: -2000}", "{t_s: 60, alt_ft: 3000}"])
    sim, _, r = fly(bada, text)
    t, h, vv = r["t"], r["h"], r["vv"]
    before = (t > 60) & (t <= 100)
    assert np.abs(h[before, 0] - 10000 * FT).max() < 1.0
    assert np.abs(vv[(t > 20) & (t < 60), 1] + 2000 * FPM).max() < 1e-6  # (the rate, while it is in force)
    for i, alt_ft, t0 in ((0, 4000, 100), (1, 3000, 60)):
        assert h[-1, i] == pytest.approx(alt_ft * FT, abs=1.0), i
        # (at a steady speed, away from the capture: the schedule's slowing to 220 kt shares the energy)
        ias = r["ias"][:, i]
        steady = np.flatnonzero((t > t0 + 30) & (h[:, i] > alt_ft * FT + 1500 * FT)
                                & (np.abs(np.gradient(ias)) < 1e-9))
        assert steady.size > 20, i
        su = sim.setup
        ref = vertical(su.coef.take(np.full(steady.size, i)), sim.config.glob, DESCENT, h[steady, i],
                       ias[steady], False, np.full(steady.size, su.mass[i])).vv
        np.testing.assert_allclose(vv[steady, i], ref, rtol=0.02)


def test_speed_change_energy_share_bounds_vv(bada):
    """BADA 3's energy share factors (User Manual 3.2): decelerating in climb and accelerating in
    descent (f = 1.7) make Vv 1.7 times the constant-speed BADA Vv; accelerating in climb
    (f = 0.3) 0.3 times, unless the speed limit of 2 ft/s^2 binds first. The reference is the
    constant-CAS Vv of the vertical model at the same altitude and speed (held to the PTF tables)."""
    from viz_sim.performance.vertical import vertical

    text = header(240)
    text += flight("DC", 50.0, 5.0, 12000, 90, phase="climb", ias=320, extra="cleared_alt_ft: 35000",
                   commands=["{t_s: 0, ias_kt: 250}"])  # decelerating in climb
    text += flight("AD", 52.0, 5.0, 20000, 90, phase="descent", ias=250,
                   extra="cleared_alt_ft: 11000", commands=["{t_s: 0, ias_kt: 320}"])
    text += flight("AC", 54.0, 5.0, 12000, 90, phase="climb", ias=250, extra="cleared_alt_ft: 35000",
                   commands=["{t_s: 0, ias_kt: 300}"])  # accelerating in climb
    sim, _, r = fly(bada, text)
    c, glob, mass = sim.setup.coef, sim.config.glob, sim.setup.mass
    acc = 2.0 * FT
    for i, share in enumerate([1.7, 1.7, 0.3]):
        k = np.arange(1, 60)
        changing = np.abs(r["ias"][k, i] - r["ias"][k - 1, i]) > 1e-6
        assert changing[:35].all(), i  # the speed changes take over half a minute
        k = k[changing][:-1]  # (the last step only completes the change)
        h, ias = r["h"][k - 1, i], r["ias"][k - 1, i]
        const = vertical(c.take([i] * k.size), glob, r["phase"][k - 1, i], h, ias,
                         np.zeros(k.size, bool), np.full(k.size, mass[i])).vv
        # Vv of the step from state k - 1, plus the constant-speed av dt (up to 0.7 % of a 0.3 share)
        ratio = r["vv"][k, i] / const
        dv = np.abs(r["ias"][k, i] - ias)
        limited = dv < acc - 1e-6  # not at the plain acceleration limit: the energy share binds
        assert limited.sum() > 30, (i, dv.max())
        assert ratio[limited] == pytest.approx(share, rel=1e-2), (i, ratio[limited].min(),
                                                                  ratio[limited].max())
        assert np.all((ratio >= 0.3 - 5e-3) & (ratio <= 1.7 + 5e-3))


def test_mach_hold_vv_is_the_constant_mach_bada_vv(bada):
    """Above the crossover a climb or descent holds the schedule's Mach: Vv is BADA's at constant
    Mach (Eq. 2 with its f_mach), not that minus the CAS change the hold itself makes."""
    from viz_sim.performance.vertical import vertical
    from viz_sim.physics.airspeed import cas_to_mach, mach_to_cas

    probe = build(load_scenario_text(header(1) + flight("P", 50.0, 5.0, 30000, 90), "p.yaml", bada),
                  bada)
    m_cl, m_des = float(probe.setup.coef.m_cl[0]), float(probe.setup.coef.m_des[0])
    ias_c = mach_to_cas(m_cl, 31000 * FT, 0.0) / KT
    ias_d = mach_to_cas(m_des, 37000 * FT, 0.0) / KT
    text = header(120)
    text += flight("MC", 50.0, 5.0, 31000, 90, phase="climb", ias=float(ias_c),
                   extra="cleared_alt_ft: 38000")
    text += flight("MD", 52.0, 5.0, 37000, 90, phase="descent", ias=float(ias_d),
                   extra="cleared_alt_ft: 30000")
    sim, _, r = fly(bada, text)
    c, glob, mass = sim.setup.coef, sim.config.glob, sim.setup.mass
    k = np.arange(2, 100)
    for i in range(2):
        h, ias = r["h"][k - 1, i], r["ias"][k - 1, i]
        mach = cas_to_mach(ias, h, 0.0)
        assert np.abs(mach - [m_cl, m_des][i]).max() < 2e-3  # the hold
        const = vertical(c.take([i] * k.size), glob, r["phase"][k - 1, i], h, mach,
                         np.ones(k.size, bool), np.full(k.size, mass[i])).vv
        assert r["vv"][k, i] / const == pytest.approx(1.0, rel=1e-2), i


# ------------------------------------------------------------------------------- separation


def test_head_on_los_starts_when_geometry_says(bada):
    lat_a, lat_b, lon = 50.0, 51.0, 5.0  # 60 NM apart on the meridian
    d_a = declination_deg(lat_a, lon, 35000 * FT)
    d_b = declination_deg(lat_b, lon, 35000 * FT)
    text = header(600)
    text += flight("N1", lat_a, lon, 35000, round((0.0 - d_a) % 360, 4), ias=270)
    text += flight("S1", lat_b, lon, 35000, round((180.0 - d_b) % 360, 4), ias=270)
    sim, res, r = fly(bada, text)
    los = res.events[res.events["kind"] == "los"]
    assert len(los) == 1
    trk, gs, h = np.degrees(r["track_true"][1:]), r["gs"][1:], r["h"][1:]
    pa = propagate(lat_a, lon, trk[:, 0], gs[:, 0], h[:, 0], sub=1)
    pb = propagate(lat_b, lon, trk[:, 1], gs[:, 1], h[:, 1], sub=1)
    dist = GEOD.inv(pa[1], pa[0], pb[1], pb[0])[2]
    k_pred = np.flatnonzero(dist < 5 * NM)[0]
    assert los["start_s"][0] == pytest.approx(r["t"][k_pred], abs=1.0), (los["start_s"][0],
                                                                        r["t"][k_pred])


# -------------------------------------------------------------------------------------- CLI

GOOD = header(60, "runways:\n  27L:\n    threshold: {lat_deg: 50.1, lon_deg: 5.2}\n"
                  "    elevation_ft: 100\n    course_mag_deg: 271\n") + flight(
    "OK1", 50.0, 5.0, 20000, 90, commands=["{t_s: 10, approach: 27L}"])
BROKEN = {
    "yaml_syntax": (GOOD.replace("duration_s: 60", "duration_s: [60"), None),
    "unknown_key": (GOOD.replace("    ias_kt: 250", "    ias_kt: 250\n    colour: red"),
                    "flights[0]"),
    "unknown_type": (GOOD.replace("type: A320", "type: A32O"), "flights[0].type"),
    "missing_field": (GOOD.replace("    heading_mag_deg: 90\n", ""), "flights[0]"),
    "bad_number": (GOOD.replace("ias_kt: 250", "ias_kt: fast"), "flights[0].ias_kt"),
    "out_of_range": (GOOD.replace("alt_ft: 20000", "alt_ft: 90000"), "flights[0].position.alt_ft"),
    "unknown_runway": (GOOD.replace("approach: 27L", "approach: 09"), "flights[0].commands[0]"),
}


def test_good_scenario_validates(tmp_path, capsys):
    path = tmp_path / "good.yaml"
    path.write_text(GOOD)
    assert main(["validate", str(path)]) == 0, capsys.readouterr().err


@pytest.mark.parametrize("kind", BROKEN)
@pytest.mark.parametrize("command", ["validate", "run"])
def test_broken_scenarios_exit_2_with_one_line(tmp_path, capsys, kind, command):
    text, field = BROKEN[kind]
    path = tmp_path / f"{kind}.yaml"
    path.write_text(text)
    out = tmp_path / "out"
    args = [command, str(path)] + (["--out", str(out), "--no-progress"] if command == "run" else [])
    assert main(args) == 2
    cap = capsys.readouterr()
    assert "Traceback" not in cap.err + cap.out
    lines = cap.err.strip().splitlines()
    assert len(lines) == 1, cap.err
    m = re.search(re.escape(str(path)) + r":(\d+): (.*)$", lines[0])
    assert m, lines[0]
    line_no = int(m.group(1))
    assert 1 <= line_no <= text.count("\n") + 1
    if field is not None:
        assert m.group(2).startswith(field), lines[0]
    if command == "run":
        assert not out.exists() or not any(out.iterdir())


def test_scheduled_climb_flies_as_the_profile(bada):
    """On the APF schedule (no speed command) the step and ``fly_profile`` agree: the time from
    8,000 ft to 34,000 ft, through the 250 kt -> V_cl2 acceleration at FL100 (the energy share)
    and the CAS/Mach crossover, and the CAS flown on the way."""
    text = header(2400, "fuel: false\n") + flight("C1", 50.0, 5.0, 7000, 90, phase="climb", ias=250)
    _, _, r = fly(bada, text)
    model = bada.resolve("A320")
    prof = fly_profile(model, GlobalValues.from_gpf(bada.gpf), "climb")  # (at one mass: fuel: false above)
    h = r["h"][:, 0]
    levels = np.array([8000.0, 10500.0, 20000.0, 34000.0]) * FT
    t_sim = np.interp(levels, h, r["t"])
    t_prof = np.interp(levels, prof.h, prof.t)
    assert h.max() > levels[-1]
    np.testing.assert_allclose(np.diff(t_sim), np.diff(t_prof), rtol=0.01)
    # at 20,000 ft both fly V_cl2, reached by the acceleration above FL100
    k = np.searchsorted(h, 20000 * FT)
    assert r["ias"][k, 0] == pytest.approx(np.interp(20000 * FT, prof.h, prof.cas), abs=0.3)


# ------------------------------------------------------------------------------------- legs


def test_an_overshoot_comes_back_onto_the_leg(bada):
    """A 150 deg turn at a route waypoint (anticipated as 120 deg at most, so the turn overshoots
    the next leg by kilometres) is followed by the leg, as an FMS's LNAV does: 25 km on, the
    aircraft is within 50 m of the leg (pyproj's geodesic from the waypoint to the next), where
    flying direct to the next waypoint from the overshoot would still be ~1 km off (the line back
    meets the leg only at the waypoint, 60 km on)."""
    a_lon, a_lat, _ = GEOD.fwd(5.0, 50.0, 0.0, 30000.0)
    b_lon, b_lat, _ = GEOD.fwd(a_lon, a_lat, 150.0, 60000.0)
    text = header(900) + flight("L1", 50.0, 5.0, 10000, 0, extra="\n".join([
        "bank_nom_deg: 25", "route:", f"  - {{lat_deg: {a_lat:.7f}, lon_deg: {a_lon:.7f}}}",
        f"  - {{lat_deg: {b_lat:.7f}, lon_deg: {b_lon:.7f}}}"]), commands=["{t_s: 0, ias_kt: 250}"])
    _, _, r = fly(bada, text)
    lat, lon = np.degrees(r["lat"][:, 0]), np.degrees(r["lon"][:, 0])
    az_ab, _, _ = GEOD.inv(a_lon, a_lat, b_lon, b_lat)
    az_ap, _, d_ap = GEOD.inv(np.full(lat.size, a_lon), np.full(lat.size, a_lat), lon, lat)
    xt = d_ap * np.sin(np.radians(az_ap - az_ab))  # (a flat split: 60 km of leg, metres of error)
    along = d_ap * np.cos(np.radians(az_ap - az_ab))
    after = np.arange(lat.size) > np.argmin(d_ap)  # (past the waypoint)
    assert np.abs(xt[after & (along > 2000.0) & (along < 15000.0)]).max() > 1000.0  # (the overshoot)
    k = np.flatnonzero(after & (along > 25000.0) & (along < 55000.0))
    assert k.size > 100 and np.abs(xt[k]).max() <= 50.0, np.abs(xt[k]).max()


def test_a_flight_leaves_the_traffic_at_leave_s(bada, tmp_path, capsys):
    """``leave_s``: from then on the flight is frozen where it was and out of the traffic (inactive:
    no separation check, no views' traffic), its end state ``left``, not counted as landed; before
    its spawn it is one line, exit 2."""
    import csv
    import json

    text = header(300) + flight("LV1", 50.0, 5.0, 20000, 90, extra="leave_s: 120") + flight("ST1", 50.2, 5.0,
                                                                                            20000, 90)
    _, _, r = fly(bada, text)
    t = r["t"]
    moving = t <= 120.0
    assert r["active"][moving, 0].all() and not r["active"][t >= 122.0, 0].any() and r["active"][:, 1].all()
    frozen = t >= 122.0
    assert np.ptp(r["lat"][frozen, 0]) == 0.0 and np.ptp(r["lon"][frozen, 0]) == 0.0
    assert np.ptp(r["lon"][moving, 0]) > 0.0  # (it flew until then)
    path = tmp_path / "leave.yaml"
    path.write_text(text)
    assert main(["run", str(path), "--out", str(tmp_path / "out"), "--no-record", "--no-progress"]) == 0
    ends = {row["callsign"]: row["end_state"] for row in csv.DictReader((tmp_path / "out" / "flights.csv").open())}
    assert ends == {"LV1": "left", "ST1": "cruise"}
    summ = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert summ["left"] == 1 and summ["landed"] == 0
    bad = tmp_path / "bad.yaml"
    bad.write_text(header(300) + flight("LV1", 50.0, 5.0, 20000, 90, extra="spawn_s: 100\nleave_s: 50"))
    capsys.readouterr()
    assert main(["validate", str(bad)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "leave_s" in err[0] and "Traceback" not in err[0], err
