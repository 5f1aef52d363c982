# The Mare Tranquillitatis pit, Moon. Sources: DESIGN §10 (about 8.34° N, 33.22° E; ~90–100 m
# inner pit, ~105 m deep). Approximate: a cylinder 100 m across and 105 m deep.
# Lunar day: sunrise 2027-01-12 11:51 UTC, sunset 2027-01-27 07:19 UTC (`pvt sun
# mare-tranquillitatis --from 2027-01-10T00:00Z --to 2027-01-30T00:00Z --step 1d`); the
# mission runs 14 days from ~12 h after sunrise.
name: mare-tranquillitatis
description: Mare Tranquillitatis pit, Moon — 100 m across, 105 m deep, SPICE sun
body: moon
location: {lat_deg: 8.34, lon_deg: 33.22}
mission:
  start: "2027-01-13T00:00:00Z"
  duration: 336h
  divisions: 14
sun: {model: spice}
coarse_model: {type: cylinder, radius_m: 50, depth_m: 105}
faces: {angular: 12, vertical: 4}
positions: {mode: synthesize, margin: 0.9}
rover:
  speed_mps: 0.05
  division_distance_m: 300
  min_approach_m: 2
  start: 0
  service_time: 60s
camera: {fov_deg: [60, 45], pixels: [1024, 768], height_m: 1.5}
thresholds: table-7.1
