name: En-route stream at FL350 (fleet-mix comparison)
# Twelve flights join one airway at ENTRY over 20 minutes and fly it eastbound, all at FL350,
# at their BADA cruise Mach (A320 about 441 kt TAS, B737 407 kt, B77W 484 kt). The seed gives
# spawn gaps of at least 59 s, so with a single type (all at one speed) no gap ever closes below
# 5 NM; a mix of speeds makes the faster ones run through the slower ones ahead: losses of
# separation. Compare mixes on the same traffic sample (spawn times, positions, headings):
#   viz-sim compare scenarios/mix_stream.yaml --mix a320=A320:1 \
#       --mix mixed=A320:0.5,B737:0.25,B77W:0.25 --out cmp --save cmp/compare.rrd
start: 2026-06-01T12:00:00Z
duration_s: 1800
dt_s: 1
origin: {lat_deg: 50.0, lon_deg: 8.0}
separation: {horizontal_nm: 5, vertical_ft: 1000, lookahead_s: 120}
fixes:
  ENTRY: {lat_deg: 50.0, lon_deg: 5.0}
  MIDPT: {lat_deg: 50.0, lon_deg: 8.0}
  EXIT: {lat_deg: 50.0, lon_deg: 13.0}
fleet:
  count: 12
  mix: {A320: 0.5, B737: 0.25, B77W: 0.25}
  spawn_window_s: [0, 1200]
  entry_fixes: [ENTRY]
  alt_ft: [35000, 35000]
  phase: cruise
  ias_kt: schedule
  heading: {toward: MIDPT}
  route: [MIDPT, EXIT]
  callsign_prefix: STR
  seed: 1945
