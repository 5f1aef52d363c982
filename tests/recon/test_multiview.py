"""Multi-view dense fusion on hand-made depth maps: a point that other views' depth maps
confirm is kept, one they contradict (or that too few see) is dropped."""

from __future__ import annotations

import numpy as np
import pytest
from pvt_recon_colmap.multiview import View, agreeing_views, confirmed, fuse_views, project, splat

F = 100.0
SHAPE = (120, 160)
K = np.array([[F, 0, SHAPE[1] / 2], [0, F, SHAPE[0] / 2], [0, 0, 1.0]])
#: Cameras 1 m apart looking along +z at a wall z = 10 m (depth 10 m everywhere for each).
CENTERS = {name: np.array([x, 0.0, 0.0]) for name, x in zip("abcde", (-2.0, -1.0, 0.0, 1.0, 2.0))}
POSES = {name: (c, np.eye(3)) for name, c in CENTERS.items()}


def wall_view(name: str, depth_m: float = 10.0) -> View:
    return View(CENTERS[name], np.eye(3), np.full(SHAPE, depth_m))


def test_depth_within_a_few_pixel_footprints_agrees_and_beyond_disagrees():
    """At 10 m one pixel covers 0.1 m, so the default 4-footprint tolerance is 0.4 m."""
    points = np.array([[0.0, 0.0, 10.0], [0.0, 0.0, 10.3], [0.0, 0.0, 9.0], [50.0, 0.0, 10.0]])
    agree, disagree = agreeing_views(points, [wall_view("c"), wall_view("d"), wall_view("e")], K)
    assert agree.tolist() == [3, 3, 0, 0]
    assert disagree.tolist() == [0, 0, 3, 0]  # the last one no view sees: neither


def test_a_view_with_no_depth_at_the_point_neither_agrees_nor_disagrees():
    holes = wall_view("c")
    holes.depth[:] = np.nan
    agree, disagree = agreeing_views(np.array([[0.0, 0.0, 10.0]]), [holes], K)
    assert agree.tolist() == [0] and disagree.tolist() == [0]


def test_splat_keeps_the_nearest_surface():
    depth = np.full(SHAPE, np.nan)
    splat(depth, np.array([[0.0, 0.0, 10.0], [0.0, 0.0, 6.0], [0.05, 0.05, 8.0]]), *POSES["c"], K)
    u, v, _ = project(np.array([[0.0, 0.0, 10.0]]), *POSES["c"], K)
    assert depth[v[0], u[0]] == 6.0 and np.isfinite(depth).sum() == 1


WALL = np.array([[x, y, 10.0] for x in np.arange(-10, 10.01, 0.05) for y in np.arange(-7, 7.01, 0.05)])
ON_WALL, WRONG = np.array([0.0, 0.0, 10.0]), np.array([0.0, 0.0, 8.0])
ONLY_C = np.array([-7.5, 0.0, 10.0])  # on the wall at the edge of c's picture, outside d's and e's


@pytest.mark.parametrize("min_views, expected", [(1, [True, False, True]), (2, [True, False, False]),
                                                 (3, [True, False, False]), (4, [False, False, False])])
def test_a_pairs_point_is_kept_when_enough_other_views_confirm_it(min_views, expected):
    """Pair (a, b) has a point on the wall, a wrong match 2 m in front of it and a wall point
    only c also sees; pairs (c, d) and (d, e) give c, d and e depth maps of the wall. The wall
    point has 3 confirming views, the edge point 1, the wrong match none (all three disagree)."""
    clouds = {("a", "b"): np.array([ON_WALL, WRONG, ONLY_C]), ("c", "d"): WALL, ("d", "e"): WALL}
    masks = confirmed(clouds, POSES, K, SHAPE, min_views=min_views)
    assert masks[("a", "b")].tolist() == expected


def test_fusion_counts_and_merges_what_is_confirmed():
    clouds = {("a", "b"): np.array([ON_WALL, WRONG, ONLY_C]), ("c", "d"): WALL, ("d", "e"): WALL}
    points, counts = fuse_views(clouds, POSES, K, SHAPE, min_views=2)
    assert counts["candidates"] == 3 + 2 * len(WALL) and 0 < counts["kept"] < counts["candidates"]
    assert len(points) < counts["kept"]  # merged one per voxel
    assert np.abs(points[:, 2] - 10.0).max() < 1e-9  # the wrong match did not survive


def test_the_pipeline_fuses_the_whole_image_set_and_says_so(tmp_path):
    """On the synthetic wall (five pictures, known poses): multi-view fusion keeps fewer of
    the pairs' points than it was given, and what it keeps is at least as precise."""
    from pvt_recon_colmap.pipeline import reconstruct_run

    from pvt_app.recon.evaluate import evaluate_model
    from pvt_app.recon.synthetic import write_synthetic_run

    run = write_synthetic_run(tmp_path / "run", n_images=5, size=(256, 192))
    scores = {}
    for fusion in ("pairs", "multi-view"):
        recon = reconstruct_run(run, run / fusion, route="known-poses", max_features=2048, num_threads=1,
                                dense_fusion=fusion, min_views=2, dense_stride=2)
        assert recon["dense_fusion"] == {"fusion": fusion, "min_views": 2, "max_turn_deg": 45.0}
        scores[fusion] = (recon, evaluate_model(run / fusion, run / "truth.ply", (0.02, 0.05), spacing_m=0.05))
    pairs, multi = scores["pairs"][0], scores["multi-view"][0]
    assert pairs["dense_kept"] == pairs["dense_candidates"] == multi["dense_candidates"]
    assert 0 < multi["dense_kept"] < multi["dense_candidates"]
    assert scores["multi-view"][1]["precision"]["0.05"] >= scores["pairs"][1]["precision"]["0.05"]
