"""Multi-view dense fusion: every image's depth map from the pairs it was matched in, and a
point kept only when other views' depth maps agree with it.

The two-view step (`pvt_recon_colmap.dense`) trusts each pair on its own: a pair's wrong
match becomes a point. Here each pair's triangulated cloud is also drawn into the depth
maps of both its images (nearest surface wins), so every image gets a depth map from all
its pairs. A point of pair (a, b) is then checked against the depth maps of the *other*
images that see it: it is consistent with an image when its depth there agrees with that
image's depth map within `tolerance_px` pixel footprints (depth · tolerance_px / f — the
size of a pixel on the surface, so the check is as strict at 100 m as at 1 m). A point is
kept when at least `min_views` other images agree (images that see the point's place but
have no depth there neither agree nor disagree). The kept points are then merged one per
voxel of the median pixel footprint, as the two-view step does.

Poses are camera centres [3] and camera-to-world rotations [3, 3] (x right, y down, z
forward); K the pinhole matrix [3, 3].
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: Depth agreement, in pixel footprints: SGM depths at a usable baseline scatter by one or
#: two footprints, a wrong match by far more.
TOLERANCE_PX = 4.0
#: Other views that must agree with a point for it to be kept.
MIN_VIEWS = 1


@dataclass(frozen=True)
class View:
    """An image's pose and its depth map [H, W] (m along the optical axis; NaN: none)."""

    center: np.ndarray
    rotation: np.ndarray
    depth: np.ndarray


def project(points: np.ndarray, center: np.ndarray, rotation: np.ndarray, K: np.ndarray,
            ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Pixel column, row (rounded to whole pixels) and depth of world points [N, 3]."""
    cam = (np.asarray(points, float) - center) @ rotation
    z = cam[:, 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        u = K[0, 0] * cam[:, 0] / z + K[0, 2]
        v = K[1, 1] * cam[:, 1] / z + K[1, 2]
    return np.floor(u).astype(np.int64, copy=False), np.floor(v).astype(np.int64, copy=False), z


def _inside(u: np.ndarray, v: np.ndarray, z: np.ndarray, shape: tuple[int, int]) -> np.ndarray:
    h, w = shape
    return (z > 0) & (u >= 0) & (u < w) & (v >= 0) & (v < h)


def splat(depth: np.ndarray, points: np.ndarray, center: np.ndarray, rotation: np.ndarray, K: np.ndarray) -> None:
    """Draw world points into `depth` [H, W] in place, the nearest one winning each pixel."""
    u, v, z = project(points, center, rotation, K)
    ok = _inside(u, v, z, depth.shape)
    flat = np.full(depth.size, np.inf)
    np.minimum.at(flat, v[ok] * depth.shape[1] + u[ok], z[ok])
    current = np.where(np.isnan(depth.ravel()), np.inf, depth.ravel())
    nearest = np.minimum(current, flat)
    depth[:] = np.where(np.isfinite(nearest), nearest, np.nan).reshape(depth.shape)


def agreeing_views(points: np.ndarray, views: list[View], K: np.ndarray,
                   tolerance_px: float = TOLERANCE_PX) -> tuple[np.ndarray, np.ndarray]:
    """Per point [N]: how many of `views` agree with its depth (within `tolerance_px` pixel
    footprints) and how many disagree (have a depth there that does not agree)."""
    agree = np.zeros(len(points), int)
    disagree = np.zeros(len(points), int)
    f = float(K[0, 0])
    for view in views:
        u, v, z = project(points, view.center, view.rotation, K)
        ok = _inside(u, v, z, view.depth.shape)
        seen = np.full(len(points), np.nan)
        seen[ok] = view.depth[v[ok], u[ok]]
        has = np.isfinite(seen)
        close = np.zeros(len(points), bool)
        close[has] = np.abs(seen[has] - z[has]) <= tolerance_px * z[has] / f
        agree += close
        disagree += has & ~close
    return agree, disagree


def confirmed(clouds: dict[tuple[str, str], np.ndarray], poses: dict[str, tuple[np.ndarray, np.ndarray]],
              K: np.ndarray, shape: tuple[int, int], min_views: int = MIN_VIEWS,
              tolerance_px: float = TOLERANCE_PX) -> dict[tuple[str, str], np.ndarray]:
    """Per pair of `clouds` (pair of image names → world points [N, 3]): the mask [N] of its
    points that at least `min_views` images other than the pair's own agree with. Every
    image's depth map is drawn from all the pairs it is in; `poses`: name → centre, rotation."""
    depth = {name: np.full(shape, np.nan) for name in poses}
    for (a, b), cloud in clouds.items():
        for name in (a, b):
            splat(depth[name], cloud, *poses[name], K)
    masks = {}
    for (a, b), cloud in clouds.items():
        others = [View(*poses[n], depth[n]) for n in poses if n not in (a, b)]
        agree, _ = agreeing_views(cloud, others, K, tolerance_px)
        masks[(a, b)] = agree >= min_views
    return masks


def fuse_views(clouds: dict[tuple[str, str], np.ndarray], poses: dict[str, tuple[np.ndarray, np.ndarray]],
               K: np.ndarray, shape: tuple[int, int], min_views: int = MIN_VIEWS,
               tolerance_px: float = TOLERANCE_PX) -> tuple[np.ndarray, dict[str, int]]:
    """The `confirmed` points of all pairs merged one per voxel of their median pixel
    footprint [M, 3], and counts: `candidates` (all pairs' points), `kept` (confirmed)."""
    from pvt_recon_colmap.dense import fuse

    masks = confirmed(clouds, poses, K, shape, min_views, tolerance_px)
    kept = {pair: cloud[masks[pair]] for pair, cloud in clouds.items() if masks[pair].any()}
    counts = {"candidates": int(sum(len(c) for c in clouds.values())), "kept": int(sum(len(k) for k in kept.values()))}
    if not kept:
        return np.zeros((0, 3)), counts
    footprints = [float(np.median(np.linalg.norm(good - poses[a][0], axis=1))) / float(K[0, 0])
                  for (a, _), good in kept.items()]
    return fuse(list(kept.values()), float(np.median(footprints))), counts
