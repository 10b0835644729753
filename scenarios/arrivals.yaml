name: Arrival stream onto EGLL 27L (mixed fleet)
# 20 arrivals, one every 90 s, from three entry fixes 28-30 NM out: BADA descent to 4,000 ft,
# a route onto the extended centreline (CL20, CL12), then cleared for the approach: the kinematic
# glide that lands each one on the threshold. Terminal radar separation: 3 NM / 1,000 ft.
start: 2026-06-01T08:00:00Z
duration_s: 2400
dt_s: 1
origin: {lat_deg: 51.4700, lon_deg: -0.4543}
separation: {horizontal_nm: 3, vertical_ft: 1000, lookahead_s: 90}
seed: 1
# stochastic inputs of `viz-sim montecarlo` (a plain `run` flies the nominal scenario)
stochastic:
  spawn_offset_s: {dist: normal, mean: 0, sd: 10, min: -20, max: 20}
  ias_offset_kt: {dist: normal, mean: 0, sd: 5, min: -15, max: 15}
  position_offset_nm: {dist: uniform, low: 0, high: 1}
  position_bearing_deg: {dist: uniform, low: 0, high: 360}
  mass_fraction: {dist: uniform, low: 0.2, high: 0.8}
  pilot_delay_s: {dist: uniform, low: 0, high: 10}
  dt_isa_k: {dist: normal, mean: 0, sd: 5, min: -15, max: 15}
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
flights:
  - callsign: ARR01
    type: A320
    phase: descent
    position: {fix: ENE30, alt_ft: 12000}
    heading_mag_deg: 197
    ias_kt: 250
    mass_fraction: 0.35
    spawn_s: 0
    cleared_alt_ft: 4000
    route: [{fix: CL20, ias_kt: 210}, {fix: CL12}]
    commands:
      - {t_s: 264, approach: 27L}
  - callsign: ARR02
    type: B738
    phase: descent
    position: {fix: E28, alt_ft: 11000}
    heading_mag_deg: 272
    ias_kt: 250
    mass_fraction: 0.38
    spawn_s: 90
    cleared_alt_ft: 4000
    route: [{fix: CL20, ias_kt: 210}, {fix: CL12}]
    commands:
      - {t_s: 223, approach: 27L}
  - callsign: ARR03
    type: E190
    phase: descent
    position: {fix: ESE30, alt_ft: 13000}
    heading_mag_deg: 347
    ias_kt: 250
    mass_fraction: 0.41
    spawn_s: 180
    cleared_alt_ft: 4000
    route: [{fix: CL20, ias_kt: 210}, {fix: CL12}]
    commands:
      - {t_s: 444, approach: 27L}
  - callsign: ARR04
    type: A332
    phase: descent
    position: {fix: ENE30, alt_ft: 12000}
    heading_mag_deg: 197
    ias_kt: 250
    mass_fraction: 0.44
    spawn_s: 270
    cleared_alt_ft: 4000
    route: [{fix: CL20, ias_kt: 210}, {fix: CL12}]
    commands:
      - {t_s: 534, approach: 27L}
  - callsign: ARR05
    type: B772
    phase: descent
    position: {fix: E28, alt_ft: 11000}
    heading_mag_deg: 272
    ias_kt: 250
    mass_fraction: 0.47
    spawn_s: 360
    cleared_alt_ft: 4000
    route: [{fix: CL20, ias_kt: 210}, {fix: CL12}]
    commands:
      - {t_s: 493, approach: 27L}
  - callsign: ARR06
    type: A321
    phase: descent
    position: {fix: ESE30, alt_ft: 13000}
    heading_mag_deg: 347
    ias_kt: 250
    mass_fraction: 0.50
    spawn_s: 450
    cleared_alt_ft: 4000
    route: [{fix: CL20, ias_kt: 210}, {fix: CL12}]
    commands:
      - {t_s: 714, approach: 27L}
  - callsign: ARR07
    type: B744
    phase: descent
    position: {fix: ENE30, alt_ft: 12000}
    heading_mag_deg: 197
    ias_kt: 250
    mass_fraction: 0.53
    spawn_s: 540
    cleared_alt_ft: 4000
    route: [{fix: CL20, ias_kt: 210}, {fix: CL12}]
    commands:
      - {t_s: 804, approach: 27L}
  - callsign: ARR08
    type: E75L
    phase: descent
    position: {fix: E28, alt_ft: 11000}
    heading_mag_deg: 272
    ias_kt: 250
    mass_fraction: 0.35
    spawn_s: 630
    cleared_alt_ft: 4000
    route: [{fix: CL20, ias_kt: 210}, {fix: CL12}]
    commands:
      - {t_s: 763, approach: 27L}
  - callsign: ARR09
    type: A319
    phase: descent
    position: {fix: ESE30, alt_ft: 13000}
    heading_mag_deg: 347
    ias_kt: 250
    mass_fraction: 0.38
    spawn_s: 720
    cleared_alt_ft: 4000
    route: [{fix: CL20, ias_kt: 210}, {fix: CL12}]
    commands:
      - {t_s: 984, approach: 27L}
  - callsign: ARR10
    type: B763
    phase: descent
    position: {fix: ENE30, alt_ft: 12000}
    heading_mag_deg: 197
    ias_kt: 250
    mass_fraction: 0.41
    spawn_s: 810
    cleared_alt_ft: 4000
    route: [{fix: CL20, ias_kt: 210}, {fix: CL12}]
    commands:
      - {t_s: 1074, approach: 27L}
  - callsign: ARR11
    type: A320
    phase: descent
    position: {fix: E28, alt_ft: 11000}
    heading_mag_deg: 272
    ias_kt: 250
    mass_fraction: 0.44
    spawn_s: 900
    cleared_alt_ft: 4000
    route: [{fix: CL20, ias_kt: 210}, {fix: CL12}]
    commands:
      - {t_s: 1033, approach: 27L}
  - callsign: ARR12
    type: B738
    phase: descent
    position: {fix: ESE30, alt_ft: 13000}
    heading_mag_deg: 347
    ias_kt: 250
    mass_fraction: 0.47
    spawn_s: 990
    cleared_alt_ft: 4000
    route: [{fix: CL20, ias_kt: 210}, {fix: CL12}]
    commands:
      - {t_s: 1254, approach: 27L}
  - callsign: ARR13
    type: E190
    phase: descent
    position: {fix: ENE30, alt_ft: 12000}
    heading_mag_deg: 197
    ias_kt: 250
    mass_fraction: 0.50
    spawn_s: 1080
    cleared_alt_ft: 4000
    route: [{fix: CL20, ias_kt: 210}, {fix: CL12}]
    commands:
      - {t_s: 1344, approach: 27L}
  - callsign: ARR14
    type: A332
    phase: descent
    position: {fix: E28, alt_ft: 11000}
    heading_mag_deg: 272
    ias_kt: 250
    mass_fraction: 0.53
    spawn_s: 1170
    cleared_alt_ft: 4000
    route: [{fix: CL20, ias_kt: 210}, {fix: CL12}]
    commands:
      - {t_s: 1303, approach: 27L}
  - callsign: ARR15
    type: B772
    phase: descent
    position: {fix: ESE30, alt_ft: 13000}
    heading_mag_deg: 347
    ias_kt: 250
    mass_fraction: 0.35
    spawn_s: 1260
    cleared_alt_ft: 4000
    route: [{fix: CL20, ias_kt: 210}, {fix: CL12}]
    commands:
      - {t_s: 1524, approach: 27L}
  - callsign: ARR16
    type: A321
    phase: descent
    position: {fix: ENE30, alt_ft: 12000}
    heading_mag_deg: 197
    ias_kt: 250
    mass_fraction: 0.38
    spawn_s: 1350
    cleared_alt_ft: 4000
    route: [{fix: CL20, ias_kt: 210}, {fix: CL12}]
    commands:
      - {t_s: 1614, approach: 27L}
  - callsign: ARR17
    type: B744
    phase: descent
    position: {fix: E28, alt_ft: 11000}
    heading_mag_deg: 272
    ias_kt: 250
    mass_fraction: 0.41
    spawn_s: 1440
    cleared_alt_ft: 4000
    route: [{fix: CL20, ias_kt: 210}, {fix: CL12}]
    commands:
      - {t_s: 1573, approach: 27L}
  - callsign: ARR18
    type: E75L
    phase: descent
    position: {fix: ESE30, alt_ft: 13000}
    heading_mag_deg: 347
    ias_kt: 250
    mass_fraction: 0.44
    spawn_s: 1530
    cleared_alt_ft: 4000
    route: [{fix: CL20, ias_kt: 210}, {fix: CL12}]
    commands:
      - {t_s: 1794, approach: 27L}
  - callsign: ARR19
    type: A319
    phase: descent
    position: {fix: ENE30, alt_ft: 12000}
    heading_mag_deg: 197
    ias_kt: 250
    mass_fraction: 0.47
    spawn_s: 1620
    cleared_alt_ft: 4000
    route: [{fix: CL20, ias_kt: 210}, {fix: CL12}]
    commands:
      - {t_s: 1884, approach: 27L}
  - callsign: ARR20
    type: B763
    phase: descent
    position: {fix: E28, alt_ft: 11000}
    heading_mag_deg: 272
    ias_kt: 250
    mass_fraction: 0.50
    spawn_s: 1710
    cleared_alt_ft: 4000
    route: [{fix: CL20, ias_kt: 210}, {fix: CL12}]
    commands:
      - {t_s: 1843, approach: 27L}
