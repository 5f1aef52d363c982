"""Which points belong to which face of the coarse model, and how much of each face a
model covers.

A point belongs to face p when its projection onto the face's plane falls inside the
face's rectangle (width × height about the centre, in the face frame) and it lies within
`band_m` of that plane on either side; of several such faces the nearest plane wins.
Points on no face (a pit floor, the plains around it) belong to none (−1).
"""

from __future__ import annotations

import numpy as np

from pvt_app.geometry.faces import FaceSet


def default_band_m(faces: FaceSet) -> float:
    """A quarter of the median smaller face side: wide enough for the truth's relief,
    narrow enough to keep a wall's points off its neighbours."""
    return 0.25 * float(np.median(np.minimum(faces.width, faces.height)))


def assign_to_faces(points: np.ndarray, faces: FaceSet, band_m: float) -> np.ndarray:
    """Face index [N] of each point [N, 3], −1 for none."""
    points = np.asarray(points, float).reshape(-1, 3)
    best = np.full(len(points), -1)
    best_off = np.full(len(points), np.inf)
    for p in range(len(faces)):
        rel = points - faces.center[p]
        off = np.abs(rel @ faces.normal[p])
        u, v = rel @ faces.x_axis[p], rel @ faces.y_axis[p]
        inside = (np.abs(u) <= faces.width[p] / 2) & (np.abs(v) <= faces.height[p] / 2) & (off <= band_m)
        better = inside & (off < best_off)
        best[better], best_off[better] = p, off[better]
    return best


def face_results(
    faces: FaceSet, truth_face: np.ndarray, truth_to_model: np.ndarray, model_face: np.ndarray,
    model_to_truth: np.ndarray, thresholds: tuple[float, ...], reconstructed_at_m: float,
    reconstructed_share: float = 0.5,
) -> list[dict[str, object]]:
    """Per face: model `points` on it, truth `samples` on it, `coverage` {d: share of its
    truth samples within d of a model point}, `precision` {d: share of its model points
    within d of the truth}, and `reconstructed` — at least `reconstructed_share` of its
    truth samples within `reconstructed_at_m` of a model point."""
    rows = []
    for p in range(len(faces)):
        mine_t, mine_m = truth_face == p, model_face == p
        n_t, n_m = int(mine_t.sum()), int(mine_m.sum())
        cover = {f"{d:g}": float(np.mean(truth_to_model[mine_t] <= d)) if n_t else 0.0 for d in thresholds}
        prec = {f"{d:g}": float(np.mean(model_to_truth[mine_m] <= d)) if n_m else 0.0 for d in thresholds}
        share = float(np.mean(truth_to_model[mine_t] <= reconstructed_at_m)) if n_t else 0.0
        rows.append({
            "face": p, "points": n_m, "samples": n_t, "coverage": cover, "precision": prec,
            "coverage_at_criterion": share, "reconstructed": bool(n_t and share >= reconstructed_share),
        })
    return rows


def near_face(points: np.ndarray, faces: FaceSet, face: int, band_m: float, grow: float = 1.5) -> np.ndarray:
    """Mask [N] of the points whose projection falls within face `face`'s rectangle grown by
    `grow` about its centre and lie within `2 * band_m` of its plane: the face's
    neighbourhood, for fitting a model's placement there."""
    points = np.asarray(points, float).reshape(-1, 3)
    rel = points - faces.center[face]
    u, v = rel @ faces.x_axis[face], rel @ faces.y_axis[face]
    return ((np.abs(u) <= grow * faces.width[face] / 2) & (np.abs(v) <= grow * faces.height[face] / 2)
            & (np.abs(rel @ faces.normal[face]) <= 2 * band_m))
