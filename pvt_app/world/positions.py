"""Where the rover may take pictures from (thesis §3.2): synthesised across the feature,
a ring, a grid, or an explicit list. Positions are [L, 3] ground points in site ENU;
the camera sits `camera.height_m` above each."""

from __future__ import annotations

import numpy as np

from pvt_app.errors import InputError
from pvt_app.geometry.faces import CoarseModel
from pvt_app.site.schema import (
    GridPositions,
    ListPositions,
    RingPositions,
    Site,
    SynthesizedPositions,
)


def polygon_contains(poly: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Even-odd rule: which of points [N, 2] are inside polygon [K, 2]."""
    x, y = points[:, 0:1], points[:, 1:2]
    a, b = poly, np.roll(poly, -1, axis=0)
    crosses = (a[:, 1] > y) != (b[:, 1] > y)
    with np.errstate(divide="ignore", invalid="ignore"):
        xint = a[:, 0] + (y - a[:, 1]) * (b[:, 0] - a[:, 0]) / (b[:, 1] - a[:, 1])
    return (np.sum(crosses & (x < xint), axis=1) % 2) == 1


def distance_to_polygon(poly: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Distance from points [N, 2] to the boundary of polygon [K, 2], metres."""
    a, b = poly[None], np.roll(poly, -1, axis=0)[None]
    p = points[:, None]
    ab = b - a
    t = np.clip(np.sum((p - a) * ab, axis=-1) / np.maximum(np.sum(ab * ab, axis=-1), 1e-12), 0, 1)
    nearest = a + t[..., None] * ab
    return np.linalg.norm(p - nearest, axis=-1).min(axis=1)


def ray_exit(poly: np.ndarray, origin: np.ndarray, direction: np.ndarray) -> float:
    """Distance along a 2D ray to its farthest crossing of the polygon boundary."""
    a, b = poly, np.roll(poly, -1, axis=0)
    e = b - a
    denom = direction[0] * e[:, 1] - direction[1] * e[:, 0]
    w = a - origin
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (w[:, 0] * e[:, 1] - w[:, 1] * e[:, 0]) / denom
        s = (w[:, 0] * direction[1] - w[:, 1] * direction[0]) / denom
    ok = (np.abs(denom) > 1e-12) & (s >= -1e-9) & (s <= 1 + 1e-9) & (t > 1e-9)
    return float(t[ok].max()) if ok.any() else 0.0


def ccw_from_north(points: np.ndarray, centre: np.ndarray) -> np.ndarray:
    """Order (indices) counterclockwise seen from above, starting at north, then by range."""
    d = points[:, :2] - centre
    azimuth = np.mod(np.arctan2(-d[:, 0], d[:, 1]), 2 * np.pi)  # 0 at north, CCW positive
    azimuth = np.round(azimuth, 9)
    return np.lexsort((-np.linalg.norm(d, axis=1), azimuth))


def rover_positions(site: Site, model: CoarseModel, source: str) -> np.ndarray:
    spec = site.positions
    if isinstance(spec, SynthesizedPositions):
        points = _synthesized(spec, site, model, source)
    elif isinstance(spec, RingPositions):
        points = _ring(spec, site, model, source)
    elif isinstance(spec, GridPositions):
        points = _grid(spec, site, model)
    else:
        points = _listed(spec)
    if len(points) == 0:
        raise InputError(source, "positions", "expected at least one rover position; none were produced")
    _check_approach(points, site, model, source)
    return points


def _centre(model: CoarseModel) -> np.ndarray:
    if model.footprint is not None:
        return model.footprint.mean(axis=0)
    return model.faces.center[:, :2].mean(axis=0)


def _synthesized(spec: SynthesizedPositions, site: Site, model: CoarseModel, source: str) -> np.ndarray:
    faces = model.faces
    rim_polygon = model.sight_rim
    if rim_polygon is None or (faces.column < 0).all():
        raise InputError(source, "positions.mode", "'synthesize' needs a coarse model with columns of faces (cylinder, outline); use ring, grid or list")
    rows = int(faces.row.max()) + 1
    k_max = spec.per_column or rows
    out = []
    for col in np.unique(faces.column[faces.column >= 0]):
        top = np.flatnonzero((faces.column == col) & (faces.row == 0))[0]
        n = faces.normal[top, :2] / np.linalg.norm(faces.normal[top, :2])
        start = faces.center[top, :2]
        across = ray_exit(rim_polygon, start, n)  # chord to the far rim
        rim = start + across * n
        for k in range(1, min(k_max, rows) + 1):
            rows_k = np.flatnonzero((faces.column == col) & (faces.row == k - 1))
            depth = -float(faces.center[rows_k[0], 2])
            beyond = spec.margin * across * site.camera.height_m / depth
            out.append([*(rim + beyond * n), 0.0])
    points = np.array(out, float).reshape(-1, 3)
    if model.footprint is not None and len(points):  # only those beyond the minimum approach
        far = distance_to_polygon(model.footprint, points[:, :2]) > site.rover.min_approach_m
        points = points[far & ~polygon_contains(model.footprint, points[:, :2])]
    return points[ccw_from_north(points, _centre(model))] if len(points) else points


def _ring(spec: RingPositions, site: Site, model: CoarseModel, source: str) -> np.ndarray:
    if spec.distance_from_edge_m < site.rover.min_approach_m:
        raise InputError(source, "positions.distance_from_edge_m",
                         f"expected at least rover.min_approach_m = {site.rover.min_approach_m:g}, got {spec.distance_from_edge_m:g}")
    centre = _centre(model)
    outline = model.footprint if model.footprint is not None else _hull(model)
    out = []
    for i in range(spec.count):
        phi = 2 * np.pi * i / spec.count
        d = np.array([-np.sin(phi), np.cos(phi)])
        edge = ray_exit(outline, centre, d)
        out.append([*(centre + (edge + spec.distance_from_edge_m) * d), 0.0])
    return np.array(out, float)


def _hull(model: CoarseModel) -> np.ndarray:
    from scipy.spatial import ConvexHull  # only for footprint-less meshes

    pts = np.asarray(model.mesh.vertices)[:, :2]  # type: ignore[attr-defined]
    return pts[ConvexHull(pts).vertices]


def _grid(spec: GridPositions, site: Site, model: CoarseModel) -> np.ndarray:
    centre = _centre(model)
    ticks = np.arange(-spec.extent_m, spec.extent_m + 1e-9, spec.spacing_m)
    ys, xs = np.meshgrid(ticks[::-1], ticks, indexing="ij")  # north row first, west to east
    points = np.column_stack([xs.ravel() + centre[0], ys.ravel() + centre[1]])
    if model.footprint is not None:
        keep = ~polygon_contains(model.footprint, points)
        keep &= distance_to_polygon(model.footprint, points) > site.rover.min_approach_m
        points = points[keep]
    return np.column_stack([points, np.zeros(len(points))])


def camera_heights(site: Site, n_positions: int) -> np.ndarray:
    """Camera height above each position's ground point [L], metres: `camera.height_m`, or a
    listed position's own `camera_heights_m` entry (an arm-mounted camera raised or lowered)."""
    spec = site.positions
    if isinstance(spec, ListPositions) and spec.camera_heights_m is not None:
        return np.asarray(spec.camera_heights_m, float)
    return np.full(n_positions, site.camera.height_m)


def _listed(spec: ListPositions) -> np.ndarray:
    return np.array([[*p[:2], p[2] if len(p) == 3 else 0.0] for p in spec.points], float)


def _check_approach(points: np.ndarray, site: Site, model: CoarseModel, source: str) -> None:
    if model.footprint is None:
        return
    inside = polygon_contains(model.footprint, points[:, :2])
    dist = distance_to_polygon(model.footprint, points[:, :2])
    bad = np.flatnonzero(inside | (dist < site.rover.min_approach_m - 1e-6))
    if len(bad):
        i = int(bad[0])
        where = "inside the feature" if inside[i] else f"{dist[i]:.2f} m from the feature edge"
        raise InputError(source, f"positions (position {i})",
                         f"is {where}, closer than rover.min_approach_m = {site.rover.min_approach_m:g}")
