"""Point picking (thesis §6.2, the first view-target algorithm): pick a surface point, fit a
plane to the samples within `face_m / 2` of it (marking those out to the square face's
corners, `face_m / √2`, as covered), then move one face width along the plane
(perpendicular to the normal) to an uncovered sample, or to a random uncovered sample when
none is there; stop when fewer than `STOP_FRACTION` of the samples are uncovered.

Unlike voxel fitting, the faces follow the surface without regard to a grid, but they
depend on the (seeded) random start and restart points.
"""

from __future__ import annotations

import numpy as np
import trimesh
from pvt_coarse_basic.meshfile import fit_planes, onto_surface, orient, square_corners
from scipy.spatial import cKDTree

from pvt_app.geometry.faces import FaceSet, face_frames

#: Picking stops when fewer than this fraction of the samples are not yet covered by a face.
STOP_FRACTION = 0.02


def picked_faces(mesh: trimesh.Trimesh, face_m: float, min_points: int, samples: int,
                 max_planarity: float, seed: int, about: np.ndarray) -> FaceSet:
    """Square faces of side `face_m` metres picked over the mesh surface, ordered
    counterclockwise from north about `about` [2], then nearer, then higher first."""
    points, tri = trimesh.sample.sample_surface(mesh, samples, seed=0)
    tri_normals = mesh.face_normals[tri]
    tree = cKDTree(points)
    rng = np.random.default_rng(seed)
    covered = np.zeros(len(points), bool)
    found: list[tuple[np.ndarray, np.ndarray, float]] = []
    current = int(rng.integers(len(points)))
    while (~covered).sum() > STOP_FRACTION * len(points):
        near = np.asarray(tree.query_ball_point(points[current], face_m / 2), int)
        covered[current] = True
        if len(near) >= min_points:
            # a face is a square: its disc of fitting misses the corners, so cover out to them
            covered[tree.query_ball_point(points[current], face_m / np.sqrt(2))] = True
            centroid, normal, planarity = _plane(points[near], tri_normals[near])
            if planarity <= max_planarity:
                found.append((centroid, normal, planarity))
            current = _next_along_plane(centroid, normal, face_m, tree, covered, rng)
        else:
            current = _random_uncovered(covered, rng)
    if not found:
        return FaceSet.from_quads(np.zeros((0, 4, 3)), np.zeros((0, 3)))
    centroids, normals, planarities = (np.array(v) for v in zip(*found))
    centre = onto_surface(mesh, centroids, normals, face_m / 2)
    order = _order(centre, about)
    corners = square_corners(centre[order], normals[order], face_m)
    return FaceSet.from_quads(corners, normals[order], planarity=planarities[order])


def _plane(points: np.ndarray, tri_normals: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
    one = np.zeros(len(points), int)
    centroid, normal, planarity = fit_planes(points, one, np.array([len(points)]))
    normal = orient(normal, tri_normals.mean(axis=0, keepdims=True))
    return centroid[0], normal[0], float(planarity[0])


def _next_along_plane(centroid: np.ndarray, normal: np.ndarray, step: float, tree: cKDTree,
                      covered: np.ndarray, rng: np.random.Generator) -> int:
    x, y = face_frames(normal[None])
    for direction in (x[0], y[0], -x[0], -y[0]):
        distance, index = tree.query(centroid + step * direction)
        if distance <= step / 2 and not covered[index]:
            return int(index)
    return _random_uncovered(covered, rng)


def _random_uncovered(covered: np.ndarray, rng: np.random.Generator) -> int:
    free = np.flatnonzero(~covered)
    return int(free[rng.integers(len(free))]) if len(free) else 0


def _order(centre: np.ndarray, about: np.ndarray) -> np.ndarray:
    d = centre[:, :2] - about
    azimuth = np.round(np.mod(np.arctan2(-d[:, 0], d[:, 1]), 2 * np.pi), 9)
    reach = np.round(np.linalg.norm(d, axis=1), 9)
    return np.lexsort((-centre[:, 2], reach, azimuth))
