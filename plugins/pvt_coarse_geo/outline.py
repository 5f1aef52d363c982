"""`geo-outline`: a feature traced in latitude/longitude (thesis §7.1: King's Bowl traced in
Google Earth and saved as KML), converted to the site frame and extruded straight down to
a depth (a pit) or straight up to a height (a rock, a mesa).

A pit is the `outline` model of pvt_coarse_basic on the converted outline. A raised
feature has the same wall faces (resampled by arc length, counterclockwise from north, top
row first) with normals pointing outward, and a mesh of walls and a flat top.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Annotated

import numpy as np
import trimesh
from pvt_coarse_basic.prism import OutlineConfig, OutlineModel, resample_from_north, signed_area, wall_faces
from pydantic import BaseModel, ConfigDict, Field, model_validator

from pvt_app.errors import InputError
from pvt_app.geometry.faces import CoarseModel, FaceSet
from pvt_app.site.loader import LoadedSite
from pvt_coarse_geo.frames import lat_lon_to_enu
from pvt_coarse_geo.outlines import GeoRing, OutlineProblem, check_simple, read_outline_file, ring_from_points

Positive = Annotated[float, Field(gt=0.0)]


class GeoOutlineConfig(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)
    path: str | None = Field(None, description="KML or GeoJSON file, relative to the site file's folder")
    points_deg: list[tuple[float, float]] | None = Field(None, description="[lat, lon] corners, closed implicitly")
    feature: str | None = Field(None, description="the Placemark / Feature name, when the file has several")
    depth_m: Positive | None = None
    height_m: Positive | None = None

    @model_validator(mode="after")
    def _one_source_one_extent(self) -> GeoOutlineConfig:
        if (self.path is None) == (self.points_deg is None):
            raise ValueError("expected exactly one of path (a KML or GeoJSON file) and points_deg (a list of [lat, lon])")
        if (self.depth_m is None) == (self.height_m is None):
            raise ValueError("expected exactly one of depth_m (a pit) and height_m (a rock or mesa)")
        return self


class GeoOutlineModel:
    name = "geo-outline"
    config = GeoOutlineConfig

    def build(self, config: GeoOutlineConfig, loaded: LoadedSite) -> CoarseModel:
        outline = site_outline(config, loaded)
        if config.depth_m is not None:
            pit = OutlineModel().build(OutlineConfig(points_m=outline.tolist(), depth_m=config.depth_m), loaded)
            return dataclasses.replace(pit, kind="geo-outline pit")
        if loaded.site.positions.mode == "synthesize":
            raise InputError(str(loaded.path), "positions.mode",
                             "'synthesize' looks across a pit; for a raised feature (height_m) use ring, grid or list")
        rim = resample_from_north(outline, loaded.site.faces.angular)
        faces = raised_faces(rim, config.height_m or 0.0, loaded.site.faces.vertical)
        return CoarseModel(faces, raised_mesh(rim, config.height_m or 0.0), footprint=rim, kind="geo-outline raised")


def site_outline(config: GeoOutlineConfig, loaded: LoadedSite) -> np.ndarray:
    """The outline in site ENU metres [N, 2], counterclockwise, checked to be simple."""
    source = str(loaded.path)
    key = "coarse_model.path" if config.path is not None else "coarse_model.points_deg"
    try:
        ring = _ring(config, loaded)
        xy = outline_to_site(ring, loaded)
        check_simple(xy, ring.name or "the outline")
    except OutlineProblem as problem:
        raise InputError(source, key, str(problem)) from None
    return xy if signed_area(xy) > 0 else xy[::-1]


def _ring(config: GeoOutlineConfig, loaded: LoadedSite) -> GeoRing:
    if config.points_deg is not None:
        return ring_from_points(list(config.points_deg))
    path = Path(config.path or "")
    return read_outline_file(path if path.is_absolute() else loaded.base_dir / path, config.feature)


def outline_to_site(ring: GeoRing, loaded: LoadedSite) -> np.ndarray:
    """Ring corners [N, 2] in site ENU metres about `location`, on the site's body."""
    site = loaded.site
    if site.body not in ("earth", "moon", "mars"):
        raise OutlineProblem("a latitude/longitude outline needs body earth, moon or mars")
    loc = site.location
    enu = lat_lon_to_enu(ring.lat_deg, ring.lon_deg, loc.lat_deg, loc.lon_deg, site.body, loc.elevation_m)
    return enu[:, :2]


def raised_faces(rim: np.ndarray, height: float, vertical: int) -> FaceSet:
    """Wall faces of a prism standing on the counterclockwise rim [N, 2] from z = 0 up to
    `height`: the pit walls of the same rim, raised and turned to face outward."""
    pit, _ = wall_faces(rim, height, vertical)
    corners = pit.corners + np.array([0.0, 0.0, height])
    return FaceSet.from_quads(corners[:, ::-1], -pit.normal, pit.column, pit.row)


def raised_mesh(rim: np.ndarray, height: float) -> trimesh.Trimesh:
    """Walls (normals outward) and a flat top (normal up) over the rim [N, 2]; the top is a
    constrained Delaunay triangulation, so a concave outline gets no triangle outside it."""
    import shapely
    from shapely.geometry import Polygon

    n = len(rim)
    vertices = np.vstack([np.column_stack([rim, np.zeros(n)]), np.column_stack([rim, np.full(n, height)])])
    tris = []
    for j in range(n):
        k = (j + 1) % n
        tris += [[j, k, n + k], [j, n + k, n + j]]
    for tri in shapely.constrained_delaunay_triangles(Polygon(rim)).geoms:
        corners = np.asarray(tri.exterior.coords)[:3]
        idx = [int(np.argmin(np.linalg.norm(rim - c, axis=1))) + n for c in corners]
        if signed_area(rim[np.array(idx) - n]) < 0:
            idx = idx[::-1]
        tris.append(idx)
    return trimesh.Trimesh(vertices, np.array(tris), process=False)
