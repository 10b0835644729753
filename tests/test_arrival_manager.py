"""The arrival manager (issue 21 item 4) and what a run's landings measure (item 5).

The interval between two landings is checked against the closed form of the classic runway
capacity model (Blumstein 1959; de Neufville & Odoni 2003, ch. 10: closing case s/v_j, opening
case (gamma + s)/v_j - gamma/v_i), here found by a different method (a search on the two flights'
distance-to-go profiles); the dog-leg's added path against pyproj's geodesics; a managed stream
end to end against the minima it must keep, and against the same stream unmanaged."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest
from pyproj import Geod

from viz_sim import units
from viz_sim.cli import main
from viz_sim.sim import landings
from viz_sim.sim.arrival_manager import (
    REDUCED_MRS_WITHIN_M,
    _dogleg_waypoints,
    dogleg_extra_m,
    dogleg_offset_m,
    required_interval_s,
    sequence,
)

SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"
WGS84 = Geod(ellps="WGS84")


def _profiles(v_lead, v_follow, gamma, dt=0.05):
    """Two flights at constant speeds over the common path gamma, each landing at t = 0 of its own
    clock (their trial landings ``t_lead = t_follow = 0``): (t, x_lead, x_follow)."""
    t = np.arange(-gamma / min(v_lead, v_follow) - 10.0, 10.0 + dt / 2, dt)
    x_l = np.where((t <= 0) & (-v_lead * t <= gamma), -v_lead * t, np.nan)
    x_f = np.where((t <= 0) & (-v_follow * t <= gamma), -v_follow * t, np.nan)
    return t, x_l, x_f


@pytest.mark.parametrize("v_lead_kt, v_follow_kt", [(130.0, 150.0), (150.0, 130.0), (140.0, 140.0),
                                                    (160.0, 120.0)])
def test_interval_is_the_closing_or_opening_case(v_lead_kt, v_follow_kt):
    """Closing (v_i <= v_j): s / v_j; opening: (gamma + s) / v_j - gamma / v_i, to 0.05 s."""
    vi, vj = v_lead_kt * units.KT, v_follow_kt * units.KT
    gamma, s = 8.0 * units.NM, 4.0 * units.NM
    t, x_l, x_f = _profiles(vi, vj, gamma)
    got = required_interval_s(t, x_l, x_f, 0.0, 0.0, s, float("nan"))
    want = s / vj if vi <= vj else (gamma + s) / vj - gamma / vi
    assert got == pytest.approx(want, abs=0.05)


def test_interval_has_the_leaders_runway_occupancy_as_floor():
    vi = vj = 140 * units.KT
    t, x_l, x_f = _profiles(vi, vj, 8 * units.NM)
    s = 2.5 * units.NM
    assert s / vj < 70.0
    assert required_interval_s(t, x_l, x_f, 0.0, 0.0, s, 70.0) == pytest.approx(70.0)
    assert required_interval_s(t, x_l, x_f, 0.0, 0.0, s, float("nan")) == pytest.approx(s / vj, abs=0.05)


def test_interval_with_the_reduced_radar_minimum_near_the_threshold():
    """3 NM away from the threshold, 2.5 NM within 10 NM of it (the follower's distance): a common
    path of 6 NM keeps the follower inside 10 NM while the leader is on it, so 2.5 NM sets the
    interval; one of 14 NM has the follower 3 NM back out there."""
    v = 140 * units.KT
    t, x_l, x_f = _profiles(v, v, 6 * units.NM)
    got = required_interval_s(t, x_l, x_f, 0.0, 0.0, 3 * units.NM, float("nan"), sep_near_m=2.5 * units.NM)
    assert got == pytest.approx(2.5 * units.NM / v, abs=0.05)
    t, x_l, x_f = _profiles(v, v, 14 * units.NM)
    got = required_interval_s(t, x_l, x_f, 0.0, 0.0, 3 * units.NM, float("nan"), sep_near_m=2.5 * units.NM)
    assert REDUCED_MRS_WITHIN_M < 14 * units.NM
    assert got == pytest.approx(3 * units.NM / v, abs=0.05)  # (same speeds: 3 NM held out there)


@pytest.mark.parametrize("tas_lead_kt, tas_follow_kt", [(140.0, 140.0), (150.0, 130.0), (130.0, 150.0)])
def test_time_based_interval_is_the_calm_air_one_in_a_headwind(tas_lead_kt, tas_follow_kt):
    """Time-based separation in a 35 kt headwind: the minimum S scaled by the follower's GS / TAS,
    S' = S g_j / v_j on the ground. Closing: S' / g_j = S / v_j, the calm air's interval; opening:
    (gamma + S') / g_j - gamma / g_i over the common path gamma on the ground; to 0.05 s. The
    distance minimum alone gives a longer interval."""
    w = 35.0 * units.KT
    vi, vj = tas_lead_kt * units.KT, tas_follow_kt * units.KT
    gamma, s = 8.0 * units.NM, 4.0 * units.NM
    t, x_l, x_f = _profiles(vi - w, vj - w, gamma)
    ratio = np.where(np.isfinite(x_f), (vj - w) / vj, np.nan)
    got = required_interval_s(t, x_l, x_f, 0.0, 0.0, s, float("nan"), ratio_follow=ratio)
    g_i, g_j = vi - w, vj - w  # (on the ground)
    want = s / vj if vi <= vj else (gamma + s * g_j / vj) / g_j - gamma / g_i
    assert got == pytest.approx(want, abs=0.05)
    plain = required_interval_s(t, x_l, x_f, 0.0, 0.0, s, float("nan"))
    assert plain > got + 10.0


def test_sequence_is_first_come_first_served_with_the_interval():
    eta = np.array([100.0, 20.0, 50.0, 400.0])
    order, slots, req = sequence(eta, lambda a, b: 60.0)
    assert list(order) == [1, 2, 0, 3]
    assert list(slots) == [20.0, 80.0, 140.0, 400.0]  # max(ETA, previous slot + 60 s)
    assert np.isnan(req[0]) and list(req[1:]) == [60.0, 60.0, 60.0]


@pytest.mark.parametrize("leg_nm, offset_nm", [(20.0, 2.0), (13.0, 6.0), (30.0, 0.5)])
def test_dogleg_adds_the_path_the_formula_says(leg_nm, offset_nm):
    """P -> S1 -> S2 -> R -> M measured on WGS-84 geodesics (pyproj) against 2 sqrt((L/4)^2 + x^2) - L/2,
    and the offset's inverse."""
    p, m = (51.7517, 0.22463), (51.46533, 0.10059)
    az, _b, _d = WGS84.inv(p[1], p[0], m[1], m[0])
    lon, lat, _c = WGS84.fwd(p[1], p[0], az, leg_nm * units.NM)
    m = (lat, lon)
    x = offset_nm * units.NM
    corners = _dogleg_waypoints(p, m, 1.0, x, 0)
    pts = [p, *((w.lat_deg, w.lon_deg) for w in corners), m]
    flown = sum(WGS84.inv(a[1], a[0], b[1], b[0])[2] for a, b in zip(pts[:-1], pts[1:], strict=True))
    extra = flown - leg_nm * units.NM
    assert extra == pytest.approx(float(dogleg_extra_m(leg_nm * units.NM, x)), rel=0.01, abs=5.0)
    assert dogleg_offset_m(leg_nm * units.NM, float(dogleg_extra_m(leg_nm * units.NM, x))) == pytest.approx(x)


def test_saturated_period_and_rate():
    """Held followers 2..5 (slot above ETA): the period is landings 1..5, rate (5 - 1) x 3600 / span."""
    eta = np.array([0.0, 100.0, 150.0, 160.0, 170.0, 180.0, 900.0])
    slot = np.array([0.0, 100.0, 190.0, 280.0, 370.0, 460.0, 900.0])
    landed = slot + 0.5
    first, last = landings.saturated_period(slot, eta, landed)
    assert (first, last) == (1, 5)
    assert landings.landing_rate_per_h(landed, first, last) == pytest.approx(4 * 3600.0 / 360.0)
    assert landings.saturated_period(eta, eta, eta) == (0, -1)


def test_final_time_is_the_distance_over_a_constant_speed():
    """Flights flying their finals at constant speeds, sampled every 1 s with crossings between the
    steps: the time over the last 3 NM is 3 NM / v (closed form), to the interpolation's 1e-6 s;
    NaN for a flight that joined inside 3 NM or never landed."""
    t = np.arange(0.0, 400.0, 1.0)
    v = np.array([70.0, 75.5, 80.25, 70.0])
    crossed = np.array([300.3, 250.7, 390.9, np.nan])
    to_go = np.where(t[:, None] <= crossed[None, :], v[None, :] * (crossed[None, :] - t[:, None]), np.nan)
    to_go[t < 330.0, 2] = np.nan  # (joined its final 4.9 km out: inside 3 NM)
    got = landings.final_time_s(t, to_go, crossed, 3 * units.NM)
    assert got[:2] == pytest.approx(3 * units.NM / v[:2], abs=1e-6)
    assert np.isnan(got[2]) and np.isnan(got[3])
    # several distances at once: each column its closed form
    both = landings.final_time_s(t, to_go, crossed, np.array([1.0, 3.0]) * units.NM)
    assert both.shape == (4, 2)
    assert both[:2] == pytest.approx(np.array([1.0, 3.0])[None, :] * units.NM / v[:2, None], abs=1e-6)
    assert np.isnan(both[2, 1]) and np.isfinite(both[2, 0]) and np.isnan(both[3]).all()


def test_capacity_as_flown_is_the_closed_form_of_the_runs_mix():
    """A period of D, B, D, D, B (B 150 kt, D 130 kt on a 10 NM common path, RECAT-EU: D behind B
    4 NM, B behind D and D behind D 3 NM, B behind B 3 NM): the shares 0.4/0.6, the speeds S over
    the times given, and E[T] = sum p_i p_j T_ij with T from the closing and opening cases written
    out here; over the sequence, the mean of its four pairs' T."""
    nm, kt = units.NM, units.KT
    names = ["A", "B", "C", "D", "E", "F"]
    sep = np.full((6, 6), 3 * nm)
    sep[1, 3] = 4 * nm
    rot = np.zeros(6)
    cats = ["D", "D", "B", "D", "D", "B", "D"]  # (landings 1..5 are the period)
    v = {"B": 150 * kt, "D": 130 * kt}
    final = np.array([3 * nm / v[c] for c in cats])
    got = landings.capacity_as_flown(cats, names, sep, rot, final, 3 * nm, 10 * nm, 1, 5)
    assert got["categories"] == ["B", "D"]
    assert list(got["mix"]) == pytest.approx([0.4, 0.6])
    assert list(got["speeds_ms"]) == pytest.approx([v["B"], v["D"]])
    g = 10 * nm
    t_bb, t_db, t_dd = 3 * nm / v["B"], 3 * nm / v["B"], 3 * nm / v["D"]
    t_bd = (g + 4 * nm) / v["D"] - g / v["B"]  # (opening: the faster B leads)
    e = 0.16 * t_bb + 0.24 * t_bd + 0.24 * t_db + 0.36 * t_dd
    assert got["landings_per_hour"] == pytest.approx(3600.0 / e, rel=1e-9)
    # (the period's pairs: D-B, B-D, D-D, D-B)
    assert got["sequence_landings_per_hour"] == pytest.approx(3600.0 / np.mean([t_db, t_bd, t_dd, t_db]))
    assert landings.capacity_as_flown(cats, names, sep, rot, final, 3 * nm, g, 3, 3) is None
    # the same flights' finals flown at those constant speeds from 20 NM out (steps of 1 s): on
    # their time-to-go profiles the pair times are the same closing and opening cases (to the
    # profile grid's interpolation)
    t = np.arange(0.0, 3000.0, 1.0)
    crossed = 400.3 + 300.0 * np.arange(len(cats))
    speed = np.array([v[c] for c in cats])
    to_go = speed[None, :] * (crossed[None, :] - t[:, None])
    to_go = np.where((to_go >= 0.0) & (to_go <= 20 * nm), to_go, np.nan)
    got = landings.capacity_as_flown(cats, names, sep, rot, final, 3 * nm, g, 1, 5, profiles=(t, to_go, crossed))
    assert got["profile_landings_per_hour"] == pytest.approx(3600.0 / e, rel=1e-4)
    assert got["profile_sequence_landings_per_hour"] == pytest.approx(
        3600.0 / np.mean([t_db, t_bd, t_dd, t_db]), rel=1e-4)
    # modelled profiles (here each landing's x / v): the category means, the same closed form
    grid = np.arange(0.0, 14 * nm + 50.0, 20.0)
    model = grid[None, :] / speed[:, None]
    got = landings.capacity_as_flown(cats, names, sep, rot, final, 3 * nm, g, 1, 5, schedule=(grid, model))
    assert got["schedule_landings_per_hour"] == pytest.approx(3600.0 / e, rel=1e-6)
    # a runway spaced by time in a headwind: the speeds above are ground speeds, the airspeeds 30 kt
    # more; every minimum scaled by the follower's GS / TAS (S' = S r_j), in all three figures
    r = {c: v[c] / (v[c] + 30 * kt) for c in v}
    ratio = np.where(np.isfinite(to_go), np.array([r[c] for c in cats])[None, :], np.nan)
    t_bb, t_db, t_dd = (3 * nm * r["B"] / v["B"],) * 2 + (3 * nm * r["D"] / v["D"],)
    t_bd = (g + 4 * nm * r["D"]) / v["D"] - g / v["B"]
    e = 0.16 * t_bb + 0.24 * t_bd + 0.24 * t_db + 0.36 * t_dd
    got = landings.capacity_as_flown(cats, names, sep, rot, final, 3 * nm, g, 1, 5,
                                     profiles=(t, to_go, crossed, ratio),
                                     schedule=(grid, model, np.array([np.full(grid.size, r[c]) for c in cats])))
    assert got["landings_per_hour"] == pytest.approx(3600.0 / e, rel=1e-6)
    assert got["profile_landings_per_hour"] == pytest.approx(3600.0 / e, rel=1e-4)
    assert got["schedule_landings_per_hour"] == pytest.approx(3600.0 / e, rel=1e-6)


@pytest.fixture(scope="module")
def managed_runs(tmp_path_factory):
    """arrivals.yaml as it is, and flown with the arrival manager (its text and an arrivals block)."""
    root = tmp_path_factory.mktemp("aman")
    managed = root / "managed.yaml"
    managed.write_text((SCENARIOS / "arrivals.yaml").read_text() + "\narrivals: {runway: 27L}\n")
    out = {}
    for name, path in (("managed", managed), ("unmanaged", SCENARIOS / "arrivals.yaml")):
        assert main(["run", str(path), "--out", str(root / name), "--no-record", "--no-png"]) == 0
        out[name] = root / name
    return out


def test_a_managed_stream_keeps_its_minima(managed_runs):
    """arrivals.yaml's 20 arrivals: unmanaged they lose separation and infringe wake minima;
    managed, no wake infringement and no loss of separation, every landing pair at least its
    minimum apart at the threshold as the run measures it (to 0.1 NM: the plans land within a few
    seconds of their slots, 0.11 NM at 140 kt per 3 s), every slot at or after its estimate."""
    un = json.loads((managed_runs["unmanaged"] / "summary.json").read_text())
    assert un["losses_of_separation"] > 0 and un["wake_infringements"] > 0
    s = json.loads((managed_runs["managed"] / "summary.json").read_text())
    assert s["wake_infringements"] == 0
    assert s["losses_of_separation"] == 0
    a = s["arrivals"]
    assert a["managed"] == 20 and a["landed"] == 20
    for pair, v in a["spacing_at_threshold"].items():
        assert v["min_nm"] >= v["required_nm"] - 0.1, pair
    with open(managed_runs["managed"] / "flights.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert {"sequence", "eta_s", "slot_s", "landed_s", "delay_s", "delay_speed_s", "delay_path_s", "delay_hold_s",
            "hold_laps"} <= set(rows[0])
    assert sorted(int(r["sequence"]) for r in rows) == list(range(1, 21))
    for r in rows:
        assert float(r["slot_s"]) >= float(r["eta_s"]) - 1e-6
        assert abs(float(r["landed_s"]) - float(r["slot_s"])) < 10.0
    assert sum(float(r["delay_s"]) for r in rows) > 300.0  # (90 s apart over three entries: some waited)


def test_managed_flights_join_the_glide_path_from_below_and_land_stable(managed_runs):
    """The manager slows flights down to absorb their delay, and BADA's idle descent at a lower
    speed is shallower: without a descent rate from the controller, 9 of the 20 joined the final
    high (up to 4,850 ft above the glide path) and dived (up to 4,790 ft/min below 1,000 ft).
    Checked on the geometry alone (pyproj): where each flight is cleared for the approach it is
    no more than 1,000 ft above the 3 degree glide path at its distance from the threshold, and
    every approach passes the stabilised-approach gate (FSF ALAR 7.1: at most 1,000 ft/min of
    sink below 1,000 ft)."""
    s = json.loads((managed_runs["managed"] / "summary.json").read_text())
    assert s["approaches"]["through_gate"] == 20 and s["approaches"]["unstable"] == 0
    t = pq.read_table(managed_runs["managed"] / "trajectories.parquet").to_pandas()
    lat0, lon0, elev_ft = 51.4648, -0.4341, 78.0
    joined = 0
    for _cs, d in t.groupby("callsign"):
        app = d[d["phase"] == "approach"]
        first = app.iloc[0]
        dist_m = WGS84.inv(lon0, lat0, float(first["lon_deg"]), float(first["lat_deg"]))[2]
        path_ft = elev_ft + units.m_to_ft(dist_m * np.tan(np.radians(3.0)))
        assert float(first["alt_ft"]) <= path_ft + 1000.0, (_cs, float(first["alt_ft"]), float(path_ft))
        joined += 1
    assert joined == 20


def test_time_based_spacing_in_a_headwind_keeps_the_wake_minima_as_times(tmp_path):
    """arrivals.yaml managed on a runway spaced by time in a 35 kt headwind: the wake check
    (separation/wake.py: a follower's time behind its leader at its ground speed against the
    minimum's time at its airspeed) finds no infringement, and every flight lands; the landings come
    closer in distance than in calm air (the minima held as S GS/TAS), not in time."""
    text = (SCENARIOS / "arrivals.yaml").read_text().replace(
        "    glide_deg: 3\n", "    glide_deg: 3\n    spacing: time\n", 1).replace(
        "duration_s: 2400", "duration_s: 3000", 1)  # (the last slot in the wind: 2,435 s)
    path = tmp_path / "tbs.yaml"
    path.write_text(text + "\narrivals: {runway: 27L}\nwind: {direction_deg: 270, speed_kt: 35}\n")
    assert main(["run", str(path), "--out", str(tmp_path / "o"), "--no-record", "--no-png"]) == 0
    s = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert s["wake_infringements"] == 0
    assert s["arrivals"]["landed"] == 20
    assert s["arrivals"]["interval_below_required_at_threshold"] == 0


def test_the_speed_schedules_capacity_is_what_the_flown_finals_give(managed_runs):
    """summary.json's analytic capacity on the approach's speed law alone (each flight's type down
    the glide path at its descent schedule, performance/approach_speeds.py) against the same model
    on the run's own flown time-to-go profiles: the step flies that law, so the two agree (within
    2 %), where the constant-speed figure, a different model, need not."""
    cap = json.loads((managed_runs["managed"] / "summary.json").read_text())["arrivals"]["capacity"]
    assert cap["schedule_landings_per_hour"] == pytest.approx(cap["profiles_landings_per_hour"], rel=0.02)


def _two_flights() -> str:
    text = (SCENARIOS / "arrivals.yaml").read_text()
    head, flights = text.split("flights:\n", 1)
    items = flights.split("\n  - callsign: ")
    return head + "flights:\n" + items[0] + "\n  - callsign: " + items[1] + "\n"


def test_arrivals_block_errors_are_one_line(tmp_path, capsys):
    text = _two_flights() + "arrivals: {runway: 09R}\n"
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    assert main(["run", str(path), "--out", str(tmp_path / "o"), "--no-record"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "arrivals.runway" in err[0] and "09R" in err[0] and "bad.yaml" in err[0]
    path.write_text(_two_flights() + "arrivals: {runway: 27L, passes: many}\n")
    assert main(["run", str(path), "--out", str(tmp_path / "o"), "--no-record"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "arrivals.passes" in err[0]


def test_the_delay_for_a_slot_is_read_off_the_flown_ladder():
    """The planning reads, on a ladder of flown (delay, landing) pairs, the least delay that lands at
    the slot: linear between the rungs that straddle it (a jump, as a whole lap makes, included),
    slope 1 beyond the ends, a rung that did not land skipped. Checked by hand."""
    from viz_sim.sim.arrival_manager import _demand_for

    d = np.array([0.0, 30.0, 60.0, 90.0, 120.0])
    landed = 1000.0 + np.array([0.0, 28.0, 150.0, np.nan, 210.0])  # (a jump of 122 s between 30 and 60)
    assert _demand_for(1014.0, d, landed) == pytest.approx(14.0 * 30.0 / 28.0)
    assert _demand_for(1100.0, d, landed) == pytest.approx(30.0 + 72.0 * 30.0 / 122.0)
    assert _demand_for(1180.0, d, landed) == pytest.approx(60.0 + 30.0 * 60.0 / 60.0)  # (across the NaN rung)
    assert _demand_for(1300.0, d, landed) == pytest.approx(120.0 + 90.0)
    assert _demand_for(990.0, d, landed) == pytest.approx(-10.0)


def test_the_split_absorbs_the_whole_delay_in_the_controllers_order():
    """A delay is split speed first (to its largest), then the dog-leg, then whole laps whose legs
    stay within 0 .. hold_leg_min minutes; the parts add up to the delay at every delay (no gap
    where speed and dog-leg together outlast the shortest hold), and each part grows with it."""
    from viz_sim.scenario.schema import ArrivalsSpec
    from viz_sim.sim.arrival_manager import _Flyable, _split

    fl = _Flyable(flight=None, route_time_s=1200.0, ias_ms=128.0, v_min_ms=105.0, tas_ms=150.0, radius_m=4000.0,
                  leg_m=40000.0, side=1.0, path_eff=0.9, hold_entry_s=40.0, hold_lap_s=250.0, hold_v_ms=120.0)
    spec = ArrivalsSpec(runway="27L", hold_leg_min=1.0)
    speed_max = 1200.0 * (128.0 / 105.0 - 1.0)
    prev = None
    for delay in np.arange(0.0, 4000.0, 0.5):
        p = _split(float(delay), fl, spec)
        assert p["speed"] + p["path"] + p["hold"] + p["unabsorbed"] == pytest.approx(delay, abs=1e-6)
        assert p["unabsorbed"] == 0.0
        assert 0.0 <= p["hold_leg_m"] <= 60.0 * 120.0 + 1e-6
        if p["path"] > 0.0 and p["laps"] == 0:
            assert p["speed"] == pytest.approx(speed_max)
        if prev is not None and p["laps"] == prev["laps"]:
            assert p["hold"] >= prev["hold"] - 1e-9
        prev = p
    assert prev["laps"] == int(np.ceil((4000.0 - 0.5 - speed_max - prev["path"] - 40.0) / (250.0 + 120.0)))


def test_stepping_stacks_worked_by_hand():
    """Worked by hand (margin M = 240 s, stagger 75 s): at fix A, k0 (in at 0, out at 1000) holds
    at the bottom, 7,000 ft; k1 (in at 200, out at 1500) enters above it at 8,000 ft and steps down
    at 1000 + M = 1240; k2 (in at 300, out at 2000) enters at 9,000 ft, steps down behind k1 at
    1000 + M + 75 = 1315 and again at 1500 + M = 1740; k3 holds alone at fix B at 7,000 ft. k4,
    not holding, enters A at 1600 at 8,500 ft, within 1,000 ft of k2's 8,000: it meets the stack.
    At fix C a holder entering at 7,500 ft above one at the bottom is given 8,000 ft: it enters at
    that level (raised), 1,000 ft above the other."""
    from viz_sim.sim.arrival_manager import stack_level_m, stack_schedule

    ft = units.FT
    fix = ["A", "A", "A", "B", "A"]
    t_in = np.array([0.0, 200.0, 300.0, 0.0, 1600.0])
    t_out = np.array([1000.0, 1500.0, 2000.0, 900.0, 1600.0])
    entry = np.array([12000.0, 12000.0, 13000.0, 12000.0, 8500.0]) * ft
    holding = np.array([True, True, True, True, False])
    stacks, raised, met = stack_schedule(fix, t_in, t_out, entry, holding)
    expect = [([0.0], [7000.0]), ([200.0, 1240.0], [8000.0, 7000.0]),
              ([300.0, 1315.0, 1740.0], [9000.0, 8000.0, 7000.0]), ([0.0], [7000.0])]
    for (times, levels), (t_x, l_x) in zip(stacks[:4], expect, strict=True):
        np.testing.assert_allclose(times, t_x)
        np.testing.assert_allclose(levels / ft, l_x)
    assert stacks[4] is None and met == 1 and raised == 0
    assert stack_level_m(stacks[2], 1314.0) / ft == pytest.approx(9000.0)
    assert stack_level_m(stacks[2], 1315.0) / ft == pytest.approx(8000.0)
    stacks, raised, met = stack_schedule(["C", "C"], np.array([0.0, 100.0]), np.array([1000.0, 2000.0]),
                                         np.array([9000.0, 7500.0]) * ft, np.array([True, True]))
    np.testing.assert_allclose(stacks[1][1] / ft, [8000.0, 7000.0])
    assert raised == 1 and met == 0  # (it enters at 8,000 ft, 1,000 ft above the holder at the bottom)


def test_stacks_are_set_again_for_a_new_holder_losing_separation_in_its_hold():
    """k2 became a holder after the stacks were set (no level): a loss between it and k0 at its
    fix during its hold, or in the 240 s after it (flying level out), sets the stacks again; one
    before or after that, with a flight at another fix, or between two stacked holders, does not."""
    from viz_sim.sim.arrival_manager import held_unstacked_in_loss

    fix = ["A", "A", "A", "B"]
    t_in, t_out = np.array([0.0, 100.0, 300.0, 300.0]), np.array([900.0, 1200.0, 800.0, 700.0])
    holding = np.array([True, True, True, True])
    stacked = [True, True, False, True]

    def check(a, b, t):
        return held_unstacked_in_loss([a], [b], [t], fix, t_in, t_out, holding, stacked)

    assert check(0, 2, 500.0) and check(2, 1, 300.0)
    assert check(2, 0, 850.0)  # (flying level out of its hold: still at its entry altitude)
    assert not check(0, 2, 200.0) and not check(2, 0, 1100.0)  # (before its hold, past its margin)
    assert not check(2, 3, 500.0)  # (at another fix)
    assert not check(0, 1, 500.0)  # (both stacked: a repair's business)
    assert held_unstacked_in_loss([0, 2], [1, 0], [500.0, 500.0], fix, t_in, t_out, holding, stacked)


def _stacked_stream() -> str:
    """Twelve arrivals offered 30 s apart, in turn at ENE30 and ESE30 (each 60 s apart, 26 NM from
    the final's CL12), entering higher as they come (7,000 to 12,000 ft, as they would be given
    the top of a growing stack): the later ones must hold."""
    head = (SCENARIOS / "saturated.yaml").read_text().split("flights:\n", 1)[0]
    flights = "".join(f"""  - callsign: STK{k + 1}
    type: {("A320", "B738", "E190")[k % 3]}
    phase: descent
    position: {{fix: {("ENE30", "ESE30")[k % 2]}, alt_ft: {7000 + 1000 * (k // 2)}}}
    heading_mag_deg: {(197, 337)[k % 2]}
    ias_kt: 250
    mass_fraction: 0.4
    spawn_s: {30 * k}
    cleared_alt_ft: 4000
    route: [{{fix: CL20, ias_kt: 210}}, {{fix: CL12}}]
    approach_at_route_end: 27L
""" for k in range(12))
    return head.replace("duration_s: 9000", "duration_s: 3600") + "flights:\n" + flights


def test_a_stack_steps_down_and_its_holders_join_the_final_stable(tmp_path):
    """Twelve arrivals at two fixes, from 7,000 to 12,000 ft: the later ones hold in stepping
    stacks at both. No loss of separation (the run's own monitor: the holders' levels stay
    1,000 ft apart as they step down; the static levels before, in this stream: 3 losses), and
    every approach passes the stabilised-approach gate (FSF ALAR 7.1: no more than 1,000 ft/min of
    sink below 1,000 ft)."""
    path = tmp_path / "stack.yaml"
    path.write_text(_stacked_stream())
    assert main(["run", str(path), "--out", str(tmp_path / "o"), "--no-record", "--no-png"]) == 0
    s = json.loads((tmp_path / "o" / "summary.json").read_text())
    with open(tmp_path / "o" / "flights.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    held = [int(r["callsign"][3:]) for r in rows if int(r["hold_laps"]) > 0]
    assert len(held) >= 4 and {k % 2 for k in held} == {0, 1}  # (both fixes' stacks)
    assert s["losses_of_separation"] == 0 and s["wake_infringements"] == 0
    assert s["approaches"]["through_gate"] == 12 and s["approaches"]["unstable"] == 0


def test_compare_recordings_draw_the_plan_as_run_does(tmp_path):
    """Each mix's recording in compare holds its plan's sequence panel, as a run's does."""
    import rerun.chunk as rc

    path = tmp_path / "two.yaml"
    path.write_text(_two_flights() + "arrivals: {runway: 27L}\n")
    assert main(["compare", str(path), "--mix", "a=A320:1", "--mix", "b=B738:1", "--save", str(tmp_path / "c.rrd"),
                 "--no-progress"]) == 0
    reader = rc.RrdReader(tmp_path / "c.rrd")
    stores = reader.recordings()
    assert len(stores) == 2
    for store in stores:
        assert any(ch.entity_path.endswith("arrivals/sequence") for ch in reader.stream(store=store)), store
