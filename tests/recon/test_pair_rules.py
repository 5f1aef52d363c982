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


def _lit_and_visible(world, face: int) -> set[tuple[int, int]]:
    return {(t, pos) for t in range(world.lit.shape[0]) for pos in range(world.visible.shape[0])
            if world.lit[t, face] and world.visible[pos, face]}


def test_seeing_nodes_are_exactly_the_lit_divisions_by_the_positions_that_see_the_face():
    """A hand-made world of 3 divisions, 4 positions and 2 faces: face 0 is lit only in
    division 1 and seen from positions 0 and 2; face 1 is lit in 0 and 2, seen from 3."""
    from types import SimpleNamespace

    from pvt_app.recon.experiment import seeing_nodes

    lit = np.array([[False, True], [True, False], [False, True]])
    visible = np.array([[True, False], [False, False], [True, False], [False, True]])
    world = SimpleNamespace(lit=lit, visible=visible)
    assert sorted(seeing_nodes(world, 0)) == [(1, 0), (1, 2)]
    assert sorted(seeing_nodes(world, 1)) == [(0, 3), (2, 3)]


def test_the_random_draws_are_pairs_of_distinct_lit_and_visible_nodes():
    """On simple-pit (half the (division, face) cells lit, half the (position, face) cells
    visible), every node of every drawn pair sees its face lit, the two differ, and the
    draws reach all of those nodes — none of the others."""
    from pvt_app.recon.experiment import draw_pairs, seeing_nodes
    from pvt_app.world import open_world

    world = open_world("simple-pit").world
    rng = np.random.default_rng(1)
    checked = 0
    for face in range(world.lit.shape[1]):
        allowed = _lit_and_visible(world, face)
        assert set(seeing_nodes(world, face)) == allowed
        if len(allowed) < 2:
            continue
        pairs = draw_pairs(world, face, 200, rng)
        assert len(pairs) == 200 and all(len(pair) == 2 and pair[0] != pair[1] for pair in pairs)
        drawn = {node for pair in pairs for node in pair}
        assert drawn == allowed
        checked += 1
    assert checked >= 2  # the site gives faces with a choice of nodes to draw from
    # and the site is not lit everywhere, so the lit filter is exercised
    assert not world.lit.all() and not world.visible.all()
