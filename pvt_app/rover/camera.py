"""The pinhole camera and camera poses, in COLMAP's conventions.

Camera axes: x right, y down, z forward (the optical axis). A pose is the camera centre C
in site ENU metres and `R_cam_to_world` (columns: the camera's x, y, z axes in the site
frame). COLMAP stores the inverse: world-to-camera rotation as a quaternion (qw, qx, qy, qz)
and translation t = −R_world_to_cam · C. Pixel (u, v) = (column, row); pixel centres sit at
half-integers, so the centre of pixel (0, 0) is (0.5, 0.5) as in COLMAP.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from numpy.typing import ArrayLike

UP = np.array([0.0, 0.0, 1.0])
NORTH = np.array([0.0, 1.0, 0.0])


@dataclass(frozen=True)
class PinholeCamera:
    """COLMAP PINHOLE: focal lengths and principal point in pixels."""

    width: int
    height: int
    fx: float
    fy: float
    cx: float
    cy: float

    def __post_init__(self) -> None:
        if self.width < 1 or self.height < 1:
            raise ValueError(f"PinholeCamera: expected a positive size, got {self.width}×{self.height}")
        if not (self.fx > 0 and self.fy > 0):
            raise ValueError("PinholeCamera: expected positive focal lengths")

    @classmethod
    def from_fov(cls, fov_deg: tuple[float, float], pixels: tuple[int, int]) -> PinholeCamera:
        """Full horizontal and vertical fields of view (degrees) across `pixels` (width, height)."""
        w, h = int(pixels[0]), int(pixels[1])
        fx = (w / 2) / math.tan(math.radians(fov_deg[0]) / 2)
        fy = (h / 2) / math.tan(math.radians(fov_deg[1]) / 2)
        return cls(w, h, fx, fy, w / 2, h / 2)

    def to_json(self) -> dict:
        return {"model": "PINHOLE", "width": self.width, "height": self.height,
                "fx": self.fx, "fy": self.fy, "cx": self.cx, "cy": self.cy}

    def pixel_directions(self) -> np.ndarray:
        """Unit ray directions in the camera frame for every pixel centre, row-major. [H·W, 3]
        (read-only; computed once per camera)"""
        return _pixel_directions(self)

    def _directions(self) -> np.ndarray:
        u = (np.arange(self.width) + 0.5 - self.cx) / self.fx
        v = (np.arange(self.height) + 0.5 - self.cy) / self.fy
        uu, vv = np.meshgrid(u, v)
        d = np.stack([uu.ravel(), vv.ravel(), np.ones(uu.size)], axis=1)
        d /= np.linalg.norm(d, axis=1, keepdims=True)
        d.setflags(write=False)
        return d

    def project(self, points_cam: np.ndarray) -> np.ndarray:
        """Camera-frame points [N, 3] (z > 0) to pixel coordinates (u, v) [N, 2]."""
        p = np.asarray(points_cam, float)
        return np.stack([self.fx * p[:, 0] / p[:, 2] + self.cx, self.fy * p[:, 1] / p[:, 2] + self.cy], axis=1)


@lru_cache(maxsize=8)
def _pixel_directions(camera: PinholeCamera) -> np.ndarray:
    return camera._directions()


def look_at(center: ArrayLike, target: ArrayLike) -> np.ndarray:
    """R_cam_to_world [3, 3] for a camera at `center` looking at `target` with no roll
    (image rows stay level). Looking straight down, image up is north."""
    forward = np.asarray(target, float) - np.asarray(center, float)
    norm = np.linalg.norm(forward)
    if norm < 1e-12:
        raise ValueError("look_at: the target is at the camera centre")
    z = forward / norm
    x = np.cross(z, UP)
    if np.linalg.norm(x) < 1e-9:
        x = np.cross(z, -NORTH) if z[2] < 0 else np.cross(z, NORTH)
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    return np.column_stack([x, y, z])


def world_to_camera(center: np.ndarray, r_cam_to_world: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Site points [N, 3] into the camera frame. [N, 3]"""
    return (np.asarray(points, float) - np.asarray(center, float)) @ np.asarray(r_cam_to_world, float)


def rotation_to_quaternion(r: np.ndarray) -> tuple[float, float, float, float]:
    """Rotation matrix [3, 3] → unit quaternion (qw, qx, qy, qz) with qw ≥ 0."""
    m = np.asarray(r, float)
    trace = m[0, 0] + m[1, 1] + m[2, 2]
    if trace > 0:
        s = 2.0 * math.sqrt(1.0 + trace)
        q = (0.25 * s, (m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s)
    elif m[0, 0] > m[1, 1] and m[0, 0] > m[2, 2]:
        s = 2.0 * math.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2])
        q = ((m[2, 1] - m[1, 2]) / s, 0.25 * s, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s)
    elif m[1, 1] > m[2, 2]:
        s = 2.0 * math.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2])
        q = ((m[0, 2] - m[2, 0]) / s, (m[0, 1] + m[1, 0]) / s, 0.25 * s, (m[1, 2] + m[2, 1]) / s)
    else:
        s = 2.0 * math.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1])
        q = ((m[1, 0] - m[0, 1]) / s, (m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, 0.25 * s)
    arr = np.array(q) / np.linalg.norm(q)
    if arr[0] < 0:
        arr = -arr
    return float(arr[0]), float(arr[1]), float(arr[2]), float(arr[3])


def quaternion_to_rotation(q: tuple[float, float, float, float] | np.ndarray) -> np.ndarray:
    """Unit quaternion (qw, qx, qy, qz) → rotation matrix [3, 3]."""
    w, x, y, z = np.asarray(q, float) / np.linalg.norm(q)
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])
