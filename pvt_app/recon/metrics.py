"""Model-against-truth metrics: precision, recall and F-score at distance thresholds
(Tanks and Temples), median error, and the thesis's voxel coverage / spurious voxels
(Table 6.3).

Definitions (distances in site metres):

- *precision(d)*: share of model points whose distance to the truth surface is ≤ d. The
  distance is point-to-triangle (trimesh's closest point on the mesh).
- *recall(d)*: share of truth surface samples (area-uniform, `sample_truth`) whose
  distance to the nearest model point is ≤ d (a k-d tree over the model points).
- *F(d)* = 2PR / (P + R), 0 when both are 0.
- *median error*: median of the model points' distances to the truth surface.
- *voxel coverage* and *spurious voxels* (thesis §6.4.1): the truth surface samples and the
  model points are each binned into a grid of cubes of side `voxel_m` (0.2 m, on a grid
  anchored at the site origin). Coverage = |truth voxels ∩ model voxels| / |truth voxels|;
  spurious = |model voxels \\ truth voxels| / |model voxels|, both in percent. The thesis
  voxelised the LIDAR model's vertices; we voxelise dense surface samples instead (spacing
  at most half a voxel), so every voxel the truth surface passes through is occupied.
  `pvt evaluate` restricts both to the target surface when the run's site gives faces: the
  truth triangles on the coarse faces, and the model points on those faces.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np


@dataclass(frozen=True)
class TruthSamples:
    """Area-uniform samples of the truth surface: points [N, 3], their triangle index [N]
    and the nominal spacing (m) between neighbours."""

    points: np.ndarray
    triangle: np.ndarray
    spacing_m: float
    _cache: dict[str, Any] = field(default_factory=dict, repr=False, compare=False)

    def tree(self) -> Any:
        """A k-d tree over the samples, built once."""
        if "tree" not in self._cache:
            from scipy.spatial import cKDTree

            self._cache["tree"] = cKDTree(self.points)
        return self._cache["tree"]


def sample_truth(mesh: object, spacing_m: float = 0.05, max_samples: int = 2_000_000,
                 seed: int = 0) -> TruthSamples:
    """Sample a trimesh surface about every `spacing_m` (area / spacing² samples), coarser if
    that would exceed `max_samples`; the spacing actually used is returned."""
    import trimesh

    area = float(mesh.area)  # type: ignore[attr-defined]
    n = int(np.ceil(area / spacing_m**2))
    if n > max_samples:
        n = max_samples
        spacing_m = float(np.sqrt(area / n))
    points, tri = trimesh.sample.sample_surface(mesh, n, seed=seed)
    return TruthSamples(np.asarray(points, float), np.asarray(tri), spacing_m)


def closest_on_mesh(mesh: object, points: np.ndarray, tree: Any = None, k: int = 16,
                    chunk: int = 20_000) -> np.ndarray:
    """The nearest surface point [N, 3] of a trimesh mesh to each of `points` [N, 3].

    Candidate triangles are the `k` whose centroids are nearest each point (`tree`: a k-d
    tree over the triangle centroids, built if not given); the exact closest point is taken
    over them. For a mesh of similar-sized triangles the nearest triangle is among them
    unless more than `k` centroids are closer than its own."""
    import trimesh
    from scipy.spatial import cKDTree

    points = np.asarray(points, float).reshape(-1, 3)
    if len(points) == 0:
        return np.zeros((0, 3))
    triangles = np.asarray(mesh.triangles)  # type: ignore[attr-defined]
    tree = cKDTree(triangles.mean(axis=1)) if tree is None else tree
    k = min(k, len(triangles))
    out = np.empty_like(points)
    for start in range(0, len(points), chunk):
        block = points[start:start + chunk]
        _, idx = tree.query(block, k=k, workers=1)
        cand = np.asarray(idx).reshape(len(block), k)
        repeated = np.repeat(block, k, axis=0)
        closest = trimesh.triangles.closest_point(triangles[cand.ravel()], repeated).reshape(len(block), k, 3)
        best = np.linalg.norm(closest - block[:, None, :], axis=2).argmin(axis=1)
        out[start:start + chunk] = closest[np.arange(len(block)), best]
    return out


def distances_to_mesh(mesh: object, points: np.ndarray, tree: Any = None, k: int = 16,
                      chunk: int = 20_000) -> np.ndarray:
    """Unsigned point-to-surface distance [N] (m) of `points` [N, 3] to a trimesh mesh (the
    candidate search of `closest_on_mesh`)."""
    points = np.asarray(points, float).reshape(-1, 3)
    return np.linalg.norm(closest_on_mesh(mesh, points, tree, k, chunk) - points, axis=1)


def distances_to_points(queries: np.ndarray, points: np.ndarray, up_to: float = np.inf) -> np.ndarray:
    """Distance [N] from each query [N, 3] to its nearest point in `points` [M, 3]; inf when
    M = 0, and (a much faster search) wherever it is more than `up_to`."""
    from scipy.spatial import cKDTree

    queries = np.asarray(queries, float).reshape(-1, 3)
    if len(points) == 0:
        return np.full(len(queries), np.inf)
    return cKDTree(np.asarray(points, float)).query(queries, workers=1, distance_upper_bound=up_to)[0]


def f_score(precision: float, recall: float) -> float:
    return 0.0 if precision + recall == 0 else 2 * precision * recall / (precision + recall)


def precision_recall(model_to_truth: np.ndarray, truth_to_model: np.ndarray,
                     thresholds: tuple[float, ...]) -> dict[str, dict[str, float]]:
    """`precision`, `recall`, `f_score`, each {str(d): value in [0, 1]} for every threshold d.
    `model_to_truth` [N] and `truth_to_model` [M] are the two directed distance arrays; an
    empty model has precision 0."""
    out: dict[str, dict[str, float]] = {"precision": {}, "recall": {}, "f_score": {}}
    for d in thresholds:
        p = float(np.mean(model_to_truth <= d)) if len(model_to_truth) else 0.0
        r = float(np.mean(truth_to_model <= d)) if len(truth_to_model) else 0.0
        key = f"{d:g}"
        out["precision"][key], out["recall"][key], out["f_score"][key] = p, r, f_score(p, r)
    return out


def voxel_keys(points: np.ndarray, voxel_m: float) -> np.ndarray:
    """The distinct voxels [K] that contain at least one of `points` [N, 3], as one int64
    key per voxel (indices on a grid anchored at the origin, 21 bits each)."""
    if len(points) == 0:
        return np.zeros(0, np.int64)
    ijk = np.floor(np.asarray(points, float) / voxel_m).astype(np.int64) + (1 << 20)
    return np.unique((ijk[:, 0] << 42) | (ijk[:, 1] << 21) | ijk[:, 2])


def voxel_metrics(model_points: np.ndarray, truth_points: np.ndarray, voxel_m: float = 0.2) -> dict[str, float]:
    """Thesis Table 6.3 figures, in percent: `voxel_coverage_pct` (truth voxels also occupied
    by the model) and `spurious_voxels_pct` (model voxels not occupied by the truth), with
    the voxel counts."""
    vm, vt = voxel_keys(model_points, voxel_m), voxel_keys(truth_points, voxel_m)
    both = len(np.intersect1d(vm, vt, assume_unique=True))
    return {
        "voxel_m": voxel_m,
        "truth_voxels": int(len(vt)),
        "model_voxels": int(len(vm)),
        "voxel_coverage_pct": 100.0 * both / len(vt) if len(vt) else 0.0,
        "spurious_voxels_pct": 100.0 * (len(vm) - both) / len(vm) if len(vm) else 0.0,
    }
