# The 24-face pit of thesis §6.3.2 (sites/pit-24.yaml: same cylinder, faces, sun, rover and
# camera) with the thesis's field thresholds, Table 7.1 (view ≤ 43°, illumination 36°–78°,
# relative view 5°–15°, relative illumination ≤ 15°), for the §7.1-style experiments
# (docs/experiments.md). pit-24 itself keeps the §3.3 thresholds of Table 6.1.
# What we add, and why (not in the thesis): pit-24's 24 synthesised positions (across from
# each column, just far enough back from the rim to see its face rows) give a valid Table 7.1
# pair on only 13.5 of 18 J of faces; rim positions 5 m back from the edge give pairs within 5°–15° on every wall face
# that is ever lit in range (a ring of 24 already reaches J_max 18; we take 48, 7.5° apart,
# so that more pictures overlap for plans that chain into one model), and 24 divisions (13.9 h) keep the
# illumination change within a division at 7.1°, under half the 15° relative limit, so
# pairs from one division or the next exist.
name: pit-24-table-7-1
description: pit-24 geometry with Table 7.1 thresholds — 48 rim positions, 24 divisions
body: moon
location: {lat_deg: 45.0, lon_deg: 0.0}
mission:
  start_after_sunrise: 10h
  duration: 334h
  divisions: 24
sun: {model: analytic}
coarse_model: {type: cylinder, radius_m: 50, depth_m: 30}
faces: {angular: 12, vertical: 2}
positions: {mode: ring, count: 48, distance_from_edge_m: 5}
rover:
  speed_mps: 0.05
  division_distance_m: 150
  total_distance_m: 1200
  min_approach_m: 3
  start: 0
  service_time: 60s
camera:
  fov_deg: [60, 45]
  pixels: [1024, 768]
  height_m: 1.5
  # τ, the target 3D resolution (eq. 4.1/4.2): eq. 4.1 at the typical range (the far wall,
  # median 93 m) gives 3 · 93 m · 2 tan(30°) / 1024 = 0.31 m, but eq. 4.2, which visibility
  # applies with the view angle, then keeps no view at all (the far edge of a 60° field
  # seen obliquely is much coarser). We take 1.0 m: eq. 4.2 then keeps 336 of the 384 views
  # within the 43° view limit (the 48 it drops would need τ up to 1.46 m), and every
  # face still has a valid pair (achievable = J_max = 18).
  target_resolution_m: 1.0
thresholds: table-7.1
scores: {step: 0.5, cap: 1.0}
failure: {lambda_t_per_h: 0.001, lambda_d_per_m: 0.0002}
view_overlap: {min_overlap: 0.5}
