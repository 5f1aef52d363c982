"""Reading elevation grids: GeoTIFF (through tifffile) or a numpy `.npy` array.

A grid is heights [R, C] in metres, row 0 the north edge, column 0 the west. The spacing
comes from the GeoTIFF's ModelPixelScale tag when present (metres for a projected raster;
degrees for a geographic one, converted at the site's latitude), else from the site. The
GeoTIFF's GDAL_NODATA tag, the site's `nodata` value and non-finite values mark holes.
"""

from __future__ import annotations

import contextlib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from pvt_coarse_geo.frames import metres_per_degree

GEO_PIXEL_SCALE, GEO_TIEPOINT, GDAL_NODATA = 33550, 33922, 42113


class RasterProblem(ValueError):
    """What is wrong with a DEM file; the caller adds the site file and key."""


@dataclass(frozen=True)
class Raster:
    """heights [R, C] metres (NaN = no data); spacing metres; `geographic_origin` is the
    (lat, lon) of sample (0, 0) when the file says so (a geographic GeoTIFF), with the
    sample steps in degrees `step_deg` (lat, lon)."""

    heights: np.ndarray
    spacing_m: float
    geographic_origin: tuple[float, float] | None = None
    step_deg: tuple[float, float] | None = None


def read_raster(path: Path, spacing_m: float | None, nodata: float | None, lat_deg: float, body: str) -> Raster:
    from pvt_app.boundary import reading

    with reading(path, passing=(RasterProblem,)):  # a truncated or odd TIFF: bad input naming it
        return _read_raster(path, spacing_m, nodata, lat_deg, body)


def _read_raster(path: Path, spacing_m: float | None, nodata: float | None, lat_deg: float, body: str) -> Raster:
    if not path.is_file():
        raise RasterProblem(f"no such file: {path}")
    suffix = path.suffix.lower()
    if suffix == ".npy":
        raster = _read_npy(path, spacing_m)
    elif suffix in (".tif", ".tiff"):
        raster = _read_geotiff(path, spacing_m, lat_deg, body)
    else:
        raise RasterProblem(f"expected a GeoTIFF (.tif, .tiff) or numpy (.npy) elevation grid, got {path.name}")
    heights = raster.heights
    if nodata is not None:
        heights = np.where(heights == nodata, np.nan, heights)
    if np.isfinite(heights).sum() < 4:
        raise RasterProblem(f"{path.name} holds no elevations (every sample is no-data)")
    return Raster(heights, raster.spacing_m, raster.geographic_origin, raster.step_deg)


def _read_npy(path: Path, spacing_m: float | None) -> Raster:
    try:
        grid = np.load(path, allow_pickle=False)
    except (OSError, ValueError) as exc:
        raise RasterProblem(f"cannot read {path.name} as a numpy array ({exc})") from None
    if spacing_m is None:
        raise RasterProblem(f"{path.name}: a .npy grid carries no spacing; give coarse_model.spacing_m")
    return Raster(_as_heights(grid, path), spacing_m)


def _as_heights(grid: np.ndarray, path: Path) -> np.ndarray:
    grid = np.squeeze(grid)
    if grid.ndim != 2 or min(grid.shape) < 3 or not np.issubdtype(grid.dtype, np.number):
        raise RasterProblem(f"{path.name}: expected a 2-D grid of numbers (at least 3 × 3), "
                            f"got shape {grid.shape} of {grid.dtype}")
    heights = grid.astype(float)
    heights[~np.isfinite(heights)] = np.nan
    return heights


def _read_geotiff(path: Path, spacing_m: float | None, lat_deg: float, body: str) -> Raster:
    import tifffile

    try:
        with tifffile.TiffFile(path) as tif:
            page = tif.pages.first
            grid = page.asarray()
            read = {code: _TagValue(page.tags.get(code)) for code in (GEO_PIXEL_SCALE, GEO_TIEPOINT, GDAL_NODATA)}
            tags = {code: (tag if tag.value is not None else None) for code, tag in read.items()}
            keys = dict(getattr(page, "geotiff_tags", None) or {})
    except Exception as exc:  # noqa: BLE001 -- tifffile raises many kinds for a bad file
        raise RasterProblem(f"cannot read {path.name} as a GeoTIFF ({exc})") from None
    heights = _as_heights(grid, path)
    nodata, pixel_scale = tags[GDAL_NODATA], tags[GEO_PIXEL_SCALE]
    if nodata is not None:
        with contextlib.suppress(ValueError):  # an unreadable no-data tag marks nothing
            heights[heights == float(str(nodata.value).strip("\x00 "))] = np.nan
    scale = pixel_scale.value if pixel_scale is not None else None
    if scale is not None and not all(np.isfinite(float(v)) and float(v) > 0 for v in tuple(scale)[:2]):
        raise RasterProblem(f"{path.name}: expected a positive, finite ModelPixelScale, got {tuple(scale)[:2]}")
    if scale is None:
        if spacing_m is None:
            raise RasterProblem(f"{path.name} has no ModelPixelScale tag; give coarse_model.spacing_m")
        return Raster(heights, spacing_m)
    if int(keys.get("GTModelTypeGeoKey", 1)) != 2:  # projected (or unstated): metres
        sx, sy = float(scale[0]), float(scale[1])
        if abs(sx - sy) > 1e-6 * max(sx, sy):
            raise RasterProblem(f"{path.name}: expected square pixels, got a pixel scale of {sx:g} × {sy:g}")
        return Raster(heights, spacing_m or sx)
    area = int(keys.get("GTRasterTypeGeoKey", 1)) == 1  # PixelIsArea: the tie point is a pixel corner
    return _geographic(heights, scale, tags[GEO_TIEPOINT], area, spacing_m, lat_deg, body, path)


class _TagValue:
    """A tag's value, read while the file is open."""

    def __init__(self, tag: object) -> None:
        self.value = None if tag is None else tag.value  # type: ignore[attr-defined]


def _geographic(heights: np.ndarray, scale, tie, area, spacing_m, lat_deg, body, path) -> Raster:  # type: ignore[no-untyped-def]
    """A latitude/longitude raster: pixel steps in degrees, metres at the site latitude.
    Resampling to square metres is not done: the steps must give square pixels there."""
    east, north = metres_per_degree(lat_deg, body)
    sx, sy = float(scale[0]) * east, float(scale[1]) * north
    if spacing_m is None and abs(sx - sy) > 0.05 * max(sx, sy):
        raise RasterProblem(f"{path.name}: geographic pixels are {sx:.3g} m × {sy:.3g} m at latitude "
                            f"{lat_deg:g}; expected square pixels (reproject the DEM, or give spacing_m)")
    origin = None
    if tie is not None:
        i, j, _, lon, lat = (float(v) for v in tie.value[:5])
        half = 0.5 if area else 0.0
        origin = (lat + (j - half) * float(scale[1]), lon + (half - i) * float(scale[0]))
    return Raster(heights, spacing_m or 0.5 * (sx + sy), origin, (float(scale[1]), float(scale[0])))
