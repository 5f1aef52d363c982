"""Reading elevation grids: any raster GDAL reads (through rasterio: GeoTIFF, PDS3 `.IMG`,
ISIS3 `.cub`, …) or a numpy `.npy` array.

A grid is heights [R, C] in metres, row 0 the north edge, column 0 the west. A raster with
a coordinate reference system is resampled onto a square grid in the site's ENU frame
around the site location (see `georaster`); one without is taken as a local metric grid
whose spacing comes from the file's pixel size, else from the site. Holes are the file's
no-data value or mask, the site's `nodata` value (in the file's own units), non-finite
values, and values beyond ±1e30 (ISIS special pixels). Elevations are the file's values
times its scale plus its offset, in metres (kilometres when the band says so).

Whatever goes wrong while a file is read (a truncated TIFF, a library's internal error) is
bad input naming the file (`boundary.reading`). The samples read from the file (the whole
grid, or the window about the site) and those of the site grid are counted from the header,
before anything is read or allocated, against the site's `limits.dem_cells`.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from pvt_app.files.limits import Limits, over
from pvt_coarse_geo.georaster import (
    GeoRasterProblem,
    SiteFrame,
    bilinear,
    native_spacing,
    site_frame,
    site_grid,
    surface_heights,
)

#: Magnitudes beyond this are special pixels (ISIS NULL, LRS, HIS, …), not elevations.
SPECIAL_PIXEL = 1e30
#: Samples read beyond the site grid's footprint in the file.
WINDOW_SPARE = 4
#: The largest site grid a DEM is resampled to, samples a side.
MAX_SIDE = 4001


class RasterProblem(ValueError):
    """What is wrong with a DEM file; the caller adds the site file and key."""


@dataclass(frozen=True)
class Place:
    """Where the site is: its location (the site origin) and body."""

    lat_deg: float
    lon_deg: float
    body: str


@dataclass(frozen=True)
class Raster:
    """heights [R, C] metres (NaN = no data) on a square grid of `spacing_m`; `origin_px` is
    the (row, col) of the site location when the raster had a CRS (the grid is then in the
    site's ENU frame), else None."""

    heights: np.ndarray
    spacing_m: float
    origin_px: tuple[float, float] | None = None


def read_raster(path: Path, spacing_m: float | None, nodata: float | None, place: Place,
                half_width_m: float | None = None, limits: Limits | None = None) -> Raster:
    """The DEM at `path`; a raster with a CRS is resampled to `spacing_m` (default: its own
    pixel size at the site) over a square of `half_width_m` about the site location. No more
    than `limits.dem_cells` samples are read from the file."""
    from pvt_app.boundary import reading

    if not path.is_file():
        raise RasterProblem(f"no such file: {path}")
    with reading(path, passing=(RasterProblem,)):  # a truncated or odd file: bad input naming it
        return _read_raster(path, spacing_m, nodata, place, half_width_m, limits or Limits())


def _read_raster(path: Path, spacing_m: float | None, nodata: float | None, place: Place,
                 half_width_m: float | None, limits: Limits) -> Raster:
    if path.suffix.lower() == ".npy":
        raster = _read_npy(path, spacing_m, nodata, limits)
    else:
        with _open(path) as src:
            raster = _read_gdal(src, path, spacing_m, nodata, place, half_width_m, limits)
    if np.isfinite(raster.heights).sum() < 4:
        raise RasterProblem(f"{path.name} holds no elevations (every sample is no-data)")
    return raster


def raster_spacing(path: Path, place: Place) -> float | None:
    """The DEM's own sample spacing in metres at the site, read from its header (None when
    the file gives none, as a `.npy` grid does)."""
    from pvt_app.boundary import reading

    if path.suffix.lower() == ".npy":
        return None
    with reading(path, passing=(RasterProblem,)), _open(path) as src:
        _check_pixel_transform(src, path)
        if src.crs is None:
            return _local_spacing(src, path, None)
        frame = _frame(src, path, place)
        return native_spacing(frame, _pixel_xy(src), _site_pixel(src, frame, path, place))


def _open(path: Path) -> Any:
    import warnings

    import rasterio
    from rasterio.errors import NotGeoreferencedWarning, RasterioIOError

    try:
        with warnings.catch_warnings():  # a bare grid is read as one, with the site's spacing
            warnings.simplefilter("ignore", NotGeoreferencedWarning)
            return rasterio.open(path)
    except RasterioIOError as exc:
        raise RasterProblem(f"cannot read {path.name} as a raster (GDAL: {exc})") from None


def _read_npy(path: Path, spacing_m: float | None, nodata: float | None, limits: Limits) -> Raster:
    try:
        grid = np.load(path, mmap_mode="r", allow_pickle=False)  # the header first: its size is checked
    except (OSError, ValueError) as exc:
        raise RasterProblem(f"cannot read {path.name} as a numpy array ({exc})") from None
    if spacing_m is None:
        raise RasterProblem(f"{path.name}: a .npy grid carries no spacing; give coarse_model.spacing_m")
    _check_cells(path, grid.size, limits)
    grid = np.squeeze(np.asarray(grid))
    if grid.ndim != 2 or min(grid.shape) < 3 or not np.issubdtype(grid.dtype, np.number):
        raise RasterProblem(f"{path.name}: expected a 2-D grid of numbers (at least 3 × 3), "
                            f"got shape {grid.shape} of {grid.dtype}")
    return Raster(_holes(grid.astype(float), nodata), spacing_m)


def _check_cells(path: Path, cells: int, limits: Limits, what: str = "the DEM samples read from the file") -> None:
    """Refuse more samples (read from the file, or in the site grid) than `limits.dem_cells`."""
    if problem := over(limits, "dem_cells", cells, f"{path.name}: {what}"):
        raise RasterProblem(problem)


def _check_pixel_transform(src: Any, path: Path) -> None:
    """The pixel → map transform must be finite and invertible. A pixel size of 0 never gets
    here: GDAL drops it and the file reads as not georeferenced."""
    t = src.transform
    coefficients = tuple(t)[:6]
    if not all(np.isfinite(coefficients)) or t.a * t.e - t.b * t.d == 0:
        raise RasterProblem(f"{path.name}: expected a finite pixel size (GeoTIFF ModelPixelScale) and an "
                            f"invertible pixel transform, got {coefficients}")


def _holes(values: np.ndarray, nodata: float | None) -> np.ndarray:
    if nodata is not None:
        values[values == nodata] = np.nan
    values[~np.isfinite(values) | (np.abs(values) > SPECIAL_PIXEL)] = np.nan
    return values


def _read_gdal(src: Any, path: Path, spacing_m: float | None, nodata: float | None, place: Place,
               half_width_m: float | None, limits: Limits) -> Raster:
    if src.count != 1:
        raise RasterProblem(f"{path.name}: expected one band of elevations, got {src.count} bands")
    if min(src.height, src.width) < 3:
        raise RasterProblem(f"{path.name}: expected at least 3 × 3 samples, got {src.height} × {src.width}")
    _check_pixel_transform(src, path)
    if src.crs is None:
        spacing = _local_spacing(src, path, spacing_m)
        _check_cells(path, src.height * src.width, limits)
        return Raster(_elevations(src, path, nodata, None), spacing)
    return _resampled(src, path, spacing_m, nodata, place, half_width_m, limits)


def _local_spacing(src: Any, path: Path, spacing_m: float | None) -> float:
    """A raster without a CRS: a metric grid, north up, with square pixels."""
    t = src.transform
    if t.is_identity:
        if spacing_m is None:
            raise RasterProblem(f"{path.name} is not georeferenced (no CRS, no pixel size); "
                                "give coarse_model.spacing_m")
        return spacing_m
    if abs(t.b) > 0 or abs(t.d) > 0 or not t.e < 0:
        raise RasterProblem(f"{path.name}: expected a north-up grid, got the pixel transform {tuple(t)[:6]}")
    if not t.a > 0:  # column 0 is the west edge; a negative size would mirror the terrain
        raise RasterProblem(f"{path.name}: expected a positive pixel size (GeoTIFF ModelPixelScale), got {t.a:g}")
    sx, sy = abs(t.a), abs(t.e)
    if abs(sx - sy) > 1e-6 * max(sx, sy):
        raise RasterProblem(f"{path.name}: expected square pixels, got a pixel size of {sx:g} × {sy:g}")
    return spacing_m or sx


def _elevations(src: Any, path: Path, nodata: float | None, window: Any) -> np.ndarray:
    """Band 1 (a window of it) in metres, holes NaN."""
    try:
        band = src.read(1, window=window, masked=True)
    except Exception as exc:  # noqa: BLE001 -- GDAL raises many kinds for a damaged file
        raise RasterProblem(f"cannot read the elevations in {path.name} (GDAL: {exc})") from None
    values = _holes(np.ma.filled(band.astype(float), np.nan), nodata)
    scale, offset = src.scales[0], src.offsets[0]
    unit = (src.units[0] or "").strip().lower()
    to_m = 1000.0 if unit in ("km", "kilometer", "kilometre", "kilometers", "kilometres") else 1.0
    return (values * scale + offset) * to_m


# ------------------------------------------------------------------- a raster with a CRS


def _frame(src: Any, path: Path, place: Place) -> SiteFrame:
    try:
        return site_frame(src.crs.to_wkt(), place.lat_deg, place.lon_deg, place.body)
    except GeoRasterProblem as problem:
        raise RasterProblem(f"{path.name}: {problem}") from None


def _pixel_xy(src: Any) -> Any:
    """(rows, cols) of pixel centres → raster CRS (x, y)."""
    t = src.transform

    def xy(rows: np.ndarray, cols: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        c, r = cols + 0.5, rows + 0.5
        return t.a * c + t.b * r + t.c, t.d * c + t.e * r + t.f

    return xy


def _pixel_rc(src: Any, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Raster CRS (x, y) → fractional (row, col) of pixel centres. Longitudes of a
    geographic raster are wrapped to the turn nearest its centre."""
    t, inv = src.transform, ~src.transform
    if src.crs.is_geographic:
        centre = t.a * src.width / 2 + t.b * src.height / 2 + t.c
        x = centre + (x - centre + 180.0) % 360.0 - 180.0
    return inv.d * x + inv.e * y + inv.f - 0.5, inv.a * x + inv.b * y + inv.c - 0.5


def _site_pixel(src: Any, frame: SiteFrame, path: Path, place: Place) -> tuple[float, float]:
    x, y, _ = frame.raster_xyh(np.zeros(1), np.zeros(1), np.zeros(1))
    rows, cols = _pixel_rc(src, x, y)
    r, c = float(rows[0]), float(cols[0])
    if not (0 <= r <= src.height - 1 and 0 <= c <= src.width - 1):
        raise RasterProblem(f"{path.name}: the site location ({place.lat_deg:g}°, {place.lon_deg:g}°) falls "
                            f"outside the DEM ({src.height} × {src.width} samples), at row {r:.0f}, column {c:.0f}")
    return r, c


def _resampled(src: Any, path: Path, spacing_m: float | None, nodata: float | None, place: Place,
               half_width_m: float | None, limits: Limits) -> Raster:
    frame = _frame(src, path, place)
    site_rc = _site_pixel(src, frame, path, place)
    spacing = spacing_m or native_spacing(frame, _pixel_xy(src), site_rc)
    half = half_width_m or 0.5 * min(src.height, src.width) * spacing
    if 2 * int(np.ceil(half / spacing)) + 1 > MAX_SIDE:
        raise RasterProblem(f"{path.name}: a grid of {half:g} m about the site at {spacing:g} m spacing would have "
                            f"more than {MAX_SIDE} samples a side; give a smaller trim_radius_m or a larger spacing_m")
    _check_cells(path, (2 * int(np.ceil(half / spacing)) + 1) ** 2, limits, "the site grid's samples")
    e, n, k = site_grid(half, spacing)
    x, y, _ = frame.raster_xyh(e.ravel(), n.ravel(), np.zeros(e.size))
    window, r0, c0 = _covering_window(src, *_pixel_rc(src, x, y))
    _check_cells(path, int(window.height) * int(window.width), limits)
    band = _elevations(src, path, nodata, window)

    def sample(x: np.ndarray, y: np.ndarray) -> np.ndarray:
        rows, cols = _pixel_rc(src, x, y)
        return bilinear(band, rows - r0, cols - c0)

    z = surface_heights(frame, e.ravel(), n.ravel(), sample)
    return Raster(z.reshape(e.shape), spacing, (float(k), float(k)))


def _covering_window(src: Any, rows: np.ndarray, cols: np.ndarray) -> tuple[Any, int, int]:
    """The file window holding the fractional pixels, with samples to spare for the second
    pass of `surface_heights`, and its first row and column."""
    from rasterio.windows import Window

    spare = WINDOW_SPARE
    r0 = int(np.clip(np.floor(np.nanmin(rows)) - spare, 0, src.height - 1))
    c0 = int(np.clip(np.floor(np.nanmin(cols)) - spare, 0, src.width - 1))
    r1 = int(np.clip(np.ceil(np.nanmax(rows)) + spare + 1, r0 + 1, src.height))
    c1 = int(np.clip(np.ceil(np.nanmax(cols)) + spare + 1, c0 + 1, src.width))
    return Window(c0, r0, c1 - c0, r1 - r0), r0, c0
