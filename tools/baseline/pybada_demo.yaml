name: pyBADA demo models (behaviour baseline)
# Six demo models of the pyBADA package (licensed-style BADA 3 files) in every phase: climbs from
# the runway, a cruise with a route, descents with a Vv command, and an approach. Flown with
# `--bada-dir <pyBADA>/aircraft/BADA3/DUMMY` by tools/compare_outputs.py.
start: 2026-06-01T10:00:00Z
duration_s: 1800
dt_s: 1
origin: {lat_deg: 48.35, lon_deg: 11.78}
separation: {horizontal_nm: 3, vertical_ft: 1000, lookahead_s: 60}
atmosphere: {dt_isa_k: 8}
runways:
  26R:
    threshold: {lat_deg: 48.3406, lon_deg: 11.8122}
    elevation_ft: 1487
    course_mag_deg: 263
    glide_deg: 3
fixes:
  W40: {lat_deg: 48.35, lon_deg: 10.78}
  E30: {lat_deg: 48.36, lon_deg: 12.55}
flights:
  - {callsign: D1, type: J2M___, phase: climb, position: {lat_deg: 48.35, lon_deg: 11.78, alt_ft: 1500}, heading_mag_deg: 260, ias_kt: schedule, cleared_alt_ft: 31000}
  - {callsign: D2, type: J2H___, phase: climb, position: {lat_deg: 48.38, lon_deg: 11.78, alt_ft: 1500}, heading_mag_deg: 260, ias_kt: schedule, cleared_alt_ft: 37000}
  - {callsign: D3, type: TP2M__, phase: climb, position: {lat_deg: 48.41, lon_deg: 11.78, alt_ft: 1500}, heading_mag_deg: 250, ias_kt: schedule, cleared_alt_ft: 21000}
  - callsign: C1
    type: J4H___
    phase: cruise
    position: {lat_deg: 48.30, lon_deg: 10.50, alt_ft: 37000}
    heading_mag_deg: 85
    ias_kt: schedule
    route: [{fix: W40}, {fix: E30}]
    commands:
      - {t_s: 600, alt_ft: 24000}
  - callsign: A1
    type: BZJT__
    phase: descent
    position: {fix: E30, alt_ft: 9000}
    heading_mag_deg: 263
    ias_kt: 220
    cleared_alt_ft: 4000
    commands:
      - {t_s: 60, vv_fpm: -1200}
      - {t_s: 200, approach: 26R}
  - {callsign: G1, type: GA____, phase: climb, position: {lat_deg: 48.45, lon_deg: 11.70, alt_ft: 2000}, heading_mag_deg: 180, ias_kt: schedule, cleared_alt_ft: 9000}
