"""The wall-area scorer of the §7.1 trajectory experiment (issue 12): how much of the truth
surface a model of a whole image set covers, in m² and as a share of the target wall.

Definitions (distances and areas in site metres):

- The truth surface is given as *wall samples*: points [N, 3], the area (m²) each stands for
  [N], and the coarse face each lies on [N] (−1 for none). From a mesh, samples are
  area-uniform (`metrics.sample_truth`, about one per spacing²), each standing for the mesh
  area over their number, and a sample lies on the face its triangle's centroid lies on
  (`faces.assign_to_faces`), as the pair experiment's `FaceScorer` assigns its truth.
- A sample is *covered* when a model point lies within 2τ of it (τ: the site's
  `camera.target_resolution_m`, as in the pair experiment).
- `covered_area_m2`: the area of the covered samples.
- The *target wall*: the samples on target faces that are lit in some division and visible
  from some position (the world's `lit` [D, F] and `visible` [P, F]).
- `wall_coverage`: covered area of the target wall over its area (0 when it is empty).
- The *observable* part of the target wall: its samples that are sunlit at some division's
  centre (facing the sun, and a ray toward it clear of the truth surface) and in a clear
  line of sight of some camera position (facing it). The world decides lit and visible for
  a whole coarse face from its centre; a face whose lower half lies in the shadow of the
  opposite rim all day, or behind the near rim from every position, is lit and visible all
  the same, and no picture can model that half. `observable_coverage` is the covered share
  of the observable part.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from pvt_app.geometry.faces import FaceSet
from pvt_app.geometry.rays import RayCaster
from pvt_app.recon.faces import assign_to_faces, default_band_m
from pvt_app.recon.metrics import distances_to_points, sample_truth


@dataclass(frozen=True)
class WallSamples:
    """Truth surface samples: `points` [N, 3], `area_m2` [N] each stands for, `face` [N],
    and (from a mesh) the unit `normal` [N, 3] of the truth triangle each lies on."""

    points: np.ndarray
    area_m2: np.ndarray
    face: np.ndarray
    normal: np.ndarray | None = None

    @classmethod
    def from_mesh(cls, mesh: Any, faces: FaceSet | None, spacing_m: float, band_m: float | None = None,
                  seed: int = 0) -> WallSamples:
        """Area-uniform samples of a trimesh mesh about every `spacing_m`, with their faces."""
        drawn = sample_truth(mesh, spacing_m, seed=seed)
        n = len(drawn.points)
        area = np.full(n, float(mesh.area) / n)
        normal = np.asarray(mesh.face_normals, float)[drawn.triangle]
        if faces is None:
            return cls(drawn.points, area, np.full(n, -1), normal)
        band = default_band_m(faces) if band_m is None else band_m
        centroid_face = assign_to_faces(np.asarray(mesh.triangles_center), faces, band)
        return cls(drawn.points, area, centroid_face[drawn.triangle], normal)


def covered(points: np.ndarray, model_points: np.ndarray, tau_m: float) -> np.ndarray:
    """Mask [N]: the sample `points` [N, 3] within 2τ of a model point."""
    within = 2 * tau_m  # the search looks no farther (strictly less than its bound: hence nextafter)
    model = np.asarray(model_points, float).reshape(-1, 3)
    return distances_to_points(points, model, float(np.nextafter(within, np.inf))) <= within


def target_wall(samples: WallSamples, target_faces: np.ndarray, lit: np.ndarray, visible: np.ndarray) -> np.ndarray:
    """Mask [N]: the samples on a target face (bool mask [F]) that is lit in some division
    (`lit` [D, F]) and visible from some position (`visible` [P, F])."""
    wanted = np.asarray(target_faces, bool) & np.asarray(lit, bool).any(axis=0) & np.asarray(visible, bool).any(axis=0)
    on_face = samples.face >= 0
    mask = np.zeros(len(samples.face), bool)
    mask[on_face] = wanted[samples.face[on_face]]
    return mask


def observable(samples: WallSamples, among: np.ndarray, rays: RayCaster, suns: np.ndarray,
               cameras: np.ndarray) -> np.ndarray:
    """Mask [N]: the samples of `among` (mask [N]) sunlit for some sun direction of `suns`
    [T, 3] and in a clear line of sight of some camera centre of `cameras` [L, 3] (`rays`:
    over the truth surface; the samples need their normals)."""
    if samples.normal is None:
        raise ValueError("observable needs samples drawn from a mesh (their normals)")
    dark = np.flatnonzero(among)  # not sunlit by any sun tried so far
    for sun in np.asarray(suns, float).reshape(-1, 3):
        dark = dark[~_clear_toward(samples, dark, rays, direction=sun)]
    unseen = np.setdiff1d(np.flatnonzero(among), dark)  # sunlit, not in sight of any camera tried so far
    for camera in np.asarray(cameras, float).reshape(-1, 3):
        unseen = unseen[~_clear_toward(samples, unseen, rays, target=camera)]
    out = np.asarray(among, bool).copy()
    out[dark] = out[unseen] = False
    return out


def _clear_toward(samples: WallSamples, idx: np.ndarray, rays: RayCaster, direction: np.ndarray | None = None,
                  target: np.ndarray | None = None) -> np.ndarray:
    """Mask [len(idx)]: the samples `idx` that face a `direction` [3] (or a `target` point
    [3]) with nothing of the truth in between."""
    assert samples.normal is not None
    points, normals = samples.points[idx], samples.normal[idx]
    toward = (np.broadcast_to(np.asarray(direction, float), points.shape) if target is None
              else np.asarray(target, float) - points)
    out = np.einsum("ij,ij->i", toward, normals) > 0
    f = np.flatnonzero(out)
    if len(f) == 0:
        return out
    if target is None:
        out[f] = rays.clear(points[f], normals[f], None, directions=np.ascontiguousarray(toward[f]))
    else:
        out[f] = rays.clear(points[f], normals[f], np.ascontiguousarray(np.broadcast_to(target, (len(f), 3))))
    return out


def covered_area_m2(samples: WallSamples, model_points: np.ndarray, tau_m: float) -> float:
    """m² of truth surface within 2τ of the model."""
    return float(samples.area_m2[covered(samples.points, model_points, tau_m)].sum())


def wall_coverage(samples: WallSamples, model_points: np.ndarray, tau_m: float, target: np.ndarray) -> float:
    """Share (0–1) of the target wall's area (`target`: mask [N], see `target_wall`)
    within 2τ of the model; 0 for an empty target wall."""
    area = samples.area_m2[target]
    if area.sum() == 0:
        return 0.0
    return float(area[covered(samples.points[target], model_points, tau_m)].sum() / area.sum())
