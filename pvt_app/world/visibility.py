"""Which faces each rover position sees, and at what view angles (thesis §3.2, §4.4.1, §6.2).

A face is visible from a position when it faces the camera, its four corners fit in the
field of view with the camera pointed at its centre, its range is within the resolution
limit of eq. 4.2 (when a target resolution is set), and the line of sight to its centre is
clear of the coarse mesh.
"""

from __future__ import annotations

import numpy as np

from pvt_app.geometry.faces import UP, FaceSet
from pvt_app.geometry.rays import RayCaster
from pvt_app.site.schema import Camera
from pvt_app.thresholds.resolution import max_distance_m


def max_view_distance(camera: Camera, view_angle_deg: np.ndarray) -> np.ndarray:
    """Eq. 4.2: the farthest range at which a face seen at `view_angle_deg` still gets the
    target 3D resolution, the smaller over the x and y axes of the image. inf without a
    target; 0 where the view is so oblique the image edge leaves the face plane."""
    if camera.target_resolution_m is None:
        return np.full(np.shape(view_angle_deg), np.inf)
    return max_distance_m(camera, camera.target_resolution_m, view_angle_deg, camera.p_ratio)


def camera_axes(boresight: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Unit boresight, right and up axes [..., 3] of cameras looking along `boresight`
    [..., 3] with no roll (right is horizontal; straight down, right is east)."""
    b = boresight / np.linalg.norm(boresight, axis=-1, keepdims=True)
    x = np.cross(b, UP)
    vertical = np.linalg.norm(x, axis=-1) < 1e-9
    x[vertical] = np.array([1.0, 0.0, 0.0])
    x /= np.linalg.norm(x, axis=-1, keepdims=True)
    return b, x, np.cross(x, b)


def corners_in_view(cams: np.ndarray, faces: FaceSet, fov_deg: tuple[float, float]) -> np.ndarray:
    """[L, P]: all four corners inside the field of view when aiming at the face centre."""
    b, x, y = camera_axes(faces.center[None] - cams[:, None])  # [L, P, 3] each
    q = faces.corners[None] - cams[:, None, None]  # [L, P, 4, 3]
    qb = np.einsum("lpck,lpk->lpc", q, b)
    qx = np.einsum("lpck,lpk->lpc", q, x)
    qy = np.einsum("lpck,lpk->lpc", q, y)
    tx, ty = np.tan(np.radians(fov_deg[0]) / 2), np.tan(np.radians(fov_deg[1]) / 2)
    with np.errstate(invalid="ignore", divide="ignore"):
        inside = (qb > 0) & (np.abs(qx) <= tx * qb) & (np.abs(qy) <= ty * qb)
    return inside.all(axis=-1)


def visible_faces(
    cams: np.ndarray, faces: FaceSet, camera: Camera, rays: RayCaster, chunk: int = 64
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Visibility and view angles from camera centres `cams` [L, 3].

    Returns visible[L, P], view single angle [L, P] and components [L, P, 2] in degrees
    (inf where not visible), and range [L, P] metres (face centre to camera).
    """
    n_pos, n_faces = len(cams), len(faces)
    visible = np.zeros((n_pos, n_faces), bool)
    single = np.full((n_pos, n_faces), np.inf)
    xy = np.full((n_pos, n_faces, 2), np.inf)
    ranges = np.linalg.norm(cams[:, None] - faces.center[None], axis=-1)
    for lo in range(0, n_pos, chunk):
        sl = slice(lo, min(lo + chunk, n_pos))
        d = cams[sl, None] - faces.center[None]
        u = d / ranges[sl, :, None]
        cos_view = np.einsum("lpk,pk->lp", u, faces.normal)
        angle = np.degrees(np.arccos(np.clip(cos_view, -1.0, 1.0)))
        ok = cos_view > 1e-9
        ok &= ranges[sl] <= max_view_distance(camera, angle)
        ok &= corners_in_view(cams[sl], faces, camera.fov_deg)
        li, pi = np.nonzero(ok)
        clear = rays.clear(faces.center[pi], faces.normal[pi], cams[sl][li])
        ok[li[~clear], pi[~clear]] = False
        visible[sl] = ok
        single[sl] = np.where(ok, angle, np.inf)
        comp = faces.components(u)
        xy[sl] = np.where(ok[..., None], comp, np.inf)
    return visible, single, xy, ranges
