"""Reader for BADA 3 directories: OPF, APF, GPF and SYNONYM.NEW (BADA 3 user manual, ch. 5-6).

Every file is read strictly: a line that is truncated, a field that is missing or not a number, a
block that is absent or out of order, or a physically impossible value raises
:class:`~viz_sim.errors.BadaFileError` naming the file, the 1-based line and the BADA field.
Unit conversion to SI happens here, with the constants of :mod:`viz_sim.units`; GPF values are the
exception and keep the file's own units (see :class:`GlobalParameters`).

File layout (user manual chapter 6, file formats): each line starts with a two-letter code, ``CC`` (comment),
``CD`` (data) or ``FI`` (end of file), and data lines end with ``/``. Numbers are Fortran style,
e.g. ``.58000E+02``.
"""

from __future__ import annotations

import difflib
import os
import re
from dataclasses import dataclass, field
from pathlib import Path

import viz_sim
from viz_sim.errors import BadaFileError, UnknownAircraftError, VizSimError
from viz_sim.performance.model import CONFIGS, AeroConfig, AircraftModel, SpeedSchedule
from viz_sim.units import FT, KT, TONNE

_NUMBER = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?")
_ENGINE_TYPES = {"jet": "Jet", "turboprop": "Turboprop", "piston": "Piston"}
_WAKE = ("L", "M", "H", "J")
_MASS_CLASSES = ("LO", "AV", "HI")
# GPF vocabulary (user manual chapter 5); engine spellings differ between BADA 3 releases.
_GPF_FLIGHTS = {"civ", "mil"}
_GPF_ENGINES = {
    "jet": "jet", "turbo": "turbo", "turboprop": "turbo", "tbp": "turbo",
    "piston": "piston", "pst": "piston", "electric": "electric", "elc": "electric",
}
_GPF_PHASES = {"to", "ic", "cl", "cr", "des", "hold", "app", "lnd", "gnd"}


# --------------------------------------------------------------------------- line reader


class _Reader:
    """The lines of one BADA file, consumed in order; errors point at ``file:line``."""

    def __init__(self, path) -> None:
        self.path = str(path)
        try:
            text = Path(path).read_text(encoding="latin-1")
        except OSError as exc:
            raise BadaFileError(f"cannot read file: {exc.strerror or exc}", file=self.path) from exc
        self.lines = text.splitlines()
        self.pos = 0  # index of the next unread line

    @property
    def last(self) -> int:
        return max(len(self.lines), 1)

    def error(self, message: str, line: int | None, field: str | None) -> BadaFileError:
        return BadaFileError(message, file=self.path, line=line, field=field)

    def data(self, line_no: int, field: str) -> list[str]:
        """Whitespace tokens of CD line ``line_no`` (1-based), between ``CD`` and the final ``/``."""
        text = self.lines[line_no - 1].rstrip()
        if not text.endswith("/"):
            raise self.error("expected the data line to end with '/'; the line looks truncated",
                             line_no, field)
        return text[2:-1].split()

    def next_data(self, block: str, what: str, *, first: bool = False) -> tuple[int, list[str]]:
        """Return ``(line, tokens)`` of the next CD line, skipping comments.

        ``first`` marks the first data line of ``block``: the ``CC====== block`` header must then
        precede it; otherwise no new block header may come before it.
        """
        header = None
        while self.pos < len(self.lines):
            self.pos += 1
            no, text = self.pos, self.lines[self.pos - 1]
            if text.startswith("CC"):
                if text.startswith("CC======"):
                    header = text[2:].rstrip("/ ").strip("= ") or header
                    if header and not first:
                        raise self.error(f"the '{block}' block ends before {what}; found the "
                                         f"'{header}' block", no, what)
                    if header and not header.lower().startswith(block.lower()):
                        raise self.error(f"expected the '{block}' block, found the '{header}' "
                                         "block", no, what)
                continue
            if text.startswith("CD"):
                if first and header is None:
                    raise self.error(f"expected the '{block}' block header before this data line",
                                     no, what)
                return no, self.data(no, what)
            if text.startswith("FI"):
                raise self.error(f"expected {what} (in the '{block}' block), found the closing "
                                 "'FI' line", no, what)
            if text.strip():
                raise self.error(f"expected a line starting with CC, CD or FI, got {text[:20]!r}",
                                 no, what)
        if first and header is None:
            raise self.error(f"file ends before the '{block}' block", self.last, what)
        raise self.error(f"file ends inside the '{block}' block, before its '{what}' data",
                         self.last, what)

    def expect_end(self, marker: str = "FI") -> None:
        """Require the closing ``FI`` line (or the ``THE END`` comment of an APF) to be present."""
        for i in range(self.pos, len(self.lines)):
            text = self.lines[i]
            if text.startswith("FI") if marker == "FI" else marker in text:
                return
            if text.startswith("CD"):
                raise self.error(f"unexpected data line; expected the closing '{marker}' line",
                                 i + 1, marker)
        raise self.error(f"file ends before the closing '{marker}' line (truncated?)",
                         self.last, marker)

    def number(self, token: str, line: int, field: str) -> float:
        if not _NUMBER.fullmatch(token):
            raise self.error(f"expected a number, got {token!r}", line, field)
        return float(token)

    def numbers(self, tokens: list[str], line: int, names: list[str], unused: int = 0,
                row: str = "", slot0: int | None = 0) -> list[float]:
        """Parse exactly the numbers ``names`` plus ``unused`` trailing (unused) columns.

        The files are fixed format with every column written, so a blank field shows up as a
        short row; requiring the unused columns keeps it from shifting the others. OPF values are
        right-aligned on a 13-character grid (field ``k`` ends at column 17 + 13 k); ``slot0`` is
        the grid slot of the first field, used to name the blank one (``None``: no grid).
        """
        full = names + [f"{row or names[-1]} unused {i}" for i in range(1, unused + 1)]
        if len(tokens) != len(full):
            named = ", ".join(n.removeprefix(f"{row} ") for n in full) or "none"
            if len(tokens) > len(full):
                missing = row or full[-1]
            else:
                missing = full[len(tokens)]
                body = self.lines[line - 1].rstrip()[:-1]
                ends = [m.end() for m in re.finditer(r"\S+", body)][len(body.split()) - len(tokens):]
                slots = [(end - 17) / 13 - (slot0 or 0) for end in ends]
                if slot0 is not None and all(x.is_integer() and 0 <= x < len(full)
                                             for x in slots):
                    missing = next(n for k, n in enumerate(full) if k not in slots)
            raise self.error(f"expected {len(full)} numbers ({named}), found {len(tokens)}", line,
                             missing)
        values = [self.number(t, line, n) for t, n in zip(tokens, full, strict=False)]
        return values[: len(names)]

    def check(self, ok: bool, message: str, line: int, field: str) -> None:
        if not ok:
            raise self.error(message, line, field)


def _header(lines: list[str]) -> tuple[str, ...]:
    """The OPF's leading comment lines (before the first ``CC======`` block), stripped."""
    out = []
    for text in lines:
        if not text.startswith("CC") or text.startswith("CC======"):
            break
        body = text.rstrip().rstrip("/")
        body = body.strip("C ") if body.startswith("CCC") else body[2:].strip()
        if body:
            out.append(body)
    return tuple(out)


# --------------------------------------------------------------------------- OPF


def parse_opf(path) -> dict:
    """Parse an Operations Performance File (user manual chapter 6, OPF format) into SI fields.

    Returns the keyword arguments of :class:`~viz_sim.performance.model.AircraftModel`, without
    ``schedules`` (those come from the APF, see :func:`load_model`).
    """
    r = _Reader(path)
    stem = Path(path).stem.upper()

    # Actype: model, number of engines, 'engines', engine type, wake category.
    line, t = r.next_data("Actype", "Actype", first=True)
    r.check(len(t) >= 5, "expected 'MODEL N engines TYPE WAKE'", line, "Actype")
    r.check(t[1].isdigit() and int(t[1]) >= 1,
            f"expected a positive whole number of engines, got {t[1]!r}", line, "Actype.n_engines")
    r.check(t[2].lower().startswith("engine"), f"expected 'engines', got {t[2]!r}", line, "Actype")
    r.check(t[3].lower() in _ENGINE_TYPES,
            f"expected engine type Jet, Turboprop or Piston, got {t[3]!r}", line,
            "Actype.engine_type")
    r.check(t[4] in _WAKE, f"expected wake category L, M, H or J, got {t[4]!r}", line,
            "Actype.wake")
    n_engines, engine_type, wake = int(t[1]), _ENGINE_TYPES[t[3].lower()], t[4]

    # Mass (section 3.4), t and ft/kg.
    line, t = r.next_data("Mass", "mass", first=True)
    names = ["mass.reference", "mass.minimum", "mass.maximum", "mass.max_payload", "mass.grad"]
    m_ref, m_min, m_max, m_pyld, m_grad = r.numbers(t, line, names)
    for value, name in zip((m_ref, m_min, m_max), names, strict=False):
        r.check(value > 0, f"expected a positive mass, got {value} t", line, name)
    r.check(m_pyld >= 0, f"expected a non-negative payload, got {m_pyld} t", line, names[3])
    r.check(m_min <= m_ref <= m_max, f"expected minimum <= reference <= maximum, got "
            f"{m_min} / {m_ref} / {m_max} t", line, "mass.reference")

    # Flight envelope (section 3.5): kt CAS, Mach, ft, ft, ft/K.
    line, t = r.next_data("Flight envelope", "envelope", first=True)
    names = ["envelope.VMO", "envelope.MMO", "envelope.max_alt", "envelope.Hmax",
             "envelope.temp_grad"]
    vmo, mmo, hmo, hmax, temp_grad = r.numbers(t, line, names)
    for value, name in zip((vmo, mmo, hmo), names, strict=False):
        r.check(value > 0, f"expected a positive value, got {value}", line, name)
    r.check(hmax >= 0, f"expected a non-negative value, got {hmax}", line, names[3])

    # Aerodynamics (section 3.6): ndrst, S, Clbo, k, CM16, then the configuration rows.
    line, t = r.next_data("Aerodynamics", "aero", first=True)
    r.check(bool(t) and t[0].isdigit(), "expected the number of configurations (ndrst)", line,
            "aero.ndrst")
    r.check(int(t[0]) == len(CONFIGS),
            f"expected {len(CONFIGS)} configurations ({' '.join(CONFIGS)}), got {t[0]}", line,
            "aero.ndrst")
    s, clbo, k_buffet, cm16 = r.numbers(t[1:], line, ["aero.S", "aero.Clbo", "aero.k",
                                                      "aero.CM16"])
    r.check(s > 0, f"expected a positive wing area, got {s} m2", line, "aero.S")

    configs = {}
    for i, phase in enumerate(CONFIGS, 1):
        row = f"config {phase}"
        line, t = r.next_data("Aerodynamics", row)
        r.check(len(t) >= 3 and t[0] == str(i) and t[1].upper() == phase,
                f"expected configuration row '{i} {phase} NAME Vstall CD0 CD2'", line, row)
        vstall, cd0, cd2 = r.numbers(t[3:], line, [f"{row} Vstall", f"{row} CD0", f"{row} CD2"],
                                     unused=1, row=row, slot0=1)
        r.check(vstall > 0, f"expected a positive stall speed, got {vstall} kt", line,
                f"{row} Vstall")
        r.check(cd0 >= 0 and cd2 >= 0, "expected non-negative drag coefficients", line, row)
        configs[phase] = AeroConfig(phase, t[2], vstall * KT, cd0, cd2)

    cd0_gear = None
    for device, labels in (("spoiler", ("RET", "EXT")), ("gear", ("UP", "DOWN")),
                           ("brakes", ("OFF", "ON"))):
        for i, label in enumerate(labels, 1):
            row = f"{device} {label}"
            line, t = r.next_data("Aerodynamics", row)
            r.check(len(t) >= 2 and t[0] == str(i) and t[1].upper() == label,
                    f"expected the '{i} {label}' row", line, row)
            # the extended / down / on rows carry CD0 (gear only), CD2 and an unused column
            used = {"gear DOWN": ["CD0", "CD2"]}.get(row, ["CD2"] if i == 2 else [])
            values = r.numbers(t[2:], line, [f"{row} {n}" for n in used], unused=i - 1, row=row,
                               slot0=4 - len(used))
            if row == "gear DOWN":
                cd0_gear = values[0]

    # Engine thrust (section 3.7).
    line, t = r.next_data("Engine Thrust", "Ctc1", first=True)
    ctc1, ctc2, ctc3, ctc4, ctc5 = r.numbers(t, line, ["Ctc1", "Ctc2", "Ctc3", "Ctc4", "Ctc5"])
    line, t = r.next_data("Engine Thrust", "Ctdes_low")
    ct_low, ct_high, hp_des, ct_app, ct_ld = r.numbers(
        t, line, ["Ctdes_low", "Ctdes_high", "Hp_des", "Ctdes_app", "Ctdes_ld"])
    line, t = r.next_data("Engine Thrust", "Vdes_ref")
    vdes_ref, mdes_ref = r.numbers(t, line, ["Vdes_ref", "Mdes_ref"], unused=3,
                                    row="descent speeds")

    # Fuel consumption (section 3.9), kept in file units.
    line, t = r.next_data("Fuel Consumption", "Cf1", first=True)
    cf1, cf2 = r.numbers(t, line, ["Cf1", "Cf2"])
    line, t = r.next_data("Fuel Consumption", "Cf3")
    cf3, cf4 = r.numbers(t, line, ["Cf3", "Cf4"])
    line, t = r.next_data("Fuel Consumption", "Cfcr")
    (cfcr,) = r.numbers(t, line, ["Cfcr"], unused=4, row="cruise fuel")

    # Ground (section 3.10), m.
    line, t = r.next_data("Ground", "TOL", first=True)
    tol, ldl, span, length = r.numbers(t, line, ["TOL", "LDL", "span", "length"], unused=1,
                                       row="ground")
    r.expect_end("FI")

    return {
        "code": stem, "file": str(path), "n_engines": n_engines, "engine_type": engine_type,
        "wake": wake, "header": _header(r.lines),
        "mass_ref_kg": m_ref * TONNE, "mass_min_kg": m_min * TONNE, "mass_max_kg": m_max * TONNE,
        "max_payload_kg": m_pyld * TONNE, "mass_grad_m": m_grad * FT,
        "vmo_ms": vmo * KT, "mmo": mmo, "hmo_m": hmo * FT, "hmax_m": hmax * FT,
        "temp_grad_m_per_k": temp_grad * FT,
        "wing_area_m2": s, "clbo": clbo, "k_buffet": k_buffet, "cm16": cm16,
        "configs": configs, "cd0_gear": cd0_gear,
        "ctc1": ctc1, "ctc2_m": ctc2 * FT,
        "ctc3": ctc3 / FT**2 if engine_type == "Jet" else ctc3,  # jet: 1/ft^2 -> 1/m^2
        "ctc4_k": ctc4, "ctc5_per_k": ctc5,
        "ctdes_low": ct_low, "ctdes_high": ct_high, "hp_des_m": hp_des * FT,
        "ctdes_app": ct_app, "ctdes_ld": ct_ld, "vdes_ref_ms": vdes_ref * KT, "mdes_ref": mdes_ref,
        "cf1": cf1, "cf2_kt": cf2, "cf3_kg_min": cf3, "cf4_ft": cf4, "cfcr": cfcr,
        "tol_m": tol, "ldl_m": ldl, "span_m": span, "length_m": length,
    }


# --------------------------------------------------------------------------- APF


def parse_apf(path) -> dict[str, SpeedSchedule]:
    """Parse an Airline Procedures File (user manual chapter 6, APF format): LO, AV, HI lines.

    After the mass-class token each line holds V_cl1 V_cl2 M_cl V_cr1 V_cr2 M_cr M_des V_des2
    V_des1 (CAS in kt, Mach in hundredths: ``74`` is M 0.74), three unused approach columns and
    the model name. The first CD line (company header, ``*** ** Default Company``) carries no
    mass class and is skipped.
    """
    r = _Reader(path)
    schedules: dict[str, SpeedSchedule] = {}
    seen_header = False
    for no, text in enumerate(r.lines, 1):
        if not text.startswith("CD"):
            continue
        t = r.data(no, "APF")
        mc = next((tok for tok in t if tok in _MASS_CLASSES), None)
        if mc is None:
            r.check(not seen_header and not schedules,
                    "expected a speed schedule line with mass class LO, AV or HI", no,
                    "mass class")
            seen_header = True
            continue
        r.check(mc not in schedules, f"mass class {mc} appears twice", no, mc)
        names = [f"{mc} {n}" for n in ("V_cl1", "V_cl2", "M_cl", "V_cr1", "V_cr2", "M_cr",
                                       "M_des", "V_des2", "V_des1")]
        rest = t[t.index(mc) + 1:]
        if rest and not _NUMBER.fullmatch(rest[-1]):
            rest = rest[:-1]  # the trailing OPF model name
        values = r.numbers(rest, no, names, unused=3, row=f"{mc} approach",
                           slot0=None)
        for value, name in zip(values, names, strict=False):
            if " M_" in name:
                r.check(1 <= value < 100, f"expected a Mach number in hundredths (74 = M 0.74), "
                        f"got {value:g}", no, name)
            else:
                r.check(value > 0, f"expected a positive CAS in kt, got {value:g}", no, name)
        v_cl1, v_cl2, m_cl, v_cr1, v_cr2, m_cr, m_des, v_des2, v_des1 = values
        schedules[mc] = SpeedSchedule(mc, v_cl1 * KT, v_cl2 * KT, m_cl / 100, v_cr1 * KT,
                                      v_cr2 * KT, m_cr / 100, m_des / 100, v_des2 * KT,
                                      v_des1 * KT)
    for mc in _MASS_CLASSES:
        r.check(mc in schedules, f"file ends without the '{mc}' speed schedule line", r.last, mc)
    r.pos = max(i for i, text in enumerate(r.lines, 1) if text.startswith("CD"))
    r.expect_end("THE END")
    return schedules


def load_model(opf_path, apf_path=None) -> AircraftModel:
    """Load one aircraft model from its OPF and APF (default: the APF with the same stem)."""
    opf_path = Path(opf_path)
    if apf_path is None:
        want = opf_path.stem.upper() + ".APF"
        parent = opf_path.parent
        matches = [p for p in parent.iterdir() if p.name.upper() == want] if parent.is_dir() else []
        if not matches:
            raise BadaFileError(f"no APF file {want} next to this OPF", file=str(opf_path),
                                field="APF")
        apf_path = matches[0]
    return AircraftModel(**parse_opf(opf_path), schedules=parse_apf(apf_path))


# --------------------------------------------------------------------------- GPF


@dataclass(frozen=True)
class GpfRow:
    """One GPF data line: parameter name, the classes it applies to, and its value."""

    name: str
    flights: tuple[str, ...]
    engines: tuple[str, ...]
    phases: tuple[str, ...]
    value: float
    line: int


@dataclass(frozen=True)
class GlobalParameters:
    """The Global Parameters File (user manual chapter 5, global aircraft parameters).

    Values keep the file's own units, as documented in the GPF comment lines (e.g.
    ``acc_long_max`` in ft/s^2, bank angles in deg, speed increments in kt CAS); callers convert
    with :mod:`viz_sim.units`.
    """

    rows: tuple[GpfRow, ...]
    file: str

    def get(self, name: str, engine: str = "jet", phase: str = "cr", flight: str = "civ") -> float:
        """The value of ``name`` for this engine type (jet/turboprop/piston), phase and flight."""
        eng = _GPF_ENGINES.get(engine.lower(), engine.lower())
        rows = [r for r in self.rows if r.name == name]
        if not rows:
            raise VizSimError("no such global parameter in the GPF", file=self.file, field=name)
        for row in rows:
            if (flight.lower() in row.flights and phase.lower() in row.phases
                    and eng in {_GPF_ENGINES[e] for e in row.engines}):
                return row.value
        raise VizSimError(f"no GPF row for engine={engine}, phase={phase}, flight={flight}",
                          file=self.file, field=name)


def parse_gpf(path) -> GlobalParameters:
    """Parse BADA.GPF: ``CD name flights engines phases value`` lines, lists comma-separated."""
    r = _Reader(path)
    rows = []
    for no, text in enumerate(r.lines, 1):
        if text.startswith("FI"):
            break
        if not text.startswith("CD"):
            continue
        t = r.data(no, "GPF")
        name = t[0] if t else "GPF"
        r.check(len(t) == 5, f"expected 'name flights engines phases value', found {len(t)} "
                "fields", no, name)
        value = r.number(t[4], no, name)
        classes = []
        for tok, vocab, what in ((t[1], _GPF_FLIGHTS, "flight"), (t[2], _GPF_ENGINES, "engine"),
                                 (t[3], _GPF_PHASES, "phase")):
            items = tuple(tok.lower().split(","))
            bad = [i for i in items if i not in vocab]
            r.check(not bad, f"unknown {what} class {bad[0] if bad else ''!r}; expected one of "
                    f"{', '.join(sorted(vocab))}", no, name)
            classes.append(items)
        rows.append(GpfRow(name, *classes, value=value, line=no))
    r.pos = rows[-1].line if rows else 0
    r.expect_end("FI")
    r.check(bool(rows), "expected at least one parameter line", r.last, "GPF")
    return GlobalParameters(tuple(rows), str(path))


# --------------------------------------------------------------------------- synonyms


def parse_synonyms(path) -> dict[str, str]:
    """Parse SYNONYM.NEW (user manual chapter 6, synonym file): ICAO code -> model file stem.

    Lines read ``CD * CODE MANUFACTURER NAME FILE Y`` (``-`` instead of ``*`` for non-ICAO codes);
    manufacturer and name may contain spaces, so the stem is the last but one token.
    """
    r = _Reader(path)
    out: dict[str, str] = {}
    for no, text in enumerate(r.lines, 1):
        if text.startswith("FI"):
            break
        if not text.startswith("CD"):
            continue
        t = r.data(no, "synonym")
        r.check(len(t) >= 4 and t[0] in ("*", "-") and t[-1] in ("Y", "N"),
                "expected '* CODE MANUFACTURER MODEL FILE Y|N'", no, "synonym")
        code, stem = t[1].upper(), t[-2].upper()
        r.check(out.get(code, stem) == stem, f"code {code} maps to both {out.get(code)} and "
                f"{stem}", no, code)
        out[code] = stem
        r.pos = no
    r.expect_end("FI")
    return out


# --------------------------------------------------------------------------- directories


def _packaged_bada_dir() -> Path:
    """The project's own BADA 3 data (open fleet): wheel ``viz_sim/_bada`` or the repo's bada/."""
    wheel = Path(viz_sim.__file__).parent / "_bada"
    return wheel if wheel.is_dir() else Path(__file__).resolve().parents[2] / "bada"


def default_bada_dir() -> Path:
    """``$VIZ_SIM_BADA_DIR`` if set, else the packaged data directory."""
    env = os.environ.get("VIZ_SIM_BADA_DIR")
    return Path(env).expanduser() if env else _packaged_bada_dir()


def _files(path: Path) -> dict[str, Path]:
    """Files of a directory keyed by upper-cased name (BADA names are case-insensitive)."""
    out: dict[str, Path] = {}
    for p in sorted(path.iterdir()):
        if p.is_file():
            if p.name.upper() in out:
                raise VizSimError(f"both {out[p.name.upper()].name} and {p.name} present "
                                  "(names are case-insensitive)", file=str(path))
            out[p.name.upper()] = p
    return out


def _closest(key: str, known: set[str], n: int = 5) -> list[str]:
    """Up to ``n`` known codes most similar to ``key`` (difflib ratio, then common prefix)."""
    scored = []
    for code in known:
        ratio = difflib.SequenceMatcher(None, key, code).ratio()
        if ratio >= 0.5:
            scored.append((-ratio, -len(os.path.commonprefix([key, code])), code))
    return [code for *_, code in sorted(scored)[:n]]


@dataclass
class BadaDirectory:
    """A loaded BADA 3 directory: models keyed by OPF file stem, synonyms, global parameters."""

    path: Path
    source: str  # "open fleet" (the packaged data) or "user BADA"
    models: dict[str, AircraftModel]
    synonyms: dict[str, str]
    gpf: GlobalParameters
    _short: dict[str, str] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        self._short = {stem.rstrip("_"): stem for stem in self.models}

    def resolve(self, code: str) -> AircraftModel:
        """Model for an ICAO code (via synonyms) or a file stem, with or without trailing '_'."""
        key = code.strip().upper()
        if key in self.models:
            return self.models[key]
        stem = self.synonyms.get(key) or self._short.get(key.rstrip("_"))
        if stem in self.models:
            return self.models[stem]
        if stem:
            raise UnknownAircraftError(f"aircraft type {code!r} maps to model {stem}, which is not "
                                       f"in {self.path}", field="type")
        close = _closest(key, {*self.synonyms, *self._short})
        hint = f"closest known: {', '.join(close)}" if close else "no similar code known"
        raise UnknownAircraftError(f"unknown aircraft type {code!r}; {hint}", field="type")

    def codes(self) -> list[tuple[str, str, str]]:
        """``(code, model stem, source)`` for every model and every synonym of a present model."""
        rows = [(stem, stem, self.source) for stem in self.models]
        rows += [(code, stem, f"synonym of {stem}") for code, stem in self.synonyms.items()
                 if stem in self.models and code not in self.models]
        return sorted(rows)


def load_bada_dir(path=None) -> BadaDirectory:
    """Load every OPF/APF pair of a BADA 3 directory (default: :func:`default_bada_dir`).

    The GPF is the directory's BADA.GPF, or else the packaged one; SYNONYM.NEW is optional.
    """
    path = Path(path).expanduser() if path is not None else default_bada_dir()
    if not path.is_dir():
        raise VizSimError("no such BADA directory", file=str(path))
    files = _files(path)
    opfs = [p for name, p in files.items() if name.endswith(".OPF")]
    if not opfs:
        raise VizSimError("no BADA 3 OPF files (*.OPF) in this directory", file=str(path))
    models = {}
    for opf in opfs:
        stem = opf.stem.upper()
        apf = files.get(stem + ".APF")
        if apf is None:
            raise BadaFileError(f"no APF file {stem}.APF for this OPF", file=str(opf), field="APF")
        models[stem] = load_model(opf, apf)
    gpf = files.get("BADA.GPF")
    packaged = _packaged_bada_dir()
    if gpf is None and packaged.is_dir():
        gpf = _files(packaged).get("BADA.GPF")
    if gpf is None:
        raise VizSimError(f"no BADA.GPF here nor in the packaged data directory {packaged}",
                          file=str(path))
    syn = files.get("SYNONYM.NEW")
    source = "open fleet" if path.resolve() == packaged.resolve() else "user BADA"
    return BadaDirectory(path, source, models, parse_synonyms(syn) if syn else {}, parse_gpf(gpf))
