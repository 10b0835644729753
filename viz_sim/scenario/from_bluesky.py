"""A BlueSky scenario (the timed commands of :mod:`viz_sim.scenario.scn_file`) as a viz-sim
scenario: the flights BlueSky would create, with their routes and timed commands, and the settings
that have a viz-sim equivalent. Every entry is commented with the ``.scn`` line it came from.

How BlueSky's commands map (its units: FLnnn or ft; kt CAS, or a Mach number between 0.1 and 1
or with an ``M``; degrees, true unless suffixed ``M``; ft/min; decimal or degree'minute'second
latitudes and longitudes with N/S/E/W):

=========================  ===================================================================
``CRE acid,type,pos,hdg,alt,spd``  a flight spawned then (``heading_true_deg``; a Mach: its CAS at
                           that level in ISA and a ``mach`` command); phase ``cruise``, or climb
                           / descent toward a first route constraint flown with VNAV
``ADDWPT acid,wpt,[alt,spd,after,before]``  a route waypoint (name or position) with its
                           constraints; the route is flown from the first one's time (BlueSky
                           engages LNAV on the first waypoint); ``FLYBY``/``FLYOVER`` modes are
                           read (viz-sim's routes are flown fly-by: noted)
``DEST``, ``ORIG``         the destination is the route's last point; the origin is noted only
``DEL acid`` / ``DEL ALL``  the flight leaves the traffic then (``leave_s``)
``ALT acid,alt,[vs]``      ``alt_ft`` (with ``vv_fpm`` toward it)
``SPD acid,cas/mach``      ``ias_kt`` or ``mach``
``HDG acid,hdg``           ``heading_true_deg`` (or ``heading_mag_deg`` with ``M``)
``VS acid,vs``             ``vv_fpm``
``DIRECT``/``DCT``         ``direct_to`` a waypoint of its route
``LNAV``/``VNAV``          ON: routes and their constraints are flown (constraints only with
                           VNAV on, as in BlueSky); an OFF, or an ON after a HDG, is noted
``DEFWPT name,pos``        a fix of the scenario
``ASAS``/``CDMETHOD``, ``ZONER``, ``ZONEDH``, ``DTLOOK``  ``separation`` (BlueSky's defaults:
                           5 NM, 1,000 ft, 300 s, probed every 1 s; detection off: no look-ahead)
``WIND lat,lon,[alt],dir,spd``  ``wind`` (one uniform wind; a field that varies is noted)
``DT``, ``DATE``, ``SCEN`` ``dt_s``, ``start``, ``name``
``PAN lat,lon``            ``origin`` (the 3D views' centre; else the first flight's position)
=========================  ===================================================================

Every other command is counted in the summary (``ignored: TRAIL x4, ZOOM x1``). A command for an
aircraft that does not exist, or an argument that cannot be read, is a VizSimError naming the
file, line and field.
"""

from __future__ import annotations

import datetime as dt
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path
from typing import NamedTuple

import yaml

from viz_sim import units
from viz_sim.errors import VizSimError
from viz_sim.physics.airspeed import mach_to_cas
from viz_sim.scenario.from_tracks import parse_types, type_choice, yaml_number
from viz_sim.scenario.scn_file import ScnLine, ScnRead, split_args
from viz_sim.scenario.scn_units import (
    RANGES,
    err,
    in_range,
    is_lat,
    read_alt_ft,
    read_angle,
    read_heading,
    read_number,
    read_speed,
    read_time_s,
)

DEFAULT_START = "2025-01-01T00:00:00Z"
#: the scenario runs this long after the last timed command (BlueSky runs until stopped)
TAIL_S = 1800.0
#: BlueSky's detection settings when the file does not set them (settings.cfg: asas_pzr,
#: asas_pzh, asas_dtlookahead, asas_dt)
BLUESKY_SEPARATION = {"horizontal_nm": 5.0, "vertical_ft": 1000.0, "lookahead_s": 300.0, "probe_s": 1.0}
SYNONYMS = {"CREATE": "CRE", "DELETE": "DEL", "DCT": "DIRECT", "DIRECTTO": "DIRECT", "DIRTO": "DIRECT",
            "HEADING": "HDG", "TURN": "HDG", "SPEED": "SPD", "CDMETHOD": "ASAS", "PZR": "ZONER", "RPZ": "ZONER",
            "PZRADIUS": "ZONER", "PZDH": "ZONEDH", "DHPZ": "ZONEDH", "PZHEIGHT": "ZONEDH"}
MAPPED = ("CRE", "ADDWPT", "DEST", "ORIG", "DEL", "ALT", "SPD", "HDG", "VS", "DIRECT", "LNAV", "VNAV", "DEFWPT",
          "ASAS", "ZONER", "ZONEDH", "DTLOOK", "WIND", "DT", "DATE", "SCEN", "PAN")
WPT_MODES = ("FLYBY", "FLYOVER", "FLYTURN", "TAKEOFF", "TURNRAD", "TURNSPD", "TURNBANK", "TURNHDGR")
#: BlueSky's own names for aircraft (its legacy performance files' and older scenarios') that are not
#: ICAO type designators, as the designator of the same aircraft (then resolved through the BADA
#: directory's synonyms like any other code); names whose aircraft is ambiguous (B73S, BA46, AT42)
#: are left out, for ``--type``. This is our reading of the names (EA = Airbus, FK = Fokker, ...):
#: neither BlueSky's repository nor its packages hold a table of them to check it against
BLUESKY_TYPES = {"EA31": "A310", "EA32": "A320", "EA33": "A333", "EA34": "A343", "B747": "B744", "B74F": "B744",
                 "B757": "B752", "B767": "B763", "B777": "B772", "B73V": "B737", "MD80": "MD82", "FK10": "F100",
                 "FK50": "F50", "FK70": "F70", "FK28": "F28"}


@dataclass
class _Wpt:
    """A route point: a position (``fix`` its name, if named), constraints, and where it came from."""

    lat: float
    lon: float
    fix: str | None
    alt_ft: float | None
    ias_kt: float | None
    src: ScnLine


@dataclass
class _Ac:
    """One BlueSky aircraft as the file builds it."""

    callsign: str
    type: str | None  # (None: skipped, no known type)
    src: ScnLine
    lat: float = 0.0
    lon: float = 0.0
    hdg: float = 0.0
    hdg_mag: bool = False
    alt_ft: float = 0.0
    ias_kt: float = 0.0
    mach: float | None = None
    note: str = ""
    route: list[_Wpt] = field(default_factory=list)
    route_t: float | None = None
    dest: _Wpt | None = None
    vnav: bool = False
    hdg_set: bool = False
    target_ft: float = 0.0
    leave_s: float | None = None
    commands: list[tuple[dict, ScnLine]] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)


class _TypeKey(NamedTuple):
    """What :func:`~viz_sim.scenario.from_tracks.type_choice` reads of a flight."""

    icao24: str | None
    callsign: str
    typecode: str


class Converter:
    """Builds the scenario from the commands in execution order (:meth:`feed`), then its text
    (:meth:`text`). ``bada``: the BADA directory (types); ``navdata``: a
    :class:`~viz_sim.scenario.navdata.NavData` or None; ``types``: ``--type`` rules."""

    def __init__(self, bada, navdata=None, types=(), echo=print, keep_going=False):
        self.bada, self.nav, self.echo = bada, navdata, echo
        self.keep_going = keep_going
        self.rules = parse_types(types, bada)
        self.acs: dict[str, _Ac] = {}
        self.gone: dict[str, _Ac] = {}
        self.order: list[_Ac] = []
        self.fixes: dict[str, tuple[float, float, ScnLine]] = {}
        self.defwpt: dict[str, tuple[float, float]] = {}
        self.ignored: Counter = Counter()
        self.notes: Counter = Counter()
        self.dt: tuple[float, ScnLine] | None = None  # (the file's DT, and its line)
        self.separation = dict(BLUESKY_SEPARATION)
        self.asas_on: bool | None = None
        self.wind: tuple[float, float, ScnLine] | None = None
        self.start = DEFAULT_START
        self.name: str | None = None
        self.origin: tuple[float, float] | None = None
        self.pan: tuple[float, float] | None = None
        self.t_last = 0.0
        self.lines = 0
        self.skipped_types: Counter = Counter()
        self.for_skipped = 0
        self.echoes: list[tuple[float, str]] = []
        self.refused: list[VizSimError] = []

    # ---- the commands
    def feed(self, read: ScnRead) -> None:
        for ln in read.lines:
            self.lines += 1
            self.t_last = max(self.t_last, ln.t_s)
            words = split_args(ln.text)
            if not words:
                continue
            if len(words) > 1 and words[0].upper() in self.acs:  # (acid CMD args)
                words[0], words[1] = words[1], words[0]
            cmd = words[0].upper()
            cmd = SYNONYMS.get(cmd, cmd)
            if cmd in self.gone and cmd not in self.acs:  # (acid CMD for a deleted aircraft: BlueSky refuses it)
                self.ignored["(a command for an aircraft deleted before)"] += 1
                continue
            if cmd not in MAPPED:
                self.ignored[cmd] += 1
                if cmd == "ECHO":
                    self.echoes.append((ln.t_s, " ".join(words[1:])))
                continue
            try:
                getattr(self, f"_c_{cmd.lower()}")(words[1:], ln, cmd)
            except VizSimError as exc:
                if not self.keep_going or exc.file is None:
                    raise
                # (--keep-going: the command refused and the file read on, as BlueSky does)
                if len(self.refused) < 20:
                    self.echo(f"warning: {exc}: command skipped")
                self.refused.append(exc)

    def _need(self, args, n, src, cmd, usage):
        if len(args) < n or any(a == "" for a in args[:n]):
            raise err(src, cmd, f"expected {usage}, got {' '.join(args) or 'nothing'}")

    def _target(self, a, n, src, cmd, usage) -> _Ac | None:
        """The aircraft of a command that needs ``n`` arguments (``usage`` if it has fewer)."""
        self._need(a, n, src, cmd, usage)
        return self._ac(a[0], src, cmd)

    def _ac(self, acid: str, src: ScnLine, cmd: str) -> _Ac | None:
        """The aircraft a command is for (None: one skipped for its type, the command counted)."""
        key = acid.upper()
        ac = self.acs.get(key)
        if ac is None:
            why = "deleted before this line" if key in self.gone else "not created before this line"
            raise err(src, cmd, f"no aircraft {acid!r} ({why})")
        if ac.type is None:
            self.for_skipped += 1
            return None
        return ac

    def _position(self, args: list[str], k: int, src: ScnLine, cmd: str, ref) -> tuple[float, float, str | None, int]:
        """``(lat, lon, name or None, next k)``: a lat/lon pair, or a name (DEFWPT, then the navigation
        data: an airport, else the navaid or fix nearest ``ref``)."""
        if k >= len(args) or args[k] == "":
            raise err(src, cmd, "expected a position (lat lon, or a name)")
        w = args[k]
        if is_lat(w):
            if k + 1 >= len(args):
                raise err(src, cmd, f"expected a longitude after the latitude {w!r}")
            return read_angle(w, src, cmd, True), read_angle(args[k + 1], src, cmd, False), None, k + 2
        name = w.upper()
        if "/" in name:  # (an airport's runway, EHAM/RW18L: the airport's reference point)
            self.notes["a runway named after its airport: the airport's reference point"] += 1
            name = name.split("/", 1)[0]
        if name in self.acs and self.acs[name].type is not None:
            a = self.acs[name]
            return a.lat, a.lon, None, k + 1
        if name in self.defwpt:
            la, lo = self.defwpt[name]
            return la, lo, name, k + 1
        if self.nav is None:
            raise err(src, cmd, f"{w!r} is a name: give --navdata DIR (BlueSky's navigation data: airports.dat, "
                                 f"nav.dat, fix.dat; or install bluesky-navdata), or write it as lat lon")
        pos = self.nav.lookup(name, ref)
        if pos is None:
            raise err(src, cmd, f"no airport, navaid or fix {w!r} in the navigation data ({self.nav.folder})")
        if k + 1 < len(args) and args[k + 1].upper().startswith("RW") and name in self.nav.airports:
            self.notes["a runway named after its airport: the airport's reference point"] += 1
            k += 1
        return pos[0], pos[1], name, k + 1

    def _c_cre(self, a, src, cmd):
        self._need(a, 3, src, cmd, "CRE acid,type,lat,lon,[hdg,alt,spd]")
        acid, code = a[0].upper(), a[1].upper()
        if acid in self.acs:  # (BlueSky: "already exists", and the line does nothing)
            self.notes["CRE of an aircraft that exists: ignored, as BlueSky does"] += 1
            return
        lat, lon, _, k = self._position(a, 2, src, cmd, self.origin)
        rest = a[k:] + [""] * 3
        hdg, mag = read_heading(rest[0], src, cmd) if rest[0] not in ("", "*") else (0.0, False)
        alt = in_range("alt_ft", read_alt_ft(rest[1], src, cmd), src, cmd) if rest[1] else 0.0
        kind, spd = read_speed(rest[2], src, cmd) if rest[2] else ("cas", 0.0)
        ours, _source, note = type_choice(_TypeKey(None, acid, code), self.rules, self.bada)
        if ours is None and code in BLUESKY_TYPES:
            ours, _source, note = type_choice(_TypeKey(None, acid, BLUESKY_TYPES[code]), self.rules, self.bada)
            note = f"BlueSky's {code} as {BLUESKY_TYPES[code]}" if ours else note
        name = acid
        if acid in self.gone:  # (created again after a DEL: another flight, under a name of its own)
            n = 2
            while any(x.callsign == f"{acid}_{n}" for x in self.order):
                n += 1
            name = f"{acid}_{n}"
            self.notes["CRE of a callsign deleted before: another flight, named CALLSIGN_2, ..."] += 1
        ac = _Ac(name, ours, src, lat, lon, hdg, mag, alt, 0.0, note=note, target_ft=alt)
        self.acs[acid] = ac
        self.gone.pop(acid, None)
        if ours is None:
            self.skipped_types[code] += 1
            self.echo(f"warning: {src.file}:{src.line}: {acid}: aircraft type {code!r} unknown to the BADA "
                      f"directory ({note}; give --type {acid}=TYPE or --type '*=TYPE'): skipped")
            return
        try:
            if kind == "mach":
                ac.mach = in_range("mach", spd, src, cmd)
                ac.ias_kt = float(mach_to_cas(spd, alt * units.FT)) / units.KT
            else:
                ac.ias_kt = spd
            if ac.ias_kt > RANGES["ias_kt"][1]:
                in_range("ias_kt", ac.ias_kt, src, cmd)
        except VizSimError:
            ac.type = None  # (refused: its later commands are those of a flight not flown)
            raise
        if ac.ias_kt < RANGES["ias_kt"][0]:
            self.echo(f"warning: {src.file}:{src.line}: {acid}: created at {ac.ias_kt:.0f} kt (on the ground: "
                      f"viz-sim flies airborne flights from 40 kt): skipped")
            ac.type = None
            self.skipped_types["(on the ground)"] += 1
            return
        if self.origin is None:
            self.origin = (lat, lon)
        self.order.append(ac)

    def _route_ref(self, ac: _Ac):
        return (ac.route[-1].lat, ac.route[-1].lon) if ac.route else (ac.lat, ac.lon)

    def _c_addwpt(self, a, src, cmd):
        ac = self._target(a, 2, src, cmd, "ADDWPT acid,wpt,[alt,spd,afterwp,beforewp]")
        if ac is None:
            return
        mode = a[1].upper()
        if mode in WPT_MODES:
            if mode in ("FLYOVER", "FLYTURN"):
                self.notes[f"ADDWPT {mode}: viz-sim flies its routes fly-by"] += 1
            elif mode != "FLYBY":
                self.notes[f"ADDWPT {mode}: not mapped"] += 1
            return
        lat, lon, name, k = self._position(a, 1, src, cmd, self._route_ref(ac))
        rest = a[k:] + [""] * 4
        alt = in_range("alt_ft", read_alt_ft(rest[0], src, cmd), src, cmd) if rest[0] else None
        ias = None
        if rest[1]:
            kind, v = read_speed(rest[1], src, cmd)
            ias = in_range("ias_kt", float(mach_to_cas(v, (alt if alt is not None else ac.alt_ft) * units.FT))
                           / units.KT if kind == "mach" else v, src, cmd)
        wp = _Wpt(lat, lon, self._fix(name, lat, lon, src), alt, ias, src)
        names = [w.fix for w in ac.route]
        if rest[2] and rest[2].upper() in names:
            ac.route.insert(names.index(rest[2].upper()) + 1, wp)
        elif rest[3] and rest[3].upper() in names:
            ac.route.insert(names.index(rest[3].upper()), wp)
        else:
            ac.route.append(wp)
        if ac.route_t is None:
            ac.route_t = src.t_s

    def _fix(self, name, lat, lon, src) -> str | None:
        """The scenario fix of a named point (names that BlueSky resolved to two places get a suffix)."""
        if name is None:
            return None
        key, n = name, 1
        while key in self.fixes and self.fixes[key][:2] != (lat, lon):
            n += 1
            key = f"{name}_{n}"
        self.fixes.setdefault(key, (lat, lon, src))
        return key

    def _c_dest(self, a, src, cmd):
        ac = self._target(a, 2, src, cmd, "DEST acid,latlon/airport")
        if ac is None:
            return
        lat, lon, name, _ = self._position(a, 1, src, cmd, self._route_ref(ac))
        ac.dest = _Wpt(lat, lon, self._fix(name, lat, lon, src), None, None, src)
        if ac.route_t is None:
            ac.route_t = src.t_s

    def _c_orig(self, a, src, cmd):
        self._need(a, 2, src, cmd, "ORIG acid,latlon/airport")
        if self._ac(a[0], src, cmd) is not None:  # (not flown: its position is not read)
            self.notes["ORIG: the origin is not flown (flights start airborne where CRE puts them)"] += 1

    def _c_del(self, a, src, cmd):
        self._need(a, 1, src, cmd, "DEL acid/ALL/WIND")
        what = a[0].upper()
        if what == "WIND":
            self.notes["DEL WIND: the wind stays (viz-sim's uniform wind holds for the whole run)"] += 1
            return
        if what != "ALL" and what not in self.acs:  # (BlueSky: not an aircraft, so a shape to delete)
            self.ignored["DEL (a shape or area)"] += 1
            return
        targets = list(self.acs) if what == "ALL" else [what]
        for acid in targets:
            ac = self.acs[acid]
            if ac.type is not None:
                ac.leave_s = src.t_s
            self.gone[acid] = self.acs.pop(acid)

    def _cmd(self, ac: _Ac, entry: dict, src: ScnLine) -> None:
        ac.commands.append(({"t_s": src.t_s, **entry}, src))

    def _c_alt(self, a, src, cmd):
        ac = self._target(a, 2, src, cmd, "ALT acid,alt,[vspd]")
        if ac is None:
            return
        alt = in_range("alt_ft", read_alt_ft(a[1], src, cmd), src, cmd)
        entry = {"alt_ft": alt}
        if len(a) > 2 and a[2]:
            vs = abs(read_number(a[2], src, cmd, "a vertical speed in ft/min"))
            if vs > 0:
                entry["vv_fpm"] = in_range("vv_fpm", vs if alt >= ac.target_ft else -vs, src, cmd)
        ac.target_ft = alt
        self._cmd(ac, entry, src)  # (one at the creation time takes effect at the spawn)
        ac.vnav = False  # (BlueSky: ALT switches VNAV off)

    def _c_spd(self, a, src, cmd):
        ac = self._target(a, 2, src, cmd, "SPD acid,cas/mach")
        if ac is None:
            return
        kind, v = read_speed(a[1], src, cmd)
        key = "mach" if kind == "mach" else "ias_kt"
        self._cmd(ac, {key: in_range(key, v, src, cmd)}, src)

    def _c_hdg(self, a, src, cmd):
        ac = self._target(a, 2, src, cmd, "HDG acid,hdg")
        if ac is None:
            return
        h, mag = read_heading(a[1], src, cmd)
        self._cmd(ac, {"heading_mag_deg" if mag else "heading_true_deg": h}, src)
        ac.hdg_set = True

    def _c_vs(self, a, src, cmd):
        ac = self._target(a, 2, src, cmd, "VS acid,vspd")
        if ac is None:
            return
        self._cmd(ac, {"vv_fpm": in_range("vv_fpm", read_number(a[1], src, cmd, "a vertical speed in ft/min"), src,
                                          cmd)}, src)

    def _c_direct(self, a, src, cmd):
        ac = self._target(a, 2, src, cmd, "DIRECT acid,wpname")
        if ac is None:
            return
        name = a[1].upper()
        names = [w.fix for w in ac.route] + ([ac.dest.fix] if ac.dest else [])
        if name not in names:
            raise err(src, cmd, f"{a[1]!r} is not a waypoint of {ac.callsign}'s route")
        self._cmd(ac, {"direct_to": name}, src)
        ac.hdg_set = False

    def _flag(self, a, src, cmd) -> bool | None:
        if len(a) < 2 or a[1] == "":
            return None
        t = a[1].upper()
        if t in ("ON", "TRUE", "YES", "1", "Y"):
            return True
        if t in ("OFF", "FALSE", "NO", "0", "N"):
            return False
        raise err(src, cmd, f"expected ON or OFF, got {a[1]!r}")

    def _switch(self, a, src, cmd) -> tuple[_Ac | None, bool | None]:
        """The aircraft and the ON/OFF of LNAV or VNAV (None for either: nothing to do)."""
        ac = self._target(a, 1, src, cmd, f"{cmd} acid,[ON/OFF]")
        return ac, self._flag(a, src, cmd)

    def _c_lnav(self, a, src, cmd):
        ac, flag = self._switch(a, src, cmd)
        if ac is None or flag is None:
            return
        if not flag or ac.hdg_set:
            self.notes["LNAV " + ("OFF" if not flag else "ON after a HDG") + ": not mapped"] += 1

    def _c_vnav(self, a, src, cmd):
        ac, flag = self._switch(a, src, cmd)
        if ac is None or flag is None:
            return
        if flag:
            ac.vnav = True
        else:
            self.notes["VNAV OFF: not mapped (the route's constraints stay)"] += 1

    def _c_defwpt(self, a, src, cmd):
        self._need(a, 2, src, cmd, "DEFWPT wpname,lat,lon,[type]")
        lat, lon, _, _ = self._position(a, 1, src, cmd, self.origin)
        self.defwpt[a[0].upper()] = (lat, lon)

    def _c_asas(self, a, src, cmd):
        if not a or a[0] == "":
            return
        self.asas_on = a[0].upper() not in ("OFF", "FALSE", "0", "NO")

    def _sep(self, a, src, cmd, key, what, read=read_number):
        if not a or a[0] == "":
            return
        if len(a) > 1:
            self.notes[f"{cmd} for some aircraft only: not mapped"] += 1
            return
        self.separation[key] = in_range(key, read(a[0], src, cmd, what), src, cmd, what)

    def _c_zoner(self, a, src, cmd):
        self._sep(a, src, cmd, "horizontal_nm", "a radius in NM")

    def _c_zonedh(self, a, src, cmd):
        self._sep(a, src, cmd, "vertical_ft", "a half-height in ft")

    def _c_dtlook(self, a, src, cmd):
        self._sep(a, src, cmd, "lookahead_s", "a look-ahead time", read=read_time_s)

    def _c_wind(self, a, src, cmd):
        self._need(a, 2, src, cmd, "WIND lat,lon,[alt],dir,spd")
        k = 2
        if not is_lat(a[0]):
            _, _, _, k = self._position(a, 0, src, cmd, self.origin)
        else:
            read_angle(a[0], src, cmd, True)
            read_angle(a[1], src, cmd, False)
        data = a[k:]
        if any(d.upper() == "DEL" for d in data):
            self.notes["WIND DEL: not mapped"] += 1
            return
        if len(data) == 3 and data[0] == "":
            data = data[1:]
        if len(data) == 2:
            d, s = (read_number(x, src, cmd, "a wind direction (deg) and speed (kt)") for x in data)
        elif len(data) >= 3 and len(data) % 3 == 0:
            trip = [(data[i + 1], data[i + 2]) for i in range(0, len(data), 3)]
            vals = {(read_number(x, src, cmd, "a wind direction"), read_number(y, src, cmd, "a wind speed"))
                    for x, y in trip}
            if len(vals) > 1:
                self.notes["WIND varying with altitude: not mapped (viz-sim's `wind` is uniform)"] += 1
                return
            d, s = vals.pop()
        else:
            raise err(src, cmd, "expected a wind direction and speed (or alt,dir,spd triples), got "
                       f"{' '.join(data)!r}")
        in_range("wind_kt", s, src, cmd)
        if src.t_s > 0.0:
            self.notes["WIND after the start: not mapped (viz-sim's wind holds from the start)"] += 1
            return
        if self.wind is not None and (self.wind[0], self.wind[1]) != (d % 360.0, s):
            self.notes["WIND differing between points: not mapped (the first one is flown everywhere)"] += 1
            return
        self.wind = (d % 360.0, s, src)

    def _c_dt(self, a, src, cmd):
        if not a or a[0] == "":
            return
        if len(a) > 1:
            self.notes["DT of one timer: not mapped"] += 1
            return
        self.dt = (in_range("dt_s", read_number(a[0], src, cmd, "a time step in s"), src, cmd), src)

    def _c_date(self, a, src, cmd):
        if len(a) < 3:
            self.notes["DATE without day, month and year: not mapped"] += 1
            return
        try:
            d, m, y = (int(x) for x in a[:3])
            hh, mm, ss = ([float(x) for x in a[3].split(":")] + [0.0, 0.0, 0.0])[:3] if len(a) > 3 else (0, 0, 0)
            when = dt.datetime(y, m, d, int(hh), int(mm), int(ss), tzinfo=dt.UTC)
        except (ValueError, TypeError):
            raise err(src, cmd, f"expected DATE day,month,year,[HH:MM:SS], got {' '.join(a)!r}") from None
        self.start = when.isoformat().replace("+00:00", "Z")

    def _c_pan(self, a, src, cmd):
        """The view's centre: the scenario's origin when it is the first PAN to a position (a view
        command: one it cannot read is counted as ignored, never an error)."""
        if self.pan is not None or not a or not a[0]:
            return
        try:
            lat, lon, _, _ = self._position(a, 0, src, cmd, None)
        except VizSimError:
            self.ignored["PAN (not a position)"] += 1
            return
        self.pan = (lat, lon)

    def _c_scen(self, a, src, cmd):
        if a and a[0]:
            self.name = " ".join(a)

    # ---- the scenario
    def text(self, source_name: str, *, start=None, duration_s=None) -> str:
        """The scenario YAML (commented), for a file named ``source_name``."""
        flights = [ac for ac in self.order if ac.type is not None]
        if not flights:
            why = f"; skipped: {counts_text(self.skipped_types)} (give --type for a type)" if self.skipped_types else ""
            raise VizSimError(f"no flight to convert (no CRE of a known type and airborne speed){why}", field="CRE")
        when = start or self.start
        end = self.t_last + TAIL_S if duration_s is None else float(duration_s)
        first = [ac.src.t_s for ac in flights]
        if end <= max(first):
            raise VizSimError(f"expected a duration beyond the last creation ({max(first):g} s), got {end:g}",
                              field="--duration-s")
        lat0, lon0 = self.pan or self.origin or (flights[0].lat, flights[0].lon)
        body = ["flights:"]
        for ac in flights:
            body += self._flight(ac)
        ign = counts_text(self.ignored)
        sep = self.separation if self.asas_on is not False else {**self.separation, "lookahead_s": 0.0}
        head = [f"# Made by viz-sim from-bluesky from {source_name}: {len(flights)} flights, "
                f"{sum(self.skipped_types.values())} skipped ({counts_text(self.skipped_types) or 'none'}).",
                f"# Ignored (no viz-sim equivalent): {ign or 'none'}."]
        head += [f"# Noted: {k} (x{v})" for k, v in sorted(self.notes.items())]
        head += [f"# ECHO at {_num(t)} s: {txt}" for t, txt in self.echoes]
        head += [f"name: {_scalar(self.name or 'BlueSky ' + source_name)}", f"start: {when}",
                 f"duration_s: {_num(end)}"]
        if self.dt is not None:
            head.append(f"dt_s: {_num(self.dt[0])}  {_cite(self.dt[1])}")
        else:
            head.append("dt_s: 1  # (BlueSky's default is 0.05 s; no DT in the file)")
        head.append(f"origin: {{lat_deg: {_num(lat0)}, lon_deg: {_num(lon0)}}}")
        how = ("BlueSky's detection off: no look-ahead" if self.asas_on is False else
               "BlueSky's ZONER/ZONEDH/DTLOOK (its defaults where not set), probed each second as its asas_dt")
        head.append(f"separation: {_flow(sep)}  # {how}")
        if self.wind is not None:
            d, s, src = self.wind
            head.append(f"wind: {_flow({'direction_deg': d, 'speed_kt': s})}  {_cite(src)}")
        if self.fixes:
            head.append("fixes:")
            head += [f"  {_scalar(k)}: {_flow({'lat_deg': la, 'lon_deg': lo})}  {_cite(src)}"
                     for k, (la, lo, src) in self.fixes.items()]
        return "\n".join(head + body) + "\n"

    def _flight(self, ac: _Ac) -> list[str]:
        out = [f"  {_cite(ac.src)}", f"  - callsign: {_scalar(ac.callsign)}", f"    type: {ac.type}"]
        route = ac.route + ([ac.dest] if ac.dest else [])
        keep = ac.vnav  # (BlueSky flies a route's constraints with VNAV only)
        if route and not keep and any(w.alt_ft is not None or w.ias_kt is not None for w in route):
            self.notes["route constraints without VNAV ON: dropped (BlueSky ignores them)"] += 1
        phase, cleared = "cruise", None
        if keep and ac.route_t is not None and ac.route_t <= ac.src.t_s and route[0].alt_ft is not None:
            cleared = route[0].alt_ft  # (the first leg's constraint: the later ones as each leg starts)
        if cleared is not None and abs(cleared - ac.alt_ft) > 1.0:
            phase = "climb" if cleared > ac.alt_ft else "descent"
        out.append(f"    phase: {phase}")
        out.append(f"    position: {_flow({'lat_deg': ac.lat, 'lon_deg': ac.lon, 'alt_ft': ac.alt_ft})}")
        out.append(f"    {'heading_mag_deg' if ac.hdg_mag else 'heading_true_deg'}: {_num(ac.hdg)}")
        out.append(f"    ias_kt: {_num(round(ac.ias_kt, 3))}" + (f"  # Mach {ac.mach:g} at this level, ISA"
                                                                 if ac.mach is not None else ""))
        if ac.src.t_s > 0:
            out.append(f"    spawn_s: {_num(ac.src.t_s)}")
        if ac.leave_s is not None:
            out.append(f"    leave_s: {_num(ac.leave_s)}")
        if cleared is not None and phase != "cruise":
            out.append(f"    cleared_alt_ft: {_num(cleared)}")
        if route and ac.route_t is not None and ac.route_t > ac.src.t_s and route[0].fix is None:
            # (a route given after the creation is joined by a direct-to its first point, which needs a name)
            route[0].fix = self._fix(f"{ac.callsign}_WP1", route[0].lat, route[0].lon, route[0].src)
        if route:
            out.append("    route:")
            for w in route:
                d = {"fix": w.fix} if w.fix else {"lat_deg": w.lat, "lon_deg": w.lon}
                if keep and w.alt_ft is not None:
                    d["alt_ft"] = w.alt_ft
                if keep and w.ias_kt is not None:
                    d["ias_kt"] = round(w.ias_kt, 3)
                out.append(f"      - {_flow(d)}  {_cite(w.src)}")
        cmds = list(ac.commands)
        # (BlueSky holds the CRE speed as its selected speed; viz-sim's flights would fly their
        # BADA schedule after the spawn without a command)
        cmds.insert(0, ({"t_s": ac.src.t_s, **({"mach": ac.mach} if ac.mach is not None else
                                               {"ias_kt": round(ac.ias_kt, 3)})}, ac.src))
        if route and ac.route_t is not None and ac.route_t > ac.src.t_s:  # (heading until the route is given)
            cmds.insert(0, ({"t_s": ac.src.t_s, "heading_mag_deg" if ac.hdg_mag else "heading_true_deg": ac.hdg},
                            ac.src))
            cmds.append(({"t_s": ac.route_t, "direct_to": route[0].fix}, route[0].src))
            cmds.sort(key=lambda c: c[0]["t_s"])
        if cmds:
            out.append("    commands:")
            out += [f"      - {_flow(e)}  {_cite(src)}" for e, src in cmds]
        return out


def counts_text(c) -> str:
    """``TRAIL x4, PAN x1``: a count per name, the largest first (ties by name)."""
    return ", ".join(f"{k} x{v}" for k, v in sorted(c.items(), key=lambda kv: (-kv[1], kv[0])))


def _num(v) -> str:
    return yaml_number(v, 9)


def _scalar(v) -> str:
    return yaml.safe_dump(v, default_flow_style=True, width=10_000).strip().removesuffix("...").strip()


def _flow(d: dict) -> str:
    return "{" + ", ".join(f"{k}: {_num(v) if isinstance(v, int | float) else _scalar(v)}" for k, v in d.items()) + "}"


def _cite(src: ScnLine) -> str:
    return f"# {Path(src.file).name}:{src.line}: {src.source}"


def convert(read: ScnRead, bada, *, navdata=None, types=(), start=None, duration_s=None, echo=print,
            source_name=None, keep_going=False) -> tuple[str, dict]:
    """``(scenario text, report)`` of a read ``.scn`` file; the report counts flights, skipped
    ones (unknown types), ignored commands and noted approximations. ``keep_going``: a command that
    would be an error (an aircraft not created, an argument that cannot be read, a name the
    navigation data lacks) is skipped and counted instead, as BlueSky refuses it and reads on."""
    conv = Converter(bada, navdata, types, echo, keep_going)
    conv.feed(read)
    name = source_name or Path(read.files[0]).name
    try:
        text = conv.text(name, start=start, duration_s=duration_s)
    except VizSimError as exc:  # (what the whole file lacks: named by the file)
        if exc.file is not None:
            raise
        raise VizSimError(exc.message, file=read.files[0], field=exc.field) from None
    report = {"flights": sum(ac.type is not None for ac in conv.order), "lines": conv.lines,
              "files": len(read.files), "skipped_lines": len(read.skipped),
              "skipped_types": dict(conv.skipped_types), "commands_for_skipped": conv.for_skipped,
              "ignored": dict(conv.ignored), "notes": dict(conv.notes), "t_last_s": conv.t_last,
              "refused": len(conv.refused),
              "last_spawn_s": max((ac.src.t_s for ac in conv.order if ac.type is not None), default=0.0)}
    return text, report
