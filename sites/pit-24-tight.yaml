# The 24-face pit of thesis §6.3.2 (sites/pit-24.yaml) with a rover that can drive only
# 120 m in the whole mission and 60 m per division: routing, not visibility, now limits the
# value, so planners differ (docs/benchmarks.md, "Planners on the thesis sites").
# Radius and depth are not given for this scenario; these are chosen so that both rows get
# sun (approximate). The distance budgets are ours, not the thesis's.
name: pit-24-tight
description: pit-24 with tight distance budgets (120 m total, 60 m per division)
body: moon
location: {lat_deg: 45.0, lon_deg: 0.0}
mission:
  start_after_sunrise: 10h
  duration: 334h
  divisions: 12
sun: {model: analytic}
coarse_model: {type: cylinder, radius_m: 50, depth_m: 30}
faces: {angular: 12, vertical: 2}
positions: {mode: synthesize, margin: 0.5}
rover:
  speed_mps: 0.05
  division_distance_m: 60
  total_distance_m: 120
  min_approach_m: 3
  start: 0
  service_time: 60s
camera:
  fov_deg: [60, 45]
  pixels: [1024, 768]
  height_m: 1.5
thresholds: section-3.3
scores: {step: 0.5, cap: 1.0}
failure: {lambda_t_per_h: 0.001, lambda_d_per_m: 0.0002}
