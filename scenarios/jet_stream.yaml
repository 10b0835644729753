name: Through a jet stream (generated weather)
# Eastbound traffic rides the jet along 50 N at FL340-FL360, westbound traffic fights it, and a
# northbound stream crosses it: same scenario geometry as a calm day would have, but the ground
# speeds, times over the fixes, fuel and conflicts follow the wind and temperature of the field.
# The field is GENERATED (an analytic jet stream, scenarios/weather/generate.py), not ERA5 or GFS.
start: 2026-06-01T12:00:00Z
duration_s: 2700
dt_s: 1
origin: {lat_deg: 50.0, lon_deg: 8.0}
weather: {file: weather/jet_stream.nc}
separation: {horizontal_nm: 5, vertical_ft: 1000, lookahead_s: 120}
fixes:
  WEST: {lat_deg: 50.0, lon_deg: 2.0}
  XING: {lat_deg: 50.0, lon_deg: 8.0}
  EAST: {lat_deg: 50.0, lon_deg: 15.0}
  SOUTH: {lat_deg: 46.5, lon_deg: 8.0}
  NORTH: {lat_deg: 54.0, lon_deg: 8.0}
flights:
  - {callsign: EB01, type: A320, phase: cruise, position: {fix: WEST, alt_ft: 35000}, heading_mag_deg: 88,
     ias_kt: schedule, route: [{fix: XING}, {fix: EAST}]}
  - {callsign: EB02, type: B738, phase: cruise, position: {lat_deg: 50.0, lon_deg: 3.0, alt_ft: 34000},
     heading_mag_deg: 88, ias_kt: schedule, route: [{fix: XING}, {fix: EAST}]}
  - {callsign: EB03, type: A332, phase: cruise, position: {lat_deg: 50.0, lon_deg: 2.5, alt_ft: 36000},
     heading_mag_deg: 88, ias_kt: schedule, route: [{fix: XING}, {fix: EAST}], spawn_s: 300}
  - {callsign: EB04, type: B772, phase: cruise, position: {fix: WEST, alt_ft: 35000}, heading_mag_deg: 88,
     ias_kt: schedule, route: [{fix: XING}, {fix: EAST}], spawn_s: 600}
  - {callsign: WB01, type: A321, phase: cruise, position: {fix: EAST, alt_ft: 36000}, heading_mag_deg: 268,
     ias_kt: schedule, route: [{fix: XING}, {fix: WEST}]}
  - {callsign: WB02, type: E190, phase: cruise, position: {lat_deg: 50.0, lon_deg: 14.0, alt_ft: 34000},
     heading_mag_deg: 268, ias_kt: schedule, route: [{fix: XING}, {fix: WEST}]}
  - {callsign: WB03, type: B744, phase: cruise, position: {fix: EAST, alt_ft: 36000}, heading_mag_deg: 268,
     ias_kt: schedule, route: [{fix: XING}, {fix: WEST}], spawn_s: 400}
  - {callsign: NB01, type: A320, phase: cruise, position: {fix: SOUTH, alt_ft: 35000}, heading_mag_deg: 358,
     ias_kt: schedule, route: [{fix: XING}, {fix: NORTH}]}
  - {callsign: NB02, type: B738, phase: cruise, position: {lat_deg: 47.0, lon_deg: 8.0, alt_ft: 33000},
     heading_mag_deg: 358, ias_kt: schedule, route: [{fix: XING}, {fix: NORTH}], spawn_s: 200}
  - {callsign: NB03, type: A332, phase: cruise, position: {fix: SOUTH, alt_ft: 37000}, heading_mag_deg: 358,
     ias_kt: schedule, route: [{fix: XING}, {fix: NORTH}], spawn_s: 500}
  - {callsign: DEP1, type: A320, phase: climb, position: {lat_deg: 49.8, lon_deg: 4.0, alt_ft: 6000},
     heading_mag_deg: 88, ias_kt: schedule, cleared_alt_ft: 33000, route: [{fix: XING}, {fix: EAST}]}
  - {callsign: ARR1, type: B738, phase: descent, position: {lat_deg: 50.2, lon_deg: 13.0, alt_ft: 36000},
     heading_mag_deg: 268, ias_kt: schedule, cleared_alt_ft: 10000, route: [{fix: XING}, {fix: WEST}]}
