# The Lacus Mortis pit, Moon (thesis §6.1: a pit "of particular exploration interest, since
# it has a relatively shallow ramp"; its coarse model came from LRO NAC stereo). Sources:
# DESIGN §10 (about 44.96° N, 25.61° E). The thesis gives no dimensions: ~120 m across and
# ~50 m deep here are APPROXIMATE, and the ramp is not modelled (a cylinder).
# Lunar day: `pvt sun lacus-mortis --from 2027-01-01T00:00Z --to 2027-02-15T00:00Z` gives
# sunrise 2027-01-13 04:11 UTC and sunset 2027-01-27 21:48 UTC (docs/sun.md); the mission
# starts ~8 h after sunrise and runs 14 Earth days, one division a day.
name: lacus-mortis
description: Lacus Mortis pit, Moon — January 2027 lunar day, SPICE sun
body: moon
location: {lat_deg: 44.96, lon_deg: 25.61}
mission:
  start: "2027-01-13T12:00:00Z"
  duration: 336h
  divisions: 14
sun: {model: spice}
coarse_model: {type: cylinder, radius_m: 60, depth_m: 50}
faces: {angular: 12, vertical: 2}
positions: {mode: synthesize, margin: 0.9}
rover:
  speed_mps: 0.05
  division_distance_m: 300
  total_distance_m: 2000
  min_approach_m: 5
  start: 0
  service_time: 60s
camera: {fov_deg: [60, 45], pixels: [1024, 768], height_m: 1.5}
thresholds: table-7.1
