name: En-route crossing traffic FL330-FL370
# Two streams cross at right angles over XING at FL330, FL350 and FL370, mixed types in cruise at
# their BADA cruise Mach. Pairs on the same level are timed to meet: losses of separation.
start: 2026-06-01T12:00:00Z
duration_s: 1800
dt_s: 1
origin: {lat_deg: 50.0, lon_deg: 8.0}
separation: {horizontal_nm: 5, vertical_ft: 1000, lookahead_s: 120}
fixes:
  XING: {lat_deg: 50.0, lon_deg: 8.0}
  W120: {lat_deg: 49.95848, lon_deg: 4.89244}
  E120: {lat_deg: 49.95848, lon_deg: 11.10756}
  N120: {lat_deg: 51.99865, lon_deg: 8.0}
  S120: {lat_deg: 48.00135, lon_deg: 8.0}
flights:
  - callsign: EB01
    type: A320
    phase: cruise
    position: {lat_deg: 49.98962, lon_deg: 6.44555, alt_ft: 33000}
    heading_mag_deg: 88
    ias_kt: schedule
    route: [{fix: XING}, {fix: E120}]
  - callsign: NB01
    type: B789
    phase: cruise
    position: {lat_deg: 49.00067, lon_deg: 8.0, alt_ft: 33000}
    heading_mag_deg: 358
    ias_kt: schedule
    route: [{fix: XING}, {fix: N120}]
  - callsign: EB02
    type: B738
    phase: cruise
    position: {lat_deg: 49.98378, lon_deg: 6.05709, alt_ft: 35000}
    heading_mag_deg: 88
    ias_kt: schedule
    route: [{fix: XING}, {fix: E120}]
  - callsign: NB02
    type: A321
    phase: cruise
    position: {lat_deg: 48.60094, lon_deg: 8.0, alt_ft: 35000}
    heading_mag_deg: 358
    ias_kt: schedule
    route: [{fix: XING}, {fix: N120}]
  - callsign: EB03
    type: A332
    phase: cruise
    position: {lat_deg: 49.97664, lon_deg: 5.66874, alt_ft: 37000}
    heading_mag_deg: 88
    ias_kt: schedule
    route: [{fix: XING}, {fix: E120}]
  - callsign: NB03
    type: E195
    phase: cruise
    position: {lat_deg: 48.35111, lon_deg: 8.0, alt_ft: 37000}
    heading_mag_deg: 358
    ias_kt: schedule
    route: [{fix: XING}, {fix: N120}]
  - callsign: EB04
    type: B77W
    phase: cruise
    position: {lat_deg: 49.96821, lon_deg: 5.28052, alt_ft: 33000}
    heading_mag_deg: 88
    ias_kt: schedule
    route: [{fix: XING}, {fix: E120}]
  - callsign: NB04
    type: B752
    phase: cruise
    position: {lat_deg: 48.10128, lon_deg: 8.0, alt_ft: 33000}
    heading_mag_deg: 358
    ias_kt: schedule
    route: [{fix: XING}, {fix: N120}]
  - callsign: EB05
    type: A359
    phase: cruise
    position: {lat_deg: 49.95848, lon_deg: 4.89244, alt_ft: 35000}
    heading_mag_deg: 88
    ias_kt: schedule
    route: [{fix: XING}, {fix: E120}]
  - callsign: NB05
    type: A388
    phase: cruise
    position: {lat_deg: 48.00135, lon_deg: 8.0, alt_ft: 35000}
    heading_mag_deg: 358
    ias_kt: schedule
    route: [{fix: XING}, {fix: N120}]
  - callsign: EB06
    type: B744
    phase: cruise
    position: {lat_deg: 49.94746, lon_deg: 4.50453, alt_ft: 37000}
    heading_mag_deg: 88
    ias_kt: schedule
    route: [{fix: XING}, {fix: E120}]
  - callsign: NB06
    type: A333
    phase: cruise
    position: {lat_deg: 47.60162, lon_deg: 8.0, alt_ft: 37000}
    heading_mag_deg: 358
    ias_kt: schedule
    route: [{fix: XING}, {fix: N120}]
  - callsign: EB07
    type: A320
    phase: cruise
    position: {lat_deg: 49.93514, lon_deg: 4.1168, alt_ft: 33000}
    heading_mag_deg: 88
    ias_kt: schedule
    route: [{fix: XING}, {fix: E120}]
  - callsign: NB07
    type: B789
    phase: cruise
    position: {lat_deg: 47.35179, lon_deg: 8.0, alt_ft: 33000}
    heading_mag_deg: 358
    ias_kt: schedule
    route: [{fix: XING}, {fix: N120}]
  - callsign: EB08
    type: B738
    phase: cruise
    position: {lat_deg: 49.92153, lon_deg: 3.72929, alt_ft: 35000}
    heading_mag_deg: 88
    ias_kt: schedule
    route: [{fix: XING}, {fix: E120}]
  - callsign: NB08
    type: A321
    phase: cruise
    position: {lat_deg: 47.10195, lon_deg: 8.0, alt_ft: 35000}
    heading_mag_deg: 358
    ias_kt: schedule
    route: [{fix: XING}, {fix: N120}]
  - callsign: EB09
    type: A332
    phase: cruise
    position: {lat_deg: 49.90664, lon_deg: 3.342, alt_ft: 37000}
    heading_mag_deg: 88
    ias_kt: schedule
    route: [{fix: XING}, {fix: E120}]
  - callsign: NB09
    type: E195
    phase: cruise
    position: {lat_deg: 47.00202, lon_deg: 8.0, alt_ft: 37000}
    heading_mag_deg: 358
    ias_kt: schedule
    route: [{fix: XING}, {fix: N120}]
  - callsign: EB10
    type: B77W
    phase: cruise
    position: {lat_deg: 49.89045, lon_deg: 2.95496, alt_ft: 33000}
    heading_mag_deg: 88
    ias_kt: schedule
    route: [{fix: XING}, {fix: E120}]
  - callsign: NB10
    type: B752
    phase: cruise
    position: {lat_deg: 46.60229, lon_deg: 8.0, alt_ft: 33000}
    heading_mag_deg: 358
    ias_kt: schedule
    route: [{fix: XING}, {fix: N120}]
  - callsign: EB11
    type: A359
    phase: cruise
    position: {lat_deg: 49.87298, lon_deg: 2.5682, alt_ft: 35000}
    heading_mag_deg: 88
    ias_kt: schedule
    route: [{fix: XING}, {fix: E120}]
  - callsign: NB11
    type: A388
    phase: cruise
    position: {lat_deg: 46.35246, lon_deg: 8.0, alt_ft: 35000}
    heading_mag_deg: 358
    ias_kt: schedule
    route: [{fix: XING}, {fix: N120}]
  - callsign: EB12
    type: B744
    phase: cruise
    position: {lat_deg: 49.85422, lon_deg: 2.18172, alt_ft: 37000}
    heading_mag_deg: 88
    ias_kt: schedule
    route: [{fix: XING}, {fix: E120}]
  - callsign: NB12
    type: A333
    phase: cruise
    position: {lat_deg: 46.10263, lon_deg: 8.0, alt_ft: 37000}
    heading_mag_deg: 358
    ias_kt: schedule
    route: [{fix: XING}, {fix: N120}]
