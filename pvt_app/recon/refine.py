"""Rigid refinement of a model's placement onto the truth before scoring, as the Tanks and
Temples benchmark does after its pose-based registration.

A model placed by its camera poses carries their error: for a two-view SfM model a few
tenths of a degree of relative-pose error moves a close-range cloud by millimetres, which
a 2τ test reads as "missing" even when the surface's shape is all there. Refinement
separates the two: trimmed point-to-surface ICP, rigid (no scale), from the placement the
poses gave, matching only points already within `reach_m` of the truth — so it can take
out a small misplacement but cannot pull a wrong surface onto the right one from afar.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from pvt_app.recon.metrics import closest_on_mesh


@dataclass(frozen=True)
class Refinement:
    """x_refined = rotation @ x + translation; how far it moved the model's centroid (m)
    and turned it (°); RMS distance (m) of the matched points before and after."""

    rotation: np.ndarray
    translation: np.ndarray
    moved_m: float
    turned_deg: float
    rms_before_m: float
    rms_after_m: float

    def apply(self, points: np.ndarray) -> np.ndarray:
        return np.asarray(points, float) @ self.rotation.T + self.translation


IDENTITY = Refinement(np.eye(3), np.zeros(3), 0.0, 0.0, 0.0, 0.0)


def refine_onto_truth(points: np.ndarray, truth_mesh: Any, reach_m: float, tree: Any = None,
                      iterations: int = 30, sample: int = 4000, seed: int = 0) -> Refinement:
    """The rigid motion that best lays `points` [N, 3] onto the truth surface, by trimmed
    ICP (pairs farther apart than `reach_m` left out at every step). Identity when fewer
    than 10 points are within reach."""
    import trimesh

    points = np.asarray(points, float).reshape(-1, 3)
    if len(points) > sample:
        points = points[np.random.default_rng(seed).choice(len(points), sample, replace=False)]
    total = np.eye(4)
    moved = points
    rms_before = None
    for _ in range(iterations):
        closest = closest_on_mesh(truth_mesh, moved, tree)
        gap = np.linalg.norm(closest - moved, axis=1)
        near = gap <= reach_m
        if near.sum() < 10:
            break
        rms = float(np.sqrt(np.mean(gap[near] ** 2)))
        rms_before = rms if rms_before is None else rms_before
        step, _, _ = trimesh.registration.procrustes(moved[near], closest[near], reflection=False, scale=False)
        total = step @ total
        moved = trimesh.transform_points(points, total)
        if np.linalg.norm(step[:3, 3]) < 1e-3 * reach_m and np.allclose(step[:3, :3], np.eye(3), atol=1e-7):
            break
    if rms_before is None:
        return IDENTITY
    closest = closest_on_mesh(truth_mesh, moved, tree)
    gap = np.linalg.norm(closest - moved, axis=1)
    near = gap <= reach_m
    rms_after = float(np.sqrt(np.mean(gap[near] ** 2))) if near.any() else float("nan")
    rotation, translation = total[:3, :3], total[:3, 3]
    centroid = points.mean(axis=0)
    turned = float(np.degrees(np.arccos(np.clip((np.trace(rotation) - 1) / 2, -1, 1))))
    return Refinement(rotation, translation, float(np.linalg.norm(rotation @ centroid + translation - centroid)),
                      turned, rms_before, rms_after)
