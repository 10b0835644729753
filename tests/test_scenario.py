"""Scenario files: schema, loader (units, line numbers, validation) and the mixed-fleet generator."""

from __future__ import annotations

import dataclasses
import math
import re
from collections import Counter
from datetime import UTC, datetime
from pathlib import Path

import numpy as np
import pytest

from viz_sim.errors import UnknownAircraftError, VizSimError
from viz_sim.performance.bada3 import load_bada_dir
from viz_sim.scenario import (
    Flight,
    Scenario,
    load_scenario,
    load_scenario_text,
    load_scenario_with_bada,
    schema_text,
)
from viz_sim.scenario.fleet import allocate, initial_bearing_rad
from viz_sim.scenario.loader import KEYS
from viz_sim.units import DEG, FT, KT, NM

FILE = "scn.yaml"


@pytest.fixture(scope="module")
def bada():
    return load_bada_dir()


def example_yaml() -> str:
    return re.search(r"```yaml\n(.*?)```", schema_text(), re.S).group(1)


# ------------------------------------------------------------------ schema document


def test_schema_text_is_the_packaged_schema_md():
    on_disk = (Path(__file__).parents[1] / "viz_sim" / "scenario" / "SCHEMA.md").read_text("utf-8")
    assert schema_text() == on_disk
    assert schema_text().startswith("# viz-sim scenario schema")


@pytest.mark.parametrize("section", sorted(KEYS))
def test_schema_documents_every_key_the_loader_accepts(section):
    doc = schema_text()
    for key in KEYS[section]:
        assert f"`{key}`" in doc, f"{section}.{key} is read by the loader but not documented in SCHEMA.md"


def test_schema_documents_every_default():
    from viz_sim.scenario.loader import DEFAULTS

    doc = schema_text()
    for key, value in DEFAULTS.items():
        row = next((ln for ln in doc.splitlines() if ln.startswith(f"| `{key}` |")), None)
        assert row is not None, key
        shown = (f"`{str(value).lower()}`" if isinstance(value, bool) else f"`{value}`" if isinstance(value, str)
                 else f"{value:g}")
        assert f"| {shown} |" in row, (key, row)


# ------------------------------------------------------------------ the full example


def test_full_example_loads_and_converts_units():
    s = load_scenario_text(example_yaml(), FILE)
    assert isinstance(s, Scenario)
    assert s.name == "Heathrow arrivals and overflights"
    assert s.start == datetime(2026, 6, 1, 12, tzinfo=UTC)
    assert (s.duration_s, s.dt_s, s.seed, s.dt_isa_k) == (3600.0, 1.0, 42, 5.0)
    assert (s.origin.lat_deg, s.origin.lon_deg) == (51.47, -0.4543)
    assert s.wind.direction_true_rad == pytest.approx(250 * math.pi / 180)
    assert s.wind.speed_ms == pytest.approx(20 * 1852 / 3600)
    assert s.separation.horizontal_m == pytest.approx(5 * 1852.0)
    assert s.separation.vertical_m == pytest.approx(304.8)
    assert s.separation.lookahead_s == 120.0
    rw = s.runways["27L"]
    assert rw.elevation_m == pytest.approx(78 * 0.3048)
    assert rw.course_mag_rad == pytest.approx(271 * DEG)
    assert rw.glide_rad == pytest.approx(3 * DEG)
    assert set(s.fixes) == {"LAM", "BIG", "OCK", "BNN"}

    baw = s.flights[0]
    assert baw.callsign == "BAW123" and not baw.generated
    assert baw.alt_m == pytest.approx(3048.0)
    assert baw.ias_ms == pytest.approx(128.611, abs=1e-3)
    assert baw.heading_mag_rad == pytest.approx(math.pi / 2)
    assert baw.heading_true_rad is None
    assert (baw.lat_deg, baw.lon_deg, baw.position_fix) == (51.6461, 0.1519, "LAM")
    assert baw.mass_fraction == 0.5 and baw.mass_kg is None  # no BADA directory given
    assert baw.route[0].fix == "BIG" and baw.route[0].alt_m == pytest.approx(7000 * FT)
    assert baw.route[0].ias_ms == pytest.approx(220 * KT)
    assert baw.route[1].fix is None and baw.route[1].alt_m is None
    kinds = [c.kind for c in baw.commands]
    assert kinds == ["alt", "direct_to", "approach"]
    assert baw.commands[0].alt_m == pytest.approx(6000 * FT)
    assert baw.commands[0].vv_ms == pytest.approx(-1500 * 0.3048 / 60)
    assert baw.commands[1].fix == "OCK" and baw.commands[2].runway == "27L"
    assert baw.roll_rate_rad_s == pytest.approx(3 * DEG)  # default
    assert baw.av_cmd_ms2 == pytest.approx(200 * 0.3048 / 60)  # default 200 ft/min/s
    assert baw.bank_nom_rad is None and baw.spawn_s == 0.0

    dlh = s.flights[1]
    assert dlh.mass_kg == 70000.0 and dlh.spawn_s == 60.0
    assert dlh.cleared_alt_m == pytest.approx(24000 * FT)
    assert dlh.bank_nom_rad == pytest.approx(25 * DEG)
    assert [c.kind for c in dlh.commands] == ["ias", "heading", "vv"]
    assert dlh.commands[2].vv_ms == pytest.approx(2000 * FT / 60)

    gen = s.flights[2:]
    assert len(gen) == 20 and all(f.generated for f in gen)
    assert [f.callsign for f in gen[:2]] == ["FLT001", "FLT002"]


def test_objects_are_frozen():
    s = load_scenario_text(example_yaml(), FILE)
    with pytest.raises(dataclasses.FrozenInstanceError):
        s.flights[0].alt_m = 0.0
    with pytest.raises(dataclasses.FrozenInstanceError):
        s.name = "x"


def test_with_bada_types_resolve_and_masses_are_set(bada):
    s = load_scenario_text(example_yaml(), FILE, bada)
    a320 = bada.resolve("A320")
    baw = s.flights[0]
    assert baw.bada_code == a320.code
    assert baw.mass_kg == pytest.approx(a320.mass_min_kg + 0.5 * (a320.mass_max_kg - a320.mass_min_kg))
    for f in s.flights:
        m = bada.resolve(f.type)
        assert m.mass_min_kg <= f.mass_kg <= m.mass_max_kg
        assert f.ias_ms is not None


def test_load_scenario_from_file_and_relative_bada_dir(tmp_path, bada):
    (tmp_path / "data").mkdir()
    text = example_yaml().replace("seed: 42", "seed: 42\nbada_dir: data")
    p = tmp_path / "s.yaml"
    p.write_text(text)
    s = load_scenario(p)
    assert s.bada_dir == (tmp_path / "data").resolve()
    assert s.file == str(p)
    # load_scenario_with_bada: an explicit directory wins over the scenario's
    s2, b = load_scenario_with_bada(p, bada_dir=bada.path)
    assert b.path == bada.path and s2.flights[0].mass_kg is not None


def test_schedule_ias_needs_bada_else_none(bada):
    text = example_yaml().replace("ias_kt: [260, 300]", "ias_kt: schedule")
    assert all(f.ias_ms is None for f in load_scenario_text(text, FILE).flights if f.generated)
    s = load_scenario_text(text, FILE, bada)
    for f in s.flights:
        assert 150 * KT < f.ias_ms < 360 * KT


# ------------------------------------------------------------------ the fleet generator

FLEET = """\
name: fleet
start: 2024-06-01T00:00:00+00:00
duration_s: 7200
origin: {lat_deg: 50.0, lon_deg: 5.0}
seed: 11
fixes:
  ALFA: {lat_deg: 50.5, lon_deg: 5.5}
  BRAV: {lat_deg: 49.5, lon_deg: 4.5}
runways:
  "09": {threshold: {lat_deg: 50.0, lon_deg: 5.0}, elevation_ft: 100, course_mag_deg: 90}
fleet:
  count: 1000
  mix: {A320: 0.5, B738: 0.3, E190: 0.2}
  spawn_window_s: [600, 3600]
  region: {lat_min_deg: 49.0, lat_max_deg: 51.0, lon_min_deg: 4.0, lon_max_deg: 6.0}
  alt_ft: [25000, 39000]
  phase: cruise
  ias_kt: [250, 300]
  heading: {heading_mag_deg: [10, 350]}
  mass_fraction: [0.2, 0.9]
"""


def test_fleet_respects_mix_window_region_and_ranges(bada):
    s = load_scenario_text(FLEET, FILE, bada)
    fl = s.flights
    assert len(fl) == 1000 and all(f.generated for f in fl)
    # exact largest-remainder allocation
    assert Counter(f.type for f in fl) == {"A320": 500, "B738": 300, "E190": 200}
    t = np.array([f.spawn_s for f in fl])
    assert t.min() >= 600 and t.max() <= 3600 and np.all(np.diff(t) >= 0)
    assert t.max() - t.min() > 2500  # actually spread over the window
    lat, lon = np.array([f.lat_deg for f in fl]), np.array([f.lon_deg for f in fl])
    assert lat.min() >= 49 and lat.max() <= 51 and lon.min() >= 4 and lon.max() <= 6
    alt = np.array([f.alt_m for f in fl])
    assert alt.min() >= 25000 * FT and alt.max() <= 39000 * FT
    ias = np.array([f.ias_ms for f in fl])
    assert ias.min() >= 250 * KT and ias.max() <= 300 * KT
    hdg = np.array([f.heading_mag_rad for f in fl])
    assert hdg.min() >= 10 * DEG and hdg.max() <= 350 * DEG
    assert all(f.heading_true_rad is None for f in fl)
    frac = np.array([f.mass_fraction for f in fl])
    assert frac.min() >= 0.2 and frac.max() <= 0.9
    assert [f.callsign for f in fl[:2]] == ["GEN0001", "GEN0002"]
    assert len({f.callsign for f in fl}) == 1000
    assert s.fleet.seed == 11  # the scenario seed by default


def test_fleet_is_deterministic_for_a_seed():
    a = load_scenario_text(FLEET, FILE).flights
    b = load_scenario_text(FLEET, FILE).flights
    assert a == b
    c = load_scenario_text(FLEET.replace("phase: cruise", "phase: cruise\n  seed: 12"), FILE).flights
    assert [f.lat_deg for f in a] != [f.lat_deg for f in c]
    # the generator's own seed wins over the scenario seed
    d = load_scenario_text(FLEET.replace("seed: 11", "seed: 99").replace("phase: cruise", "phase: cruise\n  seed: 11"),
                           FILE).flights
    assert a == d


@pytest.mark.parametrize("fractions,count,expected", [
    ([0.5, 0.3, 0.2], 1000, [500, 300, 200]),
    ([1 / 3, 1 / 3, 1 / 3], 10, [4, 3, 3]),
    ([0.25, 0.75], 3, [1, 2]),
    ([0.1, 0.9], 1, [0, 1]),
    ([0.5, 0.5], 1, [1, 0]),  # tie: the first listed
])
def test_largest_remainder_allocation(fractions, count, expected):
    got = allocate(fractions, count)
    assert got.tolist() == expected and got.sum() == count


def test_fleet_entry_fixes_and_toward(bada):
    text = FLEET.replace(
        "  region: {lat_min_deg: 49.0, lat_max_deg: 51.0, lon_min_deg: 4.0, lon_max_deg: 6.0}\n",
        "  entry_fixes: [ALFA, BRAV]\n").replace("heading: {heading_mag_deg: [10, 350]}", "heading: {approach: '09'}")
    fl = load_scenario_text(text.replace("count: 1000", "count: 50"), FILE, bada).flights
    assert {f.position_fix for f in fl} == {"ALFA", "BRAV"}
    for f in fl:
        assert f.heading_mag_rad is None
        assert f.heading_true_rad == pytest.approx(float(initial_bearing_rad(f.lat_deg, f.lon_deg, 50.0, 5.0)))
        assert f.commands[0].kind == "approach" and f.commands[0].runway == "09"
        assert f.commands[0].t_s == f.spawn_s
    alfa = next(f for f in fl if f.position_fix == "ALFA")
    assert 180 * DEG < alfa.heading_true_rad < 270 * DEG  # ALFA is north-east of the threshold


def test_initial_bearing():
    assert float(initial_bearing_rad(0, 0, 1, 0)) == pytest.approx(0.0)
    assert float(initial_bearing_rad(0, 0, 0, 1)) == pytest.approx(math.pi / 2)
    assert float(initial_bearing_rad(0, 0, -1, 0)) == pytest.approx(math.pi)
    assert float(initial_bearing_rad(0, 0, 0, -1)) == pytest.approx(1.5 * math.pi)


# (lat1, lon1, lat2, lon2): an arrival stream into Heathrow, mid-latitude and long legs, across the
# antimeridian, near a pole, southern hemisphere
BEARING_CASES = [(51.6461, 0.1519, 51.4648, -0.4341), (50.0, 4.0, 50.3, 5.0), (49.0, -1.0, 52.0, 1.0),
                 (10.0, 170.0, 12.0, -170.0), (80.0, 10.0, 85.0, 100.0), (-33.9, 151.2, -37.8, 144.9),
                 (40.6, -73.8, 51.5, -0.5)]


def test_initial_bearing_is_the_wgs84_geodesic_of_geographiclib():
    """Against GeographicLib's own Python implementation (Karney), not our code; the spherical
    bearing differs from it by up to ~0.2 deg at mid-latitudes, far above the tolerance."""
    from geographiclib.geodesic import Geodesic

    lat1, lon1, lat2, lon2 = (np.array(c) for c in zip(*BEARING_CASES, strict=True))
    got = np.degrees(initial_bearing_rad(lat1, lon1, lat2, lon2))
    ref = np.array([Geodesic.WGS84.Inverse(*c)["azi1"] % 360.0 for c in BEARING_CASES])
    np.testing.assert_allclose(got, ref, rtol=0, atol=1e-9)
    assert got.shape == (len(BEARING_CASES),) and np.all((got >= 0) & (got < 360))
    assert float(np.degrees(initial_bearing_rad(*BEARING_CASES[0]))) == pytest.approx(ref[0], abs=1e-9)  # scalars


def test_fleet_toward_flies_the_geodesic_bearing(bada):
    from geographiclib.geodesic import Geodesic

    text = FLEET.replace("heading: {heading_mag_deg: [10, 350]}", "heading: {approach: '09'}")
    for f in load_scenario_text(text.replace("count: 1000", "count: 20"), FILE, bada).flights:
        azi = Geodesic.WGS84.Inverse(f.lat_deg, f.lon_deg, 50.0, 5.0)["azi1"] % 360.0
        assert math.degrees(f.heading_true_rad) == pytest.approx(azi, abs=1e-9)


# ------------------------------------------------------------------ errors

BASE = """\
name: test
start: 2024-06-01T12:00:00Z
duration_s: 600
origin: {lat_deg: 51.0, lon_deg: 0.0}
runways:
  27L:
    threshold: {lat_deg: 51.46, lon_deg: -0.43}
    elevation_ft: 78
    course_mag_deg: 271
fixes:
  LAM: {lat_deg: 51.6, lon_deg: 0.15}
  BIG: {lat_deg: 51.3, lon_deg: 0.03}
flights:
  - callsign: AAA1
    type: A320
    phase: cruise
    position: {fix: LAM, alt_ft: 30000}
    heading_mag_deg: 90
    ias_kt: 250
"""
FLIGHT2 = """\
  - callsign: BBB2
    type: B738
    phase: climb
    position: {lat_deg: 51.2, lon_deg: 0.1, alt_ft: 5000}
    heading_mag_deg: 270
    ias_kt: 230
"""
FLEET_BLOCK = """\
fleet:
  count: 10
  mix: {A320: 0.5, B738: 0.5}
  spawn_window_s: [0, 300]
  region: {lat_min_deg: 50.0, lat_max_deg: 52.0, lon_min_deg: -1.0, lon_max_deg: 1.0}
  alt_ft: [20000, 30000]
  phase: cruise
  heading: {toward: BIG}
"""


def _edit(text: str, old: str, new: str) -> str:
    assert old in text, old
    return text.replace(old, new, 1)


# (id, scenario text with the offending line marked "#!", field, words the message must contain)
ERRORS = [
    ("alt_not_a_number", _edit(BASE, "{fix: LAM, alt_ft: 30000}", "{fix: LAM, alt_ft: high}  #!"),
     "flights[0].position.alt_ft", "expected a number of feet between -1000 and 60000, got 'high'"),
    ("alt_out_of_range", _edit(BASE, "{fix: LAM, alt_ft: 30000}", "{fix: LAM, alt_ft: 70000}  #!"),
     "flights[0].position.alt_ft", "between -1000 and 60000, got 70000"),
    ("unknown_top_key", _edit(BASE, "origin:", "duraton_s: 5  #!\norigin:"),
     "duraton_s", "did you mean 'duration_s'"),
    ("unknown_nested_key", _edit(BASE, "{fix: LAM, alt_ft: 30000}", "{fx: LAM, alt_ft: 30000}  #!"),
     "flights[0].position.fx", "did you mean 'fix'"),
    ("duplicate_key", _edit(BASE, "duration_s: 600\n", "duration_s: 600\nname: again  #!\n"),
     "name", "duplicate key 'name' (first on line 1)"),
    ("missing_required", _edit(BASE, "  - callsign: AAA1\n", "  - callsign: AAA1  #!\n")
     .replace("    ias_kt: 250\n", ""),
     "flights[0].ias_kt", "missing required key 'ias_kt'"),
    ("missing_top_required", _edit(BASE, "name: test\n", "name: test  #!\n").replace("duration_s: 600\n", ""),
     "duration_s", "missing required key 'duration_s'"),
    ("lat_out_of_range", _edit(BASE, "LAM: {lat_deg: 51.6, lon_deg: 0.15}", "LAM: {lat_deg: 95, lon_deg: 0.15}  #!"),
     "fixes.LAM.lat_deg", "latitude in degrees between -90 and 90, got 95"),
    ("lon_out_of_range", _edit(BASE, "lon_deg: 0.0}", "lon_deg: 181}  #!"),
     "origin.lon_deg", "between -180 and 180"),
    ("heading_360", _edit(BASE, "heading_mag_deg: 90", "heading_mag_deg: 360  #!"),
     "flights[0].heading_mag_deg", "between 0 and 360 (exclusive), got 360"),
    ("ias_out_of_range", _edit(BASE, "ias_kt: 250", "ias_kt: 700  #!"),
     "flights[0].ias_kt", "between 40 and 600"),
    ("wrong_type_bool", _edit(BASE, "ias_kt: 250", "ias_kt: true  #!"),
     "flights[0].ias_kt", "got true"),
    ("duration_zero", _edit(BASE, "duration_s: 600", "duration_s: 0  #!"),
     "duration_s", "above 0, got 0"),
    ("dt_too_large", _edit(BASE, "duration_s: 600", "duration_s: 600\ndt_s: 120  #!"),
     "dt_s", "between 0 (exclusive) and 60"),
    ("bad_phase", _edit(BASE, "phase: cruise", "phase: cruse  #!"),
     "flights[0].phase", "did you mean 'cruise'"),
    ("unknown_fix", _edit(BASE, "{fix: LAM, alt_ft: 30000}", "{fix: LAMB, alt_ft: 30000}  #!"),
     "flights[0].position.fix", "unknown fix 'LAMB'; did you mean 'LAM'"),
    ("unknown_route_fix", BASE + "    route:\n      - {fix: BIG}\n      - {fix: XYZ}  #!\n",
     "flights[0].route[1].fix", "unknown fix 'XYZ'"),
    ("unknown_runway", BASE + "    commands:\n      - {t_s: 10, approach: 27R}  #!\n",
     "flights[0].commands[0].approach", "unknown runway '27R'; did you mean '27L'"),
    ("command_out_of_time", BASE + "    commands:\n      - {t_s: 10, ias_kt: 240}\n"
     "      - {t_s: 900, ias_kt: 230}  #!\n",
     "flights[0].commands[1].t_s", "between 0 and 600, got 900"),
    ("command_two_actions", BASE + "    commands:\n      - {t_s: 10, ias_kt: 240, heading_mag_deg: 100}  #!\n",
     "flights[0].commands[0]", "exactly one action"),
    ("command_no_action", BASE + "    commands:\n      - t_s: 10  #!\n",
     "flights[0].commands[0]", "got none"),
    ("duplicate_callsign", BASE + FLIGHT2.replace("callsign: BBB2", "callsign: AAA1  #!"),
     "flights[1].callsign", "duplicate callsign 'AAA1' (first on line 14)"),
    ("mass_both", BASE + "    mass_kg: 60000\n    mass_fraction: 0.5  #!\n",
     "flights[0].mass_fraction", "not both"),
    ("mass_fraction_range", BASE + "    mass_fraction: 1.5  #!\n",
     "flights[0].mass_fraction", "between 0 and 1"),
    ("start_without_zone", _edit(BASE, "start: 2024-06-01T12:00:00Z", "start: 2024-06-01T12:00:00  #!"),
     "start", "no time zone"),
    ("start_not_a_time", _edit(BASE, "start: 2024-06-01T12:00:00Z", "start: noon  #!"),
     "start", "got 'noon'"),
    ("start_impossible_date", _edit(BASE, "start: 2024-06-01T12:00:00Z", "start: 2024-13-45T12:00:00Z  #!"),
     "start", "unreadable value '2024-13-45T12:00:00Z'"),
    ("mix_sum", BASE + _edit(FLEET_BLOCK, "mix: {A320: 0.5, B738: 0.5}", "mix: {A320: 0.5, B738: 0.4}  #!"),
     "fleet.mix", "sum to 1 (within 0.001), got a sum of 0.9"),
    ("callsign_number", _edit(BASE, "callsign: AAA1", "callsign: -91  #!"),
     "flights[0].callsign", "expected a callsign (text: quote a number, e.g. '-91'), got -91"),
    ("callsign_whole_number", _edit(BASE, "callsign: AAA1", "callsign: 1234  #!"),
     "flights[0].callsign", "got 1234"),
    ("fleet_window_beyond_duration", BASE + _edit(FLEET_BLOCK, "[0, 300]", "[0, 900]  #!"),
     "fleet.spawn_window_s[1]", "between 0 and 600, got 900"),
    ("fleet_region_and_entry", BASE + _edit(FLEET_BLOCK, "  alt_ft:", "  entry_fixes: [LAM]  #!\n  alt_ft:"),
     "fleet.entry_fixes", "exactly one of region and entry_fixes"),
    ("fleet_range_reversed", BASE + _edit(FLEET_BLOCK, "alt_ft: [20000, 30000]", "alt_ft: [30000, 20000]  #!"),
     "fleet.alt_ft", "low <= high"),
    ("fleet_unknown_toward", BASE + _edit(FLEET_BLOCK, "heading: {toward: BIG}", "heading: {toward: BOG}  #!"),
     "fleet.heading.toward", "unknown fix 'BOG'"),
    ("fleet_count_not_int", BASE + _edit(FLEET_BLOCK, "count: 10", "count: 2.5  #!"),
     "fleet.count", "whole number"),
    ("runway_missing_key", _edit(BASE, "    threshold: {lat_deg: 51.46, lon_deg: -0.43}\n    elevation_ft: 78\n",
                                 "    threshold: {lat_deg: 51.46, lon_deg: -0.43}  #!\n"),
     "runways.27L.elevation_ft", "missing required key 'elevation_ft'"),
    ("flights_not_a_list", BASE[: BASE.index("flights:")] + "flights: 3  #!\n",
     "flights", "expected a list of flights, got 3"),
    ("yaml_syntax", _edit(BASE, "phase: cruise", "phase: cruise: x  #!"),
     None, "YAML syntax error"),
]


# errors in the stochastic block: read by the same reader, so FILE:LINE and the field named once
STOCHASTIC_ERRORS = [
    ("duplicate_quantity", BASE + "stochastic:\n  ias_offset_kt: 3\n  ias_offset_kt: 4  #!\n",
     "stochastic.ias_offset_kt", "duplicate key 'ias_offset_kt' (first on line 21)"),
    ("duplicate_parameter", BASE + "stochastic:\n  climb_vv_fpm:\n    preset: paper_climb_vv\n    min: 1400\n"
     "    min: 1500  #!\n", "stochastic.climb_vv_fpm.min", "duplicate key 'min' (first on line 23)"),
    ("duplicate_type", BASE + "stochastic:\n  per_type:\n    A320: {ias_offset_kt: 1}\n"
     "    A320: {ias_offset_kt: 2}  #!\n", "stochastic.per_type.A320", "duplicate name 'A320'"),
    ("number_read_as_text", BASE + "stochastic:\n  ias_offset_kt: {dist: normal, mean: 1e3, sd: 1}  #!\n",
     "stochastic.ias_offset_kt.mean", "expected a number, got '1e3' (YAML reads 1e3 as text; write 1000.0)"),
    ("quoted_number", BASE + "stochastic:\n  ias_offset_kt:\n    dist: uniform\n    low: '1e3'  #!\n    high: 2\n",
     "stochastic.ias_offset_kt.low", "got '1e3'"),
    ("unknown_quantity", BASE + "stochastic:\n  ias_kt: 3  #!\n", "stochastic.ias_kt", "did you mean 'ias_offset_kt'"),
    ("per_replication_nested", BASE + "stochastic:\n  per_flight:\n    AAA1:\n      dt_isa_k: 3  #!\n",
     "stochastic.per_flight.AAA1.dt_isa_k", "drawn once per replication"),
    ("bad_parameter", BASE + "stochastic:\n  spawn_offset_s:\n    dist: normal  #!\n    mean: 0\n    sd: -1\n",
     "stochastic.spawn_offset_s", "normal needs sd > 0, got sd -1"),
    ("not_a_mapping", BASE + "stochastic: 3  #!\n", "stochastic", "expected a mapping of quantity: distribution"),
]


@pytest.mark.parametrize("text,field,words", [e[1:] for e in STOCHASTIC_ERRORS], ids=[e[0] for e in STOCHASTIC_ERRORS])
def test_stochastic_errors_name_line_and_field_once(text, field, words):
    line = _marked_line(text)
    with pytest.raises(VizSimError) as ei:
        load_scenario_text(text, FILE)
    err = ei.value
    assert (err.file, err.line, err.field) == (FILE, line, field), str(err)
    assert str(err).startswith(f"{FILE}:{line}: {field}: ") and str(err).count(field) == 1, str(err)
    assert words in str(err) and "\n" not in str(err), str(err)


@pytest.mark.parametrize("fractions, ok", [((0.333, 0.333, 0.333), True), ((0.3335, 0.3335, 0.3335), True),
                                           ((0.5, 0.4985), False), ((0.5, 0.5015), False)])
def test_one_mix_sum_tolerance_for_the_fleet_block_and_mix(fractions, ok):
    from viz_sim.scenario.mixes import parse_mix
    from viz_sim.scenario.schema import MIX_SUM_TOL

    assert MIX_SUM_TOL == 1e-3
    types = ("A320", "B738", "E190")[: len(fractions)]
    block = _edit(FLEET_BLOCK, "mix: {A320: 0.5, B738: 0.5}",
                  "mix: {" + ", ".join(f"{t}: {f}" for t, f in zip(types, fractions, strict=True)) + "}")
    cli = "m=" + ",".join(f"{t}:{f}" for t, f in zip(types, fractions, strict=True))
    if ok:
        assert load_scenario_text(BASE + block, FILE).fleet.mix == tuple(zip(types, fractions, strict=True))
        assert parse_mix(cli)[1] == tuple(zip(types, fractions, strict=True))
    else:
        with pytest.raises(VizSimError, match=r"within 0\.001"):
            load_scenario_text(BASE + block, FILE)
        with pytest.raises(VizSimError, match=r"within 0\.001"):
            parse_mix(cli)


def test_validate_checks_the_stochastic_block_and_counts_it(tmp_path, capsys):
    from viz_sim.cli import main

    block = """stochastic:
  spawn_offset_s: {dist: normal, mean: 0, sd: 15, min: -30, max: 30}
  ias_offset_kt: {dist: uniform, low: -10, high: 10}
  climb_vv_fpm: {preset: paper_climb_vv, min: 1442.8, max: 3108.9}
  dt_isa_k: {dist: normal, mean: 0, sd: 8, min: -25, max: 25}
  per_type:
    B738: {ias_offset_kt: 0}
  per_flight:
    AAA1: {mass_fraction: {dist: uniform, low: 0.2, high: 0.8}, pilot_delay_s: 2}
"""
    path = tmp_path / "s.yaml"
    path.write_text(BASE + block)
    assert main(["validate", str(path)]) == 0
    out = capsys.readouterr().out.strip()
    assert out.startswith(f"{path}: ok: 'test'") and out.endswith(", 7 stochastic quantities")
    path.write_text(BASE)
    assert main(["validate", str(path)]) == 0
    assert capsys.readouterr().out.strip().endswith(", 0 stochastic quantities")
    bad = BASE + block.replace("high: 10}", "high: 1e3}")
    path.write_text(bad)
    assert main(["validate", str(path)]) == 2
    err = capsys.readouterr().err
    line = next(i for i, s in enumerate(bad.splitlines(), 1) if "1e3" in s)
    assert err.strip() == (f"viz-sim: error: {path}:{line}: stochastic.ias_offset_kt.high: expected a number, "
                           "got '1e3' (YAML reads 1e3 as text; write 1000.0)")


def _marked_line(text: str) -> int:
    lines = [i for i, ln in enumerate(text.splitlines(), start=1) if "#!" in ln]
    assert len(lines) == 1, "mark exactly one line"
    return lines[0]


@pytest.mark.parametrize("text,field,words", [e[1:] for e in ERRORS], ids=[e[0] for e in ERRORS])
def test_errors_name_line_and_field(text, field, words):
    line = _marked_line(text)
    with pytest.raises(VizSimError) as ei:
        load_scenario_text(text, FILE)
    err = ei.value
    assert (err.file, err.line, err.field) == (FILE, line, field), str(err)
    prefix = f"{FILE}:{line}: " + (f"{field}: " if field else "")
    assert str(err).startswith(prefix), str(err)
    assert words in str(err), str(err)


BADA_ERRORS = [
    ("unknown_type", _edit(BASE, "type: A320", "type: A32O  #!"), "flights[0].type", "closest known: A320"),
    ("unknown_mix_type", BASE + _edit(FLEET_BLOCK, "mix: {A320: 0.5, B738: 0.5}", "mix: {A320: 0.5, B7388: 0.5}  #!"),
     "fleet.mix.B7388", "unknown aircraft type 'B7388'"),
    ("mass_beyond_bada_max", BASE + "    mass_kg: 500000  #!\n", "flights[0].mass_kg", "mass in kg for A320"),
]


@pytest.mark.parametrize("text,field,words", [e[1:] for e in BADA_ERRORS], ids=[e[0] for e in BADA_ERRORS])
def test_errors_with_bada(text, field, words, bada):
    line = _marked_line(text)
    load_scenario_text(text.replace("A32O", "A320").replace("B7388", "B738").replace("500000", "60000"), FILE, bada)
    with pytest.raises(VizSimError) as ei:
        load_scenario_text(text, FILE, bada)
    err = ei.value
    assert (err.file, err.line, err.field) == (FILE, line, field), str(err)
    assert str(err).startswith(f"{FILE}:{line}: {field}: "), str(err)
    assert words in str(err), str(err)
    if "type" in words or "aircraft" in words:
        assert isinstance(err, UnknownAircraftError)


def test_without_bada_types_are_not_checked():
    s = load_scenario_text(_edit(BASE, "type: A320", "type: ZZZZ"), FILE)
    assert s.flights[0].type == "ZZZZ" and s.flights[0].bada_code is None


def test_yaml_syntax_error_line():
    text = BASE + "    route: [ {fix: BIG}\n"
    with pytest.raises(VizSimError, match="YAML syntax error") as ei:
        load_scenario_text(text, FILE)
    assert ei.value.file == FILE and ei.value.line is not None


def test_missing_and_empty_files(tmp_path):
    with pytest.raises(VizSimError, match="no such scenario file") as ei:
        load_scenario(tmp_path / "nope.yaml")
    assert ei.value.file == str(tmp_path / "nope.yaml")
    empty = tmp_path / "empty.yaml"
    empty.write_text("")
    with pytest.raises(VizSimError, match="empty"):
        load_scenario(empty)
    comments = tmp_path / "comments.yaml"
    comments.write_text("# nothing here\n")
    with pytest.raises(VizSimError, match="empty"):
        load_scenario(comments)


def test_top_level_not_a_mapping():
    with pytest.raises(VizSimError) as ei:
        load_scenario_text("- 1\n- 2\n", FILE)
    assert ei.value.line == 1 and "expected a scenario mapping" in str(ei.value)


def test_no_flights_is_an_error():
    text = BASE[: BASE.index("flights:")]
    with pytest.raises(VizSimError, match="no flights"):
        load_scenario_text(text, FILE)


def test_generated_callsign_clash():
    text = _edit(BASE, "callsign: AAA1", "callsign: GEN001") + FLEET_BLOCK
    with pytest.raises(VizSimError) as ei:
        load_scenario_text(text, FILE)
    assert ei.value.field == "fleet.callsign_prefix" and "clashes" in str(ei.value)


def test_flight_type_is_dataclass_with_documented_fields():
    names = {f.name for f in dataclasses.fields(Flight)}
    assert {"callsign", "type", "alt_m", "ias_ms", "heading_mag_rad", "commands", "generated"} <= names
    assert NM == 1852.0
