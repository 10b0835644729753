name: Departures climbing side by side (the paper's Fig. 6)
# Eight types take off at the same time, 2 NM apart abeam, heading west, and climb on their BADA
# schedules to FL350 (or their ceiling): how differently mixed types climb.
start: 2026-06-01T15:00:00Z
duration_s: 2400
dt_s: 1
origin: {lat_deg: 47.45, lon_deg: -122.31}
separation: {horizontal_nm: 1, vertical_ft: 500, lookahead_s: 60}
flights:
  - callsign: DEP1
    type: E190
    phase: climb
    position: {lat_deg: 47.45, lon_deg: -122.31, alt_ft: 0}
    heading_mag_deg: 270
    ias_kt: schedule
    cleared_alt_ft: 35000
  - callsign: DEP2
    type: A320
    phase: climb
    position: {lat_deg: 47.48331, lon_deg: -122.31, alt_ft: 0}
    heading_mag_deg: 270
    ias_kt: schedule
    cleared_alt_ft: 35000
  - callsign: DEP3
    type: B738
    phase: climb
    position: {lat_deg: 47.51662, lon_deg: -122.31, alt_ft: 0}
    heading_mag_deg: 270
    ias_kt: schedule
    cleared_alt_ft: 35000
  - callsign: DEP4
    type: A321
    phase: climb
    position: {lat_deg: 47.54993, lon_deg: -122.31, alt_ft: 0}
    heading_mag_deg: 270
    ias_kt: schedule
    cleared_alt_ft: 35000
  - callsign: DEP5
    type: B752
    phase: climb
    position: {lat_deg: 47.58324, lon_deg: -122.31, alt_ft: 0}
    heading_mag_deg: 270
    ias_kt: schedule
    cleared_alt_ft: 35000
  - callsign: DEP6
    type: A332
    phase: climb
    position: {lat_deg: 47.61655, lon_deg: -122.31, alt_ft: 0}
    heading_mag_deg: 270
    ias_kt: schedule
    cleared_alt_ft: 35000
  - callsign: DEP7
    type: B772
    phase: climb
    position: {lat_deg: 47.64987, lon_deg: -122.31, alt_ft: 0}
    heading_mag_deg: 270
    ias_kt: schedule
    cleared_alt_ft: 35000
  - callsign: DEP8
    type: B744
    phase: climb
    position: {lat_deg: 47.68318, lon_deg: -122.31, alt_ft: 0}
    heading_mag_deg: 270
    ias_kt: schedule
    cleared_alt_ft: 35000
