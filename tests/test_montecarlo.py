"""Monte Carlo: per-replication streams independent of batching, the same results in-process and
on a Dask cluster, a fleet-mix study, failures reported, confidence intervals."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest

from viz_sim.cli import main
from viz_sim.errors import VizSimError
from viz_sim.jobs import montecarlo as job
from viz_sim.jobs import study as mc
from viz_sim.scenario.loader import load_scenario_with_bada
from viz_sim.scenario.stochastic import QUANTITIES

ROOT = Path(__file__).resolve().parents[1]
STREAM = ROOT / "scenarios" / "mix_stream.yaml"


@pytest.fixture(scope="module")
def stream_mc(tmp_path_factory):
    """The FL350 stream, 10 minutes, with a stochastic block (spawn, IAS, position, delays)."""
    d = tmp_path_factory.mktemp("mc")
    text = STREAM.read_text().replace("duration_s: 1800", "duration_s: 900")
    text = text.replace("spawn_window_s: [0, 1200]", "spawn_window_s: [0, 600]")
    assert "spawn_window_s: [0, 600]" in text
    text += """stochastic:
  spawn_offset_s: {dist: normal, mean: 0, sd: 15, min: -30, max: 30}
  ias_offset_kt: {dist: uniform, low: -10, high: 10}
  position_offset_nm: {dist: uniform, low: 0, high: 2}
  position_bearing_deg: {dist: uniform, low: 0, high: 360}
  mass_fraction: {dist: uniform, low: 0.2, high: 0.8}
  dt_isa_k: {dist: normal, mean: 0, sd: 8, min: -25, max: 25}
  per_type:
    B77W: {ias_offset_kt: {dist: constant, value: 0}}
"""
    path = d / "stream.yaml"
    path.write_text(text)
    return path


def test_replication_results_do_not_depend_on_the_batch(stream_mc):
    whole, _e, _k = mc.run_chunk(stream_mc, None, 7, 0, 6)
    part, _e, _k = mc.run_chunk(stream_mc, None, 7, 3, 3)
    assert [r["replication"] for r in part] == [3, 4, 5]
    assert part == whole[3:]
    assert len({r["min_separation_nm"] for r in whole}) > 1  # the replications differ


def test_draws_follow_the_stream_of_their_replication(stream_mc):
    from viz_sim.sim.build import build

    scn, bada = load_scenario_with_bada(stream_mc, None)
    spec = scn.stochastic
    sim = build(scn, bada, n_reps=1)
    a = mc.draw(spec, sim, 7, [4])
    b = mc.draw(spec, sim, 7, [0, 1, 2, 3, 4])
    for q in QUANTITIES:
        np.testing.assert_array_equal(a[q][0], b[q][4])
    b77w = np.array(sim.types) == "B77W"
    assert np.all(a["ias_offset_kt"][0][b77w] == 0.0)  # per_type override
    assert np.all(np.abs(a["ias_offset_kt"][0][~b77w]) <= 10.0) and np.any(a["ias_offset_kt"][0][~b77w] != 0)
    assert np.all(np.isnan(a["pilot_delay_s"]))  # not in the block: no perturbation
    assert np.ptp(a["dt_isa_k"][0]) == 0.0 and len(set(b["dt_isa_k"][:, 0])) == 5  # one per replication
    sim5 = mc.perturbed(build(scn, bada, n_reps=5), spec, 7, range(5))
    np.testing.assert_array_equal(np.asarray(sim5.config.dt_isa), b["dt_isa_k"].reshape(-1))
    assert np.all(np.abs(a["spawn_offset_s"]) <= 30.0)


def test_same_seed_same_outputs_in_process_on_two_processes_and_on_dask(stream_mc, tmp_path):
    pytest.importorskip("distributed")
    outs = []
    for k, kw in enumerate([dict(chunk=5, processes=1), dict(workers=1, chunk=12), dict(workers=2, chunk=3),
                            dict(processes=2, chunk=2)]):
        out = tmp_path / f"o{k}"
        job.montecarlo(stream_mc, 12, seed=11, out_dir=out, progress=False, echo=lambda *_: None, **kw)
        outs.append(out)
    for out in outs[1:]:
        assert (out / "summary.json").read_bytes() == (outs[0] / "summary.json").read_bytes()
        assert pq.read_table(out / "runs.parquet").equals(pq.read_table(outs[0] / "runs.parquet"))
        assert pq.read_table(out / "events.parquet").equals(pq.read_table(outs[0] / "events.parquet"))
    runs = pq.read_table(outs[0] / "runs.parquet").to_pandas()
    assert list(runs.replication) == list(range(12)) and (runs.seed == 11).all()
    assert (outs[0] / "min_separation.png").stat().st_size > 10_000


def test_mix_study_heavy_slow_types_make_more_losses(stream_mc, tmp_path):
    res = job.montecarlo(stream_mc, 8, seed=3, mixes=["single=A320:1", "mixed=A320:0.5,B737:0.25,B77W:0.25"],
                        out_dir=tmp_path, progress=False, echo=lambda *_: None)
    by = {r["mix"]: r for r in res["results"]}
    assert by["mixed"]["losses_of_separation"]["count"] > by["single"]["losses_of_separation"]["count"]
    lo, hi = by["mixed"]["losses_of_separation"]["ci95"]
    assert lo <= by["mixed"]["losses_of_separation"]["per_flight_hour"] <= hi
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert [r["mix"] for r in summary["results"]] == ["single", "mixed"]
    ev = pq.read_table(tmp_path / "events.parquet").to_pandas()
    assert set(ev.mix) <= {"single", "mixed"} and (ev.kind == "los").sum() == sum(
        r["losses_of_separation"]["count"] for r in res["results"])


def test_a_mix_study_on_two_processes_is_the_one_in_process(stream_mc, monkeypatch):
    """Both mixes' chunks go to one set of workers; rows and events as in one process; a chunk is
    named by its replications and mix."""
    mixes = ["single=A320:1", "mixed=A320:0.5,B737:0.25,B77W:0.25"]
    labels = []
    real = mc.run_shared

    def spy(fn, tasks, n, **kw):
        tasks = list(tasks)
        labels.extend(kw["label"](key) for key, _args in tasks)
        return real(fn, tasks, n, **kw)

    monkeypatch.setattr(mc, "run_shared", spy)
    one = mc.run_study(stream_mc, 4, seed=3, mixes=mixes, progress=False, processes=1)
    two = mc.run_study(stream_mc, 4, seed=3, mixes=mixes, progress=False, processes=2, chunk=1)
    assert two.processes == 2 and one.processes == 1
    # (as JSON: a NaN from a worker is another float object, and NaN != NaN)
    assert json.dumps(two.rows) == json.dumps(one.rows) and json.dumps(two.events) == json.dumps(one.events)
    assert two.aircraft_steps == one.aircraft_steps and len(one.rows) == 8
    assert "replications 0-3 of mix single" in labels and "replications 3-3 of mix mixed" in labels


def test_a_chunk_flies_the_same_with_its_draws_made_elsewhere(stream_mc):
    """A worker is handed its chunk's draws (chunk_draws, made where scipy is loaded): the chunk is
    the one that draws its own, with and without a mix, and for a managed arrival stream."""
    arrivals = Path(__file__).resolve().parents[1] / "scenarios" / "arrivals.yaml"
    for source, mix in ((stream_mc, None), (stream_mc, {"A320": 0.5, "B77W": 0.5}), (arrivals, None)):
        src = mc.Source.read(source)
        if mix is not None:
            mix = mc.named_mixes([f"m={','.join(f'{k}:{v}' for k, v in mix.items())}"])[0][1]
        draws = mc.chunk_draws(src, None, 7, 2, 3, mix)
        assert set(draws) == set(QUANTITIES) and all(v.shape[0] == 3 for v in draws.values())
        with_draws = mc.run_chunk(src, None, 7, 2, 3, mix, None, draws)
        own = mc.run_chunk(src, None, 7, 2, 3, mix)
        # (as JSON: NaN != NaN)
        assert json.dumps(with_draws[:2]) == json.dumps(own[:2]) and with_draws[2] == own[2]
        assert len({r["min_separation_nm"] for r in own[0]}) > 1  # (the replications differ)


def test_a_worker_handed_its_draws_does_not_load_scipy_distributions(stream_mc):
    """(scipy.stats is half a second of a worker's start, on the study's critical path; pyarrow,
    which a worker does not write with, 50-80 ms of it; pyproj, which only a generated fleet needs,
    some 60 ms: the arrival stream's flights are written out, the stream fixture's are generated)"""
    import pickle
    import subprocess
    import sys

    arrivals = Path(__file__).resolve().parents[1] / "scenarios" / "arrivals.yaml"
    for path, generated in ((stream_mc, True), (arrivals, False)):
        src = mc.Source.read(path)
        p = subprocess.Popen([sys.executable, "-m", "viz_sim.jobs.processes"], stdin=subprocess.PIPE,
                             stdout=subprocess.PIPE)
        pickle.dump((mc.run_chunk, (src, None, 7, 1, 2, None, None, mc.chunk_draws(src, None, 7, 1, 2))), p.stdin)
        pickle.dump((eval, ("[m in __import__('sys').modules for m in ('scipy.stats', 'pyarrow', 'pyproj')]",)),
                    p.stdin)
        p.stdin.close()
        (ok, got), (ok2, loaded) = pickle.load(p.stdout), pickle.load(p.stdout)
        assert p.wait(timeout=120) == 0 and ok and ok2
        assert json.dumps(got[0]) == json.dumps(mc.run_chunk(src, None, 7, 1, 2)[0])
        assert loaded == [False, False, generated], path.name


def test_a_failing_replication_is_reported_not_dropped(stream_mc, monkeypatch, tmp_path):
    distributed = pytest.importorskip("distributed")
    log = tmp_path / "calls.txt"  # (the task is pickled: count its calls in a file, not a list)

    def failing(path, bada_dir, seed, start, count, mix=None):
        with open(log, "a") as fh:
            fh.write(f"{start}\n")
        if start == 4:
            raise RuntimeError("worker lost")
        return real(path, bada_dir, seed, start, count, mix)

    real = mc.run_chunk
    monkeypatch.setattr(mc, "run_chunk", failing)
    with distributed.LocalCluster(n_workers=1, processes=False, dashboard_address=None) as cluster:
        with pytest.raises(VizSimError, match=r"4 of 8 replications failed after 2 retries .*replications 4-7"):
            job.montecarlo(stream_mc, 8, scheduler=cluster.scheduler_address, chunk=4, progress=False,
                          echo=lambda *_: None)
    assert log.read_text().split().count("4") == 3  # tried, then retried twice


def test_in_process_failure_fails_the_command(stream_mc, monkeypatch, tmp_path):
    def boom(*a, **k):
        raise RuntimeError("broken replication")

    monkeypatch.setattr(mc, "run_chunk", boom)
    with pytest.raises(RuntimeError):
        job.montecarlo(stream_mc, 3, out_dir=tmp_path, progress=False, echo=lambda *_: None)
    assert not list(tmp_path.iterdir())  # no partial outputs


def test_poisson_ci_against_published_values():
    # Garwood exact 95 % limits: k = 0 -> [0, 3.689]; k = 10 -> [4.795, 18.39] (Ulm 1990, table)
    r, lo, hi = mc.poisson_rate_ci(0, 1.0)
    assert r == 0.0 and lo == 0.0 and hi == pytest.approx(3.689, abs=1e-3)
    r, lo, hi = mc.poisson_rate_ci(10, 2.0)
    assert r == 5.0 and lo == pytest.approx(4.795 / 2, abs=1e-3) and hi == pytest.approx(18.39 / 2, abs=1e-2)


def test_record_worst_writes_the_closest_replications(stream_mc, tmp_path):
    import subprocess

    from viz_sim.io.rerun_out import rerun_executable

    assert main(["montecarlo", str(stream_mc), "--runs", "4", "--out", str(tmp_path), "--record-worst", "1",
                 "--no-progress", "--mix", "mixed=A320:0.5,B737:0.25,B77W:0.25"]) == 0
    rrd = tmp_path / "worst-1.rrd"
    assert rrd.is_file()
    out = subprocess.run([rerun_executable(), "rrd", "verify", str(rrd)], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr


def test_bad_stochastic_block_names_file_line_and_field(tmp_path, capsys):
    path = tmp_path / "bad.yaml"
    path.write_text(STREAM.read_text() + "stochastic:\n  ias_offset_kt: {dist: normal, mean: 0}\n")
    line = len(STREAM.read_text().splitlines()) + 2
    assert main(["montecarlo", str(path), "--runs", "2", "--no-progress"]) == 2
    err = capsys.readouterr().err.strip()
    assert err == f"viz-sim: error: {path}:{line}: stochastic.ias_offset_kt.sd: missing required key 'sd'"
    path.write_text(STREAM.read_text() + "stochastic:\n  ias_kt: 3\n")
    assert main(["montecarlo", str(path), "--runs", "2", "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert f"{path}:{line}: stochastic.ias_kt: unknown key 'ias_kt'; did you mean 'ias_offset_kt'?" in err
    assert main(["montecarlo", str(STREAM), "--runs", "2", "--workers", "1", "--scheduler", "tcp://x:1"]) == 2


def test_paper_climb_vv_preset_flies_a_mean_of_2501_fpm(tmp_path):
    """The Table 1 climb Vv, drawn per flight and replication, is the Vv the climbers then hold."""
    from viz_sim.scenario.stochastic import PRESETS
    from viz_sim.sim.build import build
    from viz_sim.sim.loop import run

    text = """name: climbers
start: 2026-06-01T12:00:00Z
duration_s: 60
dt_s: 1
origin: {lat_deg: 50.0, lon_deg: 8.0}
vertical_model: kinematic
fleet:
  count: 20
  mix: {A320: 0.5, B738: 0.5}
  spawn_window_s: [0, 0]
  region: {lat_min_deg: 49, lat_max_deg: 51, lon_min_deg: 7, lon_max_deg: 9}
  alt_ft: [2000, 4000]
  phase: climb
  ias_kt: [200, 220]
  heading: {heading_mag_deg: [0, 360]}
stochastic:
  climb_vv_fpm: {preset: paper_climb_vv}
"""
    path = tmp_path / "climb.yaml"
    path.write_text(text)
    scn, bada = load_scenario_with_bada(path, None)
    spec = scn.stochastic
    R = 60
    sim = mc.perturbed(build(scn, bada, n_reps=R), spec, 5, range(R))
    drawn = mc.draw(spec, build(scn, bada, n_reps=1), 5, range(R))["climb_vv_fpm"].reshape(-1)
    res = run(sim)
    vv_fpm = res.state.vv / (0.3048 / 60.0)
    np.testing.assert_allclose(vv_fpm, drawn, rtol=1e-9)  # held after the Eq. 11 turn-up
    d = PRESETS["paper_climb_vv"]
    assert drawn.mean() == pytest.approx(2501.5, abs=4 * np.sqrt(d.var() / drawn.size))


def test_schema_example_block_parses(tmp_path):
    from viz_sim.scenario import schema_text

    doc = schema_text()
    block = doc[doc.index("## `stochastic`"):].split("```text\n", 1)[1].split("```", 1)[0]
    path = tmp_path / "s.yaml"
    path.write_text(STREAM.read_text() + block)
    spec = load_scenario_with_bada(path)[0].stochastic
    assert set(spec.base) == {"spawn_offset_s", "ias_offset_kt", "climb_vv_fpm", "mass_fraction"}
    assert spec.base["climb_vv_fpm"].hi == 3108.9 and "B744" in spec.per_type
    assert main(["validate", str(path)]) == 0


def test_a_killed_worker_is_retried_and_the_results_are_whole(stream_mc, monkeypatch, tmp_path):
    """A worker process that dies in the middle of a chunk: Dask starts a new one and the chunk
    runs again; the study's results equal the in-process ones."""
    pytest.importorskip("distributed")
    marker = str(tmp_path / "killed-once")
    real = mc.run_chunk

    def dies_once(path, bada_dir, seed, start, count, mix=None):
        import os

        if start == 0 and not os.path.exists(marker):
            open(marker, "w").close()
            os._exit(1)  # the worker process is gone, mid-task
        return real(path, bada_dir, seed, start, count, mix)

    ref = job.montecarlo(stream_mc, 6, seed=2, progress=False, echo=lambda *_: None)
    monkeypatch.setattr(mc, "run_chunk", dies_once)
    got = job.montecarlo(stream_mc, 6, seed=2, workers=1, progress=False, echo=lambda *_: None)
    assert Path(marker).exists()  # it did die
    assert got["results"] == ref["results"]


def test_a_task_carries_the_scenario_text_not_its_path(stream_mc, tmp_path):
    """Workers on another machine do not see the scenario file: the task's source is its text."""
    copy = tmp_path / "elsewhere.yaml"
    copy.write_text(stream_mc.read_text())
    src = mc.Source.read(copy)
    copy.unlink()
    rows, _e, _k = mc.run_chunk(src, None, 7, 1, 2)
    ref, _e, _k = mc.run_chunk(stream_mc, None, 7, 1, 2)
    assert rows == ref


def test_histogram_names_the_scenarios_own_minima():
    from viz_sim.io.plots import min_separation_figure
    from viz_sim.scenario.schema import Separation
    from viz_sim.units import FT, NM

    fig = min_separation_figure([(None, [2.0, 3.5]), ("mixed", [1.0])], 3, "t", Separation(3 * NM, 2000 * FT, 60))
    ax = fig.axes[0]
    legend = [t.get_text() for t in ax.get_legend().get_texts()]
    assert ax.get_xlabel() == "closest horizontal approach within 2,000 ft per replication (NM)"
    assert "3 NM minimum" in legend and "scenario (2 of 3)" in legend and "mixed (1 of 3)" in legend
    assert not any("5 NM" in t or "1,000 ft" in t for t in [ax.get_xlabel(), *legend])
    assert list(ax.lines[0].get_xdata()) == [3.0, 3.0]  # the minimum's line


def test_the_study_draws_its_histogram_with_the_scenarios_minima(stream_mc, tmp_path, monkeypatch):
    text = stream_mc.read_text().replace("separation: {horizontal_nm: 5, vertical_ft: 1000, lookahead_s: 120}",
                                         "separation: {horizontal_nm: 8, vertical_ft: 2000, lookahead_s: 120}")
    assert "horizontal_nm: 8" in text
    path = tmp_path / "wide.yaml"
    path.write_text(text)
    figures = []
    real = job.min_separation_figure
    monkeypatch.setattr(job, "min_separation_figure", lambda *a, **k: figures.append(real(*a, **k)) or figures[-1])
    job.montecarlo(path, 2, seed=1, out_dir=tmp_path / "out", progress=False, echo=lambda *_: None)
    ax = figures[0].axes[0]
    assert "within 2,000 ft" in ax.get_xlabel()
    assert "8 NM minimum" in [t.get_text() for t in ax.get_legend().get_texts()]
    assert (tmp_path / "out" / "min_separation.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_a_managed_stream_gives_its_arrival_figures_the_same_in_process_and_on_dask(tmp_path):
    """arrivals.yaml's first 8 flights under the arrival manager: each replication's landings per
    hour and delay (runs.parquet) and their means with 95 % intervals (summary.json), planned in
    each process (the plan is deterministic), bit for bit in-process, on two processes and on two
    Dask workers; the
    streaming threshold crossings equal the full-profile ones of a plain run."""
    pytest.importorskip("distributed")
    text = (ROOT / "scenarios" / "arrivals.yaml").read_text()
    head, flights = text.split("flights:\n", 1)
    items = flights.split("\n  - callsign: ")
    path = tmp_path / "managed8.yaml"
    path.write_text(head + "flights:\n" + "\n  - callsign: ".join(items[:8]) + "\narrivals: {runway: 27L}\n")
    outs = []
    for k, kw in enumerate([dict(chunk=4), dict(workers=2, chunk=2), dict(processes=2, chunk=1)]):
        out = tmp_path / f"o{k}"
        job.montecarlo(path, 4, seed=5, out_dir=out, progress=False, echo=lambda *_: None, **kw)
        outs.append(out)
    for out in outs[1:]:
        assert (out / "summary.json").read_bytes() == (outs[0] / "summary.json").read_bytes()
        assert pq.read_table(out / "runs.parquet").equals(pq.read_table(outs[0] / "runs.parquet"))
    runs = pq.read_table(outs[0] / "runs.parquet").to_pandas()
    assert runs.landings_per_hour.notna().all() and (runs.mean_delay_s > 0).all()
    assert runs.landings_per_hour.nunique() > 1  # (the perturbations move the landings)
    arr = json.loads((outs[0] / "summary.json").read_text())["results"][0]["arrivals"]
    lo, hi = arr["landings_per_hour"]["ci95"]
    assert lo < arr["landings_per_hour"]["mean"] < hi
    assert arr["mean_delay_s"]["mean"] == pytest.approx(runs.mean_delay_s.mean())

    from viz_sim.jobs.common import managed
    from viz_sim.sim.arrival_manager import Crossings, FinalObserver
    from viz_sim.sim.build import build
    from viz_sim.sim.loop import run

    scn, bada = load_scenario_with_bada(path, None)
    scn, _plan = managed(scn, bada, echo=lambda *_: None)
    sim = build(scn, bada)
    full, streaming = FinalObserver(sim, 0), Crossings(sim, 0)
    run(sim, observers=[full, streaming], separation=False)
    assert np.isfinite(streaming.time).sum() == 8
    np.testing.assert_array_equal(streaming.time, full.crossings())


def test_binomial_ci_is_clopper_pearson():
    # the closed forms at the ends: k = 0 gives [0, 1 - (a/2)^(1/n)], k = n gives [(a/2)^(1/n), 1]
    assert mc.binomial_ci(0, 50) == (0.0, pytest.approx(1.0 - 0.025 ** (1 / 50)))
    assert mc.binomial_ci(50, 50) == (pytest.approx(0.025 ** (1 / 50)), 1.0)
    # symmetric: k of n and n - k of n mirror each other
    lo, hi = mc.binomial_ci(3, 40)
    lo2, hi2 = mc.binomial_ci(37, 40)
    assert (lo, hi) == (pytest.approx(1.0 - hi2), pytest.approx(1.0 - lo2))
    assert lo < 3 / 40 < hi


def test_unstable_approaches_are_counted_per_replication(tmp_path):
    # the example arrival stream, its stochastic block: some replications bring a flight in steep
    rows, _e, _k = mc.run_chunk(ROOT / "scenarios" / "arrivals.yaml", None, 1, 0, 20)
    # every flight of the stream is an arrival: each one completed (landed, FlightTally's count) went
    # down through the gate on its approach, and no other did
    assert all(r["approaches"] == r["flights_completed"] for r in rows)
    assert all(0 <= r["unstable_approaches"] <= r["approaches"] for r in rows)
    s = mc.summarise(rows)["unstable_approaches"]
    k = sum(r["unstable_approaches"] for r in rows)
    assert s["count"] == k and s["share"] == pytest.approx(k / s["approaches"])


def test_a_process_reads_a_chunks_scenario_once(stream_mc, monkeypatch):
    """Every chunk of a study has the same scenario text and BADA files: a process reads them once
    (they took 60-80 ms a chunk), and again for another text; the chunk is the same either way."""
    import dataclasses

    calls = []
    load = mc.Source.load
    monkeypatch.setattr(mc.Source, "load", lambda self, bada_dir=None: calls.append(self.text) or load(self, bada_dir))
    monkeypatch.setattr(mc, "_LOADED", {})
    src = mc.Source.read(stream_mc)
    first = mc.run_chunk(src, None, 7, 0, 2)
    mc.run_chunk(src, None, 7, 2, 2)
    assert len(calls) == 1
    other = dataclasses.replace(src, text=src.text + "\n# the same scenario, another text\n")
    assert json.dumps(mc.run_chunk(other, None, 7, 0, 2)[:2]) == json.dumps(first[:2])
    assert len(calls) == 2 and calls[1] == other.text
