"""Write ``scenarios/saturated.yaml``: a saturated arrival stream onto EGLL 27L for the arrival
manager, one arrival offered every 60 s for an hour (60 flights), from the three entry fixes of
``arrivals.yaml`` in turn. They enter higher as the hour goes on, from 8,000 ft for the first nine
to 14,000 ft for the last six, as arriving traffic is given the top of a stack that grows (the
stream is saturated: the stacks deepen by about one level per entry fix every ten minutes, and a
flight entering at a level its stack's holders still use would meet them). Each entry's stream
flies to the merge point CL20 at its own level, 1,000 ft apart (ENE30 4,000 ft, ESE30 5,000 ft,
E28 6,000 ft: the shorter the track, the less it has to lose, and a flight leaving a stack at
7,000 ft or above descends through no other stream's level near the merge point), so that streams
converging on it are apart vertically; all are cleared to 4,000 ft past it.

    python tools/make_saturated.py

The types are today's mix of ``arrivals.yaml`` (its ten types, one flight in ten each);
``viz-sim compare scenarios/saturated.yaml --mix ...`` flies the same stream under other mixes.
"""

from __future__ import annotations

from pathlib import Path

ENTRIES = (("ENE30", 197, 4000), ("E28", 272, 6000), ("ESE30", 337, 5000))
TYPES = ("A320", "B738", "E190", "A332", "B772", "A321", "B744", "E75L", "A319", "B763")
HEADER = """name: Saturated arrival stream onto EGLL 27L (one offered every 60 s for an hour)
# Written by tools/make_saturated.py. The arrival manager sequences them (arrivals block): compare
# mixes with `viz-sim compare scenarios/saturated.yaml --mix ...` (README, Arrival management).
start: 2026-06-01T08:00:00Z
duration_s: 9000
dt_s: 1
origin: {lat_deg: 51.4700, lon_deg: -0.4543}
separation: {horizontal_nm: 3, vertical_ft: 1000, lookahead_s: 90}
seed: 1
runways:
  27L:
    threshold: {lat_deg: 51.4648, lon_deg: -0.4341}
    elevation_ft: 78
    course_mag_deg: 268.65
    glide_deg: 3
fixes:
  CL12: {lat_deg: 51.46541, lon_deg: -0.11329}
  CL20: {lat_deg: 51.46533, lon_deg: 0.10059}
  ENE30: {lat_deg: 51.7517, lon_deg: 0.22463}
  E28: {lat_deg: 51.46486, lon_deg: 0.31447}
  ESE30: {lat_deg: 51.17852, lon_deg: 0.22119}
arrivals: {runway: 27L}
flights:
"""


def main() -> None:
    lines = [HEADER.rstrip("\n")]
    for k in range(60):
        fix, hdg, stream_ft = ENTRIES[k % 3]
        level = 8000 + 1000 * (k // 9)
        lines.append(f"""  - callsign: SAT{k + 1:02d}
    type: {TYPES[k % len(TYPES)]}
    phase: descent
    position: {{fix: {fix}, alt_ft: {level}}}
    heading_mag_deg: {hdg}
    ias_kt: 250
    mass_fraction: 0.4
    spawn_s: {60 * k}
    cleared_alt_ft: {stream_ft}
    route: [{{fix: CL20, ias_kt: 210}}, {{fix: CL12, alt_ft: 4000}}]
    approach_at_route_end: 27L""")
    out = Path(__file__).resolve().parents[1] / "scenarios" / "saturated.yaml"
    out.write_text("\n".join(lines) + "\n", encoding="utf-8")
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
