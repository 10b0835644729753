"""The error-free single-runway arrival capacity (viz_sim/airport/capacity.py) and ``viz-sim
capacity``: a worked example from the airport-planning literature, closed forms of the closing and
opening cases and the runway occupancy floor, the command's output and its one-line errors."""

from __future__ import annotations

import json

import numpy as np
import pytest

from viz_sim import units
from viz_sim.airport.capacity import arrival_capacity, expected_interarrival_s, pair_times_on_profiles_s, pair_times_s
from viz_sim.cli import main

NM, KT = units.NM, units.KT

# A. Trani, "Runway Saturation Capacity Estimation Using the Analytical Model of Harris" (Virginia Tech
# CEE 4674 course spreadsheet, January 2002, amended 7 April 2003; Harris, MITRE MTR-4102, 1972):
# common approach 7 NM; classes small, large, heavy; mix 50/30/20 %; approach speeds 100/140/150 kt;
# ROT 42/48/55 s; IFR minimum separations (NM, leader rows x trailer columns)
#   small 2.5 2.5 2.5 / large 4 2.5 2.5 / heavy 6 5 4.
# Its error-free matrix (s): small 90.00 64.29 60.00 / large 216.00 64.29 60.00 / heavy 300.00
# 140.57 96.00, and E(Tij) = 122.20 s.
TRANI_SEP_NM = np.array([[2.5, 2.5, 2.5], [4.0, 2.5, 2.5], [6.0, 5.0, 4.0]])
TRANI_SPEED_KT = np.array([100.0, 140.0, 150.0])
TRANI_MIX = np.array([0.5, 0.3, 0.2])
TRANI_ROT_S = np.array([42.0, 48.0, 55.0])
TRANI_T_S = np.array([[90.00, 64.29, 60.00], [216.00, 64.29, 60.00], [300.00, 140.57, 96.00]])
TRANI_E_S = 122.20


def test_worked_example_trani_harris_model():
    r = arrival_capacity(TRANI_SEP_NM * NM, TRANI_SPEED_KT * KT, TRANI_MIX, 7 * NM, TRANI_ROT_S)
    np.testing.assert_allclose(r.pair_times_s, TRANI_T_S, atol=0.005)
    assert r.expected_interarrival_s == pytest.approx(TRANI_E_S, abs=0.1)
    assert r.landings_per_hour == pytest.approx(3600.0 / TRANI_E_S, abs=0.01)  # 29.46 an hour
    assert not r.rot_bound.any()  # every pair time is above its leader's ROT here


def test_two_classes_closed_form():
    """Two classes worked by hand: fast F at 150 kt and slow S at 100 kt, common path 5 NM, minima
    F-F 3, F-S 5, S-F 3, S-S 3 NM (leader-follower).

    F-F, S-S (equal speeds) and S-F (leader slower: closing, Eq. 1, the minimum at the threshold):
        T_FF = 3/150 h = 72 s,  T_SS = 3/100 h = 108 s,  T_SF = 3/150 h = 72 s.
    F-S (leader faster: opening, Eq. 2, the minimum at the entry of the common path):
        T_FS = (5 + 5)/100 h - 5/150 h = 0.1 h - 0.0333 h = 240 s.
    Mix 1/2, 1/2: E[T] = (72 + 240 + 72 + 108)/4 = 123 s, 3600/123 = 29.27 landings an hour.
    With ROT_F = 80 s (Eq. 3, the leader's occupancy as a floor) T_FF = 80 s and E[T] = 125 s;
    ROT_S = 50 s changes nothing (T_SF = 72 s, T_SS = 108 s are above it).
    """
    sep = np.array([[3.0, 5.0], [3.0, 3.0]]) * NM
    v = np.array([150.0, 100.0]) * KT
    t = pair_times_s(sep, v, 5 * NM)
    np.testing.assert_allclose(t, [[72.0, 240.0], [72.0, 108.0]], rtol=1e-12)
    assert expected_interarrival_s(t, [0.5, 0.5]) == pytest.approx(123.0, rel=1e-12)
    r = arrival_capacity(sep, v, [0.5, 0.5], 5 * NM, [80.0, 50.0])
    np.testing.assert_allclose(r.pair_times_s, [[80.0, 240.0], [72.0, 108.0]], rtol=1e-12)
    assert r.expected_interarrival_s == pytest.approx(125.0, rel=1e-12)
    np.testing.assert_array_equal(r.rot_bound, [[True, False], [False, False]])
    assert arrival_capacity(sep, v, [0.5, 0.5], 5 * NM).landings_per_hour == pytest.approx(3600 / 123)


def test_the_two_cases_meet_at_equal_speeds_and_the_opening_grows_with_the_path():
    sep = np.full((2, 2), 4.0 * NM)
    same = pair_times_s(sep, np.array([140.0, 140.0 - 1e-9]) * KT, 8 * NM)
    np.testing.assert_allclose(same, 4.0 / 140.0 * 3600.0, rtol=1e-9)  # Eq. 2 -> Eq. 1 as v_i -> v_j
    v = np.array([160.0, 120.0]) * KT
    short, long_ = (pair_times_s(sep, v, g * NM)[0, 1] for g in (4.0, 10.0))
    assert long_ - short == pytest.approx(6.0 * (1 / 120 - 1 / 160) * 3600.0)  # d T_ij / d gamma


def run(capsys, *args):
    code = main(list(args))
    out = capsys.readouterr()
    return code, out.out, out.err


def test_profiles_of_constant_speeds_are_the_classic_cases():
    """Time-to-go profiles x / v on a grid: Trani's worked matrix (Eq. 1-3) to 0.01 s."""
    gamma = 7 * NM
    grid = np.linspace(0.0, gamma + 6 * NM, 131)
    prof = grid[None, :] / (TRANI_SPEED_KT * KT)[:, None]
    t = pair_times_on_profiles_s(TRANI_SEP_NM * NM, prof, grid, gamma, TRANI_ROT_S)
    np.testing.assert_allclose(t, TRANI_T_S, atol=0.01)


def test_profiles_a_leader_that_slows_late_opens_only_where_it_is_faster():
    """A leader at 200 kt that slows to 150 kt over its last 4 NM (constant in each part), the
    follower at 150 kt throughout, 3 NM apart, 12 NM common path: the gap opens only over the 8 NM
    where the leader is faster, closed form 3/150 h + 8 (1/150 - 1/200) h = 72 + 48 = 120 s, where a
    constant 200 kt leader over all 12 NM (Eq. 2) gives (12 + 3)/150 - 12/200 h = 144 s."""
    v_f, v_fast = 150 * KT, 200 * KT
    grid = np.linspace(0.0, 16 * NM, 321)
    lead = np.where(grid <= 4 * NM, grid / v_f, 4 * NM / v_f + (grid - 4 * NM) / v_fast)
    prof = np.stack([lead, grid / v_f])
    sep = np.full((2, 2), 3 * NM)
    t = pair_times_on_profiles_s(sep, prof, grid, 12 * NM)
    assert t[0, 1] == pytest.approx(3 * NM / v_f + 8 * NM * (1 / v_f - 1 / v_fast), abs=1e-6)
    assert t[0, 1] == pytest.approx(120.0, abs=1e-6)
    # the leader slower (follower = the late-slowing one): it closes, the minimum at the threshold
    assert t[1, 0] == pytest.approx(3 * NM / v_f, abs=1e-6)
    const = pair_times_s(sep, [v_fast, v_f], 12 * NM)
    assert const[0, 1] == pytest.approx(144.0, abs=0.01)


def test_capacity_command_on_the_worked_example(tmp_path, capsys):
    f = tmp_path / "harris.csv"
    f.write_text("# Trani's IFR minima (NM)\nleader,S,L,H\nS,2.5,2.5,2.5\nL,4,2.5,2.5\nH,6,5,4\n", encoding="utf-8")
    code, out, err = run(capsys, "capacity", "--mix", "S:0.5,L:0.3,H:0.2", "--wake", str(f), "--speeds-kt",
                         "S=100,L=140,H=150", "--rot-s", "S=42,L=48,H=55", "--mrs-nm", "2.5", "--json")
    assert code == 0, err
    r = json.loads(out)
    assert r["categories"] == ["S", "L", "H"]
    np.testing.assert_allclose(r["pair_times_s"], TRANI_T_S, atol=0.005)
    assert r["expected_interarrival_s"] == pytest.approx(TRANI_E_S, abs=0.1)
    code, out, _ = run(capsys, "capacity", "--mix", "S:0.5,L:0.3,H:0.2", "--wake", str(f), "--speeds-kt",
                       "S=100,L=140,H=150", "--mrs-nm", "2.5")
    assert code == 0
    assert "mean inter-arrival time: 122.2 s" in out and "landings per hour: 29.5" in out
    assert "216.0" in out and "140.6" in out


def test_capacity_command_by_type_with_the_open_fleet(capsys):
    code, out, err = run(capsys, "capacity", "--mix", "A320:0.5,B738:0.2,E190:0.2,B772:0.1", "--json")
    assert code == 0, err
    r = json.loads(out)
    assert r["wake"] == "recat_eu" and r["categories"] == ["B", "D", "E"]
    assert r["mix"] == pytest.approx({"B": 0.1, "D": 0.7, "E": 0.2})
    speeds = {t["type"]: t["threshold_speed_kt"] for t in r["types"]}
    assert all(120 < s < 175 for s in speeds.values())
    d = (0.5 * speeds["A320"] + 0.2 * speeds["B738"]) / 0.7  # mix-weighted within D
    assert r["speeds_kt"]["D"] == pytest.approx(d)
    t = np.array(r["pair_times_s"])
    sep = np.array(r["separation_nm"])
    np.testing.assert_array_equal(sep, [[3, 4, 5], [3, 3, 3], [3, 3, 3]])  # B-D 4, B-E 5, the rest MRS
    e = float(np.array(list(r["mix"].values())) @ t @ np.array(list(r["mix"].values())))
    assert r["expected_interarrival_s"] == pytest.approx(e)
    assert r["landings_per_hour"] == pytest.approx(3600.0 / e)
    code, out_icao, _ = run(capsys, "capacity", "--mix", "A320:0.5,B738:0.2,E190:0.2,B772:0.1", "--wake", "icao",
                            "--json")
    icao = json.loads(out_icao)
    assert icao["categories"] == ["H", "M"]
    assert icao["landings_per_hour"] < r["landings_per_hour"]  # RECAT-EU's lighter minima behind B


def test_capacity_command_by_category_and_its_text(capsys):
    code, out, err = run(capsys, "capacity", "--mix", "D:0.6,B:0.4", "--speeds-kt", "D=140,B=150",
                         "--common-path-nm", "6", "--rot-s", "D=50")
    assert code == 0, err
    assert "common approach path 6 NM" in out and "landings per hour:" in out
    lines = out.splitlines()
    assert any(line.split()[:4] == ["D", "0.600", "140.0", "50"] for line in lines)


def test_capacity_on_the_schedule_with_given_speeds_is_the_classic_model(tmp_path, capsys):
    """--speed-profile schedule with every category's speed given flies x / v: Trani's worked
    example (Eq. 1-4) to 0.1 s, as the classic model does."""
    f = tmp_path / "harris.csv"
    f.write_text("leader,S,L,H\nS,2.5,2.5,2.5\nL,4,2.5,2.5\nH,6,5,4\n", encoding="utf-8")
    code, out, err = run(capsys, "capacity", "--mix", "S:0.5,L:0.3,H:0.2", "--wake", str(f), "--speeds-kt",
                         "S=100,L=140,H=150", "--rot-s", "S=42,L=48,H=55", "--mrs-nm", "2.5",
                         "--speed-profile", "schedule", "--json")
    assert code == 0, err
    r = json.loads(out)
    assert r["speed_profile"] == "schedule"
    np.testing.assert_allclose(r["pair_times_s"], TRANI_T_S, atol=0.05)
    assert r["expected_interarrival_s"] == pytest.approx(TRANI_E_S, abs=0.1)


def test_capacity_on_the_schedule_opens_less_behind_a_faster_heavy(capsys):
    """Down the glide path every type flies faster than at its threshold (BADA's increments over
    1.3 V_stall,LD, up to 220 kt above 3,000 ft), and the differences between types shrink where they
    all reach the 220 kt cap: a B772 leader opens less on an A320 follower than at the two threshold
    speeds held over the common path (Eq. 2), and no less than the minimum at the threshold flown at
    most 10 kt above the threshold speed (BADA's increment below 1,500 ft); the closing pair (A320
    leading) is at its minimum at the threshold either way."""
    mix = ["--mix", "B772:0.5,A320:0.5", "--common-path-nm", "12", "--json"]
    _, out, _ = run(capsys, "capacity", *mix)
    classic = json.loads(out)
    code, out, err = run(capsys, "capacity", *mix, "--speed-profile", "schedule")
    assert code == 0, err
    sched = json.loads(out)
    assert sched["categories"] == classic["categories"] == ["B", "D"]
    (bb, bd), (db, dd) = sched["pair_times_s"]
    v_b, v_d = (classic["speeds_kt"][c] * KT for c in "BD")
    assert 4 * NM / (v_d + 10 * KT) < bd < classic["pair_times_s"][0][1] - 10.0
    # (the last 3 NM are flown below 1,000 ft: at the threshold speed, within 1 %)
    assert db == pytest.approx(3 * NM / v_b, rel=0.01)
    assert dd == pytest.approx(3 * NM / v_d, rel=0.01) and bb == pytest.approx(3 * NM / v_b, rel=0.01)
    assert sched["landings_per_hour"] > classic["landings_per_hour"]


@pytest.mark.parametrize("profile", ["threshold", "schedule"])
def test_capacity_in_a_headwind_by_distance_and_by_time(capsys, profile):
    """Trani's worked example in a 30 kt headwind, the speeds given (airspeeds). By distance, every
    pair time is its closed form on the ground speeds g = v - w (Eq. 1, 2: the closing case S / g_j,
    the opening (gamma + S) / g_j - gamma / g_i), at least the ROT. By time, each minimum is the
    time it takes at the follower's airspeed, S g_j / v_j on the ground: the closing case is the calm
    air's S / v_j, the opening one (gamma + S g_j / v_j) / g_j - gamma / g_i, longer than in calm air
    (the common path takes longer to open on the ground). To 0.1 s, on both speed profiles (given
    speeds: constant ones)."""
    f_args = ["--mix", "D:0.5,B:0.5", "--speeds-kt", "D=130,B=150", "--rot-s", "D=48,B=55",
              "--common-path-nm", "8", "--speed-profile", profile, "--json"]
    w = 30 * KT
    got = {}
    for spacing in ("distance", "time"):
        code, out, err = run(capsys, "capacity", *f_args, "--headwind-kt", "30", "--spacing", spacing)
        assert code == 0, err
        got[spacing] = json.loads(out)
    _, out, _ = run(capsys, "capacity", *f_args)
    calm = json.loads(out)
    cats = calm["categories"]
    v = np.array([calm["speeds_kt"][c] * KT for c in cats])
    g = v - w
    s = np.array(calm["separation_nm"]) * NM
    rot = np.array([calm["rot_s"][c] for c in cats])
    gamma = 8 * NM
    for spacing, scale in (("distance", np.ones(2)), ("time", g / v)):
        sj = s * scale[None, :]
        want = np.where(g[:, None] <= g[None, :], sj / g[None, :],
                        (gamma + sj) / g[None, :] - gamma / g[:, None])
        want = np.maximum(want, rot[:, None])
        np.testing.assert_allclose(got[spacing]["pair_times_s"], want, atol=0.1)
        assert got[spacing]["headwind_kt"] == 30.0 and got[spacing]["spacing"] == spacing
    # (time-based: the closing case, D leading B, at the calm air's time, 3 NM at 150 kt = 72 s above
    # D's 48 s occupancy; the whole below distance, above calm)
    t_calm, t_time = np.array(calm["pair_times_s"]), np.array(got["time"]["pair_times_s"])
    assert cats == ["B", "D"] and t_calm[1, 0] > rot[1] + 10.0
    assert t_time[1, 0] == pytest.approx(t_calm[1, 0], abs=0.1)
    assert calm["landings_per_hour"] > got["time"]["landings_per_hour"] > got["distance"]["landings_per_hour"]


@pytest.mark.parametrize(("args", "message"), [
    (["--mix", "A320:0.5,B738:0.4"], "--mix: the fractions sum to 0.9"),
    (["--mix", "A320=1"], "--mix: expected TYPE:FRACTION"),
    (["--mix", "XX99:1"], "--mix: unknown aircraft type 'XX99'"),
    (["--mix", "D:1", "--speeds-kt", "Q=140"], "--speeds-kt: 'Q' is not a category of recat_eu"),
    (["--mix", "D:1", "--speeds-kt", "D=fast"], "--speeds-kt: the value of D is 'fast', not a number"),
    (["--mix", "D:1", "--rot-s", "D=-3"], "--rot-s: the value of D is -3, not a number > 0"),
    (["--mix", "D:1", "--wake", "recat"], "--wake: expected recat_eu, icao or a matrix FILE.csv"),
    (["--mix", "D:1", "--speeds-kt", "D=140", "--headwind-kt", "150"], "--headwind-kt: a headwind of 150 kt stops"),
    (["--mix", "D:1", "--headwind-kt", "nan"], "--headwind-kt: expected a headwind in kt, got nan"),
])
def test_capacity_errors_are_one_line_exit_2(capsys, args, message):
    code, out, err = run(capsys, "capacity", *args)
    assert code == 2 and out == ""
    assert err.startswith("viz-sim: error: ") and message in err and err.count("\n") == 1


def test_capacity_with_a_matrix_file_takes_categories_and_their_speeds(tmp_path, capsys):
    f = tmp_path / "m.csv"
    f.write_text("leader,S,H\nS,,\nH,6,4\n", encoding="utf-8")
    code, _, err = run(capsys, "capacity", "--mix", "A320:1", "--wake", str(f))
    assert code == 2 and "with a matrix file the mix is given by category" in err
    code, _, err = run(capsys, "capacity", "--mix", "S:0.5,H:0.5", "--wake", str(f))
    assert code == 2 and "--speeds-kt: no final approach speed for category S" in err
    f.write_text("leader,S,H\nS,,\nH,6,x\n", encoding="utf-8")
    code, _, err = run(capsys, "capacity", "--mix", "S:0.5,H:0.5", "--wake", str(f), "--speeds-kt", "S=100,H=150")
    assert code == 2 and f"{f}:3: H-H: expected a distance in NM" in err


def test_aircraft_command_shows_both_categories(capsys):
    code, out, _ = run(capsys, "aircraft", "--json")
    assert code == 0
    by_code = {r["code"]: r for r in json.loads(out)}
    assert (by_code["A388"]["wake"], by_code["A388"]["recat_eu"]) == ("J", "A")
    assert (by_code["B763__"]["wake"], by_code["B763__"]["recat_eu"]) == ("H", "C")
    assert by_code["E190"]["recat_eu"] == "E" and by_code["E190"]["recat_eu_source"] == "MTOW and span (open fleet)"
    code, out, _ = run(capsys, "aircraft")
    assert out.splitlines()[0].split()[:4] == ["code", "engine", "wake", "recat"]
    assert any(line.split()[:4] == ["B744__", "Jet", "H", "B"] for line in out.splitlines())
