"""The site's point and East-North-Up axes in the body-fixed frame (DESIGN §3).

- Earth: WGS84 geodetic latitude, east longitude, height above the ellipsoid; up is the
  ellipsoid normal.
- Moon: a sphere of radius 1737.4 km; up is radial.
- Mars: planetocentric latitude, east longitude on the IAU ellipsoid (3396.19 × 3376.20 km);
  up is the ellipsoid normal there (what a level on the ground shows; it differs from the
  radial direction by up to 0.33°).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

WGS84_A_KM = 6378.137
WGS84_F = 1.0 / 298.257223563
MOON_RADIUS_KM = 1737.4
MARS_RADII_KM = (3396.19, 3396.19, 3376.20)


@dataclass(frozen=True)
class SiteFrame:
    """`point_km[3]` in the body-fixed frame; `enu[3, 3]` rows are east, north, up there."""

    point_km: np.ndarray
    enu: np.ndarray


def site_frame(body: str, lat_deg: float, lon_deg: float, height_m: float) -> SiteFrame:
    lat, lon, h = np.radians(lat_deg), np.radians(lon_deg), height_m / 1000.0
    if body == "earth":
        point, up = _geodetic(lat, lon, h, WGS84_A_KM, WGS84_F)
    elif body == "moon":
        up = _radial(lat, lon)
        point = (MOON_RADIUS_KM + h) * up
    elif body == "mars":
        point, up = _planetocentric_on_ellipsoid(lat, lon, h, np.array(MARS_RADII_KM))
    else:
        raise ValueError(f"no site frame for body {body!r}")
    return SiteFrame(point, _enu_axes(up))


def _radial(lat: float, lon: float) -> np.ndarray:
    return np.array([np.cos(lat) * np.cos(lon), np.cos(lat) * np.sin(lon), np.sin(lat)])


def _geodetic(lat: float, lon: float, h: float, a: float, f: float) -> tuple[np.ndarray, np.ndarray]:
    """Point and normal at geodetic (lat, lon, height) on an oblate spheroid, km."""
    e2 = f * (2.0 - f)
    n = a / np.sqrt(1.0 - e2 * np.sin(lat) ** 2)
    point = np.array([
        (n + h) * np.cos(lat) * np.cos(lon),
        (n + h) * np.cos(lat) * np.sin(lon),
        (n * (1.0 - e2) + h) * np.sin(lat),
    ])
    return point, _radial(lat, lon)


def _planetocentric_on_ellipsoid(lat: float, lon: float, h: float, radii: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The ellipsoid point along the planetocentric direction, raised h along its normal."""
    direction = _radial(lat, lon)
    surface = direction / np.sqrt(np.sum((direction / radii) ** 2))
    normal = surface / radii**2
    normal /= np.linalg.norm(normal)
    return surface + h * normal, normal


def _enu_axes(up: np.ndarray) -> np.ndarray:
    east = np.cross([0.0, 0.0, 1.0], up)
    norm = np.linalg.norm(east)
    east = east / norm if norm > 1e-12 else np.array([0.0, 1.0, 0.0])  # at a pole: any east
    north = np.cross(up, east)
    return np.vstack([east, north, up])
