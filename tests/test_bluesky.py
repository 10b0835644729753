"""BlueSky scenarios in (issue 23): the ``.scn`` reader, ``from-bluesky``, and flying what it makes.

References: BlueSky 1.x's reading rules (``stack/simstack.py`` readscn/pcall/merge, ``tools/misc.py``
txt2alt/txt2spd/txt2hdg/txt2lat/cmdsplit), written out by hand here as the expected values; the ISA
closed forms (pressure ratio, speed of sound, the compressible CAS of a Mach) computed in this file;
pyproj's geodesics for the waypoints flown."""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest
from pyproj import Geod

from viz_sim.cli import main
from viz_sim.errors import VizSimError
from viz_sim.performance.bada3 import default_bada_dir, load_bada_dir
from viz_sim.scenario.from_bluesky import convert
from viz_sim.scenario.loader import load_scenario_text
from viz_sim.scenario.scn_file import read_scn

FT, KT, FPM = 0.3048, 1852.0 / 3600.0, 0.3048 / 60.0
WGS84 = Geod(ellps="WGS84")


@pytest.fixture(scope="module")
def bada():
    return load_bada_dir(default_bada_dir())


def _write(path: Path, text: str) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)
    return path


def _isa(h_m: float) -> tuple[float, float]:
    """(T K, p/p0) of the ISA troposphere or lower stratosphere (closed form)."""
    if h_m <= 11000.0:
        t = 288.15 - 0.0065 * h_m
        return t, (t / 288.15) ** 5.25588
    return 216.65, 0.223361 * math.exp(-(h_m - 11000.0) / 6341.62)


def _cas_of_mach_kt(mach: float, h_m: float) -> float:
    """The CAS of a Mach number at a pressure altitude: impact pressure of the Mach at p, then the
    CAS whose impact pressure at sea level that is (compressible, gamma = 1.4)."""
    _, delta = _isa(h_m)
    qc_p0 = delta * ((1.0 + 0.2 * mach * mach) ** 3.5 - 1.0)
    a0 = math.sqrt(1.4 * 287.05287 * 288.15)
    return a0 * math.sqrt(5.0 * ((qc_p0 + 1.0) ** (2.0 / 7.0) - 1.0)) / KT


# ---- the reader


def test_lines_are_read_and_ordered_as_bluesky_reads_them(tmp_path):
    f = _write(tmp_path / "a.scn", "\n".join([
        "# a comment line",
        "00:00:10.00>ECHO later   # a trailing comment",
        "00:00:00.00>ECHO first; ECHO second",
        "short",
        "no time prefix here at all",
        "00:00:05.00>ECHO contin\\",
        "ued on this line",
        "0:00:00:00>ECHO four fields",
        "00:00:10.00>ECHO later two",
    ]) + "\n")
    read = read_scn(f)
    assert [(ln.t_s, ln.text) for ln in read.lines] == [
        (0.0, "ECHO first"), (0.0, "ECHO second"), (0.0, "ECHO four fields"), (5.0, "ECHO contin ued on this line"),
        (10.0, "ECHO later"), (10.0, "ECHO later two")]
    assert [s[2] for s in read.skipped] == ["no time prefix here at all"]
    assert read.lines[3].line == 6  # (a continued line is where it starts)


def test_pcall_arguments_and_relative_times_expand_as_bluesky(tmp_path):
    _write(tmp_path / "procs" / "sub.scn", "00:00:00.00>ALT %0 %1\n00:00:30.00>SPD %0 240\n00:00:40.00>VS %0 1000\n")
    main_text = ("00:00:00.00>CRE KL1 A320 52 4 90 FL100 250\n00:01:00.00>PCALL procs/sub KL1 FL120\n"
                 "00:01:30.00>HDG KL1 100\n00:02:00.00>SPD KL1 260\n")
    f = _write(tmp_path / "scn" / "main.scn", main_text)  # (sub is found in the folder above)
    got = [(ln.t_s, ln.text) for ln in read_scn(f).lines]
    # due at once: run in place; later: before the queued lines at or after their time, in order
    assert got == [(0.0, "CRE KL1 A320 52 4 90 FL100 250"), (60.0, "ALT KL1 FL120"), (90.0, "SPD KL1 240"),
                   (90.0, "HDG KL1 100"), (100.0, "VS KL1 1000"), (120.0, "SPD KL1 260")]
    f2 = _write(tmp_path / "scn" / "abs.scn", main_text.replace("PCALL procs/sub", "PCALL procs/sub ABS"))
    got = [(ln.t_s, ln.text) for ln in read_scn(f2).lines]
    assert got[1:4] == [(60.0, "ALT KL1 FL120"), (60.0, "SPD KL1 240"), (60.0, "VS KL1 1000")]


def test_a_pcall_loop_and_a_missing_file_are_one_line(tmp_path):
    f = _write(tmp_path / "loop.scn", "00:00:00.00>PCALL loop.scn\n")
    with pytest.raises(VizSimError, match="nested deeper"):
        read_scn(f)
    f = _write(tmp_path / "miss.scn", "00:00:00.00>PCALL nothere.scn\n")
    with pytest.raises(VizSimError, match="no file 'nothere.scn'") as e:
        read_scn(f)
    assert e.value.line == 1 and e.value.field == "PCALL"


# ---- the conversion

UNITS = """\
00:00:00.00>CRE KL1,A320,52.5,4.25,090,FL250,280
00:00:05.00>CRE KL2 B738 N52'30'00.0 E004'15'00.0 180 29000 .78
00:00:00.00>CRE KL3 B744 S12'30' W045'30' 270M 31000 M80
00:00:00.00>ZONER 3
00:00:00.00>ZONEDH 500
00:00:00.00>DTLOOK 2:00
00:00:00.00>DT 0.5
00:00:00.00>WIND 52 4 ,270,20
00:00:00.00>PAN 52 4
00:00:00.00>TRAIL ON
00:01:00.00>KL1 ALT FL300 1500
00:01:10.00>SPD KL2 250
00:01:20.00>HDG KL3 100
00:01:30.00>VS KL1 -1200
00:01:40.00>KL3 SPD 0.82
00:02:00.00>DEL KL2
"""


def test_created_flights_and_commands_equal_the_scn_values(tmp_path, bada):
    read = read_scn(_write(tmp_path / "u.scn", UNITS))
    text, report = convert(read, bada, echo=lambda _m: None)
    scn = load_scenario_text(text, str(tmp_path / "u.yaml"), bada)
    f = {x.callsign: x for x in scn.flights}
    k1, k2, k3 = f["KL1"], f["KL2"], f["KL3"]
    assert (k1.lat_deg, k1.lon_deg) == (52.5, 4.25) and k1.alt_m == pytest.approx(25000 * FT)
    assert k1.heading_true_rad == pytest.approx(math.radians(90)) and k1.heading_mag_rad is None
    assert k1.ias_ms == pytest.approx(280 * KT) and k1.spawn_s == 0
    assert k2.lat_deg == pytest.approx(52.5) and k2.lon_deg == pytest.approx(4.25) and k2.spawn_s == 5
    assert k2.alt_m == pytest.approx(29000 * FT) and k2.leave_s == 120
    assert k2.ias_ms / KT == pytest.approx(_cas_of_mach_kt(0.78, 29000 * FT), abs=0.05)
    assert k3.lat_deg == pytest.approx(-12.5) and k3.lon_deg == pytest.approx(-45.5)
    assert k3.heading_mag_rad == pytest.approx(math.radians(270)) and k3.heading_true_rad is None
    assert k3.ias_ms / KT == pytest.approx(_cas_of_mach_kt(0.80, 31000 * FT), abs=0.05)

    def cmds(x):
        return [(c.t_s, c.kind, c.ias_ms or c.mach or c.alt_m or c.heading_true_rad or c.heading_mag_rad, c.vv_ms)
                for c in x.commands]
    assert cmds(k1) == [(0, "ias", pytest.approx(280 * KT), None), (60, "alt", pytest.approx(30000 * FT),
                        pytest.approx(1500 * FPM)), (90, "vv", None, pytest.approx(-1200 * FPM))]
    assert cmds(k2) == [(5, "mach", 0.78, None), (70, "ias", pytest.approx(250 * KT), None)]
    assert cmds(k3) == [(0, "mach", 0.80, None), (80, "heading_true", pytest.approx(math.radians(100)), None),
                        (100, "mach", 0.82, None)]
    sep = scn.separation
    assert (sep.horizontal_m, sep.vertical_m, sep.lookahead_s, sep.probe_s) == \
        (pytest.approx(3 * 1852), pytest.approx(500 * FT), 120, 1)
    assert scn.dt_s == 0.5 and scn.wind.direction_true_rad == pytest.approx(math.radians(270))
    assert scn.wind.speed_ms == pytest.approx(20 * KT)
    assert report["ignored"] == {"TRAIL": 1} and report["flights"] == 3
    assert (scn.origin.lat_deg, scn.origin.lon_deg) == (52, 4)  # (PAN 52 4)
    assert "# u.scn:2: 00:00:05.00>CRE KL2 B738" in text  # (each entry names its line)


def test_route_is_flown_through_every_waypoint_in_order(tmp_path):
    wps = [(52.10, 4.30, None), (52.30, 4.45, 11000), (52.45, 4.75, 12000), (52.40, 5.05, None)]
    lines = ["00:00:00.00>CRE RT1 A320 52.0 4.0 060 FL100 250"]
    lines += [f"00:00:00.00>ADDWPT RT1 {la} {lo}" + (f" {alt}" if alt else "") for la, lo, alt in wps[:-1]]
    lines += [f"00:00:00.00>DEST RT1 {wps[-1][0]} {wps[-1][1]}", "00:00:00.00>RT1 VNAV ON", "00:00:00.00>LNAV RT1 ON"]
    scn = _write(tmp_path / "r.scn", "\n".join(lines) + "\n")
    assert main(["from-bluesky", str(scn), "--out", str(tmp_path / "r.yaml"), "--duration-s", "900"]) == 0
    assert main(["run", str(tmp_path / "r.yaml"), "--no-record", "--out", str(tmp_path / "o"), "--no-progress",
                 "--no-png"]) == 0
    t = pq.read_table(tmp_path / "o" / "trajectories.parquet").to_pandas()
    times = []
    for la, lo, _alt in wps:
        _, _, d = WGS84.inv(t.lon_deg.to_numpy(), t.lat_deg.to_numpy(), np.full(len(t), lo), np.full(len(t), la))
        k = int(np.argmin(d))
        assert d[k] < 1.0 * 1852, (la, lo, d[k] / 1852)  # (fly-by: the corner is cut by under a NM)
        times.append(t.t_s.iloc[k])
    assert times == sorted(times)
    # VNAV: the constraints become clearances as each leg starts (the first leg's from the start)
    assert t.alt_ft.max() == pytest.approx(12000, abs=5)


def test_true_heading_and_mach_commands_are_flown(tmp_path):
    scn = _write(tmp_path / "h.scn", "00:00:00.00>CRE HM1 A320 45 10 090 FL330 M78\n00:01:00.00>HDG HM1 200\n")
    assert main(["from-bluesky", str(scn), "--out", str(tmp_path / "h.yaml"), "--duration-s", "400"]) == 0
    assert main(["run", str(tmp_path / "h.yaml"), "--no-record", "--out", str(tmp_path / "o"), "--no-progress",
                 "--no-png"]) == 0
    t = pq.read_table(tmp_path / "o" / "trajectories.parquet").to_pandas()
    late = t[t.t_s >= 250]
    assert np.allclose(late.hdg_true_deg, 200.0, atol=0.2)  # (true, as BlueSky's HDG is)
    temp = _isa(33000 * FT)[0]
    mach = late.tas_kt * KT / np.sqrt(1.4 * 287.05287 * temp)
    assert np.allclose(mach, 0.78, atol=1e-3)


def test_first_predicted_conflict_is_the_look_ahead_before_the_loss(tmp_path):
    # ASAS-01's geometry at a speed inside the envelope: straight lines at constant speed, so the
    # state-based probe (each second, 300 s look-ahead) finds the conflict 300 s before the loss
    text = ("00:00:00.00>CRE CX520 B744 0. 0. 0. FL200 300\n00:00:00.00>CRE HV296 B744 1.50 1.50 270 FL200 300\n"
            "00:00:00.00>ASAS ON\n")
    scn = _write(tmp_path / "c.scn", text)
    assert main(["from-bluesky", str(scn), "--out", str(tmp_path / "c.yaml"), "--duration-s", "1300"]) == 0
    assert main(["run", str(tmp_path / "c.yaml"), "--no-record", "--out", str(tmp_path / "o"), "--no-progress",
                 "--no-png"]) == 0
    rows = list(csv.DictReader(open(tmp_path / "o" / "alerts.csv")))
    pred = min(float(r["start_s"]) for r in rows if r["kind"] == "predicted")
    los = min(float(r["start_s"]) for r in rows if r["kind"] == "los")
    assert los - 300.0 - 1.0 <= pred <= los - 300.0 + 1.0


NAV_AIRPORTS = ("# code,name,lat,lon,class,maxrunway, country code, elevation\n"
                "EHAM, Schiphol, 52.3086, 4.7639, Large, 3800, NL, -11\n")
NAV_NAV = ("I\n810 Version - test data\n\n3  52.54000000  004.85000000     0 11395  130    0.0 SPY  SPIJKERBOOR VOR\n"
           "3 -33.00000000  151.00000000     0 11395  130    0.0 SPY  FAR AWAY VOR\n99\n")
NAV_FIX = "I\n600 Version - test data\n\n 52.000000  005.000000 ARTIP\n 10.000000  010.000000 ARTIP\n99\n"


def test_names_resolve_from_navdata_nearest_duplicate_first(tmp_path, capsys):
    nav = tmp_path / "nav"
    _write(nav / "airports.dat", NAV_AIRPORTS)
    _write(nav / "nav.dat", NAV_NAV)
    _write(nav / "fix.dat", NAV_FIX)
    scn = _write(tmp_path / "n.scn", "00:00:00.00>CRE NM1 A320 EHAM 090 FL100 250\n"
                                     "00:00:00.00>ADDWPT NM1 SPY\n00:00:00.00>ADDWPT NM1 ARTIP FL120\n")
    assert main(["from-bluesky", str(scn), "--out", str(tmp_path / "a.yaml")]) == 2  # (no navdata given or installed)
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "--navdata" in err and "n.scn:1: CRE:" in err
    assert not (tmp_path / "a.yaml").exists()
    assert main(["from-bluesky", str(scn), "--out", str(tmp_path / "a.yaml"), "--navdata", str(nav)]) == 0
    s = load_scenario_text((tmp_path / "a.yaml").read_text(), str(tmp_path / "a.yaml"))
    f = s.flights[0]
    assert (f.lat_deg, f.lon_deg) == (52.3086, 4.7639)
    assert [(w.fix, w.lat_deg, w.lon_deg) for w in f.route] == [("SPY", 52.54, 4.85), ("ARTIP", 52.0, 5.0)]


@pytest.mark.parametrize("line, needle", [
    ("00:00:10.00>ALT NOSUCH FL100", "ALT: no aircraft 'NOSUCH' (not created before this line)"),
    ("00:00:10.00>ALT KL1 FLxyz", "ALT: expected an altitude (FLnnn or ft), got 'FLxyz'"),
    ("00:00:10.00>SPD KL1 fast", "SPD: expected a speed (kt CAS, or a Mach number), got 'fast'"),
    ("00:00:10.00>CRE KL2 A320 N52'30 E004'xx 0 FL100 250", "CRE: expected a longitude"),
    ("00:00:10.00>HDG KL1 east", "HDG: expected a heading in degrees"),
    ("00:00:10.00>SPD KL1 900", "SPD: expected an airborne CAS in kt of 40 .. 600"),
    ("00:00:10.00>DIRECT KL1 NOWHERE", "DIRECT: 'NOWHERE' is not a waypoint of KL1's route"),
    ("00:00:10.00>ZONER -3", "ZONER: expected a radius in NM"),
])
def test_bad_commands_are_one_line_naming_file_line_and_field(tmp_path, capsys, line, needle):
    scn = _write(tmp_path / "b.scn", f"00:00:00.00>CRE KL1 A320 52 4 90 FL100 250\n{line}\n")
    assert main(["from-bluesky", str(scn), "--out", str(tmp_path / "b.yaml")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and f"b.scn:2: {needle}" in err, err
    assert not (tmp_path / "b.yaml").exists()


def test_types_unknown_skipped_bluesky_names_and_type_rules_mapped(tmp_path, bada):
    text = ("00:00:00.00>CRE KL1 ZZZZ 52 4 90 FL100 250\n00:00:00.00>CRE KL2 EA32 52 5 90 FL100 250\n"
            "00:00:00.00>CRE KL3 A320 52 6 90 FL100 250\n00:00:10.00>ALT KL1 FL120\n")
    said = []
    _, report = convert(read_scn(_write(tmp_path / "t.scn", text)), bada, echo=said.append)
    assert report["flights"] == 2 and report["skipped_types"] == {"ZZZZ": 1} and report["commands_for_skipped"] == 1
    assert len(said) == 1 and "KL1" in said[0] and "--type" in said[0]
    text2, report = convert(read_scn(tmp_path / "t.scn"), bada, types=["KL1=B738"], echo=said.append)
    scn = load_scenario_text(text2, "t.yaml", bada)
    assert [f.type for f in scn.flights] == ["B738", "A320", "A320"] and report["skipped_types"] == {}


def test_a_speed_above_the_envelope_is_one_warning_per_flight(tmp_path, capsys):
    scn = _write(tmp_path / "v.scn", "00:00:00.00>CRE FAST B744 0 0 0 FL200 400\n00:01:00.00>SPD FAST 420\n"
                                     "00:00:00.00>CRE SLOW B744 1 1 0 FL200 300\n")
    assert main(["from-bluesky", str(scn), "--out", str(tmp_path / "v.yaml")]) == 0
    out = capsys.readouterr().out
    warn = [ln for ln in out.splitlines() if ln.startswith("warning:")]
    assert len(warn) == 1 and "FAST (B744) at 400 kt IAS is above its V_MO" in warn[0] and "flown at V_MO" in warn[0]
    assert main(["validate", str(tmp_path / "v.yaml")]) == 0
    assert sum(ln.startswith("warning:") for ln in capsys.readouterr().out.splitlines()) == 1


def _mutants(base: list[str], n: int, seed: int = 23):
    rng = np.random.default_rng(seed)
    junk = list(",;>:#.-M'\"FL0123456789 %\\\tNSEWx") + ["nan", "inf", "1e400", "-5", "CRE", "PCALL", "ALT", ""]
    for _ in range(n):
        text = base[int(rng.integers(len(base)))]
        for _ in range(int(rng.integers(1, 5))):
            op = int(rng.integers(6))
            if op == 0 and text:  # delete a character
                k = int(rng.integers(len(text)))
                text = text[:k] + text[k + 1:]
            elif op == 1:  # insert junk
                k = int(rng.integers(len(text) + 1))
                text = text[:k] + str(rng.choice(junk)) + text[k:]
            elif op == 2:  # duplicate or drop a line
                ls = text.splitlines()
                k = int(rng.integers(len(ls)))
                ls = ls[:k] + ([ls[k]] * 2 if rng.random() < 0.5 else []) + ls[k + 1:]
                text = "\n".join(ls) + "\n"
            elif op == 3:  # swap two words
                w = text.split(" ")
                i, j = rng.integers(len(w), size=2)
                w[i], w[j] = w[j], w[i]
                text = " ".join(w)
            elif op == 4:  # truncate
                text = text[: int(rng.integers(len(text) + 1))]
            else:  # a number replaced
                w = text.split(" ")
                k = int(rng.integers(len(w)))
                w[k] = str(rng.choice(["nan", "inf", "-1e400", "0", "99999", "M", "FL", "FL9999", "."]))
                text = " ".join(w)
        yield text


def test_hundred_mutated_files_never_traceback(tmp_path):
    from viz_sim.jobs.bluesky import from_bluesky

    route = ("00:00:00.00>CRE RT1 A320 52.0 4.0 060 FL100 250\n00:00:00.00>DEFWPT MYFIX 52.2 4.6\n"
             "00:00:00.00>ADDWPT RT1 52.1 4.3 FL110 240\n00:00:00.00>ADDWPT RT1 MYFIX\n"
             "00:00:00.00>DEST RT1 52.4 5.0\n00:00:00.00>RT1 VNAV ON\n00:02:00.00>DIRECT RT1 MYFIX\n")
    _write(tmp_path / "sub.scn", "00:00:00.00>ALT %0 %1\n00:00:10.00>SPD %0 250\n")
    pcall = "00:00:00.00>CRE P1 B738 52 4 90 FL100 250\n00:00:30.00>PCALL sub P1 FL150\n00:01:00.00>DEL P1\n"
    outcomes = {"ok": 0, "error": 0}
    for k, text in enumerate(_mutants([UNITS, route, pcall], 100)):
        f = _write(tmp_path / f"m{k}.scn", text)
        try:
            from_bluesky(f, tmp_path / f"m{k}.yaml", quiet=True)
            outcomes["ok"] += 1
        except VizSimError as exc:
            # (one line, naming the .scn file: the converter never writes what the loader refuses)
            assert "\n" not in str(exc) and str(exc.file).endswith(".scn"), str(exc)
            assert not (tmp_path / f"m{k}.yaml").exists()
            outcomes["error"] += 1
    assert outcomes["ok"] > 10 and outcomes["error"] > 10, outcomes


def test_a_route_given_later_is_joined_then_and_a_callsign_created_again_is_another_flight(tmp_path, bada):
    text = ("00:00:00.00>CRE LT1 A320 52 4 090 FL100 250\n00:01:00.00>ADDWPT LT1 52.2 4.5\n"
            "00:01:00.00>ADDWPT LT1 52.3 4.8\n00:02:00.00>DEL LT1\n00:03:00.00>CRE LT1 B738 53 4 180 FL120 260\n")
    out, report = convert(read_scn(_write(tmp_path / "l.scn", text)), bada, echo=lambda _m: None)
    scn = load_scenario_text(out, "l.yaml", bada)
    first, again = scn.flights
    assert (first.callsign, first.leave_s, again.callsign, again.spawn_s, again.type) == ("LT1", 120, "LT1_2", 180,
                                                                                        "B738")
    # (BlueSky: heading held until the first waypoint is given, then LNAV flies to it)
    kinds = [(c.t_s, c.kind, c.fix) for c in first.commands]
    assert kinds == [(0, "heading_true", None), (0, "ias", None), (60, "direct_to", "LT1_WP1")]
    assert [(w.lat_deg, w.lon_deg) for w in first.route] == [(52.2, 4.5), (52.3, 4.8)]


def test_the_example_converts_and_its_pcall_expands(tmp_path, bada):
    example = Path(__file__).resolve().parents[1] / "scenarios" / "bluesky" / "crossing.scn"
    assert main(["from-bluesky", str(example), "--out", str(tmp_path / "x.yaml")]) == 0
    scn = load_scenario_text((tmp_path / "x.yaml").read_text(), str(tmp_path / "x.yaml"), bada)
    klm = next(f for f in scn.flights if f.callsign == "KLM101")
    assert [(c.t_s, c.kind) for c in klm.commands] == [(0, "ias"), (120, "alt"), (180, "heading_true")]
    assert klm.commands[1].alt_m == pytest.approx(24000 * FT) and klm.commands[1].vv_ms == pytest.approx(1500 * FPM)


def test_keep_going_skips_and_counts_what_would_stop_the_conversion(tmp_path, capsys):
    scn = _write(tmp_path / "k.scn", "00:00:00.00>CRE KL1 A320 52 4 90 FL100 250\n00:00:10.00>DEST NOSUCH 52 5\n"
                                     "00:00:20.00>ALT KL1 FLxyz\n00:00:30.00>ALT KL1 FL120\n")
    assert main(["from-bluesky", str(scn), "--out", str(tmp_path / "k.yaml")]) == 2
    capsys.readouterr()
    assert main(["from-bluesky", str(scn), "--out", str(tmp_path / "k.yaml"), "--keep-going"]) == 0
    out = capsys.readouterr().out
    assert "k.scn:2: DEST: no aircraft 'NOSUCH'" in out and "k.scn:3: ALT: expected an altitude" in out
    assert "2 commands refused and skipped (--keep-going)" in out
    f = load_scenario_text((tmp_path / "k.yaml").read_text(), "k.yaml").flights[0]
    assert [(c.t_s, c.kind) for c in f.commands] == [(0, "ias"), (30, "alt")]


def test_start_is_read_as_a_scenarios_start(tmp_path, capsys):
    example = Path(__file__).resolve().parents[1] / "scenarios" / "bluesky" / "crossing.scn"
    assert main(["from-bluesky", str(example), "--out", str(tmp_path / "s.yaml"), "--start", "2024-06-01T12:00"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "--start" in err and "no time zone" in err
    assert main(["from-bluesky", str(example), "--out", str(tmp_path / "s.yaml"), "--start",
                 "2024-06-01T14:00:00+02:00"]) == 0
    assert "start: 2024-06-01T12:00:00Z" in (tmp_path / "s.yaml").read_text()
