"""Maximum viewing distance for a target 3D resolution (thesis §4.4.1, eq. 4.1 and 4.2).

`r_3d` is the target 3D resolution (metres between model points); `p_ratio` the image
pixels per model point along one axis (3: a 3×3 square of pixels per point, [73]). Each
equation is evaluated with the x and with the y field of view and pixel count, and the
smaller distance is kept.
"""

from __future__ import annotations

import math
from typing import Protocol

import numpy as np

from pvt_app.thresholds.cameras import CameraSpec

DEFAULT_P_RATIO = 3.0


class Optics(Protocol):
    """What eq. 4.2 needs of a camera: a `CameraSpec`, or a site file's `camera`."""

    @property
    def fov_deg(self) -> tuple[float, float]: ...

    @property
    def pixels(self) -> tuple[int, int]: ...


def _check(r_3d_m: float, p_ratio: float) -> None:
    if not r_3d_m > 0:
        raise ValueError(f"3D resolution: expected > 0 m, got {r_3d_m}")
    if not p_ratio > 0:
        raise ValueError(f"p_ratio: expected > 0, got {p_ratio}")


def max_distance_straight_m(camera: CameraSpec, r_3d_m: float, p_ratio: float = DEFAULT_P_RATIO) -> float:
    """Eq. 4.1: the farthest distance (m) at which a face seen straight on gets `r_3d_m`.

    d ≤ min over axes of (r_3d / p_ratio) · pixels / (2 tan(fov / 2))."""
    _check(r_3d_m, p_ratio)
    r_surface = r_3d_m / p_ratio
    return min(r_surface * px / (2 * math.tan(math.radians(fov) / 2))
               for fov, px in zip(camera.fov_deg, camera.pixels))


def max_distance_m(camera: Optics, r_3d_m: float, view_angle_deg: float | np.ndarray,
                   p_ratio: float = DEFAULT_P_RATIO) -> np.ndarray:
    """Eq. 4.2: the farthest distance (m) from the face centre at view angle α (deg) at which
    the largest pixel — at the far edge of the field of view — still gets `r_3d_m`.

    d ≤ (r_3d/p_ratio) · cos(α + fov/2) · cos(α + A) / (cos α · sin(fov/2 − A)),
    A = atan((1 − 2/pixels) · tan(fov/2)). 0 where the far edge of the view misses the
    face plane (α + fov/2 ≥ 90°). Same shape as `view_angle_deg`."""
    _check(r_3d_m, p_ratio)
    alpha = np.radians(np.asarray(view_angle_deg, dtype=float))
    r_surface = r_3d_m / p_ratio
    out = np.full(alpha.shape, np.inf)
    for fov_deg, px in zip(camera.fov_deg, camera.pixels):
        half = math.radians(fov_deg) / 2
        a = math.atan((1 - 2 / px) * math.tan(half))
        with np.errstate(invalid="ignore", divide="ignore"):
            d = r_surface * np.cos(alpha + half) * np.cos(alpha + a) / (np.cos(alpha) * math.sin(half - a))
        out = np.minimum(out, np.where(alpha + half < math.pi / 2, d, 0.0))
    return out


def max_view_angle_deg(camera: CameraSpec, r_3d_m: float, distance_m: float,
                       p_ratio: float = DEFAULT_P_RATIO) -> float:
    """The largest view angle (deg) at which eq. 4.2 still allows `distance_m`; 0 when even
    straight on is too far. (§4.4.1: a 500 m canyon at 10 cm with the T3 gives ≈ 30°.)"""
    if not distance_m > 0:
        raise ValueError(f"viewing distance: expected > 0 m, got {distance_m}")

    def slack(angle: float) -> float:
        return float(max_distance_m(camera, r_3d_m, angle, p_ratio)) - distance_m

    if slack(0.0) < 0:
        return 0.0
    lo, hi = 0.0, 90.0 - max(camera.fov_deg) / 2  # eq. 4.2 falls monotonically to 0 here
    while hi - lo > 1e-7:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if slack(mid) >= 0 else (lo, mid)
    return lo
