"""Evaluation metrics on synthetic point clouds with known answers."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from pvt_app.geometry.faces import FaceSet
from pvt_app.recon.evaluate import Truth, evaluate_points
from pvt_app.recon.metrics import sample_truth, voxel_metrics

D = 0.1


@pytest.fixture(scope="module")
def wall() -> Truth:
    """A 4 m × 2 m vertical wall in the plane y = 0, facing −y (north wall of a pit seen from the south)."""
    mesh = trimesh.Trimesh(vertices=[[-2, 0, -2], [2, 0, -2], [2, 0, 0], [-2, 0, 0]], faces=[[0, 1, 2], [0, 2, 3]])
    mesh = mesh.subdivide().subdivide()
    return Truth(mesh, sample_truth(mesh, spacing_m=0.02, seed=1), spacing_m=0.02, seed=1)


def wall_face() -> FaceSet:
    corners = np.array([[[-2, 0, 0], [2, 0, 0], [2, 0, -2], [-2, 0, -2]]], float)
    return FaceSet.from_quads(corners, np.array([[0.0, -1.0, 0.0]]))


def points_on(truth: Truth, n: int, seed: int = 2) -> np.ndarray:
    return trimesh.sample.sample_surface(truth.mesh, n, seed=seed)[0]


def test_points_on_the_surface_have_precision_one(wall):
    result = evaluate_points(points_on(wall, 30_000), wall, (D,))
    assert result["precision"]["0.1"] == 1.0
    assert result["median_error_m"] < 1e-9
    assert result["recall"]["0.1"] > 0.99 and result["f_score"]["0.1"] > 0.99


def test_points_offset_by_twice_the_threshold_have_precision_zero(wall):
    pts = points_on(wall, 5000) + np.array([0.0, -2 * D, 0.0])
    result = evaluate_points(pts, wall, (D, 3 * D))
    assert result["precision"]["0.1"] == 0.0 and result["recall"]["0.1"] == 0.0
    assert result["precision"]["0.3"] == 1.0
    assert result["median_error_m"] == pytest.approx(2 * D, abs=1e-9)


def test_a_missing_half_gives_recall_one_half(wall):
    pts = points_on(wall, 30_000)
    result = evaluate_points(pts[pts[:, 0] < 0], wall, (D,), faces=wall_face())
    assert result["recall"]["0.1"] == pytest.approx(0.5, abs=0.03)
    assert result["precision"]["0.1"] == 1.0
    face = result["faces"][0]
    assert face["coverage"]["0.1"] == pytest.approx(0.5, abs=0.03)
    assert face["points"] == int((pts[:, 0] < 0).sum())


def test_a_face_counts_as_reconstructed_only_past_half_its_surface(wall):
    pts = points_on(wall, 30_000)
    most = evaluate_points(pts[pts[:, 0] < 0.8], wall, (D,), faces=wall_face(), criterion_m=D)
    some = evaluate_points(pts[pts[:, 0] < -0.8], wall, (D,), faces=wall_face(), criterion_m=D)
    assert most["faces"][0]["reconstructed"] and not some["faces"][0]["reconstructed"]


def test_an_empty_model_scores_zero(wall):
    result = evaluate_points(np.zeros((0, 3)), wall, (D,), faces=wall_face())
    assert result["precision"]["0.1"] == 0.0 and result["recall"]["0.1"] == 0.0
    assert result["median_error_m"] is None and not result["faces"][0]["reconstructed"]


def test_voxel_coverage_and_spurious_voxels():
    truth = np.array([[0.05, 0.05, 0.05], [0.25, 0.05, 0.05], [0.45, 0.05, 0.05], [0.65, 0.05, 0.05]])
    model = np.array([[0.06, 0.04, 0.05], [0.26, 0.05, 0.1], [5.0, 5.0, 5.0]])  # two right voxels, one stray
    v = voxel_metrics(model, truth, voxel_m=0.2)
    assert (v["truth_voxels"], v["model_voxels"]) == (4, 3)
    assert v["voxel_coverage_pct"] == pytest.approx(50.0)
    assert v["spurious_voxels_pct"] == pytest.approx(100.0 / 3)


def test_surface_samples_voxelise_the_whole_surface(wall):
    result = evaluate_points(wall.samples.points[::3], wall, (D,))
    assert result["voxels"]["voxel_coverage_pct"] > 99.0 and result["voxels"]["spurious_voxels_pct"] == 0.0
