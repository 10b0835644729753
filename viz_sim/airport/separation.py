"""Wake turbulence separation minima on final approach: leader x follower matrices read from CSV.

A matrix file (the shipped ``data/recat_eu.csv`` and ``data/icao.csv``, or a user's ``FILE.csv``):
``#`` comment lines (cite the source there), then the header ``leader,CAT1,CAT2,...`` naming the
follower categories, then one row per leader category (each category once, any order), each cell
the wake minimum in NM, or empty (or ``MRS``) where there is none. The minimum applied between two
arrivals is the larger of the wake minimum and the minimum radar separation (MRS, 3 NM, or 2.5 NM
within 10 NM of the threshold where the runway allows it: ICAO Doc 4444 8.7.3.2, ``rules.yaml``).

Categories are indices into :attr:`WakeTable.categories`; :func:`wake_minimum_nm` and
:func:`separation_minimum_m` index the matrix with whole arrays of leaders and followers.
"""

from __future__ import annotations

import csv
import functools
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from viz_sim import units
from viz_sim.airport.rules import DATA_DIR, rules
from viz_sim.errors import VizSimError

#: the shipped tables, by name
SHIPPED = {"recat_eu": DATA_DIR / "recat_eu.csv", "icao": DATA_DIR / "icao.csv"}
NO_MINIMUM = ("", "MRS", "-")


@dataclass(frozen=True)
class WakeTable:
    """A wake separation matrix: ``minimum_nm[leader, follower]`` (NM, 0 where no wake minimum)."""

    name: str  # "recat_eu", "icao", or the file's path
    categories: tuple[str, ...]  # in the order of the rows and columns of minimum_nm
    minimum_nm: np.ndarray  # (n, n) float, read-only
    file: str
    scheme: str | None = None  # "recat_eu" or "icao" for the shipped tables, None for a user's file

    def index(self, cats) -> np.ndarray:
        """Category names -> indices into this table (a one-line VizSimError for an unknown one)."""
        pos = {c: i for i, c in enumerate(self.categories)}
        out = []
        for c in np.atleast_1d(cats):
            key = str(c).strip().upper()
            if key not in pos:
                raise VizSimError(f"category {key!r} is not in {self.name} ({', '.join(self.categories)})",
                                  file=self.file, field="category")
            out.append(pos[key])
        return np.array(out, dtype=np.intp).reshape(np.shape(cats))


def read_wake_table(path, name: str | None = None, scheme: str | None = None) -> WakeTable:
    """Read a matrix file (format in this module's docstring); errors name file, line and field."""
    path = Path(path)
    where = str(path)

    def err(msg, line=None, field=None):
        return VizSimError(msg, file=where, line=line, field=field)

    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise err(f"cannot read the separation matrix: {exc.strerror}") from exc
    except UnicodeDecodeError:
        raise err("not a text (UTF-8) file") from None
    header, rows = None, {}
    last = 0
    for no, line in enumerate(text.splitlines(), start=1):
        last = no
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        cells = [c.strip() for c in next(csv.reader([line]))]
        if header is None:
            cats = [c.upper() for c in cells[1:]]
            if cells[0].lower() != "leader" or not cats:
                raise err("expected the header leader,CAT1,CAT2,... (follower categories)", no, "header")
            for c in cats:
                if not c or cats.count(c) > 1:
                    raise err(f"follower category {c!r} empty or named twice", no, "header")
            header = cats
            continue
        leader = cells[0].upper()
        if leader not in header:
            raise err(f"leader category {cells[0]!r} is not a column of the header ({', '.join(header)})", no,
                      "leader")
        if leader in rows:
            raise err(f"leader category {leader} has two rows (also line {rows[leader][0]})", no, "leader")
        if len(cells) != len(header) + 1:
            raise err(f"expected {len(header) + 1} cells (leader and {len(header)} followers), got {len(cells)}",
                      no, leader)
        values = []
        for follower, cell in zip(header, cells[1:], strict=True):
            if cell.upper() in NO_MINIMUM:
                values.append(0.0)
                continue
            try:
                v = float(cell)
            except ValueError:
                raise err(f"expected a distance in NM (or empty / MRS), got {cell!r}", no,
                          f"{leader}-{follower}") from None
            if not math.isfinite(v) or v < 0 or v > 50:
                raise err(f"expected a distance of 0 to 50 NM, got {cell}", no, f"{leader}-{follower}")
            values.append(v)
        rows[leader] = (no, values)
    if header is None:
        raise err("no header line leader,CAT1,CAT2,...", last or None, "header")
    missing = [c for c in header if c not in rows]
    if missing:
        raise err(f"no row for leader categor{'y' if len(missing) == 1 else 'ies'} {', '.join(missing)}", last,
                  "leader")
    nm = np.array([rows[c][1] for c in header], dtype=float)
    nm.setflags(write=False)
    return WakeTable(name or where, tuple(header), nm, where, scheme)


@functools.cache
def _shipped(name: str) -> WakeTable:
    table = read_wake_table(SHIPPED[name], name=name, scheme=name)
    expected = rules().icao.categories if name == "icao" else rules().recat_eu.categories
    if table.categories != expected:
        raise VizSimError(f"expected the categories {', '.join(expected)} in this order", file=table.file,
                          field="header")
    return table


def wake_table(name_or_path="recat_eu") -> WakeTable:
    """``"recat_eu"``, ``"icao"`` (the shipped tables, read once) or the path of a matrix file."""
    key = str(name_or_path)
    if key in SHIPPED:
        return _shipped(key)
    if not Path(key).suffix and not Path(key).exists():
        raise VizSimError(f"expected {', '.join(SHIPPED)} or a matrix FILE.csv, got {key!r}", field="--wake")
    return read_wake_table(key)


def wake_minimum_nm(leader, follower, table: WakeTable) -> np.ndarray:
    """The wake minimum (NM; 0 where the table has none) behind each ``leader`` of each ``follower``,
    both arrays of category indices into ``table`` (broadcast against each other)."""
    return table.minimum_nm[np.asarray(leader, dtype=np.intp), np.asarray(follower, dtype=np.intp)]


def radar_minimum_nm(reduced: bool = False) -> float:
    """The minimum radar separation (Doc 4444 8.7.3.2): 3 NM, or 2.5 NM where the runway allows the
    reduced minimum within 10 NM of the threshold (``rules.yaml``)."""
    r = rules()
    return r.reduced_mrs_nm if reduced else r.mrs_nm


def separation_minimum_nm(leader, follower, table: WakeTable, mrs_nm: float | None = None) -> np.ndarray:
    """The separation to hold on final, NM: max(wake minimum, MRS); ``mrs_nm`` default 3 NM."""
    mrs = radar_minimum_nm() if mrs_nm is None else float(mrs_nm)
    return np.maximum(wake_minimum_nm(leader, follower, table), mrs)


def separation_minimum_m(leader, follower, table: WakeTable, mrs_nm: float | None = None) -> np.ndarray:
    """:func:`separation_minimum_nm` in metres (SI, for the physics and the capacity model)."""
    return units.nm_to_m(separation_minimum_nm(leader, follower, table, mrs_nm))


def pair_matrix_m(table: WakeTable, mrs_nm: float | None = None) -> np.ndarray:
    """The whole (n, n) matrix of :func:`separation_minimum_m`, leader x follower."""
    n = len(table.categories)
    lead, follow = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
    return separation_minimum_m(lead, follow, table, mrs_nm)


def runway_occupancy_s(table: WakeTable, overrides: dict[str, float] | None = None) -> np.ndarray:
    """Arrival runway occupancy time per category of ``table`` (s): ``rules.yaml`` for the shipped
    schemes (an assumption, see there), then ``overrides`` by category name; NaN where neither has
    one (a user's matrix file without ``--rot-s``: no floor)."""
    base = rules().rot_s.get(table.scheme or "", {})
    overrides = {str(k).upper(): float(v) for k, v in (overrides or {}).items()}
    unknown = sorted(set(overrides) - set(table.categories))
    if unknown:
        raise VizSimError(f"category {unknown[0]!r} is not in {table.name} ({', '.join(table.categories)})",
                          field="--rot-s")
    return np.array([overrides.get(c, base.get(c, math.nan)) for c in table.categories], dtype=float)


def scheme_minimum_nm(table: WakeTable, scheme: str) -> np.ndarray:
    """``table``'s wake minima (NM) re-indexed in the order of ``scheme``'s categories (J, H, M, L or
    A .. F), so a fleet's category indices of that scheme index it directly; ``table`` must hold
    exactly those categories (in any order)."""
    from viz_sim.airport.categories import scheme_categories

    idx = table.index(scheme_categories(scheme))
    return table.minimum_nm[np.ix_(idx, idx)]


def runway_wake_table(wake: str, wake_table=None) -> WakeTable | None:
    """A runway's wake matrix: its ``wake_table`` file, else the shipped table of ``wake``
    (``recat_eu`` or ``icao``); None for ``wake: none``."""
    if wake == "none":
        return None
    if wake_table is not None:
        return read_wake_table(wake_table, scheme=wake)
    return wake_table_shipped(wake)


def wake_table_shipped(name: str) -> WakeTable:
    """The shipped table ``recat_eu`` or ``icao``, read once."""
    return _shipped(name)
