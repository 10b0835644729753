"""The replay as a reviewer reads it: ground, data blocks, declutter, protected zones, closest
approach, flight strips, per-type plots and the framing, read back from the recording (rerun's own
RrdReader) and held to independent references: pyproj's projection, the trajectories table,
alerts.csv, numpy's percentiles, a brute-force label check and the pixels of a headless render."""

from __future__ import annotations

import csv
import itertools
import os
import re
from pathlib import Path

import numpy as np
import pytest

rc = pytest.importorskip("rerun.chunk")

from viz_sim.cli import main  # noqa: E402
from viz_sim.io.datablock import data_blocks, declutter, level_text, trend  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
ARRIVALS = ROOT / "scenarios" / "arrivals.yaml"
NM = 1852.0
needs_viewer = pytest.mark.skipif(
    not (os.environ.get("VIZ_SIM_REQUIRE_VIEWER") or any(Path("/usr/share/vulkan/icd.d").glob("lvp_icd*.json"))),
    reason="the headless viewer needs Mesa's lavapipe (mesa-vulkan-drivers)")


def rows_of(path, entity, column):
    """{sim_time s: the row's list of values} of one component of an entity's temporal rows."""
    out = {}
    for ch in rc.RrdReader(path).stream():
        if ch.entity_path == entity and not ch.is_static:
            rb = ch.to_record_batch()
            if column not in rb.schema.names:
                continue
            for ts, v in zip(rb.column("sim_time").to_pylist(), rb.column(column).to_pylist(), strict=True):
                out[ts.total_seconds()] = v or []
    return out


def static_of(path, entity, column):
    for ch in rc.RrdReader(path).stream():
        if ch.entity_path == entity and ch.is_static:
            rb = ch.to_record_batch()
            if column in rb.schema.names:
                return rb.column(column).to_pylist()[-1]
    return None


@pytest.fixture(scope="module")
def arrivals(tmp_path_factory):
    d = tmp_path_factory.mktemp("radar")
    assert main(["run", str(ARRIVALS), "--out", str(d), "--save", str(d / "a.rrd"), "--no-progress", "--no-png"]) == 0
    return d


def _traj(d):
    import pyarrow.parquet as pq

    t = pq.read_table(d / "trajectories.parquet").to_pandas()
    return t[t.phase != "landed"]


def _alerts(d, kind):
    with open(d / "alerts.csv", newline="") as fh:
        return [a for a in csv.DictReader(fh) if a["kind"] == kind]


# ---------------------------------------------------------------- data blocks and declutter
def test_level_text_trend_and_data_block():
    assert list(level_text([4450.0, 6000.0, 6049.0, 8530.0, 35000.0])) == ["A045", "A060", "060", "085", "350"]
    assert list(trend(np.array([-1500.0, -299.0, 0.0, 301.0]))) == [2, 0, 0, 1]
    ft, fpm, kt = 0.3048, 0.3048 / 60.0, 1852.0 / 3600.0
    got = data_blocks(["BAW12 A320", "EZY3 A319"], np.array([8530.0, 3000.0]) * ft, np.array([-900.0, 0.0]) * fpm,
                      np.array([210.4, 180.6]) * kt, hidden=[2, 0])
    assert list(got) == ["BAW12 A320 +2 / 085↓ 210", "EZY3 A319 / A030 181"]
    assert list(data_blocks(["BAW12"], [1000.0], [0.0], [100.0], mode="callsign", hidden=[-1])) == [""]


def _greedy(x, y, p, w, h):
    kept = []
    for a in np.lexsort((np.arange(x.size), p)):
        if not any(abs(x[a] - x[b]) < w and abs(y[a] - y[b]) < h for b in kept):
            kept.append(a)
    return set(kept)


def test_declutter_never_shows_two_close_labels():
    rng = np.random.default_rng(7)
    w, h = 40.0, 12.0
    shown_ours = shown_greedy = 0
    for _ in range(200):
        counts = rng.integers(0, 40, size=3)
        n = int(counts.sum())
        x, y, p = rng.uniform(0, 300, n), rng.uniform(0, 100, n), rng.uniform(size=n)
        out = declutter(x, y, p, counts, (w, h))
        start = 0
        for m in counts:  # rows are separate pictures
            sl = slice(start, start + m)
            shown = np.flatnonzero(out[sl] >= 0)
            for a, b in itertools.combinations(shown, 2):
                assert not (abs(x[sl][a] - x[sl][b]) < w and abs(y[sl][a] - y[sl][b]) < h)
            # every hidden label is counted on a shown one near it, or nowhere: the counts add up to at most that
            assert out[sl][shown].sum() <= (out[sl] < 0).sum()
            shown_ours += shown.size
            shown_greedy += len(_greedy(x[sl], y[sl], p[sl], w, h))
            start += m
    assert shown_ours >= 0.9 * shown_greedy  # (the greedy rule: the most that can be shown in this order)


def test_declutter_keeps_the_leader_of_a_final_approach_stack():
    # seven aircraft 1 NM apart on a final, stepping up 300 ft, one 20 NM away; labels 5 NM x 2 NM
    x = np.array([0.0, 1, 2, 3, 4, 5, 6, 20]) * NM
    y = np.zeros(8)
    alt = np.array([300.0, 600, 900, 1200, 1500, 1800, 2100, 9000])
    out = declutter(x, y, alt, [8], (5 * NM, 2 * NM))
    assert out[0] == 4 and out[5] == 1 and out[7] == 0  # the lowest leads; 5 NM on, the next; the far one alone
    assert (out[[1, 2, 3, 4, 6]] == -1).all()
    status_first = declutter(x, y, np.where(np.arange(8) == 3, -1e6, alt), [8], (5 * NM, 2 * NM))
    assert status_first[3] >= 0 and status_first[0] == -1  # an aircraft in alert comes first


# ---------------------------------------------------------------- the recording
def _distance_to_lines(strips, e, n) -> float:
    """The shortest distance (m) from (e, n) to the polylines ``strips``."""
    best = np.inf
    for s in strips:
        p = np.asarray(s, dtype=float)[:, :2]
        a, b = p[:-1], p[1:]
        ab = b - a
        u = np.clip(((np.array([e, n]) - a) * ab).sum(1) / np.maximum((ab * ab).sum(1), 1e-9), 0.0, 1.0)
        best = min(best, float(np.hypot(*(a + u[:, None] * ab - [e, n]).T).min()))
    return best


def test_ground_lies_in_the_aircraft_frame_and_covers_the_estuary(arrivals):
    from pyproj import Transformer

    from viz_sim.io.ground import load_ground
    from viz_sim.scenario.loader import load_scenario_with_bada

    o = load_scenario_with_bada(ARRIVALS, None)[0].origin
    strips = static_of(arrivals / "a.rrd", "/world/ground/coastline", "LineStrips3D:strips")
    assert strips, "no coastline in the recording"
    pts = np.concatenate([np.asarray(s, dtype=float) for s in strips])
    assert np.all(pts[:, 2] == 0.0)
    # every packaged coastline vertex within 60 NM of the origin is a vertex of the recording, where
    # pyproj's topocentric projection of its lat/lon puts it (within 1 m)
    ll, _ = load_ground()["coastline"]
    topo = Transformer.from_pipeline(f"+proj=pipeline +step +proj=cart +ellps=WGS84 +step +proj=topocentric "
                                     f"+ellps=WGS84 +lat_0={o.lat_deg} +lon_0={o.lon_deg} +h_0=0")
    near = (np.abs(ll[:, 1] - o.lat_deg) < 1.5) & (np.abs(ll[:, 0] - o.lon_deg) < 2.5)
    e, n, _ = topo.transform(ll[near, 0], ll[near, 1], np.zeros(near.sum()))
    inside = np.hypot(e, n) < 60 * NM
    assert inside.sum() > 20
    from scipy.spatial import cKDTree

    d, _ = cKDTree(pts[:, :2]).query(np.column_stack([e, n])[inside])
    assert d.max() < 1.0, d.max()
    # the Thames estuary and the Kent coast, inside 80 NM of the origin
    for name, lat, lon in (("Southend-on-Sea", 51.535, 0.71), ("Margate", 51.39, 1.38), ("Dover", 51.125, 1.32)):
        pe, pn, _ = topo.transform(lon, lat, 0.0)
        assert np.hypot(pe, pn) < 80 * NM
        assert _distance_to_lines(strips, pe, pn) < 3000.0, name
    assert static_of(arrivals / "a.rrd", "/world/ground/river", "LineStrips3D:strips")  # the Thames
    rings = static_of(arrivals / "a.rrd", "/world/rings", "LineStrips3D:strips")
    radii = sorted({round(float(np.hypot(*np.asarray(r)[0][:2])) / NM, 6) for r in rings})
    assert radii[:3] == [10.0, 20.0, 30.0]
    ticks = static_of(arrivals / "a.rrd", "/world/runways/ticks", "LineStrips3D:strips")
    assert len(ticks) == 10  # one per NM of the 10 NM final


def test_data_blocks_carry_the_flight_level_trend_and_speed(arrivals):
    from tests.test_recording import recorded_callsigns

    traj = _traj(arrivals)
    callsigns = recorded_callsigns(arrivals / "a.rrd")
    labels = rows_of(arrivals / "a.rrd", "/world/aircraft", "Points3D:labels")
    ids = rows_of(arrivals / "a.rrd", "/world/aircraft", "Points3D:class_ids")
    checked = trends = 0
    for t_s in np.arange(100.0, 2300.0, 100.0):
        at = traj[traj.t_s == t_s].set_index("callsign")
        for k, lab in zip(ids[t_s], labels[t_s], strict=True):
            cs = callsigns[k]
            if not lab:
                continue
            m = re.fullmatch(r"(\S+) (\S+)( \+\d+)? / (A?)(\d{3})([↑↓]?) (\d+)", lab)
            assert m, lab
            row = at.loc[cs]
            assert m[1] == cs and m[2] == row.type
            assert int(m[5]) == int(np.floor(row.alt_ft / 100.0 + 0.5)) and (m[4] == "A") == (row.alt_ft <= 6000.0)
            assert m[6] == ("↑" if row.vv_fpm > 300 else "↓" if row.vv_fpm < -300 else "")
            assert abs(int(m[7]) - row.gs_kt) <= 0.5
            checked += 1
            trends += m[6] == "↓"
    assert checked >= 40 and trends >= 20


def test_labels_on_final_do_not_pile_up(arrivals):
    """At t = 1500 s seven aircraft are on the final: no two labels shown are closer than a label's
    box at the default plan camera (the recorder's rule), and some are folded into a +k."""
    from viz_sim.io.datablock import LABEL_H_PX, LABEL_W_PX
    from viz_sim.io.rerun_sink import traffic_frame
    from viz_sim.scenario.loader import load_scenario_with_bada
    from viz_sim.sim.build import build

    scn, bada = load_scenario_with_bada(ARRIVALS, None)
    mpp = traffic_frame(build(scn, bada)).m_per_px()
    pos = np.asarray(rows_of(arrivals / "a.rrd", "/world/aircraft", "Points3D:positions")[1500.0])
    labels = rows_of(arrivals / "a.rrd", "/world/aircraft", "Points3D:labels")[1500.0]
    shown = [k for k, lab in enumerate(labels) if lab]
    assert 0 < len(shown) < len(labels)
    assert any("+" in labels[k].split(" / ")[0] for k in shown)
    for a, b in itertools.combinations(shown, 2):
        assert abs(pos[a, 0] - pos[b, 0]) >= LABEL_W_PX * mpp or abs(pos[a, 1] - pos[b, 1]) >= LABEL_H_PX * mpp


def test_protected_zones_exist_exactly_while_the_alerts_last(arrivals):
    from viz_sim.scenario.schema import DEFAULTS

    PROBE_S = DEFAULTS["probe_s"]

    rrd = arrivals / "a.rrd"
    los = _alerts(arrivals, "los")
    zones = rows_of(rrd, "/world/alerts/zones/los", "Cylinders3D:centers")
    radii = rows_of(rrd, "/world/alerts/zones/los", "Cylinders3D:radii")
    lengths = rows_of(rrd, "/world/alerts/zones/los", "Cylinders3D:lengths")
    assert los and zones
    for t_s, centres in zones.items():
        open_now = [a for a in los if float(a["start_s"]) <= t_s <= float(a["end_s"])]
        aircraft = {a["callsign_a"] for a in open_now} | {a["callsign_b"] for a in open_now}
        assert len(centres) == len(aircraft), t_s
        assert all(r == pytest.approx(3 * NM) for r in radii[t_s])  # the scenario's 3 NM / 1,000 ft
        assert all(h == pytest.approx(2 * 1000 * 0.3048) for h in lengths[t_s])
    # a predicted conflict is in force from the probe that finds it until the probe that no longer
    # does (the conflict probe runs every PROBE_S): zones through [start, end], none PROBE_S after it
    pred = _alerts(arrivals, "predicted")
    pz = rows_of(rrd, "/world/alerts/zones/predicted", "Cylinders3D:centers")
    for t_s, centres in pz.items():
        inside = [a for a in pred if float(a["start_s"]) <= t_s <= float(a["end_s"])]
        near = [a for a in pred if float(a["start_s"]) <= t_s < float(a["end_s"]) + PROBE_S]
        if inside:
            assert len(centres) > 0, t_s
        if not near:
            assert len(centres) == 0, t_s


def test_closest_approach_points_are_the_predicted_ones(arrivals):
    """At a predicted conflict's time of minimum (a probe), the two closest-approach points drawn
    are the monitor's predicted horizontal miss distance apart (its ECEF prediction vs the
    recording's local straight lines)."""
    pred = _alerts(arrivals, "predicted")
    strips = rows_of(arrivals / "a.rrd", "/world/alerts/cpa", "LineStrips3D:strips")
    checked = 0
    for a in pred:
        t_min = float(a["t_min_s"])
        segs = [np.asarray(s) for s in strips.get(t_min, [])]
        if not segs:
            continue
        d = [float(np.hypot(*(s[1][:2] - s[0][:2]))) / NM for s in segs]
        assert min(abs(x - float(a["min_h_nm"])) for x in d) < 0.003 * float(a["min_h_nm"]) + 0.002, (a, d)
        checked += 1
    assert checked >= 5


def test_flight_strips_list_the_flying_aircraft(arrivals):
    traj = _traj(arrivals)
    docs = rows_of(arrivals / "a.rrd", "/strips", "TextDocument:text")
    doc = docs[1500.0][0]
    at = traj[traj.t_s == 1500.0]
    rows = [r for r in doc.splitlines() if r.startswith("| ARR")]
    assert len(rows) == len(at)
    for r in rows:
        cells = [c.strip() for c in r.strip("|").split("|")]
        alert = cells.pop(1)  # (the alert column, beside the callsign)
        assert alert in ("", "conflict", "**LOS**")
        f = at[at.callsign == cells[0]].iloc[0]
        assert cells[1] == f.type and cells[2] == f.phase
        assert cells[3] == level_text([f.alt_ft])[0]
        assert int(cells[4]) == round(f.ias_kt) and abs(int(cells[5]) - f.vv_fpm) <= 5.0
        assert int(cells[6]) % 360 == round(f.hdg_mag_deg) % 360
        assert int(cells[7].replace(",", "")) == round(f.fuel_burnt_kg)


def test_per_type_plots_are_the_median_and_band(tmp_path):
    import warnings

    rrd = tmp_path / "t.rrd"
    assert main(["run", str(ARRIVALS), "--out", str(tmp_path), "--save", str(rrd), "--plots", "types",
                 "--labels", "callsign", "--colour-by", "altitude", "--no-progress", "--no-png"]) == 0
    traj = _traj(tmp_path)
    vals = rows_of(rrd, "/plots/altitude/A320", "Scalars:scalars")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        for t_s in (300.0, 900.0, 1500.0):
            alt = traj[(traj.t_s == t_s) & (traj.type == "A320")].alt_ft.to_numpy()
            want = np.percentile(alt, [50, 5, 95]) if alt.size else [np.nan] * 3
            np.testing.assert_allclose(vals[t_s], want, rtol=1e-6)
    # callsign labels; colours the altitude on matplotlib's turbo
    from matplotlib import colormaps

    from tests.test_recording import recorded_callsigns

    calls = recorded_callsigns(rrd)
    at = traj[traj.t_s == 600.0].set_index("callsign")
    ids = rows_of(rrd, "/world/aircraft", "Points3D:class_ids")[600.0]
    cols = rows_of(rrd, "/world/aircraft", "Points3D:colors")[600.0]
    labels = rows_of(rrd, "/world/aircraft", "Points3D:labels")[600.0]
    for k, c, lab in zip(ids, cols, labels, strict=True):
        assert lab in ("", calls[k]) or lab.startswith(calls[k] + " +")
        rgba = (np.array(colormaps["turbo"](min(at.loc[calls[k]].alt_ft / 40000.0, 1.0))) * 255).round()
        if c not in (0xE61E1EFF, 0xFF9600FF):  # (red and orange: in alert)
            assert [(c >> s) & 255 for s in (24, 16, 8, 0)] == list(rgba.astype(int))


def test_follow_view_and_its_errors(tmp_path, capsys):
    rrd = tmp_path / "f.rrd"
    assert main(["run", str(ARRIVALS), "--save", str(rrd), "--follow", "ARR05", "--labels", "none",
                 "--no-progress"]) == 0
    pos = rows_of(rrd, "/world/follow", "Points3D:positions")
    flying = [t for t, p in pos.items() if p]
    assert flying and all(len(p) <= 1 for p in pos.values())
    assert min(flying) == 360.0  # ARR05 spawns at 360 s
    assert not rows_of(rrd, "/world/aircraft", "Points3D:labels")  # --labels none
    capsys.readouterr()
    assert main(["run", str(ARRIVALS), "--save", str(tmp_path / "g.rrd"), "--follow", "NOPE", "--no-progress"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "NOPE" in err[0] and "--follow" in err[0]
    assert not (tmp_path / "g.rrd").exists()


@needs_viewer
def test_plan_view_opens_framed_on_the_traffic(arrivals, tmp_path):
    """The plan view, rendered headless at a moment when the stream reaches from the entry fixes
    to the runway: the aircraft and their trails (their type colours) span at least 60 % of the
    picture's width or height."""
    from PIL import Image

    from viz_sim.io.rerun_sink import type_colours

    png = tmp_path / "plan.png"
    assert main(["snapshot", str(arrivals / "a.rrd"), "--time", "1500", "--png", str(png), "--view",
                 "Plan (top-down)"]) == 0
    img = np.asarray(Image.open(png).convert("RGB")).astype(int)
    types = sorted(set(_traj(arrivals).type))
    bg = np.array([14, 20, 30])
    mask = np.zeros(img.shape[:2], bool)
    for rgb in type_colours(types).values():
        for c in (np.array(rgb), 0.6 * np.array(rgb) + 0.4 * bg):  # the dots, the trails over the background
            mask |= np.abs(img - c).sum(axis=2) < 40
    ys, xs = np.nonzero(mask)
    assert xs.size > 50
    span_x = (np.percentile(xs, 99.5) - np.percentile(xs, 0.5)) / img.shape[1]
    span_y = (np.percentile(ys, 99.5) - np.percentile(ys, 0.5)) / img.shape[0]
    assert max(span_x, span_y) >= 0.6, (span_x, span_y)
