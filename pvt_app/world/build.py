"""Build the World from a loaded site: faces, sun, lit table, positions, visibility, paths."""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any

import networkx as nx
import numpy as np

from pvt_app.errors import InputError
from pvt_app.geometry.faces import CoarseModel, FaceSet
from pvt_app.geometry.rays import RayCaster
from pvt_app.geometry.terrain import Terrain
from pvt_app.site.contract import LoadedSite
from pvt_app.world.illumination import (
    illumination_angles,
    largest_change_within_division,
    lit_faces,
)
from pvt_app.world.paths import rover_paths
from pvt_app.world.positions import camera_heights, rover_positions
from pvt_app.world.terrain_paths import on_terrain
from pvt_app.world.visibility import visible_faces

SAMPLES_PER_DIVISION = 5


@dataclass(frozen=True, eq=False)
class World:
    """W = (T, L, P). Shapes: sun [T, 3]; lit, illum [T, P]; illum_xy [T, P, 2];
    positions [L, 3] (ground); view, range [L, P]; view_xy [L, P, 2]; dist [L, L].
    Angles in degrees, inf where not lit / not visible / unreachable."""

    loaded: LoadedSite
    model: CoarseModel
    division_s: float
    sun: np.ndarray
    lit: np.ndarray
    illum: np.ndarray
    illum_xy: np.ndarray
    positions: np.ndarray
    cameras: np.ndarray
    visible: np.ndarray
    view: np.ndarray
    view_xy: np.ndarray
    range: np.ndarray
    dist: np.ndarray
    graph: nx.Graph = field(repr=False)
    max_illumination_change_deg: float = 0.0
    stats: dict[str, Any] = field(default_factory=dict)

    @property
    def faces(self) -> FaceSet:
        return self.model.faces

    @property
    def site(self):  # type: ignore[no-untyped-def]
        return self.loaded.site

    @property
    def n_divisions(self) -> int:
        return len(self.sun)

    def division_bounds(self, t: int) -> tuple[float, float]:
        return t * self.division_s, (t + 1) * self.division_s


def build_world(loaded: LoadedSite) -> World:
    site, source = loaded.site, str(loaded.path)
    clock = time.perf_counter()
    model: CoarseModel = loaded.coarse_plugin.build(loaded.coarse_config, loaded)
    faces = model.faces
    if len(faces) == 0:
        raise InputError(source, "coarse_model", "expected the coarse model to give at least one face")
    rays = RayCaster(model.mesh)  # type: ignore[arg-type]
    t_model = time.perf_counter()

    n_div, div_s = site.mission.divisions, site.division_s
    centres = (np.arange(n_div) + 0.5) * div_s
    sun = _unit(loaded.sun_plugin.directions(loaded.sun_config, site, centres))
    lit = lit_faces(faces, sun, rays)
    illum, illum_xy = illumination_angles(faces, sun, lit)
    offsets = np.linspace(-0.5, 0.5, SAMPLES_PER_DIVISION) * div_s
    samples = loaded.sun_plugin.directions(loaded.sun_config, site, (centres[:, None] + offsets).ravel())
    change = largest_change_within_division(faces, _unit(samples).reshape(n_div, SAMPLES_PER_DIVISION, 3), lit)
    t_sun = time.perf_counter()

    positions = rover_positions(site, model, source)
    if isinstance(model.terrain, Terrain):
        positions = on_terrain(positions, model.terrain, source)
    _check_rover_indices(site, len(positions), source)
    cameras = positions.copy()
    cameras[:, 2] += camera_heights(site, len(positions))
    visible, view, view_xy, ranges = visible_faces(cameras, faces, site.camera, rays)
    t_vis = time.perf_counter()

    graph, dist = rover_paths(site, model, positions, source)
    t_paths = time.perf_counter()

    stats = {
        "rays": rays.rays_cast,
        "seconds": {
            "coarse_model": t_model - clock, "sun_and_shadows": t_sun - t_model,
            "visibility": t_vis - t_sun, "paths": t_paths - t_vis, "total": t_paths - clock,
        },
    }
    return World(loaded, model, div_s, sun, lit, illum, illum_xy, positions, cameras, visible,
                 view, view_xy, ranges, dist, graph, change, stats)


def _unit(v: np.ndarray) -> np.ndarray:
    v = np.asarray(v, float)
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def _check_rover_indices(site, n: int, source: str) -> None:  # type: ignore[no-untyped-def]
    for key in ("start", "end"):
        value = getattr(site.rover, key)
        if value is not None and value >= n:
            raise InputError(source, f"rover.{key}", f"expected a position index < {n} (the site has {n} positions), got {value}")
    for i, (a, b, _) in enumerate(site.rover.path_edges or []):
        if a >= n or b >= n:
            raise InputError(source, f"rover.path_edges[{i}]", f"expected position indices < {n}")

