# The 24-face pit of thesis §6.3.2 (Table 6.1): 12 × 2 wall faces, 24 rover positions
# (synthesised: two across from each column), 12 time divisions, §3.3 thresholds.
# Radius and depth are not given for this scenario; these are chosen so that both rows get
# sun (approximate).
name: pit-24
description: Thesis §6.3.2 pit — 24 faces, 24 positions, 12 divisions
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
  division_distance_m: 150
  total_distance_m: 1200
  min_approach_m: 3
  start: 0
  service_time: 60s
  # Localisation error of the recorded camera poses (σ per axis, σ of heading), drawn per
  # stop by the simulated rover. Assumed, not from the thesis (its Ch. 4 gives no figure): a
  # planetary rover localised against orbital imagery to about half a metre.
  pose_noise: {position_m: 0.5, heading_deg: 1.0}
camera:
  fov_deg: [60, 45]
  pixels: [1024, 768]
  height_m: 1.5
thresholds: section-3.3
scores: {step: 0.5, cap: 1.0}
failure: {lambda_t_per_h: 0.001, lambda_d_per_m: 0.0002}
