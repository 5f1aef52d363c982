"""Minimum relative view angle from feature-localisation precision (thesis §4.4.4, Table 4.2).

The thesis's two-camera simulation: a planar face (the plane z = 0 of the face frame,
normal +z) is seen by camera 1 straight on and by camera 2 at view-angle components
(θx, θy) — both from the same distance, both aimed at the face centre. Both cameras have an
even number of pixels, so the boresight falls between the four central pixels. The feature
is where the ray through the upper-left of camera 1's four central pixels meets the face.
Camera 2's *correct* pixel is the one whose ray meets the face closest to the feature. The
feature is then mis-localised in camera 2 by δ pixels along a row, along a column and along
the diagonal; each mis-localised ray is triangulated with camera 1's ray (the midpoint of
their closest approach) and its distance from the true feature is divided by camera 2's
surface resolution there (the larger side of the matched pixel's footprint on the face).
Where the largest of the three ratios exceeds 3 (the 3×3-pixels-per-point rule, [73]) the
relative view angle is "too small"; the minimum relative view angle is the largest view-
angle component of camera 2 in that region (Fig. 4.24 is drawn over the two components).

Camera frames: x right, y up, looking along −n for camera 1; camera 2 keeps the face's
y axis as its "up" (no roll). Image coordinates are in pixels from the principal point,
pixel centres at half-integers. Everything is in units of the viewing distance, so the
answer does not depend on the distance (and barely on the camera, as the thesis found).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from pvt_app.thresholds.cameras import CANON_T3_100MM, CameraSpec

#: Table 4.2 of the thesis: localisation precision (px) → minimum relative view angle (deg).
TABLE_4_2 = {0.1: 2.5, 0.2: 5.0, 0.3: 7.0, 1.0: 22.0}
#: The lab's viewing distance in the simulation (§4.4.4), metres.
LAB_DISTANCE_M = 1.35
#: Error over surface resolution above which the relative angle is "too small".
ERROR_RATIO_LIMIT = 3.0


@dataclass(frozen=True)
class AmbiguityMap:
    """The simulation over a grid of camera-2 view-angle components.

    `theta_x_deg`, `theta_y_deg` [N]: the grid axes; `ratio` [3, N, N] error over camera 2's
    surface resolution for the row, column and diagonal mis-localisations, indexed
    [case, θx, θy]; `correct_ratio` [N, N] the same for the correct pixel.
    """

    theta_x_deg: np.ndarray
    theta_y_deg: np.ndarray
    ratio: np.ndarray
    correct_ratio: np.ndarray
    localisation_px: float

    def too_small(self, limit: float = ERROR_RATIO_LIMIT) -> np.ndarray:
        """[N, N] True where the worst mis-localisation error exceeds `limit` resolutions."""
        return np.nanmax(self.ratio, axis=0) > limit

    def min_relative_view_deg(self, limit: float = ERROR_RATIO_LIMIT) -> float:
        """The largest view-angle component of camera 2 inside the too-small region."""
        tx, ty = np.meshgrid(self.theta_x_deg, self.theta_y_deg, indexing="ij")
        component = np.maximum(np.abs(tx), np.abs(ty))
        return float(component[self.too_small(limit)].max(initial=0.0))

    def min_relative_vector_deg(self, limit: float = ERROR_RATIO_LIMIT) -> float:
        """The largest single angle between the two view directions in the too-small region."""
        tx, ty = np.meshgrid(np.radians(self.theta_x_deg), np.radians(self.theta_y_deg), indexing="ij")
        angle = np.degrees(np.arccos(1.0 / np.sqrt(1 + np.tan(tx) ** 2 + np.tan(ty) ** 2)))
        return float(angle[self.too_small(limit)].max(initial=0.0))


def simulate(localisation_px: float, camera: CameraSpec = CANON_T3_100MM, half_range_deg: float = 30.0,
             step_deg: float = 0.1) -> AmbiguityMap:
    """Run the two-camera simulation on a square (θx, θy) grid, −half_range…+half_range deg."""
    axis = np.arange(-half_range_deg, half_range_deg + step_deg / 2, step_deg)
    return simulate_grid(localisation_px, axis, axis, camera)


def simulate_grid(localisation_px: float, theta_x_deg: np.ndarray, theta_y_deg: np.ndarray,
                  camera: CameraSpec = CANON_T3_100MM) -> AmbiguityMap:
    """Run the two-camera simulation on the grid `theta_x_deg` [Nx] × `theta_y_deg` [Ny] (deg)."""
    if not localisation_px > 0:
        raise ValueError(f"localisation precision: expected > 0 px, got {localisation_px}")
    tx, ty = np.meshgrid(np.radians(theta_x_deg), np.radians(theta_y_deg), indexing="ij")
    focal = camera.focal_px
    c1 = np.array([0.0, 0.0, 1.0])
    d1 = np.array([-0.5, 0.5, -focal])  # ray through the upper-left central pixel
    feature = c1 - d1 * (c1[2] / d1[2])
    cam2 = _camera2_frames(tx, ty)
    centre = _correct_pixel(cam2, feature, focal)
    # Column (+x), row (one row down is −y) and diagonal mis-localisations, in pixels.
    cases = [(localisation_px, 0.0), (0.0, -localisation_px), (localisation_px, -localisation_px)]
    resolution = _footprint(cam2, centre, focal)
    ratio = np.stack([_triangulation_error(c1, d1, cam2, centre + np.array(off), focal, feature)
                      for off in cases]) / resolution
    correct = _triangulation_error(c1, d1, cam2, centre, focal, feature) / resolution
    return AmbiguityMap(np.asarray(theta_x_deg), np.asarray(theta_y_deg), ratio, correct, localisation_px)


@lru_cache(maxsize=64)
def min_relative_view_deg(localisation_px: float, camera: CameraSpec = CANON_T3_100MM,
                          limit: float = ERROR_RATIO_LIMIT, step_deg: float = 0.05) -> float:
    """Table 4.2 by the thesis's method, before rounding: the largest camera-2 view-angle
    component (deg) at which a δ-pixel mis-localisation still exceeds `limit` resolutions.

    A coarse grid finds the too-small region; fine strips at `step_deg` around its extreme
    components then pin the extent down (the full fine grid is ~50× slower at 1 px)."""
    half = _search_range(localisation_px, limit)
    coarse = half / 60.0
    extent = simulate(localisation_px, camera, half, coarse).min_relative_view_deg(limit)
    if extent == 0.0:
        return 0.0
    band = np.arange(extent - 2 * coarse, extent + 2 * coarse + step_deg / 2, step_deg)
    band = np.concatenate([-band[::-1], band])
    full = np.arange(-extent - 2 * coarse, extent + 2 * coarse + step_deg / 2, step_deg)
    strips = [simulate_grid(localisation_px, band, full, camera), simulate_grid(localisation_px, full, band, camera)]
    return max(m.min_relative_view_deg(limit) for m in strips)


@lru_cache(maxsize=64)
def min_relative_vector_deg(localisation_px: float, camera: CameraSpec = CANON_T3_100MM,
                            limit: float = ERROR_RATIO_LIMIT, steps: int = 150) -> float:
    """The largest *single* angle between the two view directions inside the too-small
    region (deg), on a grid of 2·`steps` + 1 points a side: the stricter reading of Table 4.2
    for sites, which compare the single relative angle."""
    half = _search_range(localisation_px, limit)
    return simulate(localisation_px, camera, half, half / steps).min_relative_vector_deg(limit)


def min_relative_view_threshold_deg(localisation_px: float, camera: CameraSpec = CANON_T3_100MM,
                                    limit: float = ERROR_RATIO_LIMIT, round_to_deg: float = 0.5) -> float:
    """The threshold "just larger than" the too-small region: `min_relative_view_deg`
    rounded up to the next multiple of `round_to_deg` (the thesis's Table 4.2 values)."""
    return just_above(min_relative_view_deg(localisation_px, camera, limit), round_to_deg)


def just_above(angle_deg: float, round_to_deg: float = 0.5) -> float:
    """The next multiple of `round_to_deg` strictly above `angle_deg`."""
    return float(np.floor(angle_deg / round_to_deg + 1e-9) + 1) * round_to_deg


def min_relative_view_simple_deg(localisation_px: float, limit: float = ERROR_RATIO_LIMIT) -> float:
    """The simple model: a disparity error of δ px moves the point δ/sin β resolutions along
    camera 1's ray, so β_min = asin(δ / limit). Ignores the diagonal case and the footprint."""
    if localisation_px <= 0:
        raise ValueError(f"localisation precision: expected > 0 px, got {localisation_px}")
    return float(np.degrees(np.arcsin(min(1.0, localisation_px / limit))))


def _search_range(localisation_px: float, limit: float) -> float:
    # Comfortably beyond the too-small region: twice the simple estimate, at least 5°.
    return float(min(80.0, max(5.0, 2.5 * min_relative_view_simple_deg(localisation_px, limit))))


def _camera2_frames(tx: np.ndarray, ty: np.ndarray) -> dict[str, np.ndarray]:
    """Camera 2 centre and axes [..., 3] for view components (θx, θy), at unit distance."""
    u = np.stack([np.tan(ty), np.tan(tx), np.ones_like(tx)], axis=-1)
    u /= np.linalg.norm(u, axis=-1, keepdims=True)
    forward = -u
    right = np.cross(forward, np.array([0.0, 1.0, 0.0]))
    right /= np.linalg.norm(right, axis=-1, keepdims=True)
    up = np.cross(right, forward)
    return {"centre": u, "forward": forward, "right": right, "up": up}


def _ray(cam: dict[str, np.ndarray], xy: np.ndarray, focal: float) -> np.ndarray:
    """Ray directions [..., 3] through image points `xy` [..., 2] (pixels, x right, y up)."""
    return (focal * cam["forward"] + xy[..., :1] * cam["right"] + xy[..., 1:] * cam["up"])


def _hit_plane(origin: np.ndarray, ray: np.ndarray) -> np.ndarray:
    """Where rays meet the face plane z = 0, [..., 3]."""
    return origin - ray * (origin[..., 2:] / ray[..., 2:])


def _correct_pixel(cam: dict[str, np.ndarray], feature: np.ndarray, focal: float) -> np.ndarray:
    """[..., 2] centre of camera 2's pixel whose ray meets the face closest to the feature."""
    v = feature - cam["centre"]
    depth = np.sum(v * cam["forward"], axis=-1, keepdims=True)
    proj = focal * np.concatenate([np.sum(v * cam["right"], -1, keepdims=True),
                                   np.sum(v * cam["up"], -1, keepdims=True)], axis=-1) / depth
    base = np.floor(proj) + 0.5
    best, best_d = base, np.full(proj.shape[:-1], np.inf)
    for dx in (-1.0, 0.0, 1.0):
        for dy in (-1.0, 0.0, 1.0):
            cand = base + np.array([dx, dy])
            d = np.linalg.norm(_hit_plane(cam["centre"], _ray(cam, cand, focal)) - feature, axis=-1)
            better = d < best_d
            best = np.where(better[..., None], cand, best)
            best_d = np.where(better, d, best_d)
    return best


def _footprint(cam: dict[str, np.ndarray], centre: np.ndarray, focal: float) -> np.ndarray:
    """[...] the larger side of a pixel's footprint on the face (camera 2's surface resolution)."""
    sides = []
    for half in (np.array([0.5, 0.0]), np.array([0.0, 0.5])):
        a = _hit_plane(cam["centre"], _ray(cam, centre - half, focal))
        b = _hit_plane(cam["centre"], _ray(cam, centre + half, focal))
        sides.append(np.linalg.norm(b - a, axis=-1))
    return np.maximum(*sides)


def _triangulation_error(c1: np.ndarray, d1: np.ndarray, cam: dict[str, np.ndarray], xy: np.ndarray,
                         focal: float, feature: np.ndarray) -> np.ndarray:
    """[...] distance from the feature of the midpoint of closest approach of the two rays."""
    c2, d2 = cam["centre"], _ray(cam, xy, focal)
    w0 = c1 - c2
    a, b, c = d1 @ d1, np.sum(d2 * d1, -1), np.sum(d2 * d2, -1)
    d, e = w0 @ d1, np.sum(d2 * w0, -1)
    denom = a * c - b * b
    with np.errstate(divide="ignore", invalid="ignore"):
        s = (b * e - c * d) / denom
        t = (a * e - b * d) / denom
    mid = 0.5 * ((c1 + s[..., None] * d1) + (c2 + t[..., None] * d2))
    err = np.linalg.norm(mid - feature, axis=-1)
    return np.where(denom > 0, err, np.inf)
