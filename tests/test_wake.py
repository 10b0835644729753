"""Wake infringements on final (viz_sim/separation/wake.py) against geometry computed by hand:
aircraft placed on the extended centreline with pyproj's WGS-84 geodesic at chosen distances from
the threshold, the minima read from ICAO Doc 4444 / RECAT-EU as the shipped tables cite them; the
runway keys of the scenario (wake, spacing, mrs_nm, reduced_mrs, wake_table) and their errors; and
one scenario flown end to end, its alerts.csv rows of kind wake."""

from __future__ import annotations

import csv
import math

import numpy as np
import pytest
from pyproj import Geod

from viz_sim import units
from viz_sim.airport.separation import runway_wake_table, scheme_minimum_nm
from viz_sim.errors import VizSimError
from viz_sim.physics.geodesy import ground_ecef
from viz_sim.scenario.loader import load_scenario_text
from viz_sim.separation.wake import SCHEME_COLUMN, wake_pairs

GEOD = Geod(ellps="WGS84")
THR = (51.4648, -0.4341)  # lat, lon deg
COURSE_DEG = 270.0  # true final course: the final lies east of the threshold
# ICAO categories J H M L -> 0 1 2 3; RECAT-EU A .. F -> 0 .. 5
ICAO = {"J": 0, "H": 1, "M": 2, "L": 3}
RECAT = {c: i for i, c in enumerate("ABCDEF")}


def _on_final(dist_nm, thr=THR, course=COURSE_DEG):
    """(lat, lon) rad of a point dist_nm out on the extended centreline (geodesic from the threshold
    against the course)."""
    lon, lat, _ = GEOD.fwd(thr[1], thr[0], (course + 180.0) % 360.0, dist_nm * units.NM)
    return math.radians(lat), math.radians(lon)


def _check(dists_nm, alts_ft, cats, scheme="icao", rwy=None, runways=1, ratio=None):
    """wake_pairs of aircraft at these distances (NM), altitudes (ft) and categories ((recat, icao)
    per aircraft), runway 0 (or ``rwy``) of ``runways`` runways all using ``scheme``; ``ratio``: each
    aircraft's GS / TAS on a runway spaced by time."""
    n = len(dists_nm)
    lat, lon = np.array([_on_final(d) for d in dists_nm]).T
    x, y, z, *_ = ground_ecef(lat, lon, np.zeros(n), np.zeros(n))
    thr_lat, thr_lon = np.radians([THR[0]] * runways), np.radians([THR[1]] * runways)
    tx, ty, tz, ux, uy, uz = ground_ecef(thr_lat, thr_lon, np.radians([COURSE_DEG] * runways), np.ones(runways))
    minimum = np.zeros((runways, 6, 6))
    sch = np.full(runways, -1)
    if scheme != "none":
        m = units.nm_to_m(scheme_minimum_nm(runway_wake_table(scheme), scheme))
        minimum[:, :m.shape[0], :m.shape[1]] = m
        sch[:] = SCHEME_COLUMN[scheme]
    return wake_pairs(np.zeros(n, int), np.zeros(n, int) if rwy is None else np.asarray(rwy), np.ones(n, bool),
                      x, y, z, np.asarray(alts_ft, float) * units.FT, np.asarray(cats), sch, minimum,
                      np.column_stack([tx, ty, tz]), np.column_stack([ux, uy, uz]), ratio=ratio)


def _glide_ft(d_nm):  # 3 deg glide path above a 78 ft threshold
    return 78.0 + d_nm * units.NM * math.tan(math.radians(3.0)) / units.FT


HEAVY, MEDIUM = (1, ICAO["H"]), (4, ICAO["M"])  # (RECAT-EU, ICAO): a B744-like C/H and an E-like M


def test_icao_heavy_leading_medium_at_4nm_infringes_5nm():
    # leader at 2 NM, follower 4.0 NM behind at 6 NM, both on the glide path (follower 1,274 ft above)
    lead, foll, dh, dv, req = _check([2.0, 6.0], [_glide_ft(2.0), _glide_ft(6.0)], [HEAVY, MEDIUM])
    assert (lead.tolist(), foll.tolist()) == ([0], [1])
    assert req[0] == pytest.approx(5.0 * units.NM)  # Doc 4444 8.7.3.4: HEAVY -> MEDIUM 5 NM
    assert dh[0] / units.NM == pytest.approx(4.0, abs=1e-3)  # the chord of two points on one geodesic
    assert dv[0] / units.FT == pytest.approx(_glide_ft(6.0) - _glide_ft(2.0))


def test_time_based_spacing_checks_the_calm_air_time_of_the_minimum():
    # HEAVY -> MEDIUM 5 NM; on a runway spaced by time the follower needs the 5 NM's calm-air time
    # (5 NM / TAS) behind the leader at its ground speed: 5 NM x GS / TAS of distance
    alts = [_glide_ft(2.0), _glide_ft(6.0)]
    head = np.array([1.0, 110.0 / 145.0])  # (a 35 kt headwind on a 145 kt final: 3.79 NM)
    lead, *_, req = _check([2.0, 6.0], alts, [HEAVY, MEDIUM], ratio=head)  # 4.0 NM behind
    assert lead.size == 0
    lead, *_, req = _check([2.0, 5.7], [_glide_ft(2.0), _glide_ft(5.7)], [HEAVY, MEDIUM], ratio=head)
    assert lead.size == 1 and req[0] == pytest.approx(5.0 * units.NM * 110.0 / 145.0)  # 3.7 NM < 3.79
    tail = np.array([1.0, 160.0 / 145.0])  # (a tailwind: 5.52 NM needed)
    assert _check([2.0, 7.3], [_glide_ft(2.0), _glide_ft(7.3)], [HEAVY, MEDIUM], ratio=tail)[0].size == 1
    assert _check([2.0, 7.3], [_glide_ft(2.0), _glide_ft(7.3)], [HEAVY, MEDIUM])[0].size == 0  # (distance: 5.3)


def test_order_in_the_arrays_does_not_matter():
    lead, foll, *_ = _check([6.0, 2.0], [2000.0, 1000.0], [MEDIUM, HEAVY])
    assert (lead.tolist(), foll.tolist()) == ([1], [0])


def test_icao_at_5_5nm_is_clear():
    assert _check([2.0, 7.5], [_glide_ft(2.0), _glide_ft(7.5)], [HEAVY, MEDIUM])[0].size == 0


def test_follower_1500ft_below_is_clear_900ft_below_is_not():
    assert _check([2.0, 6.0], [3000.0, 1500.0], [HEAVY, MEDIUM])[0].size == 0
    assert _check([2.0, 6.0], [3000.0, 2100.0], [HEAVY, MEDIUM])[0].size == 1


def test_another_runway_is_clear():
    assert _check([2.0, 6.0], [1000.0, 2000.0], [HEAVY, MEDIUM], rwy=[0, 1], runways=2)[0].size == 0
    assert _check([2.0, 6.0], [1000.0, 2000.0], [HEAVY, MEDIUM], rwy=[1, 1], runways=2)[0].size == 1


def test_medium_leading_heavy_has_no_wake_minimum():
    assert _check([2.0, 4.0], [1000.0, 1500.0], [MEDIUM, HEAVY])[0].size == 0


def test_every_pair_on_the_final_not_only_consecutive_ones():
    # H at 2, M at 5 (3 NM: infringes H-M 5), L at 7.5 (5.5 NM behind H: infringes H-L 6; 2.5 behind M: M-L 5)
    light = (5, ICAO["L"])
    lead, foll, _dh, _dv, req = _check([2.0, 5.0, 7.5], [1000.0, 1500.0, 2000.0], [HEAVY, MEDIUM, light])
    got = sorted(zip(lead.tolist(), foll.tolist(), np.round(req / units.NM, 6).tolist(), strict=True))
    assert got == [(0, 1, 5.0), (0, 2, 6.0), (1, 2, 5.0)]


def test_recat_eu_upper_heavy_leading_lower_medium():
    b, e, d = (RECAT["B"], 1), (RECAT["E"], 2), (RECAT["D"], 2)
    lead, _f, _dh, _dv, req = _check([2.0, 6.0], [1000.0, 1500.0], [b, e], scheme="recat_eu")
    assert lead.size == 1 and req[0] == pytest.approx(5.0 * units.NM)  # RECAT-EU B -> E 5 NM
    assert _check([2.0, 7.1], [1000.0, 1500.0], [b, e], scheme="recat_eu")[0].size == 0
    # D behind D: no wake minimum (the radar minimum only), even 2 NM apart
    assert _check([2.0, 4.0], [1000.0, 1500.0], [d, d], scheme="recat_eu")[0].size == 0


def test_wake_none_checks_nothing():
    assert _check([2.0, 3.0], [1000.0, 1100.0], [HEAVY, MEDIUM], scheme="none")[0].size == 0


# ---------------------------------------------------------------- the scenario keys

BASE = """name: wake
start: 2026-06-01T08:00:00Z
duration_s: 60
origin: {lat_deg: 51.47, lon_deg: -0.45}
runways:
  27L:
    threshold: {lat_deg: 51.4648, lon_deg: -0.4341}
    elevation_ft: 78
    course_mag_deg: 268.65
RUNWAY_KEYS
flights:
  - {callsign: A1, type: A320, phase: cruise, position: {lat_deg: 51.5, lon_deg: 0.0, alt_ft: 5000},
     heading_mag_deg: 270, ias_kt: 200}
"""


def _load(keys: str, tmp_path=None):
    text = BASE.replace("RUNWAY_KEYS", "\n".join("    " + k for k in keys.splitlines()) if keys else "")
    return load_scenario_text(text, "s.yaml", base_dir=tmp_path)


def test_runway_defaults_and_keys(tmp_path):
    rw = _load("").runways["27L"]
    assert (rw.wake, rw.spacing, rw.mrs_m, rw.reduced_mrs, rw.wake_table) == ("recat_eu", "distance", None, False,
                                                                              None)
    rw = _load("wake: icao\nspacing: time\nmrs_nm: 2.5\nreduced_mrs: true").runways["27L"]
    assert (rw.wake, rw.spacing, rw.reduced_mrs) == ("icao", "time", True)
    assert rw.mrs_m == pytest.approx(2.5 * 1852.0)


def test_a_users_matrix_in_any_category_order(tmp_path):
    (tmp_path / "m.csv").write_text("# mine\nleader,M,L,H,J\nH,6,7,5,\nJ,7,8,6,\nM,,6,,\nL,,,,\n")
    rw = _load("wake: icao\nwake_table: m.csv", tmp_path).runways["27L"]
    m = scheme_minimum_nm(runway_wake_table(rw.wake, rw.wake_table), "icao")  # J H M L order
    assert m[ICAO["H"], ICAO["M"]] == 6.0 and m[ICAO["H"], ICAO["H"]] == 5.0 and m[ICAO["M"], ICAO["L"]] == 6.0


@pytest.mark.parametrize("keys, field, words", [
    ("wake: recat", "runways.27L.wake", "expected one of recat_eu, icao, none"),
    ("spacing: distances", "runways.27L.spacing", "expected one of distance, time"),
    ("mrs_nm: 0", "runways.27L.mrs_nm", "a distance in NM"),
    ("reduced_mrs: 2.5", "runways.27L.reduced_mrs", "true or false"),
    ("wake_table: nowhere.csv", "runways.27L.wake_table", "existing matrix file"),
    ("wake: none\nwake_table: m.csv", "runways.27L.wake_table", "wake: none"),
    ("wake_table: m.csv", "runways.27L.wake_table", "needs exactly A, B, C, D, E, F"),
])
def test_runway_key_errors_name_file_line_field(tmp_path, keys, field, words):
    (tmp_path / "m.csv").write_text("leader,J,H,M,L\nJ,,6,7,8\nH,,4,5,6\nM,,,,5\nL,,,,\n")
    with pytest.raises(VizSimError) as e:
        _load(keys, tmp_path)
    text = str(e.value)
    assert "s.yaml:" in text and field in text and words in text and "\n" not in text
    assert e.value.line is not None and 9 <= e.value.line <= 11


def test_a_bad_matrix_names_its_own_file_and_line(tmp_path):
    (tmp_path / "m.csv").write_text("leader,J,H,M,L\nJ,,6,7,8\nH,,four,5,6\nM,,,,5\nL,,,,\n")
    with pytest.raises(VizSimError) as e:
        _load("wake: icao\nwake_table: m.csv", tmp_path)
    assert "m.csv" in str(e.value) and e.value.line == 3 and "H-H" in str(e.value)


# ---------------------------------------------------------------- end to end

E2E = """name: wake end to end
start: 2026-06-01T08:00:00Z
duration_s: 20
origin: {lat_deg: 51.47, lon_deg: -0.45}
separation: {horizontal_nm: 3, vertical_ft: 1000, lookahead_s: 60}
WIND
runways:
  27L:
    threshold: {lat_deg: 51.4648, lon_deg: -0.4341}
    elevation_ft: 78
    course_mag_deg: 268.65
    wake: WAKE
    spacing: SPACING
flights:
  - {callsign: HVY, type: B744, phase: approach, position: {lat_deg: LAT, lon_deg: LON1, alt_ft: ALT1},
     heading_mag_deg: 268.65, ias_kt: 160, commands: [{t_s: 0, approach: 27L}]}
  - {callsign: MED, type: A320, phase: approach, position: {lat_deg: LAT, lon_deg: LON2, alt_ft: ALT2},
     heading_mag_deg: 268.65, ias_kt: 160, commands: [{t_s: 0, approach: 27L}]}
"""


def _fly(tmp_path, wake, gap_nm=4.0, spacing="distance", headwind_kt=None):
    from viz_sim.jobs.run import run_scenario

    lat1, lon1 = _on_final(4.0)
    lat2, lon2 = _on_final(4.0 + gap_nm)
    text = (E2E.replace("WAKE", wake).replace("LAT", f"{math.degrees(lat1):.6f}")
            .replace("LON1", f"{math.degrees(lon1):.6f}").replace("LON2", f"{math.degrees(lon2):.6f}")
            .replace("ALT1", f"{_glide_ft(4.0):.0f}").replace("ALT2", f"{_glide_ft(4.0 + gap_nm):.0f}")
            .replace("SPACING", spacing)
            .replace("WIND", "" if headwind_kt is None else f"wind: {{direction_deg: 270, speed_kt: {headwind_kt}}}"))
    (tmp_path / "s.yaml").write_text(text)
    out = tmp_path / f"{wake}-{spacing}-{headwind_kt}-{gap_nm}"
    assert run_scenario(tmp_path / "s.yaml", out_dir=out, progress=False, echo=lambda *_: None,
                        picture=False) == 0
    with open(out / "alerts.csv", newline="") as fh:
        return [r for r in csv.DictReader(fh) if r["kind"] == "wake"]


def test_flown_heavy_leading_medium_4nm_icao_and_none(tmp_path):
    # (the threshold's course is magnetic 268.65; the final placed on true 270 is ~1.3 deg off it, a
    # few hundred metres at 8 NM: the aircraft stay within a metre or so of 4 NM apart along it)
    rows = _fly(tmp_path, "icao")
    assert len(rows) == 1
    r = rows[0]
    assert (r["callsign_a"], r["callsign_b"], float(r["required_nm"])) == ("HVY", "MED", 5.0)
    assert 3.5 < float(r["min_h_nm"]) < 4.1 and float(r["start_s"]) == 0.0
    assert _fly(tmp_path, "none") == []
    # RECAT-EU (the default): B744 B (upper heavy) -> A320 D (upper medium) 4 NM; 3.5 NM apart infringes
    rows = _fly(tmp_path, "recat_eu", gap_nm=3.5)
    assert len(rows) == 1 and float(rows[0]["required_nm"]) == 4.0


def test_flown_time_based_spacing_in_a_headwind_allows_the_shorter_distance(tmp_path):
    # 4.3 NM behind a heavy (ICAO 5 NM): an infringement by distance, and by time in calm air; with
    # 35 kt on the nose (GS / TAS about 0.79 on a 165 kt final: 3.9 NM of calm-air time) it is clear
    assert len(_fly(tmp_path, "icao", gap_nm=4.3, headwind_kt=35)) == 1
    assert len(_fly(tmp_path, "icao", gap_nm=4.3, spacing="time")) == 1
    assert _fly(tmp_path, "icao", gap_nm=4.3, spacing="time", headwind_kt=35) == []
    rows = _fly(tmp_path, "icao", gap_nm=3.5, spacing="time", headwind_kt=35)  # (3.5 < 3.9: still one)
    assert len(rows) == 1 and 3.7 < float(rows[0]["required_nm"]) < 4.1


@pytest.mark.parametrize("layout", ["replications in order", "replications interleaved", "one crowded final"])
def test_wake_pairs_are_every_pair_the_definition_names(layout):
    # the compiled pass (its order by insertion within each replication, or by merge sorts)
    # against every pair tested directly: same replication and runway, both on final, the
    # follower farther out and less than 1,000 ft below, closer than its minimum
    rng = np.random.default_rng(7)
    n = 300
    reps = np.zeros(n, int) if layout == "one crowded final" else np.sort(rng.integers(0, 40, n))
    if layout == "replications interleaved":
        reps = rng.permutation(reps)
    rwy = rng.integers(-1, 2, n)  # (-1: no runway)
    on = rng.random(n) < 0.8
    d_nm = rng.uniform(0.5, 15.0 if layout != "one crowded final" else 60.0, n)
    alt_ft = np.array([_glide_ft(d) for d in d_nm]) + rng.uniform(-1500.0, 1500.0, n)
    cats = np.column_stack([rng.integers(0, 6, n), rng.integers(0, 4, n)])
    lat, lon = np.array([_on_final(d) for d in d_nm]).T
    x, y, z, *_ = ground_ecef(lat, lon, np.zeros(n), np.zeros(n))
    tx, ty, tz, ux, uy, uz = ground_ecef(np.radians([THR[0]] * 2), np.radians([THR[1]] * 2),
                                         np.radians([COURSE_DEG] * 2), np.ones(2))
    minimum = np.zeros((2, 6, 6))
    minimum[0] = units.nm_to_m(scheme_minimum_nm(runway_wake_table("recat_eu"), "recat_eu"))
    m_icao = units.nm_to_m(scheme_minimum_nm(runway_wake_table("icao"), "icao"))
    minimum[1, :m_icao.shape[0], :m_icao.shape[1]] = m_icao
    scheme = np.array([SCHEME_COLUMN["recat_eu"], SCHEME_COLUMN["icao"]])
    ratio = rng.uniform(0.7, 1.1, n)
    h = alt_ft * units.FT
    lead, foll, dh, dv, req = wake_pairs(reps, rwy, on, x, y, z, h, cats, scheme, minimum,
                                         np.column_stack([tx, ty, tz]), np.column_stack([ux, uy, uz]), ratio=ratio)
    got = sorted(zip(lead.tolist(), foll.tolist(), strict=True))
    want = []
    for f in range(n):
        for ld in range(n):
            if ld == f or not (on[f] and on[ld]) or rwy[f] < 0 or rwy[f] != rwy[ld] or reps[f] != reps[ld]:
                continue
            if not d_nm[f] > d_nm[ld] or h[ld] - h[f] >= 304.8:
                continue
            s = scheme[rwy[f]]
            need = minimum[rwy[f], cats[ld, s], cats[f, s]] * ratio[f]
            d = math.dist((x[f], y[f], z[f]), (x[ld], y[ld], z[ld]))
            if need > 0.0 and d < need - 1e-6:
                want.append((ld, f))
    assert len(want) > 20  # (the draw has infringements to find)
    assert got == sorted(want)
    k = {p: q for q, p in enumerate(zip(lead.tolist(), foll.tolist(), strict=True))}
    ld, f = want[0]
    assert dh[k[(ld, f)]] == pytest.approx(math.dist((x[f], y[f], z[f]), (x[ld], y[ld], z[ld])))
    assert dv[k[(ld, f)]] == pytest.approx(abs(h[f] - h[ld]))
    s = scheme[rwy[f]]
    assert req[k[(ld, f)]] == pytest.approx(minimum[rwy[f], cats[ld, s], cats[f, s]] * ratio[f])


def test_the_pairs_not_seen_yet_are_those_numpy_isin_does_not_find():
    """wake._unseen (the pairs remembered for the events' labels): keys of (min id, max id) and
    which of them the sorted known keys lack, against numpy's own packing and np.isin."""
    from viz_sim.separation.search import _ID_BITS
    from viz_sim.separation.wake import _unseen

    rng = np.random.default_rng(7)
    ids = rng.permutation(10_000)[:400].astype(np.int64)
    lead, foll = rng.integers(0, 400, 300), rng.integers(0, 400, 300)
    want_key = (np.minimum(ids[lead], ids[foll]) << _ID_BITS) | np.maximum(ids[lead], ids[foll])
    for known in (np.zeros(0, np.int64), np.unique(want_key[::3]), np.unique(np.concatenate([want_key, [-1, 2**62]]))):
        key, lead_id, foll_id, new = _unseen(known, ids, lead, foll)
        np.testing.assert_array_equal(key, want_key)
        np.testing.assert_array_equal(lead_id, ids[lead])
        np.testing.assert_array_equal(foll_id, ids[foll])
        np.testing.assert_array_equal(new, ~np.isin(want_key, known))


def test_the_new_pairs_merge_into_the_kept_ones_as_numpy_unique_and_a_sort_would():
    """wake._merged (the pairs kept for the labels): the new keys, each at its first place, merged
    into the sorted kept ones with their leaders, followers and minima, against np.unique's first
    index and a stable argsort of the concatenation."""
    from viz_sim.separation.wake import _merged

    rng = np.random.default_rng(11)
    k0 = np.unique(rng.integers(0, 5_000, 300)).astype(np.int64)
    lead0, foll0, req0 = rng.integers(0, 99, k0.size), rng.integers(0, 99, k0.size), rng.random(k0.size)
    for m in (0, 1, 40, 400):
        key = rng.integers(0, 5_000, m).astype(np.int64)
        key[: m // 2] = key[m // 4: m // 4 + m // 2]  # (keys new more than once)
        lead, foll, req = rng.integers(0, 99, m), rng.integers(0, 99, m), rng.random(m)
        new = ~np.isin(key, k0)
        got = _merged(k0, lead0, foll0, req0, key, lead, foll, req, new)
        u_key, u = np.unique(key[new], return_index=True)
        k = np.concatenate([k0, u_key])
        o = np.argsort(k, kind="stable")
        want = (k[o], np.concatenate([lead0, lead[new][u]])[o], np.concatenate([foll0, foll[new][u]])[o],
                np.concatenate([req0, req[new][u]])[o])
        for a, b in zip(got, want, strict=True):
            np.testing.assert_array_equal(a, b)
