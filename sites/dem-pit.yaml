# A pit from a DEM (thesis §6.1, Fig. 6.1): the elevation grid dem-pit.npy is trimmed to a
# disc around the pit, meshed, and cut into 3 m faces by voxel plane fitting (§6.2). The
# DEM is SYNTHETIC (pvt_coarse_geo.synthetic.pit_with_ramp): an 81 m × 81 m grid at 1 m, a
# pit 28 m across and 12 m deep with steep walls and a 25° ramp cut into its east side (as
# at Lacus Mortis), elevations about −2100 m like the Lacus Mortis DEM of Fig. 6.2. Rover
# paths are A* searches over the DEM with a 20° slope limit, around the pit and around a
# boulder field to the north-west marked as a keep-out zone. Analytic sun, lunar day.
name: dem-pit
description: Synthetic DEM pit with a ramp — voxel-fitted faces, A* paths with a slope limit and a keep-out zone
body: moon
location: {lat_deg: 44.96, lon_deg: 25.61}
mission:
  start_after_sunrise: 24h
  duration: 300h
  divisions: 12
sun: {model: analytic}
coarse_model:
  type: dem
  path: dem-pit.npy             # row 0 is the north edge, column 0 the west edge
  spacing_m: 1.0                # a .npy grid carries no spacing
  trim_radius_m: 26             # the coarse model is the DEM within 26 m of the centre
  face_m: 3
  face_method: voxel            # or point-picking
  min_relief_m: 5               # refuse a trim region with less relief than this
positions: {mode: ring, count: 12, distance_from_edge_m: 4}
rover:
  speed_mps: 0.05
  division_distance_m: 200
  min_approach_m: 2
  max_slope_deg: 20             # steeper DEM cells are not driven
  keep_out:                     # a boulder field, site metres
    - [[-13, 11], [-9, 13], [-8, 19], [-12, 22], [-16, 16]]
  start: 0
  service_time: 60s
camera:
  fov_deg: [60, 45]
  pixels: [1024, 768]
  height_m: 1.5
thresholds: table-7.1
