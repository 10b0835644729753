"""The ``viz-sim aircraft`` and ``viz-sim profile`` commands, including their error paths."""

import csv
import json
import shutil
import subprocess
import sys
from importlib import resources
from pathlib import Path

import numpy as np
import pytest

from viz_sim.cli import PROFILE_COLUMNS, main

pytest.importorskip("pyBADA")
DUMMY = str(resources.files("pyBADA") / "aircraft/BADA3/DUMMY")


def run(capsys, *args):
    code = main(list(args))
    out = capsys.readouterr()
    return code, out.out, out.err


def test_aircraft_json_lists_models_and_synonyms(capsys):
    code, out, _ = run(capsys, "aircraft", "--bada-dir", DUMMY, "--json")
    assert code == 0
    rows = json.loads(out)
    assert {"code", "file", "engine", "wake", "mass_ref_kg", "source"} <= set(rows[0])
    by_code = {r["code"]: r for r in rows}
    assert by_code["J2M___"]["mass_ref_kg"] == 58000.0
    assert by_code["A320"]["source"] == "synonym of J2M___"
    assert by_code["J2M___"]["source"] == "user BADA"


def test_aircraft_default_is_the_open_fleet(capsys):
    code, out, _ = run(capsys, "aircraft", "--json")
    assert code == 0
    rows = json.loads(out)
    models = [r for r in rows if r["source"] == "open fleet"]
    assert len(models) >= 25
    assert all(r["engine"] == "Jet" for r in models)


def test_profile_csv_and_png(tmp_path, capsys):
    csv_path, png_path = tmp_path / "p.csv", tmp_path / "p.png"
    code, out, err = run(capsys, "profile", "A320", "--phase", "climb", "--ias", "200",
                         "--bada-dir", DUMMY, "--csv", str(csv_path), "--png", str(png_path))
    assert code == 0, err
    with open(csv_path) as fh:
        rows = list(csv.reader(fh))
    assert tuple(rows[0]) == PROFILE_COLUMNS
    data = np.array([[float(x) for x in r[:9]] for r in rows[1:]])
    assert data[0, 1] == 0.0 and data[-1, 1] > 36000  # 0 ft to the ceiling (37,000 ft) ...
    assert data[-1, 1] == pytest.approx(37000, abs=1) or data[-1, 2] <= 300  # ... or 300 ft/min
    assert np.all(data[:-1, 2] > 300)
    assert np.all(np.diff(data[:, 0]) == 1.0)  # dt = 1 s
    assert np.allclose(data[:, 4], 200.0)  # constant IAS
    assert {r[9] for r in rows[1:]} == {"TO", "IC", "CR"}
    # fuel: BADA 3.9's jet climb flow by hand from the OPF's Cf1, Cf2, at the CSV's own thrust and TAS
    from viz_sim.performance.bada3 import load_bada_dir

    j2m = load_bada_dir(DUMMY).models["J2M___"]
    mass, flow, burnt = (np.array([float(r[k]) for r in rows[1:]]) for k in (10, 11, 12))
    nominal = j2m.cf1 * (1 + data[:, 5] / j2m.cf2_kt) * data[:, 7] / 1000 / 60
    assert np.allclose(mass, j2m.mass_ref_kg) and np.allclose(flow, nominal, rtol=2e-5)
    assert burnt[0] == 0.0 and burnt[-1] == pytest.approx(np.trapezoid(flow, data[:, 0]), rel=1e-5)
    assert png_path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_profile_descent_schedule(tmp_path, capsys):
    csv_path = tmp_path / "d.csv"
    code, _, err = run(capsys, "profile", "J2M", "--phase", "descent", "--schedule",
                       "--bada-dir", DUMMY, "--csv", str(csv_path), "--dt-isa", "10")
    assert code == 0, err
    with open(csv_path) as fh:
        rows = list(csv.DictReader(fh))
    alt = np.array([float(r["alt_ft"]) for r in rows])
    assert alt[-1] == 0.0 and alt[0] > 30000
    assert {"AP", "LD"} <= {r["config"] for r in rows}


@pytest.mark.parametrize(
    "args, needle",
    [
        (["profile", "A32O", "--phase", "climb"], "closest known"),
        (["profile", "A320", "--phase", "climb", "--mass", "1"], "mass"),
        (["profile", "A320", "--phase", "climb", "--ias", "200", "--schedule"], "--ias"),
        (["profile", "A320", "--phase", "hover"], "hover"),
        (["aircraft", "--bada-dir", "/nonexistent/dir"], "/nonexistent/dir"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(capsys, args, needle):
    code, out, err = run(capsys, *args, *(["--bada-dir", DUMMY] if args[0] == "profile" else []))
    assert code == 2
    assert needle in err
    assert "Traceback" not in err
    assert len([line for line in err.splitlines() if line.strip()]) <= 3


def test_corrupt_bada_file_names_file_line_field(tmp_path, capsys):
    bad = tmp_path / "bada"
    shutil.copytree(DUMMY, bad, ignore=shutil.ignore_patterns("*.py", "__pycache__"))
    opf = bad / "J2M___.OPF"
    text = opf.read_text(encoding="latin-1").replace(".13899E+06", ".1389XE+06")
    opf.write_text(text, encoding="latin-1")
    line = next(i for i, s in enumerate(text.splitlines(), 1) if ".1389XE+06" in s)
    code, _, err = run(capsys, "profile", "A320", "--phase", "climb", "--bada-dir", str(bad))
    assert code == 2
    assert f"{opf}:{line}:" in err and "Ctc1" in err


def test_failed_run_leaves_no_partial_output(tmp_path, capsys):
    csv_path = tmp_path / "x.csv"
    code, _, _ = run(capsys, "profile", "A320", "--phase", "climb", "--mass", "1",
                     "--bada-dir", DUMMY, "--csv", str(csv_path))
    assert code == 2 and not csv_path.exists()
    assert list(tmp_path.iterdir()) == []


def test_console_script_exit_code():
    exe = shutil.which("viz-sim")
    cmd = [exe] if exe else [sys.executable, "-m", "viz_sim.cli"]
    res = subprocess.run([*cmd, "profile", "NOPE", "--phase", "climb"], capture_output=True,
                         text=True)
    assert res.returncode == 2
    assert "unknown aircraft type" in res.stderr and "Traceback" not in res.stderr


def test_run_writes_outputs_and_overview(tmp_path, capsys):
    import pyarrow.parquet as pq

    from viz_sim.io.tables import ALERT_COLUMNS, TRAJECTORY_COLUMNS

    scn = str(Path(__file__).resolve().parents[1] / "scenarios" / "crossing.yaml")
    code, out, err = run(capsys, "run", scn, "--out", str(tmp_path), "--no-progress", "--every", "5")
    assert code == 0, err
    table = pq.read_table(tmp_path / "trajectories.parquet")
    assert tuple(table.column_names) == TRAJECTORY_COLUMNS
    t = np.asarray(table.column("t_s"))
    assert set(np.unique(t) % 5) == {0.0}  # every 5th step recorded
    with open(tmp_path / "alerts.csv") as fh:
        rows = list(csv.reader(fh))
    assert tuple(rows[0]) == ALERT_COLUMNS
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["losses_of_separation"] == sum(r[1] == "los" for r in rows[1:]) >= 1
    assert summary["aircraft_steps_per_s"] > 0
    assert (tmp_path / "overview.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]  # no temporary leftovers


def test_interrupted_run_writes_what_was_simulated(tmp_path, monkeypatch, capsys):
    """Ctrl-C during a run: the outputs hold the simulated part, summary says so, exit code 130."""
    import pyarrow.parquet as pq

    from viz_sim.io import tables

    calls = {"n": 0}
    original = tables.TrajectoryWriter.__call__

    def interrupting(self, state, monitor=None):
        calls["n"] += 1
        if calls["n"] == 50:
            raise KeyboardInterrupt
        return original(self, state, monitor)

    monkeypatch.setattr(tables.TrajectoryWriter, "__call__", interrupting)
    scn = str(Path(__file__).resolve().parents[1] / "scenarios" / "departures.yaml")
    code, out, err = run(capsys, "run", scn, "--out", str(tmp_path), "--no-progress", "--no-png")
    assert code == 130
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["interrupted"] is True and 40 <= summary["simulated_s"] <= 50
    t = np.asarray(pq.read_table(tmp_path / "trajectories.parquet").column("t_s"))
    assert t.max() <= summary["simulated_s"] and t.max() >= 40
    assert "interrupted" in out
