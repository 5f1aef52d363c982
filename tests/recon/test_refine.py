"""Rigid refinement before scoring: it takes out a small misplacement and nothing more."""

from __future__ import annotations

import numpy as np
import pytest

from pvt_app.recon.metrics import closest_on_mesh, distances_to_mesh, sample_truth
from pvt_app.recon.refine import refine_onto_truth
from pvt_app.recon.synthetic import relief_wall


def _rotation(axis, degrees):
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    a = np.radians(degrees)
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(a) * k + (1 - np.cos(a)) * k @ k


@pytest.fixture(scope="module")
def wall():
    return relief_wall(seed=0)


def test_closest_points_lie_on_the_mesh_at_the_distance(wall):
    points = sample_truth(wall, 0.3).points + np.array([0.0, -0.04, 0.0])
    closest = closest_on_mesh(wall, points)
    assert np.allclose(np.linalg.norm(closest - points, axis=1), distances_to_mesh(wall, points))
    assert distances_to_mesh(wall, closest).max() < 1e-9


def test_a_small_misplacement_is_taken_out(wall):
    """Truth samples turned 0.3° and moved 2 cm (the size of a two-view model's pose error
    at close range): refinement brings them back onto the surface, to well under 1 mm."""
    points = sample_truth(wall, 0.05).points
    center = points.mean(axis=0)
    moved = (points - center) @ _rotation([0.3, 0.2, 1.0], 0.3).T + center + np.array([0.012, -0.015, 0.006])
    assert np.median(distances_to_mesh(wall, moved)) > 0.005
    fit = refine_onto_truth(moved, wall, reach_m=0.1)
    assert np.median(distances_to_mesh(wall, fit.apply(moved))) < 0.001
    assert fit.turned_deg == pytest.approx(0.3, abs=0.1)
    assert fit.rms_after_m < fit.rms_before_m


def test_a_surface_out_of_reach_is_left_where_it_is(wall):
    points = sample_truth(wall, 0.1).points + np.array([0.0, -0.5, 0.0])
    fit = refine_onto_truth(points, wall, reach_m=0.1)
    assert fit.moved_m == 0.0 and np.allclose(fit.apply(points), points)
