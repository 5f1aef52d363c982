# The Marius Hills Hole, Moon. Sources: DESIGN §10 (about 14.09° N, 303.22° E = 56.78° W, the
# LROC-era position; ~58–65 m across, ~80 m deep). The SELENE-era 14.09° N, 303.31° E (quoted
# e.g. by Ashley et al. 2011, LPSC XLII abstract 2771) lies ~2.6 km further east and is not
# used. Approximate: a cylinder 60 m across and 80 m deep.
# Lunar day: sunrise 2027-01-19 21:38 UTC, sunset 2027-02-03 16:50 UTC (`pvt sun marius-hills
# --from 2027-01-15T00:00Z --to 2027-02-05T00:00Z --step 1d`); the mission runs 14 days from
# ~14 h after sunrise.
name: marius-hills
description: Marius Hills Hole, Moon — a deep 60 m pit, SPICE sun
body: moon
location: {lat_deg: 14.09, lon_deg: 303.22}
mission:
  start: "2027-01-20T12:00:00Z"
  duration: 336h
  divisions: 14
sun: {model: spice}
coarse_model: {type: cylinder, radius_m: 30, depth_m: 80}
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
