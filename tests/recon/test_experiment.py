"""The §7.2 experiment refuses, in one clear line, a plan with no stereo pair to compare."""

from __future__ import annotations

import pytest

from pvt_app.errors import PlanError
from pvt_app.recon.experiment import planned_vs_random
from pvt_app.world import open_world


def test_a_plan_without_pairs_is_refused_before_anything_is_rendered(tmp_path):
    # pit-24-tight's 120 m budget leaves TO-INTReP only first views (33.3 %).
    with pytest.raises(PlanError, match="images no face as a valid stereo pair"):
        planned_vs_random(open_world("pit-24-tight"), trials=1, seed=1, workdir=tmp_path)
    assert not (tmp_path / "planned").exists()


def _wall_scorer(tmp_path, tau_m):
    import numpy as np

    from pvt_app.geometry.faces import FaceSet
    from pvt_app.recon.experiment import FaceScorer
    from pvt_app.recon.synthetic import relief_wall

    wall = relief_wall(seed=0)
    wall.export(tmp_path / "truth.ply")
    # Two 4 m × 4 m faces on the wall (x ≤ 0 and x ≥ 0), facing −y.
    corners = np.array([[[x0, 0, -4], [x0 + 4, 0, -4], [x0 + 4, 0, 0], [x0, 0, 0]] for x0 in (-4.0, 0.0)])
    faces = FaceSet.from_quads(corners, np.array([[0.0, -1.0, 0.0]] * 2))
    return wall, FaceScorer(tmp_path / "truth.ply", faces, tau_m)


def test_the_face_criterion_reads_coverage_and_refinement_fixes_only_placement(tmp_path):
    """τ = 2 cm. The truth surface of the right face only: the right face is reconstructed,
    the left is not. The same points moved 6 cm (3τ) off the wall: not reconstructed as
    placed, reconstructed after refinement — which still cannot give the left face a model."""
    import numpy as np

    from pvt_app.recon.metrics import sample_truth

    wall, scorer = _wall_scorer(tmp_path, 0.02)
    points = sample_truth(wall, 0.02).points
    right = points[points[:, 0] > 0.0]
    placed = scorer.score(right, 1)
    assert placed["reconstructed"] and placed["coverage"] > 0.9 and placed["precision"] > 0.95
    assert not scorer.score(right, 0)["reconstructed"] and not scorer.score(right, 0)["refined"]["reconstructed"]
    shifted = right + np.array([0.0, -0.06, 0.0])
    moved = scorer.score(shifted, 1)
    assert not moved["reconstructed"] and moved["coverage"] < 0.5
    assert moved["refined"]["reconstructed"] and moved["refined"]["moved_m"] > 0.03
    assert scorer.score(np.zeros((0, 3)), 1)["refined"]["reconstructed"] is False


def test_observable_share_needs_the_face_framed_unoccluded_and_lit(tmp_path):
    """A camera 8 m in front of the wall, looking at the right face: framed and lit from the
    front, most of it observable; the sun behind the wall, none; looking away, none."""
    import numpy as np

    from pvt_app.recon.runfile import Capture
    from pvt_app.recon.synthetic import look_at

    _, scorer = _wall_scorer(tmp_path, 0.05)
    center = np.array([2.0, -8.0, -2.0])
    rotation = look_at(center, np.array([2.0, 0.0, -2.0]))
    intrinsics = (640, 480, 500.0, 500.0, 320.0, 240.0)
    front = np.array([0.0, -1.0, 0.5]) / np.linalg.norm([0.0, -1.0, 0.5])

    def view(sun, rot=rotation):
        return Capture("x.png", 0, 1, center, rot, 0.0, sun)

    assert scorer.observable(1, [view(front)], intrinsics) > 0.8
    assert scorer.observable(1, [view(-front)], intrinsics) == 0.0
    away = look_at(center, np.array([2.0, -16.0, -2.0]))
    assert scorer.observable(1, [view(front, away)], intrinsics) == 0.0
    # the left face is mostly outside this camera's 65° field of view
    assert scorer.observable(0, [view(front)], intrinsics) < scorer.observable(1, [view(front)], intrinsics)


def test_the_experiment_json_has_the_issue_fields_and_adds_up(tmp_path):
    """The whole experiment at toy size (simple-pit, 160×120 pictures, one trial per face):
    the machine-readable fields the issue names are there and the counts are consistent."""
    result = planned_vs_random(open_world("simple-pit"), trials=1, seed=1, pixels="160x120", workdir=tmp_path)
    for key in ("planned", "random", "trials", "seed", "seconds"):
        assert key in result
    targeted = result["planned"]["faces_targeted"]
    assert targeted == len(result["faces"]) == 5  # simple-pit's plan pairs five faces
    assert result["random"]["faces_targeted"] == targeted * result["trials"]
    for label in ("planned", "random"):
        totals = result[label]
        for key in ("faces_targeted", "faces_reconstructed", "sfm_failures", "mean_f_score"):
            assert key in totals
        assert 0 <= totals["faces_reconstructed"] <= totals["faces_targeted"]
        assert 0 <= totals["sfm_failures"] <= totals["pairs"]
        assert 0.0 <= totals["mean_f_score"] <= 1.0
    row = result["faces"][0]
    assert len(row["planned_views"]) == 2 and len(row["random"]) == 1
    assert (tmp_path / "planned" / "run.json").is_file() and (tmp_path / "models" / "whole" / "recon.json").is_file()
