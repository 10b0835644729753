name: Saturated arrival stream onto EGLL 27L (one offered every 60 s for an hour)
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
  - callsign: SAT01
    type: A320
    phase: descent
    position: {fix: ENE30, alt_ft: 8000}
    heading_mag_deg: 197
    ias_kt: 250
    mass_fraction: 0.4
    spawn_s: 0
    cleared_alt_ft: 4000
    route: [{fix: CL20, ias_kt: 210}, {fix: CL12, alt_ft: 4000}]
    approach_at_route_end: 27L
  - callsign: SAT02
    type: B738
    phase: descent
    position: {fix: E28, alt_ft: 8000}
    heading_mag_deg: 272
    ias_kt: 250
    mass_fraction: 0.4
    spawn_s: 60
    cleared_alt_ft: 6000
    route: [{fix: CL20, ias_kt: 210}, {fix: CL12, alt_ft: 4000}]
    approach_at_route_end: 27L
  - callsign: SAT03
    type: E190
    phase: descent
    position: {fix: ESE30, alt_ft: 8000}
    heading_mag_deg: 337
    ias_kt: 250
    mass_fraction: 0.4
    spawn_s: 120
    cleared_alt_ft: 5000
    route: [{fix: CL20, ias_kt: 210}, {fix: CL12, alt_ft: 4000}]
    approach_at_route_end: 27L
  - callsign: SAT04
    type: A332
    phase: descent
    position: {fix: ENE30, alt_ft: 8000}
    heading_mag_deg: 197
    ias_kt: 250
    mass_fraction: 0.4
    spawn_s: 180
    cleared_alt_ft: 4000
    route: [{fix: CL20, ias_kt: 210}, {fix: CL12, alt_ft: 4000}]
    approach_at_route_end: 27L
  - callsign: SAT05
    type: B772
    phase: descent
    position: {fix: E28, alt_ft: 8000}
    heading_mag_deg: 272
    ias_kt: 250
    mass_fraction: 0.4
    spawn_s: 240
    cleared_alt_ft: 6000
    route: [{fix: CL20, ias_kt: 210}, {fix: CL12, alt_ft: 4000}]
    approach_at_route_end: 27L
  - callsign: SAT06
    type: A321
    phase: descent
    position: {fix: ESE30, alt_ft: 8000}
    heading_mag_deg: 337
    ias_kt: 250
    mass_fraction: 0.4
    spawn_s: 300
    cleared_alt_ft: 5000
    route: [{fix: CL20, ias_kt: 210}, {fix: CL12, alt_ft: 4000}]
    approach_at_route_end: 27L
  - callsign: SAT07
    type: B744
    phase: descent
    position: {fix: ENE30, alt_ft: 8000}
    heading_mag_deg: 197
    ias_kt: 250
    mass_fraction: 0.4
    spawn_s: 360
    cleared_alt_ft: 4000
    route: [{fix: CL20, ias_kt: 210}, {fix: CL12, alt_ft: 4000}]
    approach_at_route_end: 27L
  - callsign: SAT08
    type: E75L
    phase: descent
    position: {fix: E28, alt_ft: 8000}
    heading_mag_deg: 272
    ias_kt: 250
    mass_fraction: 0.4
    spawn_s: 420
    cleared_alt_ft: 6000
    route: [{fix: CL20, ias_kt: 210}, {fix: CL12, alt_ft: 4000}]
    approach_at_route_end: 27L
  - callsign: SAT09
    type: A319
    phase: descent
    position: {fix: ESE30, alt_ft: 8000}
    heading_mag_deg: 337
    ias_kt: 250
    mass_fraction: 0.4
    spawn_s: 480
    cleared_alt_ft: 5000
    route: [{fix: CL20, ias_kt: 210}, {fix: CL12, alt_ft: 4000}]
    approach_at_route_end: 27L
  - callsign: SAT10
    type: B763
    phase: descent
    position: {fix: ENE30, alt_ft: 9000}
    heading_mag_deg: 197
    ias_kt: 250
    mass_fraction: 0.4
    spawn_s: 540
    cleared_alt_ft: 4000
    route: [{fix: CL20, ias_kt: 210}, {fix: CL12, alt_ft: 4000}]
    approach_at_route_end: 27L
  - callsign: SAT11
    type: A320
    phase: descent
    position: {fix: E28, alt_ft: 9000}
    heading_mag_deg: 272
    ias_kt: 250
    mass_fraction: 0.4
    spawn_s: 600
    cleared_alt_ft: 6000
    route: [{fix: CL20, ias_kt: 210}, {fix: CL12, alt_ft: 4000}]
    approach_at_route_end: 27L
  - callsign: SAT12
    type: B738
    phase: descent
    position: {fix: ESE30, alt_ft: 9000}
    heading_mag_deg: 337
    ias_kt: 250
    mass_fraction: 0.4
    spawn_s: 660
    cleared_alt_ft: 5000
    route: [{fix: CL20, ias_kt: 210}, {fix: CL12, alt_ft: 4000}]
    approach_at_route_end: 27L
  - callsign: SAT13
    type: E190
    phase: descent
    position: {fix: ENE30, alt_ft: 9000}
    heading_mag_deg: 197
    ias_kt: 250
    mass_fraction: 0.4
    spawn_s: 720
    cleared_alt_ft: 4000
    route: [{fix: CL20, ias_kt: 210}, {fix: CL12, alt_ft: 4000}]
    approach_at_route_end: 27L
  - callsign: SAT14
    type: A332
    phase: descent
    position: {fix: E28, alt_ft: 9000}
    heading_mag_deg: 272
    ias_kt: 250
    mass_fraction: 0.4
    spawn_s: 780
    cleared_alt_ft: 6000
    route: [{fix: CL20, ias_kt: 210}, {fix: CL12, alt_ft: 4000}]
    approach_at_route_end: 27L
  - callsign: SAT15
    type: B772
    phase: descent
    position: {fix: ESE30, alt_ft: 9000}
    heading_mag_deg: 337
    ias_kt: 250
    mass_fraction: 0.4
    spawn_s: 840
    cleared_alt_ft: 5000
    route: [{fix: CL20, ias_kt: 210}, {fix: CL12, alt_ft: 4000}]
    approach_at_route_end: 27L
  - callsign: SAT16
    type: A321
    phase: descent
    position: {fix: ENE30, alt_ft: 9000}
    heading_mag_deg: 197
    ias_kt: 250
    mass_fraction: 0.4
    spawn_s: 900
    cleared_alt_ft: 4000
    route: [{fix: CL20, ias_kt: 210}, {fix: CL12, alt_ft: 4000}]
    approach_at_route_end: 27L
  - callsign: SAT17
    type: B744
    phase: descent
    position: {fix: E28, alt_ft: 9000}
    heading_mag_deg: 272
    ias_kt: 250
    mass_fraction: 0.4
    spawn_s: 960
    cleared_alt_ft: 6000
    route: [{fix: CL20, ias_kt: 210}, {fix: CL12, alt_ft: 4000}]
    approach_at_route_end: 27L
  - callsign: SAT18
    type: E75L
    phase: descent
    position: {fix: ESE30, alt_ft: 9000}
    heading_mag_deg: 337
    ias_kt: 250
    mass_fraction: 0.4
    spawn_s: 1020
    cleared_alt_ft: 5000
    route: [{fix: CL20, ias_kt: 210}, {fix: CL12, alt_ft: 4000}]
    approach_at_route_end: 27L
  - callsign: SAT19
    type: A319
    phase: descent
    position: {fix: ENE30, alt_ft: 10000}
    heading_mag_deg: 197
    ias_kt: 250
    mass_fraction: 0.4
    spawn_s: 1080
    cleared_alt_ft: 4000
    route: [{fix: CL20, ias_kt: 210}, {fix: CL12, alt_ft: 4000}]
    approach_at_route_end: 27L
  - callsign: SAT20
    type: B763
    phase: descent
    position: {fix: E28, alt_ft: 10000}
    heading_mag_deg: 272
    ias_kt: 250
    mass_fraction: 0.4
    spawn_s: 1140
    cleared_alt_ft: 6000
    route: [{fix: CL20, ias_kt: 210}, {fix: CL12, alt_ft: 4000}]
    approach_at_route_end: 27L
  - callsign: SAT21
    type: A320
    phase: descent
    position: {fix: ESE30, alt_ft: 10000}
    heading_mag_deg: 337
    ias_kt: 250
    mass_fraction: 0.4
    spawn_s: 1200
    cleared_alt_ft: 5000
    route: [{fix: CL20, ias_kt: 210}, {fix: CL12, alt_ft: 4000}]
    approach_at_route_end: 27L
  - callsign: SAT22
    type: B738
    phase: descent
    position: {fix: ENE30, alt_ft: 10000}
    heading_mag_deg: 197
    ias_kt: 250
    mass_fraction: 0.4
    spawn_s: 1260
    cleared_alt_ft: 4000
    route: [{fix: CL20, ias_kt: 210}, {fix: CL12, alt_ft: 4000}]
    approach_at_route_end: 27L
  - callsign: SAT23
    type: E190
    phase: descent
    position: {fix: E28, alt_ft: 10000}
    heading_mag_deg: 272
    ias_kt: 250
    mass_fraction: 0.4
    spawn_s: 1320
    cleared_alt_ft: 6000
    route: [{fix: CL20, ias_kt: 210}, {fix: CL12, alt_ft: 4000}]
    approach_at_route_end: 27L
  - callsign: SAT24
    type: A332
    phase: descent
    position: {fix: ESE30, alt_ft: 10000}
    heading_mag_deg: 337
    ias_kt: 250
    mass_fraction: 0.4
    spawn_s: 1380
    cleared_alt_ft: 5000
    route: [{fix: CL20, ias_kt: 210}, {fix: CL12, alt_ft: 4000}]
    approach_at_route_end: 27L
  - callsign: SAT25
    type: B772
    phase: descent
    position: {fix: ENE30, alt_ft: 10000}
    heading_mag_deg: 197
    ias_kt: 250
    mass_fraction: 0.4
    spawn_s: 1440
    cleared_alt_ft: 4000
    route: [{fix: CL20, ias_kt: 210}, {fix: CL12, alt_ft: 4000}]
    approach_at_route_end: 27L
  - callsign: SAT26
    type: A321
    phase: descent
    position: {fix: E28, alt_ft: 10000}
    heading_mag_deg: 272
    ias_kt: 250
    mass_fraction: 0.4
    spawn_s: 1500
    cleared_alt_ft: 6000
    route: [{fix: CL20, ias_kt: 210}, {fix: CL12, alt_ft: 4000}]
    approach_at_route_end: 27L
  - callsign: SAT27
    type: B744
    phase: descent
    position: {fix: ESE30, alt_ft: 10000}
    heading_mag_deg: 337
    ias_kt: 250
    mass_fraction: 0.4
    spawn_s: 1560
    cleared_alt_ft: 5000
    route: [{fix: CL20, ias_kt: 210}, {fix: CL12, alt_ft: 4000}]
    approach_at_route_end: 27L
  - callsign: SAT28
    type: E75L
    phase: descent
    position: {fix: ENE30, alt_ft: 11000}
    heading_mag_deg: 197
    ias_kt: 250
    mass_fraction: 0.4
    spawn_s: 1620
    cleared_alt_ft: 4000
    route: [{fix: CL20, ias_kt: 210}, {fix: CL12, alt_ft: 4000}]
    approach_at_route_end: 27L
  - callsign: SAT29
    type: A319
    phase: descent
    position: {fix: E28, alt_ft: 11000}
    heading_mag_deg: 272
    ias_kt: 250
    mass_fraction: 0.4
    spawn_s: 1680
    cleared_alt_ft: 6000
    route: [{fix: CL20, ias_kt: 210}, {fix: CL12, alt_ft: 4000}]
    approach_at_route_end: 27L
  - callsign: SAT30
    type: B763
    phase: descent
    position: {fix: ESE30, alt_ft: 11000}
    heading_mag_deg: 337
    ias_kt: 250
    mass_fraction: 0.4
    spawn_s: 1740
    cleared_alt_ft: 5000
    route: [{fix: CL20, ias_kt: 210}, {fix: CL12, alt_ft: 4000}]
    approach_at_route_end: 27L
  - callsign: SAT31
    type: A320
    phase: descent
    position: {fix: ENE30, alt_ft: 11000}
    heading_mag_deg: 197
    ias_kt: 250
    mass_fraction: 0.4
    spawn_s: 1800
    cleared_alt_ft: 4000
    route: [{fix: CL20, ias_kt: 210}, {fix: CL12, alt_ft: 4000}]
    approach_at_route_end: 27L
  - callsign: SAT32
    type: B738
    phase: descent
    position: {fix: E28, alt_ft: 11000}
    heading_mag_deg: 272
    ias_kt: 250
    mass_fraction: 0.4
    spawn_s: 1860
    cleared_alt_ft: 6000
    route: [{fix: CL20, ias_kt: 210}, {fix: CL12, alt_ft: 4000}]
    approach_at_route_end: 27L
  - callsign: SAT33
    type: E190
    phase: descent
    position: {fix: ESE30, alt_ft: 11000}
    heading_mag_deg: 337
    ias_kt: 250
    mass_fraction: 0.4
    spawn_s: 1920
    cleared_alt_ft: 5000
    route: [{fix: CL20, ias_kt: 210}, {fix: CL12, alt_ft: 4000}]
    approach_at_route_end: 27L
  - callsign: SAT34
    type: A332
    phase: descent
    position: {fix: ENE30, alt_ft: 11000}
    heading_mag_deg: 197
    ias_kt: 250
    mass_fraction: 0.4
    spawn_s: 1980
    cleared_alt_ft: 4000
    route: [{fix: CL20, ias_kt: 210}, {fix: CL12, alt_ft: 4000}]
    approach_at_route_end: 27L
  - callsign: SAT35
    type: B772
    phase: descent
    position: {fix: E28, alt_ft: 11000}
    heading_mag_deg: 272
    ias_kt: 250
    mass_fraction: 0.4
    spawn_s: 2040
    cleared_alt_ft: 6000
    route: [{fix: CL20, ias_kt: 210}, {fix: CL12, alt_ft: 4000}]
    approach_at_route_end: 27L
  - callsign: SAT36
    type: A321
    phase: descent
    position: {fix: ESE30, alt_ft: 11000}
    heading_mag_deg: 337
    ias_kt: 250
    mass_fraction: 0.4
    spawn_s: 2100
    cleared_alt_ft: 5000
    route: [{fix: CL20, ias_kt: 210}, {fix: CL12, alt_ft: 4000}]
    approach_at_route_end: 27L
  - callsign: SAT37
    type: B744
    phase: descent
    position: {fix: ENE30, alt_ft: 12000}
    heading_mag_deg: 197
    ias_kt: 250
    mass_fraction: 0.4
    spawn_s: 2160
    cleared_alt_ft: 4000
    route: [{fix: CL20, ias_kt: 210}, {fix: CL12, alt_ft: 4000}]
    approach_at_route_end: 27L
  - callsign: SAT38
    type: E75L
    phase: descent
    position: {fix: E28, alt_ft: 12000}
    heading_mag_deg: 272
    ias_kt: 250
    mass_fraction: 0.4
    spawn_s: 2220
    cleared_alt_ft: 6000
    route: [{fix: CL20, ias_kt: 210}, {fix: CL12, alt_ft: 4000}]
    approach_at_route_end: 27L
  - callsign: SAT39
    type: A319
    phase: descent
    position: {fix: ESE30, alt_ft: 12000}
    heading_mag_deg: 337
    ias_kt: 250
    mass_fraction: 0.4
    spawn_s: 2280
    cleared_alt_ft: 5000
    route: [{fix: CL20, ias_kt: 210}, {fix: CL12, alt_ft: 4000}]
    approach_at_route_end: 27L
  - callsign: SAT40
    type: B763
    phase: descent
    position: {fix: ENE30, alt_ft: 12000}
    heading_mag_deg: 197
    ias_kt: 250
    mass_fraction: 0.4
    spawn_s: 2340
    cleared_alt_ft: 4000
    route: [{fix: CL20, ias_kt: 210}, {fix: CL12, alt_ft: 4000}]
    approach_at_route_end: 27L
  - callsign: SAT41
    type: A320
    phase: descent
    position: {fix: E28, alt_ft: 12000}
    heading_mag_deg: 272
    ias_kt: 250
    mass_fraction: 0.4
    spawn_s: 2400
    cleared_alt_ft: 6000
    route: [{fix: CL20, ias_kt: 210}, {fix: CL12, alt_ft: 4000}]
    approach_at_route_end: 27L
  - callsign: SAT42
    type: B738
    phase: descent
    position: {fix: ESE30, alt_ft: 12000}
    heading_mag_deg: 337
    ias_kt: 250
    mass_fraction: 0.4
    spawn_s: 2460
    cleared_alt_ft: 5000
    route: [{fix: CL20, ias_kt: 210}, {fix: CL12, alt_ft: 4000}]
    approach_at_route_end: 27L
  - callsign: SAT43
    type: E190
    phase: descent
    position: {fix: ENE30, alt_ft: 12000}
    heading_mag_deg: 197
    ias_kt: 250
    mass_fraction: 0.4
    spawn_s: 2520
    cleared_alt_ft: 4000
    route: [{fix: CL20, ias_kt: 210}, {fix: CL12, alt_ft: 4000}]
    approach_at_route_end: 27L
  - callsign: SAT44
    type: A332
    phase: descent
    position: {fix: E28, alt_ft: 12000}
    heading_mag_deg: 272
    ias_kt: 250
    mass_fraction: 0.4
    spawn_s: 2580
    cleared_alt_ft: 6000
    route: [{fix: CL20, ias_kt: 210}, {fix: CL12, alt_ft: 4000}]
    approach_at_route_end: 27L
  - callsign: SAT45
    type: B772
    phase: descent
    position: {fix: ESE30, alt_ft: 12000}
    heading_mag_deg: 337
    ias_kt: 250
    mass_fraction: 0.4
    spawn_s: 2640
    cleared_alt_ft: 5000
    route: [{fix: CL20, ias_kt: 210}, {fix: CL12, alt_ft: 4000}]
    approach_at_route_end: 27L
  - callsign: SAT46
    type: A321
    phase: descent
    position: {fix: ENE30, alt_ft: 13000}
    heading_mag_deg: 197
    ias_kt: 250
    mass_fraction: 0.4
    spawn_s: 2700
    cleared_alt_ft: 4000
    route: [{fix: CL20, ias_kt: 210}, {fix: CL12, alt_ft: 4000}]
    approach_at_route_end: 27L
  - callsign: SAT47
    type: B744
    phase: descent
    position: {fix: E28, alt_ft: 13000}
    heading_mag_deg: 272
    ias_kt: 250
    mass_fraction: 0.4
    spawn_s: 2760
    cleared_alt_ft: 6000
    route: [{fix: CL20, ias_kt: 210}, {fix: CL12, alt_ft: 4000}]
    approach_at_route_end: 27L
  - callsign: SAT48
    type: E75L
    phase: descent
    position: {fix: ESE30, alt_ft: 13000}
    heading_mag_deg: 337
    ias_kt: 250
    mass_fraction: 0.4
    spawn_s: 2820
    cleared_alt_ft: 5000
    route: [{fix: CL20, ias_kt: 210}, {fix: CL12, alt_ft: 4000}]
    approach_at_route_end: 27L
  - callsign: SAT49
    type: A319
    phase: descent
    position: {fix: ENE30, alt_ft: 13000}
    heading_mag_deg: 197
    ias_kt: 250
    mass_fraction: 0.4
    spawn_s: 2880
    cleared_alt_ft: 4000
    route: [{fix: CL20, ias_kt: 210}, {fix: CL12, alt_ft: 4000}]
    approach_at_route_end: 27L
  - callsign: SAT50
    type: B763
    phase: descent
    position: {fix: E28, alt_ft: 13000}
    heading_mag_deg: 272
    ias_kt: 250
    mass_fraction: 0.4
    spawn_s: 2940
    cleared_alt_ft: 6000
    route: [{fix: CL20, ias_kt: 210}, {fix: CL12, alt_ft: 4000}]
    approach_at_route_end: 27L
  - callsign: SAT51
    type: A320
    phase: descent
    position: {fix: ESE30, alt_ft: 13000}
    heading_mag_deg: 337
    ias_kt: 250
    mass_fraction: 0.4
    spawn_s: 3000
    cleared_alt_ft: 5000
    route: [{fix: CL20, ias_kt: 210}, {fix: CL12, alt_ft: 4000}]
    approach_at_route_end: 27L
  - callsign: SAT52
    type: B738
    phase: descent
    position: {fix: ENE30, alt_ft: 13000}
    heading_mag_deg: 197
    ias_kt: 250
    mass_fraction: 0.4
    spawn_s: 3060
    cleared_alt_ft: 4000
    route: [{fix: CL20, ias_kt: 210}, {fix: CL12, alt_ft: 4000}]
    approach_at_route_end: 27L
  - callsign: SAT53
    type: E190
    phase: descent
    position: {fix: E28, alt_ft: 13000}
    heading_mag_deg: 272
    ias_kt: 250
    mass_fraction: 0.4
    spawn_s: 3120
    cleared_alt_ft: 6000
    route: [{fix: CL20, ias_kt: 210}, {fix: CL12, alt_ft: 4000}]
    approach_at_route_end: 27L
  - callsign: SAT54
    type: A332
    phase: descent
    position: {fix: ESE30, alt_ft: 13000}
    heading_mag_deg: 337
    ias_kt: 250
    mass_fraction: 0.4
    spawn_s: 3180
    cleared_alt_ft: 5000
    route: [{fix: CL20, ias_kt: 210}, {fix: CL12, alt_ft: 4000}]
    approach_at_route_end: 27L
  - callsign: SAT55
    type: B772
    phase: descent
    position: {fix: ENE30, alt_ft: 14000}
    heading_mag_deg: 197
    ias_kt: 250
    mass_fraction: 0.4
    spawn_s: 3240
    cleared_alt_ft: 4000
    route: [{fix: CL20, ias_kt: 210}, {fix: CL12, alt_ft: 4000}]
    approach_at_route_end: 27L
  - callsign: SAT56
    type: A321
    phase: descent
    position: {fix: E28, alt_ft: 14000}
    heading_mag_deg: 272
    ias_kt: 250
    mass_fraction: 0.4
    spawn_s: 3300
    cleared_alt_ft: 6000
    route: [{fix: CL20, ias_kt: 210}, {fix: CL12, alt_ft: 4000}]
    approach_at_route_end: 27L
  - callsign: SAT57
    type: B744
    phase: descent
    position: {fix: ESE30, alt_ft: 14000}
    heading_mag_deg: 337
    ias_kt: 250
    mass_fraction: 0.4
    spawn_s: 3360
    cleared_alt_ft: 5000
    route: [{fix: CL20, ias_kt: 210}, {fix: CL12, alt_ft: 4000}]
    approach_at_route_end: 27L
  - callsign: SAT58
    type: E75L
    phase: descent
    position: {fix: ENE30, alt_ft: 14000}
    heading_mag_deg: 197
    ias_kt: 250
    mass_fraction: 0.4
    spawn_s: 3420
    cleared_alt_ft: 4000
    route: [{fix: CL20, ias_kt: 210}, {fix: CL12, alt_ft: 4000}]
    approach_at_route_end: 27L
  - callsign: SAT59
    type: A319
    phase: descent
    position: {fix: E28, alt_ft: 14000}
    heading_mag_deg: 272
    ias_kt: 250
    mass_fraction: 0.4
    spawn_s: 3480
    cleared_alt_ft: 6000
    route: [{fix: CL20, ias_kt: 210}, {fix: CL12, alt_ft: 4000}]
    approach_at_route_end: 27L
  - callsign: SAT60
    type: B763
    phase: descent
    position: {fix: ESE30, alt_ft: 14000}
    heading_mag_deg: 337
    ias_kt: 250
    mass_fraction: 0.4
    spawn_s: 3540
    cleared_alt_ft: 5000
    route: [{fix: CL20, ias_kt: 210}, {fix: CL12, alt_ft: 4000}]
    approach_at_route_end: 27L
