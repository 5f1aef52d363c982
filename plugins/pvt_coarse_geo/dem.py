"""`dem`: a coarse model from a digital elevation model trimmed around the feature (thesis
§6.1, Fig. 6.1), meshed with trimesh and cut into planar faces (§6.2) by voxel plane
fitting or by point picking.

The site frame has its origin at the feature centre at rim level (the median elevation on
the edge of the trim disc). For a DEM with a CRS the centre is the site `location` and the
grid is the DEM resampled into the site's ENU frame through PROJ (`rasters`, `georaster`);
for one without (a `.npy` grid, a bare TIFF) it is `centre_px`, default the grid centre. The feature is the connected region around the centre lying more than
`edge_m` below rim level (a pit) or above it (a mound, a rock); its outline is the footprint
the rover keeps `rover.min_approach_m` from. The whole grid (for a DEM with a CRS, the window
read around the site) becomes the model's terrain, on which rover positions are set and
paths searched.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Literal

import numpy as np
import trimesh
from pvt_coarse_basic.meshfile import voxel_faces
from pydantic import BaseModel, ConfigDict, Field

from pvt_app.errors import InputError
from pvt_app.geometry.faces import CoarseModel, FaceSet
from pvt_app.geometry.terrain import Terrain
from pvt_app.site.loader import LoadedSite
from pvt_coarse_geo.mask_outline import OutlineLost, mask_outline
from pvt_coarse_geo.picking import picked_faces
from pvt_coarse_geo.rasters import Place, Raster, RasterProblem, read_raster

Positive = Annotated[float, Field(gt=0.0)]
#: A DEM with a CRS is read this many trim radii around the site (room for the positions).
WINDOW_PER_TRIM = 1.25


class DemConfig(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)
    path: str = Field(description="elevation raster (GeoTIFF, PDS3 .IMG, ISIS3 .cub, any GDAL raster) or .npy "
                                  "grid, relative to the site file's folder")
    spacing_m: Positive | None = Field(None, description="sample spacing; required for .npy; for a DEM with a CRS, "
                                                         "the site grid's (default: the DEM's own at the site)")
    nodata: float | None = Field(None, description="file value that marks a hole (besides the file's own)")
    centre_px: tuple[float, float] | None = Field(None, description="[row, col] of the feature centre (a DEM "
                                                                    "without a CRS; one with is centred on location)")
    trim_radius_m: Positive | None = Field(None, description="radius of the trimmed coarse model")
    window_m: Positive | None = Field(None, description="half-width of the terrain read around the site from a DEM "
                                                        "with a CRS (default 1.25 × trim_radius_m, else all of it)")
    min_relief_m: Positive = 2.0
    edge_m: Positive = 1.0
    face_method: Literal["voxel", "point-picking"] = "voxel"
    face_m: Positive
    min_points: Annotated[int, Field(ge=3)] = 20
    samples: Annotated[int, Field(ge=100)] = 20000
    max_planarity: Annotated[float, Field(gt=0.0, le=1.0)] = 1.0
    seed: int = 0
    feature_faces_only: bool = True


class DemModel:
    name = "dem"
    config = DemConfig

    def build(self, config: DemConfig, loaded: LoadedSite) -> CoarseModel:
        source = str(loaded.path)
        raster = load_raster(config, loaded)
        centre = feature_centre(config, raster, loaded)
        terrain = site_terrain(config, raster, centre, source)
        mesh = trimmed_mesh(terrain, trim_radius(config, raster))
        footprint = feature_outline(terrain, config, trim_radius(config, raster), source)
        faces = dem_faces(mesh, config, footprint)
        if len(faces) == 0:
            raise InputError(source, "coarse_model.face_m",
                             f"expected at least one face with min_points = {config.min_points} samples; "
                             f"try a larger face_m or more samples (got face_m = {config.face_m:g})")
        kind = f"dem {config.face_method}"
        return CoarseModel(faces, mesh, footprint=footprint, kind=kind, terrain=terrain)


def load_raster(config: DemConfig, loaded: LoadedSite) -> Raster:
    path = Path(config.path)
    path = path if path.is_absolute() else loaded.base_dir / path
    site = loaded.site
    place = Place(site.location.lat_deg, site.location.lon_deg, site.body)
    try:
        return read_raster(path, config.spacing_m, config.nodata, place, terrain_half_width(config), site.limits)
    except RasterProblem as problem:
        raise InputError(str(loaded.path), "coarse_model.path", str(problem)) from None


def terrain_half_width(config: DemConfig) -> float | None:
    """How far from the site location a DEM with a CRS is read (None: all of it)."""
    if config.window_m is not None:
        return config.window_m
    return None if config.trim_radius_m is None else WINDOW_PER_TRIM * config.trim_radius_m


def feature_centre(config: DemConfig, raster: Raster, loaded: LoadedSite) -> tuple[float, float]:
    """(row, col) of the feature centre, fractional."""
    rows, cols = raster.heights.shape
    if raster.origin_px is not None:
        if config.centre_px is not None:
            raise InputError(str(loaded.path), "coarse_model.centre_px",
                             "a DEM with a CRS is centred on the site location; leave centre_px out")
        return raster.origin_px
    if config.centre_px is None:
        return (rows - 1) / 2, (cols - 1) / 2
    r, c = config.centre_px
    if not (0 <= r <= rows - 1 and 0 <= c <= cols - 1):
        raise InputError(str(loaded.path), "coarse_model.centre_px",
                         f"expected the feature centre inside the DEM ({rows} × {cols} samples); it falls at "
                         f"row {r:.1f}, column {c:.1f}")
    return float(r), float(c)


def trim_radius(config: DemConfig, raster: Raster) -> float:
    return config.trim_radius_m or 0.4 * min(raster.heights.shape) * raster.spacing_m


def site_terrain(config: DemConfig, raster: Raster, centre: tuple[float, float], source: str) -> Terrain:
    """The grid in the site frame: z = elevation − rim level, origin at the centre."""
    s = raster.spacing_m
    r0, c0 = centre
    base = Terrain(raster.heights, s, -c0 * s, r0 * s)
    x, y = base.sample_xy()
    d = np.hypot(x, y)
    radius = trim_radius(config, raster)
    edge = (d <= radius) & (d >= radius - 2 * s) & np.isfinite(raster.heights)
    if not edge.any():
        raise InputError(source, "coarse_model.trim_radius_m",
                         f"expected the trim disc ({radius:g} m) to have DEM samples on its edge")
    rim = float(np.median(raster.heights[edge]))
    return Terrain(raster.heights - rim, s, base.x0, base.y0)


def trimmed_mesh(terrain: Terrain, radius: float) -> trimesh.Trimesh:
    """The DEM inside the trim disc as triangles wound counterclockwise from above (normals
    out of the ground), two per grid cell whose four samples have data."""
    x, y = terrain.sample_xy()
    z = terrain.heights
    rows, cols = terrain.shape
    idx = np.arange(rows * cols).reshape(rows, cols)
    nw, ne, sw, se = idx[:-1, :-1], idx[:-1, 1:], idx[1:, :-1], idx[1:, 1:]
    cx = 0.5 * (x[:-1, :-1] + x[:-1, 1:])
    cy = 0.5 * (y[:-1, :-1] + y[1:, :-1])
    valid = np.isfinite(z)
    keep = (np.hypot(cx, cy) <= radius) & valid[:-1, :-1] & valid[:-1, 1:] & valid[1:, :-1] & valid[1:, 1:]
    tris = np.vstack([np.column_stack([nw[keep], sw[keep], se[keep]]),
                      np.column_stack([nw[keep], se[keep], ne[keep]])])
    vertices = np.column_stack([x.ravel(), y.ravel(), np.nan_to_num(z).ravel()])
    mesh = trimesh.Trimesh(vertices, tris, process=False)
    mesh.remove_unreferenced_vertices()
    return mesh


def feature_outline(terrain: Terrain, config: DemConfig, radius: float, source: str) -> np.ndarray:
    """Counterclockwise outline [K, 2] of the feature: the connected region around the
    centre lying more than `edge_m` below rim level (or above it, for a raised feature)."""
    from scipy import ndimage

    x, y = terrain.sample_xy()
    z = terrain.heights
    inside = (np.hypot(x, y) <= radius) & np.isfinite(z)
    low, high = -float(np.nanmin(np.where(inside, z, np.nan))), float(np.nanmax(np.where(inside, z, np.nan)))
    relief = max(low, high)
    if relief < config.min_relief_m:
        raise InputError(source, "coarse_model.min_relief_m",
                         f"expected a feature inside the trim region ({radius:g} m around the centre): its relief "
                         f"is only {relief:.2f} m from rim level, less than min_relief_m = {config.min_relief_m:g}")
    sign = -1.0 if low >= high else 1.0
    mask = inside & (sign * np.nan_to_num(z) > config.edge_m)
    if not mask.any():
        raise InputError(source, "coarse_model.edge_m",
                         f"expected edge_m below the feature's relief ({relief:.2f} m), got {config.edge_m:g}")
    labels, count = ndimage.label(mask)
    d = np.where(mask, np.hypot(x, y), np.inf)
    label = labels.flat[int(np.argmin(d))]
    try:
        return mask_outline(labels == label, terrain.spacing_m, terrain.x0, terrain.y0)
    except OutlineLost as lost:
        raise InputError(source, "coarse_model", f"{lost} (please report this)") from None


def dem_faces(mesh: trimesh.Trimesh, config: DemConfig, footprint: np.ndarray) -> FaceSet:
    about = footprint.mean(axis=0)
    if config.face_method == "voxel":
        faces = voxel_faces(mesh, config.face_m, config.min_points, config.samples, config.max_planarity, about=about)
    else:
        faces = picked_faces(mesh, config.face_m, config.min_points, config.samples, config.max_planarity,
                             config.seed, about)
    if not config.feature_faces_only:
        return faces
    from shapely import contains_xy
    from shapely.geometry import Polygon

    near = Polygon(footprint).buffer(config.face_m)
    keep = contains_xy(near, faces.center[:, 0], faces.center[:, 1])
    return FaceSet.from_quads(faces.corners[keep], faces.normal[keep], planarity=faces.planarity[keep])
