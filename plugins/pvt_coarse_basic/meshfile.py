"""A coarse model from a mesh file (PLY, OBJ, STL): voxel plane fitting (thesis §6.2).

The mesh surface is sampled uniformly by area; the samples are binned into cubic voxels of
side `voxel_m`, and every voxel holding at least `min_points` samples gets one planar face
fitted to its points by PCA. The grid has a cell centred on the centre of the mesh's
bounding box, so the faces move with the mesh (the thesis notes that voxel-fitted faces
depend on where the grid falls).

Per face:
- normal: the direction of least spread of its points, turned to agree with the mean of the
  mesh's own triangle normals there (a mesh's normals point out of the rock into free
  space; `flip_normals` is for meshes wound the other way);
- planarity: smallest over middle eigenvalue of the points' covariance (0 = flat);
- centre: the centroid of its points, moved along the normal onto the mesh surface. On a
  curved patch the centroid lies a few millimetres inside (or outside) the surface, and rays
  cast from inside the rock would hit the rock's own skin: every convex face would come out
  shadowed and out of sight;
- corners: a square of side `voxel_m` in the fitted plane, sides along the face frame of
  DESIGN §3 (x = up × n, y = n × x), ordered c0 = −x−y, c1 = +x−y, c2 = +x+y, c3 = −x+y.

Faces are ordered counterclockwise seen from above, starting at north, by the azimuth of
their voxel column's centre about the mesh centroid; then nearer columns first; within a
column top first. `column`/`row` are -1 (the faces have no grid structure).

Footprint rule: a mesh whose lowest point is no more than one voxel below the ground
(z = 0) is a raised object (a rock); its footprint, the rover's keep-out, is the
counterclockwise convex hull of its vertices in xy. A mesh reaching deeper (a pit or a
terrain patch) has no footprint.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import numpy as np
import trimesh
from pydantic import BaseModel, ConfigDict, Field
from scipy.spatial import ConvexHull

from pvt_app.errors import InputError
from pvt_app.geometry.faces import CoarseModel, FaceSet, face_frames
from pvt_app.geometry.rays import RayCaster
from pvt_app.site.loader import LoadedSite

Array = np.ndarray

#: A covariance eigenvalue below this (m²) counts as zero spread: points on a line.
FLAT_EPS_M2 = 1e-18


class MeshFileConfig(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)
    path: str = Field(description="mesh file (PLY, OBJ, STL), relative to the site file's folder")
    voxel_m: Annotated[float, Field(gt=0.0, description="voxel side = face side, metres")]
    min_points: Annotated[int, Field(ge=3, description="samples a voxel needs to get a face")] = 20
    samples: Annotated[int, Field(ge=100, description="area-weighted surface samples")] = 20000
    scale: Annotated[float, Field(gt=0.0, description="mesh units to metres")] = 1.0
    offset_m: tuple[float, float, float] = Field((0.0, 0.0, 0.0), description="added after scaling")
    flip_normals: bool = Field(False, description="the mesh's normals point into the rock")
    max_planarity: Annotated[
        float, Field(gt=0.0, le=1.0, description="drop faces whose planarity exceeds this")
    ] = 1.0


class MeshFileModel:
    name = "mesh"
    config = MeshFileConfig

    def build(
        self, config: MeshFileConfig, loaded: LoadedSite
    ) -> CoarseModel:
        mesh = load_mesh(config, loaded)
        faces = fit_faces(mesh, config)
        if len(faces) == 0:
            raise InputError(
                str(loaded.path), "coarse_model.voxel_m",
                f"expected at least one voxel with min_points = {config.min_points} samples "
                f"and planarity <= {config.max_planarity:g}; try a larger voxel_m or more "
                f"samples (got voxel_m = {config.voxel_m:g})",
            )
        footprint = raised_footprint(mesh, config.voxel_m)
        return CoarseModel(faces, mesh, footprint=footprint, kind="mesh")


def load_mesh(config: MeshFileConfig, loaded: LoadedSite) -> trimesh.Trimesh:
    """The mesh in site metres: read with trimesh, scaled, then offset."""
    path = Path(config.path)
    path = path if path.is_absolute() else loaded.base_dir / path
    if not path.is_file():
        raise bad_mesh(loaded, f"no such file: {path}")
    try:
        mesh = trimesh.load(path, force="mesh")
    except Exception as exc:  # noqa: BLE001 -- trimesh readers raise many kinds; all mean bad file
        raise bad_mesh(loaded, f"cannot read {path} ({exc})") from None
    if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0 or mesh.area <= 0.0:
        raise bad_mesh(loaded, f"{path} has no triangles")
    mesh.apply_scale(config.scale)
    mesh.apply_translation(config.offset_m)
    return mesh


def bad_mesh(loaded: LoadedSite, why: str) -> InputError:
    return InputError(str(loaded.path), "coarse_model.path",
                      f"expected a mesh file (PLY, OBJ or STL) with triangles; {why}")


def fit_faces(mesh: trimesh.Trimesh, config: MeshFileConfig) -> FaceSet:
    """Voxel plane fitting over `config.samples` surface samples; faces in site order."""
    return voxel_faces(mesh, config.voxel_m, config.min_points, config.samples,
                       config.max_planarity, config.flip_normals)


def voxel_faces(mesh: trimesh.Trimesh, voxel: float, min_points: int, samples: int,
                max_planarity: float = 1.0, flip_normals: bool = False,
                about: Array | None = None) -> FaceSet:
    """Voxel plane fitting of any mesh: one square face of side `voxel` metres per voxel
    holding at least `min_points` of `samples` area-weighted surface samples, ordered
    counterclockwise from north about `about` [2] (default: the mesh centroid)."""
    points, face_index = trimesh.sample.sample_surface(mesh, samples, seed=0)
    tri_normals = mesh.face_normals[face_index] * (-1.0 if flip_normals else 1.0)
    origin = mesh.bounds.mean(axis=0)
    keys, inverse, counts = voxel_groups(points, origin, voxel)
    centroid, normal, planarity = fit_planes(points, inverse, counts)
    normal = orient(normal, group_mean(tri_normals, inverse, counts))
    keep = (counts >= min_points) & (planarity <= max_planarity)
    keys, centroid, normal, planarity = keys[keep], centroid[keep], normal[keep], planarity[keep]
    centre = onto_surface(mesh, centroid, normal, voxel / 2)
    about = mesh.centroid[:2] if about is None else about
    order = face_order(keys, origin, voxel, centre[:, 2], about)
    corners = square_corners(centre[order], normal[order], voxel)
    return FaceSet.from_quads(corners, normal[order], planarity=planarity[order])


def voxel_groups(points: Array, origin: Array, voxel: float) -> tuple[Array, Array, Array]:
    """Bin points [N, 3] into cubic cells of side `voxel` metres, one centred on `origin`.

    Returns the occupied cells' integer keys [V, 3] (sorted), each point's cell [N] and the
    points per cell [V].
    """
    cells = np.floor((points - origin) / voxel + 0.5).astype(np.int64)
    keys, inverse, counts = np.unique(cells, axis=0, return_inverse=True, return_counts=True)
    return keys, inverse.reshape(-1), counts


def group_mean(values: Array, inverse: Array, counts: Array) -> Array:
    """Mean of values [N, ...] per group (`inverse` [N] in 0..V-1, `counts` [V]): [V, ...]."""
    sums = np.zeros((len(counts), *values.shape[1:]))
    np.add.at(sums, inverse, values)
    return sums / counts.reshape(-1, *([1] * (values.ndim - 1)))


def fit_planes(points: Array, inverse: Array, counts: Array) -> tuple[Array, Array, Array]:
    """Least-squares plane per group of points [N, 3]: centroid [V, 3], unit normal [V, 3]
    (unoriented), planarity [V] = smallest / middle covariance eigenvalue (1 on a line)."""
    centroid = group_mean(points, inverse, counts)
    d = points - centroid[inverse]  # centre each group first: E[xxᵀ] − mmᵀ loses precision
    cov = group_mean(d[:, :, None] * d[:, None, :], inverse, counts)
    eigenvalues, eigenvectors = np.linalg.eigh(cov)  # ascending; eigenvectors in columns
    lo, mid = eigenvalues[:, 0], eigenvalues[:, 1]
    with np.errstate(divide="ignore", invalid="ignore"):
        planarity = np.where(mid > FLAT_EPS_M2, np.maximum(lo, 0.0) / mid, 1.0)
    return centroid, eigenvectors[:, :, 0], planarity


def orient(normals: Array, reference: Array) -> Array:
    """Unit normals [V, 3] turned to the side of the reference directions [V, 3]."""
    sign = np.where(np.einsum("vk,vk->v", normals, reference) < 0.0, -1.0, 1.0)
    normals = normals * sign[:, None]
    return normals / np.linalg.norm(normals, axis=1, keepdims=True)


def onto_surface(mesh: trimesh.Trimesh, points: Array, normals: Array, reach: float) -> Array:
    """Points [V, 3] moved along their normals [V, 3] to the nearer mesh hit, either way,
    within `reach` metres; points with no hit that close stay where they are."""
    rays = RayCaster(mesh)
    ahead = rays.first_hit_distance(points, normals)
    behind = rays.first_hit_distance(points, -normals)
    step = np.where(ahead <= behind, ahead, -behind)
    step = np.where(np.abs(step) <= reach, step, 0.0)
    return points + step[:, None] * normals


def face_order(keys: Array, origin: Array, voxel: float, z: Array, about: Array) -> Array:
    """Indices ordering faces counterclockwise from north about `about` [2] by the azimuth of
    their voxel column's centre (cells `keys` [P, 3]), then nearer columns, then by
    descending face height `z` [P] (top first)."""
    column_xy = origin[:2] + keys[:, :2] * voxel - about
    azimuth = np.round(np.mod(np.arctan2(-column_xy[:, 0], column_xy[:, 1]), 2 * np.pi), 9)
    reach = np.round(np.linalg.norm(column_xy, axis=1), 9)
    return np.lexsort((-z, reach, azimuth))


def square_corners(centre: Array, normal: Array, side: float) -> Array:
    """Corners [P, 4, 3] of squares of side `side` metres centred at `centre` [P, 3] in the
    planes of `normal` [P, 3]: c0 = −x−y, c1 = +x−y, c2 = +x+y, c3 = −x+y (DESIGN §3 frame)."""
    x, y = face_frames(normal)
    signs = np.array([[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]]) * (side / 2)
    along_x, along_y = signs[None, :, 0:1], signs[None, :, 1:2]  # [1, 4, 1]
    return centre[:, None] + along_x * x[:, None] + along_y * y[:, None]


def raised_footprint(mesh: trimesh.Trimesh, voxel: float) -> Array | None:
    """Counterclockwise convex hull [K, 2] of the vertices in xy if the mesh stands on the
    ground (lowest point at most one voxel below z = 0); None for pits and terrain."""
    if float(mesh.bounds[0, 2]) < -voxel:
        return None
    xy = np.asarray(mesh.vertices)[:, :2]
    return xy[ConvexHull(xy).vertices]  # scipy gives 2-D hull vertices counterclockwise
