# Meteor Crater (Barringer Crater), Arizona. Sources: DESIGN §10 (35.03° N, 111.02° W;
# 1.19 km across, ~170 m deep). Approximate: a circular rim (the real rim is squarish), rim
# elevation ~1,740 m, and the date (2026-06-21, a solstice day; 13:00–01:00 UTC is about
# 05:35–17:35 local mean solar time).
name: meteor-crater
description: Meteor Crater, Arizona — 1.19 km cylinder, 12 rim positions, 2-hour divisions, SPICE sun
body: earth
location: {lat_deg: 35.03, lon_deg: -111.02, elevation_m: 1740}
mission:
  start: "2026-06-21T13:00:00Z"
  duration: 12h
  divisions: 6
sun: {model: spice}
coarse_model: {type: cylinder, radius_m: 595, depth_m: 170}
faces: {angular: 12, vertical: 2}
positions: {mode: ring, count: 12, distance_from_edge_m: 30}
rover:
  speed_mps: 0.3
  min_approach_m: 20
  start: 0
  service_time: 5min
camera: {fov_deg: [60, 45], pixels: [2048, 1536], height_m: 1.5}
thresholds: table-7.1
