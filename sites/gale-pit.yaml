# A pit near Gale crater, Mars (4.59° S, 137.44° E planetocentric, east longitude; the
# Curiosity landing region). HYPOTHETICAL: no particular pit is modelled; 50 m across and
# 20 m deep are APPROXIMATE, chosen so that the walls get sun over a sol.
# Sol: sunrise 2027-03-01 04:25 UTC, sunset 16:28 UTC (`pvt sun gale-pit --from
# 2027-03-01T00:00Z --to 2027-03-01T20:00Z`); the mission runs 11 h from 35 min after sunrise.
name: gale-pit
description: A hypothetical pit near Gale crater, Mars — one sol, SPICE sun
body: mars
location: {lat_deg: -4.59, lon_deg: 137.44}
mission:
  start: "2027-03-01T05:00:00Z"
  duration: 11h
  divisions: 11
sun: {model: spice}
coarse_model: {type: cylinder, radius_m: 25, depth_m: 20}
faces: {angular: 12, vertical: 2}
positions: {mode: synthesize, margin: 0.9}
rover:
  speed_mps: 0.04
  min_approach_m: 3
  start: 0
  service_time: 60s
camera: {fov_deg: [60, 45], pixels: [1024, 768], height_m: 2.0}
thresholds: table-7.1
