# The Mars rock scenario of thesis §7.2: "a Mars rover has one day to model a rock with an
# arm-mounted camera. It can drive around the rock (turntable rotation), or it can raise or
# lower its arm (tripod angle change) to achieve different view angles", with sun vectors
# "over a single Mars day at approximately 4-minute increments, using SPICE", and the
# Table 7.1 limits.
# The rock is the SYNTHETIC sites/mesh-rock.ply scaled by 0.43 to about 0.30 m × 0.26 m
# across and 0.19 m tall (the thesis's lava rock is a lab sample; its LIDAR model is not
# reproduced). Camera positions: six arm stations around the rock, 0.6 m from its centre
# (where the rover parks and reaches out), each with the arm low (camera 0.30 m above the
# ground) and raised (0.45 m) — two listed positions at the same ground point whose
# `camera_heights_m` differ; moving between them is 0 m of driving. The two heights see the
# rock about 12° apart, inside Table 7.1's 5–15° relative view window, so a station can
# make a stereo pair; the stations are 60° apart, too far for one. (0.25 m and 0.6 m were
# 26° apart: no face could get a valid pair, and `pvt world` said achievable 15.5 of 31.)
# Window: 10:00–14:00 local true solar time on 2027-03-01 near Gale (4.59° S, 137.44° E),
# the middle of the sol when rovers do arm work (power and warm actuators) and the sun is
# high enough (> 45°) to light the rock's sides at the Table 7.1 illumination angles
# (36–78° from a face normal). `pvt sun mars-rock --from 2027-03-01T00:00Z --to
# 2027-03-01T20:00Z` gives sunrise 04:25 UTC and sunset 16:28 UTC, so local noon is about
# 10:26 UTC; four Mars hours (4 × 3,699 s = 14,796 s) from 08:23 UTC, in 60 divisions of
# 246.6 s (≈ 4.1 min).
name: mars-rock
description: Thesis §7.2 Mars rock — arm-camera stations at two heights, 4-minute divisions near Gale, SPICE sun
body: mars
location: {lat_deg: -4.59, lon_deg: 137.44}
mission:
  start: "2027-03-01T08:23:00Z"
  duration: 14796s
  divisions: 60
sun: {model: spice}
coarse_model: {type: mesh, path: mesh-rock.ply, scale: 0.43, voxel_m: 0.07, min_points: 20, samples: 20000}
positions:
  mode: list
  points: [[0.0, 0.6], [0.0, 0.6], [-0.52, 0.3], [-0.52, 0.3], [-0.52, -0.3], [-0.52, -0.3],
           [0.0, -0.6], [0.0, -0.6], [0.52, -0.3], [0.52, -0.3], [0.52, 0.3], [0.52, 0.3]]
  camera_heights_m: [0.3, 0.45, 0.3, 0.45, 0.3, 0.45, 0.3, 0.45, 0.3, 0.45, 0.3, 0.45]
rover:
  speed_mps: 0.02           # slow, careful repositioning next to a target
  min_approach_m: 0.3
  start: 0
  service_time: 60s         # arm move, focus and one image
camera:
  fov_deg: [34, 26]         # approximate: an arm-mounted close-up imager (MAHLI-like)
  pixels: [1600, 1200]
  height_m: 0.4             # unused here: camera_heights_m gives each position's height
thresholds: table-7.1
