# King's Bowl, Great Rift of Idaho (Craters of the Moon National Monument), the field site of
# thesis §7.1 and Appendix B.1. Sources: thesis §7.1 (outline traced in Google Earth and
# projected down to the estimated depth; camera positions "at roughly 8 m increments along
# both the east and west side of the pit"; time "discretized into two-hour increments");
# DESIGN §10 (about 42.96° N, 113.22° W; ~76 m long, 30 m wide, 30 m deep).
# Approximate: the outline is a smooth elongated shape 76 m × 30 m with its long axis due
# north (the thesis's traced KML is not reproduced), the elevation (~1,500 m), the date (a
# summer day, 2026-07-15; the field days are not given), and the hand-measured path lengths
# (replaced by straight legs that keep 1 m from the rim).
# What we change from the thesis, and why: the thesis's two-hour divisions let the sun move
# up to 27.9° on a face within one division, more than Table 7.1's 15° relative illumination
# limit, so two pictures the value function pairs (or the overlap graph links) in one
# division could differ by more than the limit in reality. One-hour divisions (12) bring the
# largest change within a division to 14.0°. The thesis's 8 m spacing already gives Table 7.1
# pairs (relative view 5°–15°) for every face that has two valid views at all (achievable
# 30.5 of J_max 36, the same with 4 m spacing), so the positions are the thesis's.
# Times: 13:00–01:00 UTC is 05:27–17:27 local mean solar time (UTC − 113.22°/15 = UTC − 7 h 33 min;
# 05:21–17:21 apparent solar time with the equation of time of −5.8 min: solar noon ≈ 19:39 UTC).
name: kings-bowl
description: King's Bowl pit, Idaho (thesis §7.1) — outline, 18 rim positions, 1-hour divisions, SPICE sun
body: earth
location: {lat_deg: 42.96, lon_deg: -113.22, elevation_m: 1500}
mission:
  start: "2026-07-15T13:00:00Z"
  duration: 12h
  divisions: 12          # the thesis had 6 (two hours): see the top
sun: {model: spice}
coarse_model:
  type: outline
  depth_m: 30
  points_m: [[0.0, 38.0], [-7.0, 35.7], [-11.4, 28.8], [-14.1, 17.6], [-15.0, 0.0], [-14.1, -17.6],
             [-11.4, -28.8], [-7.0, -35.7], [0.0, -38.0], [7.0, -35.7], [11.4, -28.8], [14.1, -17.6],
             [15.0, 0.0], [14.1, 17.6], [11.4, 28.8], [7.0, 35.7]]
faces: {angular: 20, vertical: 2}
positions:
  mode: list
  # West rim north to south (0–8), then east rim south to north (9–17): ~8 m apart.
  # About 1.5 m back from the rim, as a person with a tripod stands to look down the far wall.
  points: [[-11, 32], [-14, 24], [-16, 16], [-16.5, 8], [-16.5, 0], [-16.5, -8], [-16, -16], [-14, -24], [-11, -32],
           [11, -32], [14, -24], [16, -16], [16.5, -8], [16.5, 0], [16.5, 8], [16, 16], [14, 24], [11, 32]]
rover:
  speed_mps: 0.5          # a person carrying a tripod over broken basalt
  min_approach_m: 1
  start: 0
  service_time: 2min
  # Localisation error of the recorded camera poses (σ per axis, σ of heading), drawn per
  # stop by the simulated rover. Assumed, not from the thesis (its Ch. 4 gives no figure):
  # §7.1's tripods stood at surveyed positions, known to a few centimetres.
  pose_noise: {position_m: 0.05, heading_deg: 0.5}
camera:
  fov_deg: [40, 27]       # approximate: Canon EOS Rebel T3 (APS-C) with a wide lens setting
  pixels: [4272, 2848]
  height_m: 1.5           # tripod
  # τ, the target 3D resolution (eq. 4.1/4.2; the experiments' 2τ coverage tolerance). Eq. 4.1
  # at the typical range (median face range 46 m) gives 3 · 46 m · 2 tan(20°) / 4272 = 0.024 m,
  # but eq. 4.2, which visibility applies with the view angle, then keeps only 22 of the 160
  # views within the 43° view limit. 0.1 m is the smallest round τ that keeps all 160
  # (the largest need is 0.081 m).
  target_resolution_m: 0.1
thresholds: table-7.1
view_overlap: {min_overlap: 0.5}  # the view-overlap graph for ils:objective=model (docs/optwind.md)
