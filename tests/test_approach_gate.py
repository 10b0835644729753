"""The stabilised-approach gate (Flight Safety Foundation ALAR Briefing Note 7.1: no more than
1,000 ft/min of sink below 1,000 ft above the airport): a flight on the 3 deg glide path sinks at
its ground speed times tan(3 deg) (the closed form) and passes; one cleared far above the path
comes down steeply to the threshold and is reported, in flights.csv, summary.json, the run's
warning line and approaches.png."""

import csv
import json
import math

import numpy as np
import pytest
from test_stepper import GEOD, NM, declination_deg, flight, header

from viz_sim import units
from viz_sim.jobs.run import run_scenario

THR_LAT, THR_LON, ELEV_FT, COURSE_MAG = 50.0, 5.0, 300.0, 270.0


def _run(tmp_path, flights, picture=False):
    course_true = COURSE_MAG + declination_deg(THR_LAT, THR_LON, 0.0)
    rwy = (f"runways:\n  27:\n    threshold: {{lat_deg: {THR_LAT}, lon_deg: {THR_LON}}}\n"
           f"    elevation_ft: {ELEV_FT}\n    course_mag_deg: {COURSE_MAG}\n    glide_deg: 3\n")
    text = header(900, rwy)
    for callsign, dist_nm, alt_ft in flights:
        lon0, lat0, _ = GEOD.fwd(THR_LON, THR_LAT, course_true + 180.0, dist_nm * NM)
        text += flight(callsign, lat0, lon0, alt_ft, COURSE_MAG, phase="descent", ias=150,
                       commands=["{t_s: 0, approach: '27'}"])
    path = tmp_path / "gate.yaml"
    path.write_text(text)
    lines = []
    assert run_scenario(path, tmp_path / "out", progress=False, echo=lines.append, picture=picture) == 0
    rows = {r["callsign"]: r for r in csv.DictReader(open(tmp_path / "out" / "flights.csv"))}
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    return rows, summary, lines


def _path_ft(dist_nm):
    return ELEV_FT + dist_nm * NM * math.tan(math.radians(3.0)) / units.FT


def test_a_flight_on_the_glide_path_sinks_at_ground_speed_times_tan_glide(tmp_path):
    rows, summary, lines = _run(tmp_path, [("ON1", 8.0, _path_ft(8.0))])
    sink_fpm = float(rows["ON1"]["sink_below_1000ft_fpm"])
    import pyarrow.parquet as pq

    t = pq.read_table(tmp_path / "out" / "trajectories.parquet").to_pandas()
    low = t[(t.phase == "approach") & (t.alt_ft - ELEV_FT < 1000.0)]
    gs_ms = units.kt_to_ms(low.gs_kt.to_numpy())
    closed_fpm = units.ms_to_fpm(gs_ms * math.tan(math.radians(3.0)))
    assert sink_fpm == pytest.approx(float(np.max(closed_fpm)), rel=0.03)
    assert sink_fpm < 1000.0 and rows["ON1"]["unstable_approach"] == "no"
    assert summary["approaches"]["through_gate"] == 1 and summary["approaches"]["unstable"] == 0
    assert not any("unstable" in x for x in lines)


def test_a_flight_cleared_far_above_the_path_is_an_unstable_approach(tmp_path):
    # 3 NM out at 3,500 ft, the path at 1,255 ft: 3,200 ft to lose in about 75 s
    rows, summary, lines = _run(tmp_path, [("HI1", 3.0, 3500.0), ("ON2", 8.0, _path_ft(8.0))], picture=True)
    assert float(rows["HI1"]["sink_below_1000ft_fpm"]) > 2000.0
    assert rows["HI1"]["unstable_approach"] == "yes" and rows["ON2"]["unstable_approach"] == "no"
    ap = summary["approaches"]
    assert (ap["through_gate"], ap["unstable"], ap["unstable_flights"]) == (2, 1, ["HI1"])
    assert ap["max_sink_fpm"] == pytest.approx(float(rows["HI1"]["sink_below_1000ft_fpm"]), abs=0.6)
    assert any(x.startswith("warning: 1 of 2 approaches unstable") and "HI1" in x for x in lines)
    # the picture of the approaches against the glide path and the gate
    assert (tmp_path / "out" / "approaches.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
