# King's Bowl (Great Rift, Craters of the Moon, Idaho; thesis §7.1) from a latitude/longitude
# outline, the way the thesis built its coarse model: the rim traced as lat/lon points
# (there in Google Earth, saved as KML), converted to the local East-North-Up frame (WGS84)
# and projected straight down to the estimated depth.
# The outline in kings-bowl-geo.geojson is APPROXIMATE, drawn to the published dimensions
# (about 76 m long north-south, 30 m wide, 30 m deep, at about 42.96° N, 113.22° W); it is
# not traced from imagery or surveyed. Two-hour divisions as in §7.1; analytic sun.
name: kings-bowl-geo
description: King's Bowl from an approximate lat/lon GeoJSON outline — 16×3 faces, 2-hour divisions
body: earth
location: {lat_deg: 42.96, lon_deg: -113.22, elevation_m: 1530}
mission:
  start_after_sunrise: 2h
  duration: 10h
  divisions: 5                  # 2-hour divisions (§7.1)
sun: {model: analytic, declination_deg: 15.0}   # about the start of May
coarse_model:
  type: geo-outline
  path: kings-bowl-geo.geojson  # GeoJSON Polygon, [lon, lat]; the origin is location
  depth_m: 30
faces: {angular: 16, vertical: 3}
positions: {mode: synthesize, per_column: 2, margin: 0.9}
rover:                          # a person with a tripod
  speed_mps: 0.5
  min_approach_m: 2
  start: 0
  service_time: 2min
camera:
  fov_deg: [60, 45]
  pixels: [4272, 2848]
  height_m: 1.5
thresholds: table-7.1
