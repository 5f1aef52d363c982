"""The rules of the §7.2 pair experiment, pinned where they are written: the 0.5
"reconstructed" cut-off (from both sides), and the random draws restricted to nodes where
the face is lit and visible."""

from __future__ import annotations

import numpy as np
import pytest

from pvt_app.recon.experiment import RECONSTRUCTED_SHARE, FaceScorer, is_reconstructed


@pytest.mark.parametrize("coverage", [0.0, 0.3, 0.49, 0.4999, np.nextafter(0.5, 0.0)])
def test_a_face_under_half_covered_is_not_reconstructed(coverage):
    assert is_reconstructed(float(coverage)) is False


@pytest.mark.parametrize("coverage", [0.5, np.nextafter(0.5, 1.0), 0.5001, 0.51, 1.0])
def test_a_face_half_covered_or_more_is_reconstructed(coverage):
    assert is_reconstructed(float(coverage)) is True


def test_the_cut_off_is_the_half_the_experiment_reports():
    assert RECONSTRUCTED_SHARE == 0.5


def test_the_face_scorer_flips_at_half_of_the_face_covered(tmp_path):
    """τ = 5 cm on a 4 m × 4 m face of a relief wall. Model points are the face's own truth
    samples taken from the left edge rightwards; the smallest such set that covers half the
    face at 2τ is reconstructed, one point fewer (just under half) is not."""
    from pvt_app.geometry.faces import FaceSet
    from pvt_app.recon.faces import assign_to_faces
    from pvt_app.recon.metrics import distances_to_points
    from pvt_app.recon.synthetic import relief_wall

    tau = 0.05
    relief_wall(seed=0).export(tmp_path / "truth.ply")
    corners = np.array([[[x0, 0, -4], [x0 + 4, 0, -4], [x0 + 4, 0, 0], [x0, 0, 0]] for x0 in (-4.0, 0.0)])
    faces = FaceSet.from_quads(corners, np.array([[0.0, -1.0, 0.0]] * 2))
    scorer = FaceScorer(tmp_path / "truth.ply", faces, tau)
    samples = scorer.samples[scorer.truth_face == 1]
    ordered = samples[assign_to_faces(samples, faces, scorer.band) == 1]
    ordered = ordered[np.argsort(ordered[:, 0])]

    def coverage(k: int) -> float:
        return float(np.mean(distances_to_points(samples, ordered[:k]) <= 2 * tau))

    low, high = 1, len(ordered)  # coverage(low) < 0.5 <= coverage(high); coverage grows with k
    while high - low > 1:
        mid = (low + high) // 2
        low, high = (mid, high) if coverage(mid) < 0.5 else (low, mid)
    under, at = scorer.score(ordered[:low], 1), scorer.score(ordered[:high], 1)
    assert 0.49 < under["coverage"] < 0.5 <= at["coverage"] < 0.51
    assert under["coverage"] == pytest.approx(coverage(low)) and at["coverage"] == pytest.approx(coverage(high))
    assert under["reconstructed"] is False and at["reconstructed"] is True
