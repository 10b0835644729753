"""BlueSky's navigation data (airports, navaids, fixes), where the user has it, to resolve the names
a ``.scn`` file uses. The data is GPL (X-Plane's nav.dat/fix.dat, OurAirports), so it is never
shipped with viz-sim: it is read from ``--navdata DIR`` or from an installed ``bluesky-navdata``
package (``bluesky/resources/navdata``).

Files read, as BlueSky's ``navdatabase/loadnavdata_txt.py`` reads them: ``airports.dat``
(``code, name, lat, lon, ...``), ``nav.dat`` (X-Plane 810: row code, lat, lon, elevation,
frequency, range, ..., ident; NDBs (2), VORs (3) and DMEs (12, 13)) and ``fix.dat`` (``lat lon
ident``). A name with several positions (fixes and navaids repeat across the world) is the one
nearest to a reference point, as BlueSky's ``getwpidx`` chooses: the previous point of the route
being built, else the aircraft's position.
"""

from __future__ import annotations

import importlib.util
import math
from dataclasses import dataclass, field
from pathlib import Path

from viz_sim.errors import VizSimError

FILES = ("airports.dat", "nav.dat", "fix.dat")
_NAVAID_CODES = {"2", "3", "12", "13"}


def installed_navdata() -> Path | None:
    """The folder of an installed ``bluesky-navdata`` package, if any (found without importing
    BlueSky)."""
    try:
        spec = importlib.util.find_spec("bluesky")
    except (ImportError, ValueError):
        return None
    for loc in (spec.submodule_search_locations or []) if spec else []:
        p = Path(loc) / "resources" / "navdata"
        if (p / "fix.dat").is_file():
            return p
    return None


@dataclass
class NavData:
    """Names -> candidate positions ``[(lat_deg, lon_deg)]``: airports first (BlueSky looks an
    airport up before a waypoint), then navaids and fixes."""

    folder: Path
    airports: dict[str, tuple[float, float]] = field(default_factory=dict)
    points: dict[str, list[tuple[float, float]]] = field(default_factory=dict)

    def lookup(self, name: str, ref: tuple[float, float] | None) -> tuple[float, float] | None:
        """The position of ``name`` (upper-cased): an airport, else the navaid or fix of that name
        nearest to ``ref`` (lat, lon in degrees; None: the first listed); None if unknown."""
        key = name.upper()
        if key in self.airports:
            return self.airports[key]
        cands = self.points.get(key)
        if not cands:
            return None
        if ref is None or len(cands) == 1:
            return cands[0]
        return min(cands, key=lambda p: _d2(p, ref))


def _d2(p, ref) -> float:
    """Squared flat-earth distance in degrees (BlueSky's ``findnearest``), enough to pick among
    duplicates thousands of km apart."""
    dlat = p[0] - ref[0]
    dlon = ((p[1] - ref[1] + 180.0) % 360.0 - 180.0) * math.cos(math.radians(ref[0]))
    return dlat * dlat + dlon * dlon


def load_navdata(folder) -> NavData:
    """Read the three files of ``folder``; a folder without them is an error naming the option."""
    folder = Path(folder)
    missing = [f for f in FILES if not (folder / f).is_file()]
    if missing:
        raise VizSimError(f"expected BlueSky's navigation data ({', '.join(FILES)}) in {folder}, "
                          f"missing {', '.join(missing)}", field="--navdata")
    nav = NavData(folder)
    for line in _text(folder / "airports.dat").splitlines():
        if line.startswith("#"):
            continue
        parts = [p.strip() for p in line.split(",")]
        if len(parts) >= 4 and parts[0]:
            pos = _pos(parts[2], parts[3])
            if pos is not None:
                nav.airports.setdefault(parts[0].upper(), pos)
    for line in _text(folder / "nav.dat").splitlines():
        parts = line.split()
        if len(parts) >= 8 and parts[0] in _NAVAID_CODES:
            pos = _pos(parts[1], parts[2])
            if pos is not None:
                nav.points.setdefault(parts[7].upper(), []).append(pos)
    for line in _text(folder / "fix.dat").splitlines():
        parts = line.split()
        if len(parts) == 3:
            pos = _pos(parts[0], parts[1])
            if pos is not None:
                nav.points.setdefault(parts[2].upper(), []).append(pos)
    return nav


def _text(path: Path) -> str:
    try:
        return path.read_bytes().decode("latin-1")
    except OSError as exc:
        raise VizSimError(f"cannot read ({exc.strerror or exc})", file=str(path), field="--navdata") from None


def _pos(lat: str, lon: str) -> tuple[float, float] | None:
    try:
        la, lo = float(lat), float(lon)
    except ValueError:
        return None
    if abs(la) <= 90.0 and abs(lo) <= 180.0:
        return la, lo
    return None
