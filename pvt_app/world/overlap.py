"""The view-overlap graph the world writes into the instance (`view_overlap`, overlap/1).

SfM chains pictures only where they see the same surface. Planners see no geometry, so
the world says which views (a camera at a position aimed at a face) share enough of the
coarse wall:

- a view's *footprint* is the coarse-model area inside its frustum (the camera aimed at the
  face centre, the site's field of view) that faces the camera with a clear line of sight.
  Faces are sampled on a SAMPLES × SAMPLES grid of cell centres, each cell carrying its
  share of the face's area, so a footprint can take part of a face;
- two views are linked when the area both footprints hold is at least `min_overlap` of the
  smaller footprint, and the angle at the shared area's centroid between the two cameras is
  at most the ceiling of the relative view limit. The floor of that limit is a stereo
  baseline requirement, not a matching one (two pictures from one spot chain perfectly),
  so it is not applied here. Illumination depends on the divisions and is judged by the
  reader from the instance's `sun` table (pvt_app/optwind/overlap.py).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from scipy import sparse

from pvt_app.geometry.faces import FaceSet
from pvt_app.geometry.rays import RayCaster
from pvt_app.world.build import World
from pvt_app.world.visibility import camera_axes

SAMPLES = 4  # per face side: 16 area cells per face
DEFAULT_MIN_OVERLAP = 0.5  # shared area / smaller footprint


def face_samples(faces: FaceSet, n: int = SAMPLES) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Cell centres [P·n², 3], their normals, areas [P·n²] and face index [P·n²]."""
    g = (np.arange(n) + 0.5) / n
    grid_u, grid_v = np.meshgrid(g, g, indexing="ij")
    u, v = grid_u.ravel(), grid_v.ravel()
    c = faces.corners  # [P, 4, 3], in order around the face
    pts = (c[:, None, 0] + u[None, :, None] * (c[:, None, 1] - c[:, None, 0])
           + v[None, :, None] * (c[:, None, 3] - c[:, None, 0]))
    p = len(faces)
    area = np.repeat(faces.width * faces.height / (n * n), n * n)
    return pts.reshape(-1, 3), np.repeat(faces.normal, n * n, axis=0), area, np.repeat(np.arange(p), n * n)


def _sees(cams: np.ndarray, pts: np.ndarray, normals: np.ndarray, rays: RayCaster) -> np.ndarray:
    """[L, S]: the cell faces the camera and the line of sight to it is clear."""
    d = cams[:, None] - pts[None]
    facing = np.einsum("lsk,sk->ls", d, normals) > 1e-9
    li, si = np.nonzero(facing)
    out = np.zeros(facing.shape, bool)
    clear = rays.clear(pts[si], normals[si], cams[li])
    out[li[clear], si[clear]] = True
    return out


def _in_frustum(cam: np.ndarray, aims: np.ndarray, pts: np.ndarray, fov_deg: tuple[float, float]) -> np.ndarray:
    """[A, S]: cells inside the field of view with the camera at `cam` aimed at each of `aims`."""
    b, x, y = camera_axes(aims - cam)
    q = pts - cam
    qb, qx, qy = b @ q.T, x @ q.T, y @ q.T
    tx, ty = np.tan(np.radians(fov_deg[0]) / 2), np.tan(np.radians(fov_deg[1]) / 2)
    return (qb > 0) & (np.abs(qx) <= tx * qb) & (np.abs(qy) <= ty * qb)


def footprints(world: World) -> tuple[list[tuple[int, int]], sparse.csr_matrix, np.ndarray, np.ndarray]:
    """Visible views (position, face), their footprints [V, S] (bool), cell areas and centres."""
    pts, normals, area, _ = face_samples(world.faces)
    sees = _sees(world.cameras, pts, normals, RayCaster(world.model.mesh))  # type: ignore[arg-type]
    views: list[tuple[int, int]] = []
    rows = []
    fov = world.site.camera.fov_deg
    for l, cam in enumerate(world.cameras):
        aimed = np.flatnonzero(world.visible[l])
        if len(aimed) == 0:
            continue
        inside = _in_frustum(cam, world.faces.center[aimed], pts, fov) & sees[l][None, :]
        views.extend((l, int(p)) for p in aimed)
        rows.append(sparse.csr_matrix(inside))
    foot = sparse.vstack(rows, format="csr") if rows else sparse.csr_matrix((0, len(pts)), dtype=bool)
    return views, foot.astype(float), area, pts


def view_overlap(world: World, min_overlap: float = DEFAULT_MIN_OVERLAP) -> dict[str, Any]:
    """The `view_overlap` section (overlap/1) for the world's instance."""
    views, foot, area, pts = footprints(world)
    cams = world.cameras[[l for l, _ in views]] if views else np.zeros((0, 3))
    ceiling = world.site.thresholds.relative_view_deg[1]
    links = overlap_links(foot, area, pts, cams, ceiling, min_overlap)
    return {"format": "overlap/1", "min_overlap": min_overlap, "views": [list(v) for v in views],
            "links": links}


def overlap_links(foot: sparse.csr_matrix, area: np.ndarray, pts: np.ndarray, cams: np.ndarray,
                  ceiling_deg: float, min_overlap: float) -> list[list[float]]:
    """[i, j, overlap] for views i < j whose footprints (rows of `foot` over cells with
    `area` at `pts`, cameras `cams` [V, 3]) share >= min_overlap of the smaller one, seen
    from the two cameras at most `ceiling_deg` apart at the shared area's centroid."""
    weighted = foot.multiply(area[None, :]).tocsr()
    shared = (weighted @ foot.T).tocoo()  # area both footprints hold
    own = np.asarray(weighted.sum(axis=1)).ravel()
    i, j, a = shared.row, shared.col, shared.data
    keep = (i < j) & (a > 0)
    i, j, a = i[keep], j[keep], a[keep]
    ratio = a / np.minimum(own[i], own[j])
    keep = ratio >= min_overlap - 1e-12
    i, j, a, ratio = i[keep], j[keep], a[keep], ratio[keep]
    centroid = _shared_centroids(weighted, foot, pts, i, j, a)
    u1, u2 = _unit(cams[i] - centroid), _unit(cams[j] - centroid)
    angle = np.degrees(np.arccos(np.clip(np.einsum("nk,nk->n", u1, u2), -1.0, 1.0)))
    keep = angle <= ceiling_deg + 1e-9
    return [[int(a_), int(b_), round(float(min(r, 1.0)), 4)]
            for a_, b_, r in zip(i[keep], j[keep], ratio[keep])]


def _shared_centroids(weighted: sparse.csr_matrix, foot: sparse.csr_matrix, pts: np.ndarray,
                      i: np.ndarray, j: np.ndarray, a: np.ndarray) -> np.ndarray:
    """Area-weighted centre of the cells two footprints share, per pair (i, j)."""
    out = np.zeros((len(i), 3))
    for k in range(3):
        m = (weighted.multiply(pts[None, :, k]).tocsr() @ foot.T).tocsr()
        out[:, k] = np.asarray(m[i, j]).ravel() / a
    return out


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.maximum(np.linalg.norm(v, axis=-1, keepdims=True), 1e-12)
