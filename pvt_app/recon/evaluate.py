"""Scoring a reconstructed model against the truth terrain (`pvt evaluate`).

Reads a model directory (`points.ply` in site metres, `recon.json` from `pvt reconstruct`)
and the truth mesh; returns overall precision / recall / F-score at each threshold, the
median error, the thesis's voxel coverage and spurious voxels (Table 6.3), per-face results
over the run site's coarse faces, and a check that each registered image sits where the
rover recorded it. See `pvt_app/recon/metrics.py` for the exact definitions.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from pvt_app.errors import InputError
from pvt_app.geometry.faces import FaceSet
from pvt_app.recon.faces import assign_to_faces, default_band_m, face_results
from pvt_app.recon.metrics import (
    TruthSamples,
    distances_to_mesh,
    distances_to_points,
    precision_recall,
    sample_truth,
    voxel_metrics,
)
from pvt_app.recon.plyio import read_points_ply, read_truth_mesh

DEFAULT_THRESHOLDS = (0.05, 0.1, 0.2)
#: A registered image farther than this from the rover's recorded camera centre is flagged.
DEFAULT_MAX_POSITION_ERROR_M = 1.0
#: Coarse samples of the whole truth surface (candidate triangles for point distances).
COARSE_SAMPLES = 400_000


@dataclass(frozen=True)
class Truth:
    """The truth mesh, made once and reused across models: `samples`, coarse samples of the
    whole surface (≤ `COARSE_SAMPLES`); a k-d tree over its triangle centroids (point
    distances); and, per face set, dense samples of the *target surface* (the truth
    triangles whose centroid lies on a coarse face; the whole surface when no faces are
    given) at `spacing_m`, used for recall, coverage and voxels."""

    mesh: object
    samples: TruthSamples
    spacing_m: float = 0.07
    seed: int = 0
    _targets: dict[int, tuple[TruthSamples, np.ndarray]] = field(default_factory=dict, repr=False)
    _cache: dict[str, Any] = field(default_factory=dict, repr=False)

    def centroid_tree(self) -> Any:
        if "centroids" not in self._cache:
            from scipy.spatial import cKDTree

            self._cache["centroids"] = cKDTree(np.asarray(self.mesh.triangles_center))  # type: ignore[attr-defined]
        return self._cache["centroids"]

    def distances(self, points: np.ndarray) -> np.ndarray:
        """Distance [N] (m) from points [N, 3] to the truth surface."""
        return distances_to_mesh(self.mesh, points, self.centroid_tree())

    @classmethod
    def load(cls, path: str | Path, spacing_m: float = 0.07, seed: int = 0) -> Truth:
        mesh = read_truth_mesh(path)
        return cls(mesh, sample_truth(mesh, spacing_m, max_samples=COARSE_SAMPLES, seed=seed), spacing_m, seed)

    def target(self, faces: FaceSet | None, band_m: float | None = None) -> tuple[TruthSamples, np.ndarray]:
        """Dense samples of the target surface and each sample's face (−1 without faces)."""
        key = id(faces)
        if key not in self._targets:
            if faces is None:
                dense = sample_truth(self.mesh, self.spacing_m, seed=self.seed)
                self._targets[key] = (dense, np.full(len(dense.points), -1))
            else:
                band = default_band_m(faces) if band_m is None else band_m
                centroid_face = assign_to_faces(self.mesh.triangles_center, faces, band)  # type: ignore[attr-defined]
                picked = np.flatnonzero(centroid_face >= 0)
                sub = self.mesh.submesh([picked], append=True)  # type: ignore[attr-defined]
                dense = sample_truth(sub, self.spacing_m, seed=self.seed)
                self._targets[key] = (dense, centroid_face[picked][dense.triangle])
        return self._targets[key]


def evaluate_points(
    points: np.ndarray, truth: Truth, thresholds: tuple[float, ...] = DEFAULT_THRESHOLDS,
    faces: FaceSet | None = None, criterion_m: float | None = None, voxel_m: float = 0.2,
) -> dict[str, Any]:
    """Every metric for model points [N, 3] (site m). Precision and the median error use all
    model points against the whole truth mesh; recall, voxels and per-face coverage use
    the target surface (the truth on the coarse faces, or all of it without faces) and, for
    voxels, the model points on the faces. `criterion_m`: a face counts as reconstructed
    when half its truth surface is within it of a model point; default 2 × the largest
    threshold."""
    points = np.asarray(points, float).reshape(-1, 3)
    criterion_m = 2 * max(thresholds) if criterion_m is None else criterion_m
    target, truth_face = truth.target(faces)
    model_to_truth = truth.distances(points)
    truth_to_model = distances_to_points(target.points, points)
    out: dict[str, Any] = {"points": int(len(points)), "thresholds_m": list(thresholds)}
    out.update(precision_recall(model_to_truth, truth_to_model, thresholds))
    out["median_error_m"] = float(np.median(model_to_truth)) if len(points) else None
    out["truth_sample_spacing_m"] = target.spacing_m
    if faces is None:
        out["voxels"] = voxel_metrics(points, target.points, voxel_m)
        return out
    band = default_band_m(faces)
    model_face = assign_to_faces(points, faces, band)
    out["voxels"] = voxel_metrics(points[model_face >= 0], target.points, voxel_m)
    out["face_criterion"] = {"distance_m": criterion_m, "share": 0.5, "band_m": band}
    out["faces"] = face_results(faces, truth_face, truth_to_model, model_face, model_to_truth,
                                thresholds, criterion_m)
    return out


def read_recon(model_dir: str | Path) -> dict[str, Any]:
    path = Path(model_dir) / "recon.json"
    if not path.is_file():
        raise InputError(str(model_dir), None, "not a model directory: no recon.json (make one with `pvt reconstruct`)")
    try:
        return json.loads(path.read_text())
    except json.JSONDecodeError as exc:
        raise InputError(str(path), None, f"not valid JSON ({exc.msg})") from None


def registration_check(recon: dict[str, Any], max_error_m: float) -> dict[str, Any]:
    """Registered images (in any SfM component, each aligned on its own) and their position
    errors against the rover record; those beyond `max_error_m` are listed as `misplaced`
    (registered is not the same as correct). An image COLMAP registered in two components
    has a record in each: it counts once, misplaced if either puts it wrong."""
    images = recon.get("images", [])
    errors = [im["position_error_m"] for im in images]
    return {
        "registered_images": len({im["image"] for im in images}),
        "input_images": recon.get("input_images"),
        "max_position_error_m": max_error_m,
        "median_position_error_m": float(np.median(errors)) if errors else None,
        "misplaced": sorted({im["image"] for im in images if im["position_error_m"] > max_error_m}),
    }


def evaluate_model(
    model_dir: str | Path, truth_path: str | Path, thresholds: tuple[float, ...] = DEFAULT_THRESHOLDS,
    faces: FaceSet | None = None, criterion_m: float | None = None,
    max_position_error_m: float = DEFAULT_MAX_POSITION_ERROR_M, spacing_m: float = 0.07,
) -> dict[str, Any]:
    """`pvt evaluate`: the metrics of `evaluate_points` for `model_dir/points.ply`, plus the
    registration check of `model_dir/recon.json`. The faces default to the coarse faces of
    the site recorded in the model's run; `spacing_m` is the truth sampling (keep it at most
    half a voxel for the voxel figures)."""
    recon = read_recon(model_dir)
    points = read_points_ply(Path(model_dir) / "points.ply")
    if faces is None and recon.get("site"):
        faces = site_faces(recon["site"])
    result = evaluate_points(points, Truth.load(truth_path, spacing_m), thresholds, faces, criterion_m)
    check = registration_check(recon, max_position_error_m)
    result.update({"model": str(model_dir), "truth": str(truth_path), "route": recon.get("route"),
                   "registered_images": check["registered_images"], "registration": check})
    return result


def site_faces(site: str | Path) -> FaceSet:
    """The coarse faces of a site (file or built-in name)."""
    from pvt_app.site import load_site

    loaded = load_site(site)
    return loaded.coarse_plugin.build(loaded.coarse_config, loaded).faces


def evaluation_text(result: dict[str, Any]) -> str:
    """The table `pvt evaluate` prints."""
    lines = [f"model {result['model']}  ({result['points']} points, route {result.get('route')})",
             f"{'d (m)':>8} {'precision':>10} {'recall':>8} {'F':>6}"]
    for d in result["precision"]:
        lines.append(f"{d:>8} {result['precision'][d]:>10.3f} {result['recall'][d]:>8.3f} {result['f_score'][d]:>6.3f}")
    med = result["median_error_m"]
    vox = result["voxels"]
    lines.append(f"median error {'—' if med is None else f'{med:.3f} m'}   voxels {vox['voxel_m']} m: "
                 f"coverage {vox['voxel_coverage_pct']:.1f} %, spurious {vox['spurious_voxels_pct']:.1f} %")
    reg = result["registration"]
    med_pos = reg["median_position_error_m"]
    lines.append(f"registered images {reg['registered_images']}"
                 f"{'' if reg['input_images'] is None else ' of ' + str(reg['input_images'])}, median position "
                 f"error {'—' if med_pos is None else f'{med_pos:.3f} m'}, "
                 f"{len(reg['misplaced'])} beyond {reg['max_position_error_m']} m")
    if "faces" in result:
        crit = result["face_criterion"]
        lines.append(f"faces (reconstructed: ≥ {crit['share']:.0%} of the face's truth within "
                     f"{crit['distance_m']:g} m of a model point)")
        for row in result["faces"]:
            cover = "  ".join(f"{d}:{v:.2f}" for d, v in row["coverage"].items())
            lines.append(f"  face {row['face']:>3}  {'yes' if row['reconstructed'] else 'no ':<3}  "
                         f"points {row['points']:>6}  coverage {cover}")
    return "\n".join(lines)
