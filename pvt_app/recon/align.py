"""Similarity alignment of a reconstructed model to the rover's recorded camera poses.

A rover's imaging arc is often nearly straight, so camera centres alone leave the rotation
about the arc poorly determined (exactly undetermined for two cameras). The alignment here
takes the scale from the centres' spread and the rotation from the centres *and* the camera
orientations together: each camera contributes its centred centre (normalised by the
spread) and its three camera axes, as point pairs of one Kabsch problem.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Similarity:
    """x_target = scale · R @ x_source + t."""

    scale: float
    rotation: np.ndarray  # [3, 3]
    translation: np.ndarray  # [3]

    def apply(self, points: np.ndarray) -> np.ndarray:
        """Transform points [N, 3] (source frame) into the target frame."""
        return self.scale * np.asarray(points, float) @ self.rotation.T + self.translation

    def rotate(self, rotations: np.ndarray) -> np.ndarray:
        """Camera-to-world rotations [N, 3, 3] of the source frame in the target frame."""
        return np.einsum("ij,njk->nik", self.rotation, rotations)


def _project_to_rotation(h: np.ndarray) -> np.ndarray:
    """The rotation nearest to `h` [3, 3] (Kabsch / orthogonal Procrustes, det +1)."""
    u, _, vt = np.linalg.svd(h)
    d = np.sign(np.linalg.det(u @ vt)) or 1.0
    return u @ np.diag([1.0, 1.0, d]) @ vt


def align_poses(
    src_centers: np.ndarray, src_rotations: np.ndarray,
    tgt_centers: np.ndarray, tgt_rotations: np.ndarray,
    weights: np.ndarray | None = None, axes_weight: float = 1.0,
) -> Similarity:
    """Similarity taking source cameras onto target cameras.

    `*_centers` [N, 3] camera centres; `*_rotations` [N, 3, 3] camera-to-world rotations.
    N ≥ 1; with one camera the scale is taken as 1. `weights` [N] (default all 1) weight
    each camera in both the scale and the rotation. `axes_weight`: the camera axes' weight
    in the rotation against the centres' (1: equal; more when the target orientations are
    known better than the centres' directions, e.g. a rover's record).
    """
    cs, ct = np.asarray(src_centers, float), np.asarray(tgt_centers, float)
    rs, rt = np.asarray(src_rotations, float), np.asarray(tgt_rotations, float)
    w = np.ones(len(cs)) if weights is None else np.asarray(weights, float)
    w = w / w.sum()
    ms, mt = w @ cs, w @ ct
    ds, dt = cs - ms, ct - mt
    spread_s = np.sqrt(w @ (ds**2).sum(axis=1))
    spread_t = np.sqrt(w @ (dt**2).sum(axis=1))
    scale = spread_t / spread_s if spread_s > 1e-12 and spread_t > 1e-12 else 1.0
    h = np.einsum("n,ni,nj->ij", w, dt / max(spread_t, 1e-12), ds / max(spread_s, 1e-12))
    h += axes_weight * np.einsum("n,nij,nkj->ik", w, rt, rs)  # Σ w R_t R_sᵀ: the axes as point pairs
    rotation = _project_to_rotation(h)
    return Similarity(float(scale), rotation, mt - scale * rotation @ ms)


def pose_errors(
    sim: Similarity, src_centers: np.ndarray, src_rotations: np.ndarray,
    tgt_centers: np.ndarray, tgt_rotations: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """Per camera: position error (target units) and orientation error (degrees), [N] each."""
    moved = sim.apply(src_centers)
    pos = np.linalg.norm(moved - np.asarray(tgt_centers, float), axis=1)
    rel = np.einsum("nji,njk->nik", np.asarray(tgt_rotations, float), sim.rotate(src_rotations))
    cos = np.clip((np.trace(rel, axis1=1, axis2=2) - 1.0) / 2.0, -1.0, 1.0)
    return pos, np.degrees(np.arccos(cos))


def align_poses_robust(
    src_centers: np.ndarray, src_rotations: np.ndarray,
    tgt_centers: np.ndarray, tgt_rotations: np.ndarray,
    rounds: int = 3, axes_weight: float = 1.0,
) -> tuple[Similarity, np.ndarray]:
    """`align_poses` (with `axes_weight`), then refit without cameras whose position error
    exceeds 3× the median (and 1 % of the target spread), so one badly registered image
    cannot tilt the model. Returns the similarity and the inlier mask [N]."""
    n = len(src_centers)
    inliers = np.ones(n, bool)
    sim = align_poses(src_centers, src_rotations, tgt_centers, tgt_rotations, axes_weight=axes_weight)
    spread = float(np.linalg.norm(np.asarray(tgt_centers) - np.mean(tgt_centers, axis=0), axis=1).max()) or 1.0
    for _ in range(rounds):
        if n < 4:
            break
        pos, _ = pose_errors(sim, src_centers, src_rotations, tgt_centers, tgt_rotations)
        keep = pos <= max(3.0 * float(np.median(pos)), 0.01 * spread)
        if keep.sum() < 3 or (keep == inliers).all():
            break
        inliers = keep
        sim = align_poses(src_centers[keep], src_rotations[keep], tgt_centers[keep], tgt_rotations[keep],
                          axes_weight=axes_weight)
    return sim, inliers
