"""BlueSky scenario files (``.scn``) read as BlueSky 1.x reads them, into timed command lines.

The format (BlueSky's ``stack/simstack.py`` ``readscn``/``pcall``/``merge`` and ``tools/misc.py``
``cmdsplit``, which this module follows rather than copies):

* one command per line, ``H:MM:SS.hh>COMMAND args``; lines under 10 characters, lines starting with
  ``#`` and the text after a ``#`` are comments; a line ending in ``\\`` continues on the next one;
* a line without a readable time prefix is skipped by BlueSky: here it is counted and reported;
* a file's lines are sorted by time (stable: the order of the file at equal times);
* ``;`` separates several commands on one line (all at the line's time);
* arguments are separated by spaces or commas (two commas: an empty argument), and a command may
  be written ``CMD acid args`` or ``acid CMD args`` (the callsign first, when it names an aircraft
  created before);
* ``PCALL FILE [REL|ABS] [args]`` (alias ``CALL``) merges another file's lines into the queue when
  the PCALL is executed: ``%0``, ``%1``, ... in it replaced by the arguments, its times relative to
  the PCALL's (the default, ``REL``) or absolute (``ABS``); its lines due at once run in place, the
  later ones are inserted before the queued lines of the same time. The file is looked for beside
  the calling file, then in each folder above it (BlueSky looks in its scenario folder, and the
  corpus writes paths from there: ``PCALL Sectors/NL/fir.scn``).

BlueSky 1.x's own ``pcall`` reads the flag inverted (``isrelative = arg == 'ABS'``); this reader
follows its documentation (``REL`` relative, ``ABS`` absolute), the two agree when no flag is given.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

from viz_sim.errors import VizSimError

#: PCALL nesting deeper than this is taken as a PCALL loop
MAX_DEPTH = 8


@dataclass(frozen=True)
class ScnLine:
    """One command as BlueSky's stack would execute it: ``t_s`` the scenario time, ``text`` the
    command (one of a line's ``;`` parts, PCALL arguments substituted), where it was written
    (``file``, ``line``) and that line as written (``source``, for the converted scenario's
    comments)."""

    t_s: float
    text: str
    file: str
    line: int
    source: str


@dataclass
class ScnRead:
    """The expanded command lines of a scenario file, and the lines BlueSky would skip (no time
    prefix: ``(file, line, text)``)."""

    lines: list[ScnLine]
    skipped: list[tuple[str, int, str]]
    files: list[str]


def split_args(text: str) -> list[str]:
    """A command's words as BlueSky's ``cmdsplit`` makes them: spaces and commas separate, two
    commas in a row mark an empty argument (``''``)."""
    text = text.strip()
    while ",," in text:
        text = text.replace(",,", ",@,")
    return ["" if w == "@" else w for w in text.replace(",", " ").split()]


def _file_lines(path: Path, shown: str) -> tuple[list[tuple[float, int, str, str]], list[tuple[str, int, str]]]:
    """``[(t_s, line number, command text, the line as written)]`` of one file, sorted by time
    (stable), and its skipped lines."""
    try:
        raw = path.read_bytes().decode("utf-8", errors="replace")
    except OSError as exc:
        raise VizSimError(f"cannot read the scenario file ({exc.strerror or exc})", file=shown) from None
    out, skipped = [], []
    prev, first = "", 0
    for no, line in enumerate(raw.splitlines(), start=1):
        line = line.strip()
        if len(line) < 10 or line[0] == "#":  # (BlueSky: shorter lines and comments are skipped)
            continue
        if not prev:
            first = no
        line = prev + line
        if line.endswith("\\"):
            prev = line[:-1].strip() + " "
            continue
        prev = ""
        body = line.split("#")[0].strip()
        stamp, sep, cmd = body.partition(">")
        t = _stamp(stamp) if sep else None
        if t is None:
            skipped.append((shown, first, line))
            continue
        out.append((t, first, cmd.strip(), body))
    out.sort(key=lambda r: r[0])
    return out, skipped


def _stamp(text: str) -> float | None:
    """``H:MM:SS.hh`` in seconds, read as BlueSky reads it (hours and minutes as integers, seconds as
    a number, any further fields ignored: ``0:00:00:00`` is 0 s); None if it cannot be read."""
    parts = text.strip().split(":")
    try:
        t = int(parts[0]) * 3600.0 + int(parts[1]) * 60.0 + float(parts[2])
    except (ValueError, IndexError):
        return None
    return t if math.isfinite(t) and t >= 0.0 else None


def _find(name: str, here: Path) -> Path | None:
    """The PCALL'd file: beside the caller, else in a folder above it (``.scn`` added if missing;
    names matched without regard to case where the exact one is missing: the corpus was written on
    systems whose file names ignore case, ``PCALL Sectors/NL/ALL`` for ``all.scn``)."""
    cands = [name] if name.lower().endswith(".scn") else [name, name + ".scn"]
    for folder in [here, *here.parents]:
        for c in cands:
            p = folder / c
            if p.is_file():
                return p
        for c in cands:
            p = _caseless(folder, Path(c).parts)
            if p is not None:
                return p
    return None


def _caseless(folder: Path, parts: tuple[str, ...]) -> Path | None:
    """``folder / parts`` matching each part without regard to case, or None."""
    for part in parts:
        try:
            folder = next(p for p in folder.iterdir() if p.name.lower() == part.lower())
        except (StopIteration, OSError):
            return None
    return folder if folder.is_file() else None


def read_scn(path) -> ScnRead:
    """Every command of a ``.scn`` file, PCALLs expanded, in the order BlueSky executes them."""
    path = Path(path)
    shown = str(path)
    if not path.is_file():
        raise VizSimError("expected an existing .scn file", file=shown)
    rows, skipped = _file_lines(path, shown)
    queue = [(t, ScnLine(t, txt, shown, no, raw), path, 0) for t, no, txt, raw in rows]
    out: list[ScnLine] = []
    files = [shown]
    k = 0
    while k < len(queue):
        t, item, where, depth = queue[k]
        k += 1
        _run(item, t, where, depth, queue, k, out, skipped, files)
    return ScnRead(out, skipped, files)


def _run(item: ScnLine, t: float, where: Path, depth: int, queue: list, k: int, out: list, skipped: list,
         files: list) -> None:
    """Execute one queued line at time ``t``: its ``;`` parts in turn, a PCALL merged into
    ``queue[k:]`` (the lines not yet run)."""
    for part in item.text.split(";"):
        words = split_args(part)
        if not words:
            continue
        if words[0].upper() not in ("PCALL", "CALL"):
            out.append(ScnLine(t, part.strip(), item.file, item.line, item.source))
            continue
        if len(words) < 2:
            raise VizSimError("PCALL: expected a file name", file=item.file, line=item.line, field="PCALL")
        if depth >= MAX_DEPTH:
            raise VizSimError(f"PCALL nested deeper than {MAX_DEPTH} files (a file that calls itself?)",
                              file=item.file, line=item.line, field="PCALL")
        args = words[2:]
        relative = True
        if args and args[0].upper() in ("REL", "ABS"):
            relative = args[0].upper() == "REL"
            args = args[1:]
        target = _find(words[1], where.parent)
        if target is None:
            raise VizSimError(f"PCALL: no file {words[1]!r} beside {where.name} or in a folder above it",
                              file=item.file, line=item.line, field="PCALL")
        shown = str(target)
        files.append(shown)
        rows, skip = _file_lines(target, shown)
        skipped.extend(skip)
        offset = t if relative else 0.0
        now, ins_idx, ins_t = [], 0, t
        for ct, no, txt, raw in rows:
            ct += offset
            for i, a in enumerate(args):  # (as BlueSky: %0, %1, ... replaced in turn)
                txt = txt.replace(f"%{i}", a)
            new = ScnLine(ct, txt, shown, no, raw)
            entry = (ct, new, target, depth + 1)
            rest = len(queue) - k
            if ct <= t:
                now.append(entry)
            elif rest == 0 or ct >= queue[-1][0]:
                queue.append(entry)
            else:
                if ct > ins_t:  # (BlueSky: before the first queued line at or after this time)
                    ins_idx, ins_t = next(((j, queue[k + j][0]) for j in range(rest) if queue[k + j][0] >= ct),
                                          (rest, queue[-1][0]))
                queue.insert(k + ins_idx, entry)
                ins_idx += 1
        for _ct, new, tgt, d in now:  # (due already: run at once, in place)
            _run(new, t, tgt, d, queue, k, out, skipped, files)
