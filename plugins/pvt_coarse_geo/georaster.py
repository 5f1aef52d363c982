"""A DEM with a coordinate reference system, resampled onto the site's East-North-Up grid.

Every transform goes through PROJ: the raster's own CRS (equirectangular, polar
stereographic, latitude/longitude, UTM, … on the Moon, Mars or Earth) to body-fixed
Cartesian coordinates on the raster's datum, then PROJ's `topocentric` conversion to ENU
about the site location (DESIGN §3: the site origin, with `up` along the datum's normal).
Nothing is converted by a scale taken at one latitude.

The site grid is square in ENU metres. Each grid node (e, n, u) goes back to the raster's
pixels, its elevation is interpolated there (bilinear; a node next to no-data has none), and
that surface point comes forward again to give z. A surface point lies on the body's radius
through its pixel, which leans from the site's `up` by the angle the distance subtends at the
body's centre; so a first pass at u = 0 finds the surface, and a second starts from there
(else a DEM whose elevations are kilometres below the datum would put each sample
centimetres beside its node). Only the window of the file the grid covers is read.

The site's location is a latitude and longitude on the raster's datum: geodetic on Earth,
planetocentric on the Moon and Mars (DESIGN §3), which agree on the spherical datums that
lunar and Martian DTMs use; an ellipsoidal Moon or Mars datum is refused.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

#: Radii (metres) a body's datums have; a raster whose datum is not within 1 % of one of its
#: body's is for another body (or names no datum, when GDAL falls back to WGS84).
BODY_RADII_M = {"earth": (6_378_137.0,), "moon": (1_737_400.0,), "mars": (3_396_190.0, 3_389_500.0)}


class GeoRasterProblem(ValueError):
    """What is wrong with a georeferenced DEM; the caller names the file and key."""


@dataclass(frozen=True)
class SiteFrame:
    """PROJ transforms between a raster's CRS (x, y, h) and the site's ENU (e, n, u)."""

    to_ecef: Any  # pyproj.Transformer, raster CRS → body-fixed Cartesian
    to_enu: Any  # pyproj.Transformer, body-fixed Cartesian → topocentric ENU

    def enu(self, x: np.ndarray, y: np.ndarray, h: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        return self.to_enu.transform(*self.to_ecef.transform(x, y, h))

    def raster_xyh(self, e: np.ndarray, n: np.ndarray, u: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        from pyproj.enums import TransformDirection

        back = TransformDirection.INVERSE
        return self.to_ecef.transform(*self.to_enu.transform(e, n, u, direction=back), direction=back)


def site_frame(crs_wkt: str, lat_deg: float, lon_deg: float, body: str) -> SiteFrame:
    """The transforms for a raster in the CRS `crs_wkt` and a site at (lat, lon) on `body`."""
    import pyproj

    crs = pyproj.CRS.from_wkt(crs_wkt)
    ellipsoid = crs.ellipsoid
    if crs.datum is None or ellipsoid is None:
        raise GeoRasterProblem(f"its CRS ({crs.name}) names no datum; expected one on {body}")
    a, b = ellipsoid.semi_major_metre, ellipsoid.semi_minor_metre
    check_body(crs.name, a, body)
    if body != "earth" and abs(a - b) > 1e-9 * a:
        raise GeoRasterProblem(f"its datum {crs.datum.name} is an ellipsoid; site latitudes on {body} are "
                               "planetocentric, so expected a spherical datum (reproject the DEM to the "
                               "body's sphere, e.g. an IAU_2015 'Sphere' CRS)")
    geocentric = pyproj.crs.GeocentricCRS(name="body-fixed", datum=crs.datum.to_json_dict())
    to_ecef = pyproj.Transformer.from_crs(crs, geocentric, always_xy=True)
    to_enu = pyproj.Transformer.from_pipeline(
        f"+proj=topocentric +lat_0={lat_deg!r} +lon_0={lon_deg!r} +h_0=0 +a={a!r} +b={b!r}")
    return SiteFrame(to_ecef, to_enu)


def check_body(name: str, radius_m: float, body: str) -> None:
    radii = BODY_RADII_M.get(body)
    if radii is None:
        raise GeoRasterProblem(f"a DEM with a CRS needs body earth, moon or mars, got {body!r}")
    if not any(abs(radius_m - r) <= 0.01 * r for r in radii):
        others = [b for b, rs in BODY_RADII_M.items() if any(abs(radius_m - r) <= 0.01 * r for r in rs)]
        on = f"on {others[0]}" if others else "on no body pvt knows"
        hint = "; the file may name no datum, so GDAL assumed WGS84" if "WGS84" in name or "unknown" in name else ""
        raise GeoRasterProblem(f"its CRS ({name}) has a radius of {radius_m / 1000:g} km, {on}; "
                               f"expected a datum on {body}{hint}")


def native_spacing(frame: SiteFrame, pixel_xy: Any, row_col: tuple[float, float]) -> float:
    """Ground distance (metres) between neighbouring pixel centres at `row_col`, the finer
    of the two directions; `pixel_xy(rows, cols)` gives raster CRS coordinates."""
    r, c = row_col
    x, y = pixel_xy(np.array([r, r, r + 1.0]), np.array([c, c + 1.0, c]))
    e, n, _ = frame.enu(x, y, np.zeros(3))
    return float(min(np.hypot(e[1] - e[0], n[1] - n[0]), np.hypot(e[2] - e[0], n[2] - n[0])))


def site_grid(half_width_m: float, spacing_m: float) -> tuple[np.ndarray, np.ndarray, int]:
    """ENU nodes (e [R, C], n [R, C]) of a square grid about the site origin, row 0 north,
    column 0 west, and the index k of the origin's row and column."""
    k = int(np.ceil(half_width_m / spacing_m))
    steps = np.arange(-k, k + 1) * spacing_m
    e, n = np.meshgrid(steps, steps[::-1])
    return e, n, k


def surface_heights(frame: SiteFrame, e: np.ndarray, n: np.ndarray, sample: Any) -> np.ndarray:
    """z [N] of the surface under ENU nodes (e, n) [N]; `sample(x, y)` gives the DEM's
    elevation at raster CRS points (NaN where it has none)."""
    u = np.zeros(e.shape)
    z = np.full(e.shape, np.nan)
    for _ in range(2):
        x, y, _ = frame.raster_xyh(e, n, u)
        h = sample(x, y)
        have = np.isfinite(h)
        z = np.full(e.shape, np.nan)
        z[have] = frame.enu(x[have], y[have], h[have])[2]
        u = np.where(have, z, u)
    return z


def bilinear(heights: np.ndarray, rows: np.ndarray, cols: np.ndarray) -> np.ndarray:
    """Heights at fractional pixel (rows, cols) [N]; NaN outside or next to no data."""
    r_max, c_max = heights.shape
    inside = (rows >= 0) & (rows <= r_max - 1) & (cols >= 0) & (cols <= c_max - 1)
    r0 = np.clip(np.floor(rows).astype(int), 0, max(r_max - 2, 0))
    c0 = np.clip(np.floor(cols).astype(int), 0, max(c_max - 2, 0))
    tr, tc = rows - r0, cols - c0
    r1, c1 = np.minimum(r0 + 1, r_max - 1), np.minimum(c0 + 1, c_max - 1)
    top = heights[r0, c0] * (1 - tc) + heights[r0, c1] * tc
    bottom = heights[r1, c0] * (1 - tc) + heights[r1, c1] * tc
    return np.where(inside, top * (1 - tr) + bottom * tr, np.nan)
