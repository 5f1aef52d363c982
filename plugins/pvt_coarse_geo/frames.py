"""Latitude/longitude to the site's local East-North-Up frame (DESIGN §3).

Earth uses the WGS84 ellipsoid and geodetic latitude; the Moon a sphere of radius
1737.4 km; Mars planetocentric latitude and east longitude on a sphere of the IAU mean
radius 3389.5 km (on a sphere, planetocentric and planetographic latitude agree). The
origin is the site's `location` (feature centre at rim level); points are taken at the
origin's elevation, so z is the curvature drop only (centimetres over a kilometre).
"""

from __future__ import annotations

from typing import Any

import numpy as np

MOON_RADIUS_M = 1_737_400.0
MARS_RADIUS_M = 3_389_500.0


def body_ellipsoid(body: str) -> Any:
    """The pymap3d ellipsoid of a site's `body` (earth, moon, mars); ValueError otherwise."""
    import pymap3d

    if body == "earth":
        return pymap3d.Ellipsoid.from_name("wgs84")
    radius = {"moon": MOON_RADIUS_M, "mars": MARS_RADIUS_M}.get(body)
    if radius is None:
        raise ValueError(f"no reference surface for body {body!r}; expected earth, moon or mars")
    return pymap3d.Ellipsoid(radius, radius, name=body, model=body)


def lat_lon_to_enu(lat_deg: np.ndarray, lon_deg: np.ndarray, origin_lat_deg: float,
                   origin_lon_deg: float, body: str, elevation_m: float = 0.0) -> np.ndarray:
    """Points [N] of latitude/longitude (degrees) to ENU [N, 3] metres about the origin."""
    import pymap3d

    lat = np.asarray(lat_deg, float)
    lon = np.asarray(lon_deg, float)
    e, n, u = pymap3d.geodetic2enu(lat, lon, np.full(lat.shape, elevation_m), origin_lat_deg,
                                   origin_lon_deg, elevation_m, ell=body_ellipsoid(body))
    return np.column_stack([np.atleast_1d(e), np.atleast_1d(n), np.atleast_1d(u)])


def metres_per_degree(lat_deg: float, body: str) -> tuple[float, float]:
    """(east, north) metres per degree of longitude and latitude at `lat_deg`, for converting
    a geographic raster's pixel scale."""
    d = 1e-4
    p = lat_lon_to_enu(np.array([lat_deg, lat_deg + d]), np.array([d, 0.0]), lat_deg, 0.0, body)
    return float(np.hypot(*p[0, :2]) / d), float(np.hypot(*p[1, :2]) / d)
