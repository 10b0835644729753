"""BADA 3 reader: the pyBADA demo set (DUMMY), cross-checked against pyBADA's own parser."""

from __future__ import annotations

import importlib.resources
import shutil
from pathlib import Path

import pytest

pytest.importorskip("pyBADA")

from pyBADA.bada3 import Parser

from viz_sim.errors import BadaFileError, UnknownAircraftError, VizSimError
from viz_sim.performance import bada3
from viz_sim.performance.bada3 import (
    default_bada_dir,
    load_bada_dir,
    load_model,
    parse_apf,
    parse_gpf,
    parse_opf,
    parse_synonyms,
)
from viz_sim.units import FT, KT, TONNE

DUMMY = Path(str(importlib.resources.files("pyBADA") / "aircraft/BADA3/DUMMY"))
STEMS = ["BZJT__", "GA____", "J2H___", "J2M___", "J4H___", "TP2M__"]


@pytest.fixture(scope="module")
def bada():
    return load_bada_dir(DUMMY)


def _copy(tmp_path: Path, stems=("J2M___",), gpf=True) -> Path:
    for stem in stems:
        for ext in (".OPF", ".APF"):
            shutil.copy(DUMMY / (stem + ext), tmp_path / (stem + ext))
    if gpf:
        shutil.copy(DUMMY / "BADA.GPF", tmp_path / "BADA.GPF")
    return tmp_path


def _lines(name: str) -> list[str]:
    return (DUMMY / name).read_text(encoding="latin-1").splitlines(keepends=True)


def _write(path: Path, lines: list[str]) -> Path:
    path.write_text("".join(lines), encoding="latin-1")
    return path


def _line_of(lines: list[str], needle: str) -> int:
    return next(i for i, text in enumerate(lines, 1) if needle in text)


def _raises(func, path: Path, line: int | None = None) -> BadaFileError:
    with pytest.raises(BadaFileError) as info:
        func(path)
    err = info.value
    assert err.file == str(path)
    assert err.line is not None and err.field
    if line is not None:
        assert err.line == line
    assert str(err).startswith(f"{path}:{err.line}: ")
    return err


# --------------------------------------------------------------------------- the demo set


def test_all_dummy_models_load(bada):
    assert sorted(bada.models) == STEMS
    assert bada.source == "user BADA"
    for model in bada.models.values():
        assert list(model.configs) == ["CR", "IC", "TO", "AP", "LD"]
        assert set(model.schedules) == {"LO", "AV", "HI"}
        assert model.header and model.header[0].endswith(".OPF")


def test_j2m_spot_values(bada):
    m = bada.models["J2M___"]
    assert (m.n_engines, m.engine_type, m.wake) == (2, "Jet", "M")
    assert m.mass_ref_kg == pytest.approx(58000)
    assert m.mass_grad_m == pytest.approx(0.36172 * FT)
    assert m.vmo_ms == pytest.approx(340 * KT)
    assert m.hmo_m == pytest.approx(37000 * FT)
    assert m.temp_grad_m_per_k == pytest.approx(-38.85 * FT)
    assert m.wing_area_m2 == pytest.approx(91.09)
    assert m.configs["LD"].cd0 == pytest.approx(0.0833)
    assert m.configs["LD"].label == "Flap30"
    assert m.configs["CR"].vstall_ms == pytest.approx(152 * KT)
    assert m.cd0_gear == pytest.approx(0.0228)
    assert m.ctc1 == pytest.approx(138990)
    assert m.ctc2_m == pytest.approx(45045 * FT)
    assert m.ctc3 == pytest.approx(0.10941e-9 / FT**2)
    assert m.hp_des_m == pytest.approx(31470 * FT)
    assert m.vdes_ref_ms == pytest.approx(280 * KT)
    assert m.mdes_ref == pytest.approx(0.76)
    assert m.schedules["AV"].v_cl2_ms == pytest.approx(290 * KT)
    assert m.schedules["AV"].m_cl == pytest.approx(0.74)
    assert m.schedules["AV"].v_cr1_ms == pytest.approx(250 * KT)
    assert (m.tol_m, m.ldl_m, m.span_m, m.length_m) == pytest.approx((2664, 1539, 28.9, 36.45))


def test_engine_types(bada):
    assert bada.models["TP2M__"].engine_type == "Turboprop"
    assert bada.models["TP2M__"].ctc3 == pytest.approx(0.26533e4)  # N, unconverted
    assert bada.models["GA____"].engine_type == "Piston"
    assert bada.models["GA____"].wake == "L"
    assert bada.models["TP2M__"].configs["TO"].label == "15"


@pytest.mark.parametrize("stem", STEMS)
def test_matches_pybada_parser(bada, stem):
    """Second implementation: every field pyBADA also reads must agree."""
    opf = Parser.parseOPF(str(DUMMY), stem).iloc[0]
    apf = Parser.parseAPF(str(DUMMY), stem).iloc[0]
    m = bada.models[stem]
    approx = pytest.approx
    assert m.engine_type.upper() == opf["engineType"].upper()
    assert m.wake == opf["WTC"]
    assert m.n_engines == int(opf["numberOfEngines"])
    assert m.mass_ref_kg == approx(opf["MREF"])
    assert m.mass_min_kg == approx(opf["OEW"])
    assert m.mass_max_kg == approx(opf["MTOW"])
    assert m.max_payload_kg == approx(opf["MPL"])
    assert m.mass_grad_m == approx(opf["massGrad"] * FT)
    assert m.vmo_ms == approx(opf["VMO"] * KT)
    assert m.mmo == approx(opf["MMO"])
    assert m.hmo_m == approx(opf["hmo"] * FT)
    assert m.hmax_m == approx(opf["Hmax"] * FT)
    assert m.temp_grad_m_per_k == approx(opf["tempGrad"] * FT)
    assert m.wing_area_m2 == approx(opf["S"])
    assert m.clbo == approx(opf["Clbo"])
    assert m.k_buffet == approx(opf["k"])
    assert list(m.configs) == list(opf["HLids"])
    for phase, cfg in m.configs.items():
        assert cfg.vstall_ms == approx(opf["Vstall"][phase] * KT)
        assert cfg.cd0 == approx(opf["CD0"][phase])
        assert cfg.cd2 == approx(opf["CD2"][phase])
    assert m.cd0_gear == approx(opf["CD0"]["GEAR_DOWN"])
    ctc = opf["Ct"]
    ctc3 = ctc[2] / FT**2 if m.engine_type == "Jet" else ctc[2]
    assert [m.ctc1, m.ctc2_m, m.ctc3, m.ctc4_k, m.ctc5_per_k] == approx(
        [ctc[0], ctc[1] * FT, ctc3, ctc[3], ctc[4]])
    assert m.ctdes_low == approx(opf["CTdeslow"])
    assert m.ctdes_high == approx(opf["CTdeshigh"])
    assert m.ctdes_app == approx(opf["CTdesapp"])
    assert m.ctdes_ld == approx(opf["CTdesld"])
    assert m.hp_des_m == approx(opf["HpDes"] * FT)
    assert [m.cf1, m.cf2_kt] == approx(list(opf["Cf"]))
    assert [m.cf3_kg_min, m.cf4_ft] == approx(list(opf["CfDes"]))
    assert m.cfcr == approx(opf["CfCrz"])
    assert [m.tol_m, m.ldl_m, m.span_m, m.length_m] == approx(
        [opf["TOL"], opf["LDL"], opf["span"], opf["length"]])
    av = m.schedules["AV"]
    assert [av.v_cl1_ms, av.v_cr1_ms, av.v_des1_ms] == approx(
        [apf["V1"]["cl"], apf["V1"]["cr"], apf["V1"]["des"]])
    assert [av.v_cl2_ms, av.v_cr2_ms, av.v_des2_ms] == approx(
        [apf["V2"]["cl"], apf["V2"]["cr"], apf["V2"]["des"]])
    assert [av.m_cl, av.m_cr, av.m_des] == approx([apf["M"]["cl"], apf["M"]["cr"], apf["M"]["des"]])


def test_synonyms_and_resolve(bada):
    syn = parse_synonyms(DUMMY / "SYNONYM.NEW")
    assert syn["A320"] == "J2M___" and syn["TP2M"] == "TP2M__"
    assert bada.resolve("A320").code == "J2M___"
    assert bada.resolve("a320") is bada.resolve("J2M___")
    assert bada.resolve("j2m").code == "J2M___"
    assert bada.resolve("GA").code == "GA____"
    with pytest.raises(UnknownAircraftError) as info:
        bada.resolve("A32O")
    err = info.value
    assert err.field == "type"
    assert "unknown aircraft type 'A32O'; closest known: " in str(err)
    assert "A320" in str(err).split("closest known: ")[1].split(", ")


def test_codes(bada):
    rows = bada.codes()
    assert rows == sorted(rows)
    assert ("J2M___", "J2M___", "user BADA") in rows
    assert ("A320", "J2M___", "synonym of J2M___") in rows
    assert {stem for _, stem, _ in rows} == set(STEMS)


def test_gpf(bada):
    gpf = bada.gpf
    assert gpf.get("acc_long_max") == 2.0  # ft/s^2, file units
    assert gpf.get("ang_bank_nom", phase="to") == 15.0
    assert gpf.get("ang_bank_nom", phase="cr") == 30.0
    assert gpf.get("ang_bank_nom", flight="mil") == 50.0
    assert gpf.get("C_red_turbo", engine="Turboprop", phase="cl") == 0.25
    assert gpf.rows[0].line == _line_of(_lines("BADA.GPF"), "acc_long_max")
    with pytest.raises(VizSimError, match="no_such_param"):
        gpf.get("no_such_param")
    with pytest.raises(VizSimError, match="V_cl_1"):
        gpf.get("V_cl_1", engine="piston", phase="cl")


def test_default_dir_env(monkeypatch, tmp_path):
    monkeypatch.setenv("VIZ_SIM_BADA_DIR", str(tmp_path))
    assert default_bada_dir() == tmp_path
    monkeypatch.delenv("VIZ_SIM_BADA_DIR")
    assert default_bada_dir().name in ("bada", "_bada")


def test_gpf_fallback(monkeypatch, tmp_path):
    _copy(tmp_path, gpf=False)
    monkeypatch.setattr(bada3, "_packaged_bada_dir", lambda: DUMMY)
    d = load_bada_dir(tmp_path)
    assert d.gpf.file == str(DUMMY / "BADA.GPF")
    assert load_bada_dir(DUMMY).source == "open fleet"
    monkeypatch.setattr(bada3, "_packaged_bada_dir", lambda: tmp_path / "nowhere")
    with pytest.raises(VizSimError, match="BADA.GPF"):
        load_bada_dir(tmp_path)


def test_lowercase_names(tmp_path):
    shutil.copy(DUMMY / "J2M___.OPF", tmp_path / "j2m___.opf")
    shutil.copy(DUMMY / "J2M___.APF", tmp_path / "j2m___.apf")
    shutil.copy(DUMMY / "BADA.GPF", tmp_path / "bada.gpf")
    d = load_bada_dir(tmp_path)
    assert d.resolve("J2M").wing_area_m2 == pytest.approx(91.09)
    assert d.synonyms == {}


# --------------------------------------------------------------------------- errors


@pytest.mark.parametrize("keep", [1, 15, 22, 30, 45, 55, 60])
def test_truncated_opf(tmp_path, keep):
    path = _write(tmp_path / "J2M___.OPF", _lines("J2M___.OPF")[:keep])
    err = _raises(parse_opf, path, line=keep)
    assert "file ends" in err.message


def test_truncated_mid_line(tmp_path):
    lines = _lines("J2M___.OPF")
    no = _line_of(lines, ".58000E+02")
    lines[no - 1] = lines[no - 1][:63]  # ends in the middle of the mass gradient
    _raises(parse_opf, _write(tmp_path / "J2M___.OPF", lines[:no]), line=no)


def test_corrupt_number(tmp_path):
    lines = _lines("J2M___.OPF")
    no = _line_of(lines, ".58000E+02")
    lines[no - 1] = lines[no - 1].replace(".58000E+02", ".5800XE+02")
    err = _raises(parse_opf, _write(tmp_path / "J2M___.OPF", lines), line=no)
    assert "mass" in err.field
    assert "expected a number, got '.5800XE+02'" in str(err)


@pytest.mark.parametrize("needle, blank, field", [
    (".13899E+06", ".73089E-02", "Ctc5"),
    ("CD 1 CR", ".25953E-01", "config CR CD0"),  # a blank column is named, not shifted
    ("DOWN", ".22800E-01", "gear DOWN CD0"),
    (".58000E+02", ".34820E+02", "mass.minimum"),
])
def test_missing_number(tmp_path, needle, blank, field):
    lines = _lines("J2M___.OPF")
    no = _line_of(lines, needle)
    lines[no - 1] = lines[no - 1].replace(blank, " " * len(blank))
    err = _raises(parse_opf, _write(tmp_path / "J2M___.OPF", lines), line=no)
    assert err.field == field
    assert "expected" in err.message and "numbers" in err.message


def test_missing_block(tmp_path):
    lines = _lines("J2M___.OPF")
    start = _line_of(lines, "CC====== Flight envelope")
    del lines[start - 1:start + 2]
    err = _raises(parse_opf, _write(tmp_path / "J2M___.OPF", lines), line=start)
    assert "Flight envelope" in err.message


def test_negative_wing_area(tmp_path):
    lines = _lines("J2M___.OPF")
    no = _line_of(lines, ".91090E+02")
    lines[no - 1] = lines[no - 1].replace(" .91090E+02", "-.91090E+02")
    err = _raises(parse_opf, _write(tmp_path / "J2M___.OPF", lines), line=no)
    assert err.field == "aero.S"


@pytest.mark.parametrize("old, new, field", [
    (".34820E+02", ".78000E+02", "mass.reference"),  # minimum > reference
    (".15200E+03", ".00000E+00", "config CR Vstall"),
    ("2 engines", "x engines", "Actype.n_engines"),
    ("Jet  ", "Rock ", "Actype.engine_type"),
])
def test_bad_values(tmp_path, old, new, field):
    lines = _lines("J2M___.OPF")
    no = _line_of(lines, old)
    lines[no - 1] = lines[no - 1].replace(old, new)
    err = _raises(parse_opf, _write(tmp_path / "J2M___.OPF", lines), line=no)
    assert err.field == field


@pytest.mark.parametrize("old, new, field", [
    ("AV  290 290 74", "AV  290 2X0 74", "AV V_cl2"),
    ("AV  290 290 74          250 280 74  74 290 290            0   0   0  J2M___",
     "AV  290 290 74          250 280", "AV M_cr"),
    ("HI  290 290 74", "HI  290 290 .74", "HI M_cl"),
    ("AV  290", "XX  290", "mass class"),
])
def test_corrupt_apf(tmp_path, old, new, field):
    lines = _lines("J2M___.APF")
    no = _line_of(lines, old)
    lines[no - 1] = lines[no - 1].replace(old, new)
    path = _write(tmp_path / "J2M___.APF", lines)
    err = _raises(parse_apf, path)
    assert err.field == field
    assert err.line == no


def test_truncated_apf(tmp_path):
    lines = _lines("J2M___.APF")
    no = _line_of(lines, "HI  290")
    _raises(parse_apf, _write(tmp_path / "J2M___.APF", lines[:no - 1]), line=no - 1)
    _raises(parse_apf, _write(tmp_path / "J2M___.APF", lines[:no]), line=no)  # no THE END


def test_corrupt_gpf_and_synonyms(tmp_path):
    lines = _lines("BADA.GPF")
    no = _line_of(lines, "ang_bank_max    civ     jet,turbo,piston hold")
    lines[no - 1] = lines[no - 1].replace(".35000E+02", ".3500?E+02")
    err = _raises(parse_gpf, _write(tmp_path / "BADA.GPF", lines), line=no)
    assert err.field == "ang_bank_max"
    lines = _lines("BADA.GPF")
    _raises(parse_gpf, _write(tmp_path / "BADA.GPF", lines[:40]), line=40)
    lines = _lines("SYNONYM.NEW")
    no = _line_of(lines, "A320")
    lines[no - 1] = lines[no - 1].replace("J2M___  Y", "J2M___  ?")
    _raises(parse_synonyms, _write(tmp_path / "SYNONYM.NEW", lines), line=no)


def test_directory_errors(tmp_path):
    with pytest.raises(VizSimError) as info:
        load_bada_dir(tmp_path / "missing")
    assert str(tmp_path / "missing") in str(info.value)
    (tmp_path / "BADA.GPF").write_text("")
    with pytest.raises(VizSimError) as info:
        load_bada_dir(tmp_path)
    assert str(tmp_path) in str(info.value) and "OPF" in str(info.value)
    shutil.copy(DUMMY / "J2M___.OPF", tmp_path / "J2M___.OPF")
    with pytest.raises(BadaFileError) as info:
        load_bada_dir(tmp_path)
    assert info.value.file == str(tmp_path / "J2M___.OPF") and "APF" in str(info.value)
    with pytest.raises(BadaFileError, match="APF"):
        load_model(tmp_path / "J2M___.OPF")


def test_directory_load_uses_masses_in_tonnes(bada):
    assert bada.models["J4H___"].mass_max_kg == pytest.approx(396.8 * TONNE)
