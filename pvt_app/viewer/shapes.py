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


# Labels drawn as line strokes lying on the ground, north up (meshcat has no text): seven
# segments for digits, plus N (north) and f (face). Unit cell: 0.6 wide, 1 high.
_W = 0.6
_SEG = {"a": ((0, 1), (_W, 1)), "b": ((_W, 1), (_W, 0.5)), "c": ((_W, 0.5), (_W, 0)), "d": ((0, 0), (_W, 0)),
        "e": ((0, 0), (0, 0.5)), "f": ((0, 0.5), (0, 1)), "g": ((0, 0.5), (_W, 0.5))}
_DIGITS = ("abcdef", "bc", "abged", "abgcd", "fgbc", "afgcd", "afgedc", "abc", "abcdefg", "abfgcd")
_GLYPHS: dict[str, tuple[tuple[tuple[float, float], tuple[float, float]], ...]] = {
    **{str(i): tuple(_SEG[s] for s in segs) for i, segs in enumerate(_DIGITS)},
    "N": (((0, 0), (0, 1)), ((0, 1), (_W, 0)), ((_W, 0), (_W, 1))),
    "f": (((0.1, 0), (0.1, 0.9)), ((0.1, 0.9), (_W, 1)), ((0, 0.5), (0.45, 0.5))),
}


def text_segments(text: str, origin: np.ndarray, height_m: float) -> np.ndarray:
    """Segments [S, 2, 3] writing `text` (digits, N, f) on the plane z = origin[2], reading
    west to east with north up, its lower left corner at `origin`."""
    out = []
    for i, ch in enumerate(text):
        for (x0, y0), (x1, y1) in _GLYPHS[ch]:
            dx = i * 0.9
            out.append([[dx + x0, y0, 0.0], [dx + x1, y1, 0.0]])
    if not out:
        return np.zeros((0, 2, 3))
    return np.asarray(out, float) * height_m + np.asarray(origin, float)
