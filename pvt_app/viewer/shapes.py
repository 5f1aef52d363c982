"""Plain geometry for the 3D view, in site ENU metres (z up); no meshcat here.

Shapes: points [N, 3]; segments [S, 2, 3] (start, end); transforms 4×4 homogeneous.
"""

from __future__ import annotations

import math

import numpy as np

from pvt_app.world.build import World

Y = np.array([0.0, 1.0, 0.0])


def scene_radius(world: World) -> float:
    """Metres from the site origin to the farthest face corner, rover position or camera."""
    pts = np.vstack([world.faces.corners.reshape(-1, 3), world.positions, world.cameras])
    return float(max(np.linalg.norm(pts[:, :2], axis=1).max(), np.abs(pts[:, 2]).max(), 1.0))


def metres_per_unit(radius_m: float) -> float:
    """A round display scale (1, 2 or 5 × 10^k metres per unit) fitting the scene in ~10 units,
    so meshcat's 1-unit grid cells are round numbers of metres."""
    target = radius_m / 10.0
    k = math.floor(math.log10(target))
    for m in (1.0, 2.0, 5.0, 10.0):
        if m * 10.0**k >= target:
            return m * 10.0**k
    return 10.0 ** (k + 1)


def face_quads(world: World, lift_m: float) -> tuple[np.ndarray, np.ndarray]:
    """Vertices [4P, 3] and triangles [2P, 3] of the faces, lifted `lift_m` along their
    normals so they show in front of the terrain mesh."""
    corners = world.faces.corners + lift_m * world.faces.normal[:, None, :]
    base = 4 * np.arange(len(corners))[:, None]
    tris = np.concatenate([base + [0, 1, 2], base + [0, 2, 3]])
    return corners.reshape(-1, 3), tris


def rotation_y_to(direction: np.ndarray) -> np.ndarray:
    """3×3 rotation taking +y (meshcat's cylinder axis) to the unit `direction`."""
    d = np.asarray(direction, float)
    d = d / np.linalg.norm(d)
    v = np.cross(Y, d)
    c = float(Y @ d)
    if np.linalg.norm(v) < 1e-12:
        return np.eye(3) if c > 0 else np.diag([1.0, -1.0, -1.0])
    k = np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])
    return np.eye(3) + k + k @ k / (1.0 + c)


def transform(rotation: np.ndarray | None = None, translation: np.ndarray | None = None,
              scale: float = 1.0) -> np.ndarray:
    """4×4 homogeneous transform: x ↦ R·(scale·x) + t."""
    m = np.eye(4)
    m[:3, :3] = (np.eye(3) if rotation is None else rotation) * scale
    if translation is not None:
        m[:3, 3] = translation
    return m


def yaw_towards(origin: np.ndarray, target: np.ndarray) -> np.ndarray:
    """3×3 rotation about z turning +x toward `target` seen from `origin` (the rover heading)."""
    d = np.asarray(target, float)[:2] - np.asarray(origin, float)[:2]
    yaw = math.atan2(d[1], d[0]) if np.linalg.norm(d) > 1e-9 else 0.0
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
