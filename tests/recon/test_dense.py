"""The CPU dense step (OpenCV semi-global matching of posed pairs): rectification geometry,
pair choice, accuracy on the synthetic wall, and what the pipeline writes with it."""

from __future__ import annotations

import json

import numpy as np
import pytest
from pvt_recon_colmap.dense import (  # noqa: E402
    NotRectifiable,
    PosedImage,
    Rectified,
    choose_pairs,
    dense_pair,
    fuse,
    match_pair,
    matchable_columns,
    rectify,
)
from pvt_recon_colmap.pipeline import reconstruct_run  # noqa: E402

from pvt_app.recon.evaluate import Truth, evaluate_model  # noqa: E402
from pvt_app.recon.metrics import sample_truth  # noqa: E402
from pvt_app.recon.plyio import read_points_ply  # noqa: E402
from pvt_app.recon.synthetic import look_at, relief_wall, render, write_synthetic_run  # noqa: E402

SIZE = (320, 240)
F_PX = 0.9 * SIZE[0]
SUN = np.array([0.3, -0.8, 0.5]) / np.linalg.norm([0.3, -0.8, 0.5])
K = np.array([[F_PX, 0, SIZE[0] / 2], [0, F_PX, SIZE[1] / 2], [0, 0, 1.0]])


@pytest.fixture(scope="module")
def wall():
    return relief_wall(seed=0)


def _posed(wall, tmp_path, name, center, target=(0.0, 0.0, -2.0)) -> PosedImage:
    from PIL import Image

    center = np.asarray(center, float)
    rotation = look_at(center, np.asarray(target, float))
    path = tmp_path / f"{name}.png"
    Image.fromarray(render(wall, center, rotation, SIZE, F_PX, SUN)).save(path)
    return PosedImage(path, center, rotation)


@pytest.mark.parametrize("offset", [(0.6, 0.0, 0.0), (0.0, 0.0, 0.6), (0.4, 0.2, -0.3)],
                         ids=["sideways", "vertical", "oblique"])
def test_rectification_puts_matches_on_one_row_and_triangulates_back(wall, tmp_path, offset):
    """A world point lands on the same rectified row in both pictures — for a vertical
    baseline (an arm raised) as for a sideways one — and the disparity between its two
    rectified columns triangulates back to it."""
    import cv2

    first = _posed(wall, tmp_path, "a", (0.0, -5.0, -1.0))
    second = _posed(wall, tmp_path, "b", np.add((0.0, -5.0, -1.0), offset))
    rect = rectify(first, second, K)
    # World points on rays through whole left-rectified pixels, so triangulate sees them exactly.
    pixels = np.array([[100, 80], [160, 120], [250, 200]])
    depths = np.array([4.0, 5.0, 6.5])
    rel = np.column_stack([(pixels[:, 0] - rect.cx[0]) * depths / rect.f,
                           (pixels[:, 1] - rect.cy) * depths / rect.f, depths])
    points = rect.origin + rel @ rect.world_from_rect.T
    rectified = []
    for posed, cx in zip((first, second), rect.cx):
        cam = (points - posed.center) @ posed.rotation
        pix = cam @ K.T
        K_new = np.array([[rect.f, 0, cx], [0, rect.f, rect.cy], [0, 0, 1]])
        H = K_new @ rect.world_from_rect.T @ posed.rotation @ np.linalg.inv(K)
        rectified.append(cv2.perspectiveTransform((pix[:, :2] / pix[:, 2:])[None], H)[0])
    left, right = rectified
    assert np.allclose(left, pixels, atol=1e-6)
    assert np.allclose(right[:, 1], left[:, 1], atol=1e-6)
    disparity = np.full(rect.left.shape, np.nan)
    disparity[pixels[:, 1], pixels[:, 0]] = left[:, 0] - right[:, 0]
    back = rect.triangulate(disparity)
    order = np.lexsort((pixels[:, 0], pixels[:, 1]))  # triangulate goes row by row
    assert np.allclose(back, points[order], atol=1e-9)


def test_dense_points_of_a_vertical_pair_sit_on_the_wall(wall, tmp_path):
    """Two pictures 1 m apart vertically (11° at the wall), 5 m from the relief wall: tens of
    thousands of points, median error under what a fifth of a pixel of disparity costs in
    depth (Z² / (f B) × 0.2 = 25 / 288 × 0.2 = 1.7 cm)."""
    first = _posed(wall, tmp_path, "low", (0.0, -5.0, -1.5))
    second = _posed(wall, tmp_path, "high", (0.0, -5.0, -0.5))
    truth_points = np.asarray(wall.vertices)[::50]
    points = dense_pair(first, second, K, truth_points)
    assert len(points) > 20_000
    truth = Truth(wall, sample_truth(wall, 0.1))
    error = truth.distances(points)
    assert np.median(error) < 0.017
    assert np.mean(error < 0.05) > 0.95


def test_a_pair_taken_from_one_place_is_not_rectified(wall, tmp_path):
    first = _posed(wall, tmp_path, "a", (0.0, -5.0, -1.0))
    turned = _posed(wall, tmp_path, "b", (0.0, -5.0, -1.0), target=(1.0, 0.0, -2.0))
    with pytest.raises(NotRectifiable, match="one place"):
        rectify(first, turned, K)


def test_the_turn_limit_decides_a_pair_whose_baseline_runs_near_the_line_of_sight(wall, tmp_path):
    """Both cameras look at the wall along +y; the second is 0.5 m aside and 0.7 m nearer,
    a baseline 35.5° off the optical axis, so each turns 54.5° to the common orientation:
    not rectified at the default 45° nor at 54°, rectified at 55°."""
    first = _posed(wall, tmp_path, "far", (0.0, -5.0, -2.0), target=(0.0, 0.0, -2.0))
    second = _posed(wall, tmp_path, "near", (0.5, -4.3, -2.0), target=(0.5, 0.0, -2.0))
    with pytest.raises(NotRectifiable, match="baseline runs within 3[56]° of a line of sight"):
        rectify(first, second, K)
    with pytest.raises(NotRectifiable):
        rectify(first, second, K, max_turn_deg=54.0)
    rect = rectify(first, second, K, max_turn_deg=55.0)
    assert rect.baseline_m == pytest.approx(np.hypot(0.5, 0.7))


def test_the_turn_limit_is_recorded_and_checked(wall_run, tmp_path, capsys):
    from pvt_app.cli import main

    recon = reconstruct_run(wall_run, tmp_path / "model", route="known-poses", max_features=2048,
                            dense_max_turn_deg=60.0)
    assert recon["dense_fusion"]["max_turn_deg"] == 60.0
    assert main(["reconstruct", str(wall_run), "-o", str(tmp_path / "bad"), "--dense-max-turn", "90"]) == 2
    err = capsys.readouterr().err.strip()
    assert "--dense-max-turn" in err and "between 0 and 90" in err and len(err.splitlines()) == 1
    assert not (tmp_path / "bad").exists()


def test_pairs_need_baseline_and_likeness():
    """No partner without baseline (same place) or with too much (70° apart); the rest ranked by
    shared points."""
    down = np.eye(3)
    poses = {"a": (np.array([0.0, 0, 0]), down), "b": (np.array([0.5, 0, 0]), down),
             "c": (np.array([0.0, 0, 0]), down), "d": (np.array([14.0, 0, 0]), down)}
    points = np.column_stack([np.linspace(-1, 1, 40), np.zeros(40), np.full(40, 10.0)])
    shared = {("a", "b"): points, ("a", "c"): points, ("a", "d"): points, ("b", "c"): points[:5]}
    assert choose_pairs(poses, shared) == [("a", "b")]


def test_fuse_keeps_one_point_per_voxel():
    cloud = np.array([[0.01, 0.01, 0.01], [0.02, 0.02, 0.02], [0.5, 0.5, 0.5]])
    fused = fuse([cloud, cloud[:1]], 0.1)
    assert len(fused) == 2
    assert np.allclose(sorted(fused[:, 0]), [(0.01 + 0.02 + 0.01) / 3, 0.5])


@pytest.fixture(scope="module")
def wall_run(tmp_path_factory):
    return write_synthetic_run(tmp_path_factory.mktemp("dense-wall") / "run", n_images=4, size=SIZE)


def test_the_dense_model_covers_the_wall_the_sparse_one_does_not(wall_run):
    """Known poses, the same matches: the dense model (points.ply) against the sparse one
    (sparse.ply) — as precise, and covering most of the wall the cameras see."""
    recon = reconstruct_run(wall_run, wall_run / "model", route="known-poses", max_features=2048)
    assert recon["dense_pairs"] and all(p["points"] > 0 for p in recon["dense_pairs"])
    assert recon["points"] > 10 * recon["sparse_points"]
    dense = evaluate_model(wall_run / "model", wall_run / "truth.ply", (0.02, 0.05), spacing_m=0.05)
    (wall_run / "sparse-only").mkdir()
    (wall_run / "sparse-only" / "points.ply").write_bytes((wall_run / "model" / "sparse.ply").read_bytes())
    (wall_run / "sparse-only" / "recon.json").write_text(json.dumps(recon))
    sparse = evaluate_model(wall_run / "sparse-only", wall_run / "truth.ply", (0.02, 0.05), spacing_m=0.05)
    assert dense["median_error_m"] < 0.017 and dense["precision"]["0.05"] > 0.95
    assert dense["recall"]["0.05"] > 2 * sparse["recall"]["0.05"]
    assert dense["recall"]["0.05"] > 0.4  # the cameras see part of the 8 m × 4 m wall


def test_dense_off_writes_the_sparse_model(wall_run):
    recon = reconstruct_run(wall_run, wall_run / "sparse-model", route="known-poses", max_features=2048,
                            dense=False)
    assert recon["dense_pairs"] == [] and recon["points"] == recon["sparse_points"]
    assert "CUDA" in recon["dense"]
    assert len(read_points_ply(wall_run / "sparse-model" / "points.ply")) == recon["sparse_points"]


def test_a_disparity_window_that_does_not_fit_the_image_matches_nothing_instead_of_crashing():
    """Sparse points at a disparity of 310 px in 320 px wide pictures: the search window
    [306, 322) fits in no column (OpenCV then asked for 2⁶⁴ − 671 bytes: seen on a random
    kings-bowl image set). The pair gives no dense point; a window that fits is matched."""
    rng = np.random.default_rng(0)
    left, right = ((rng.random((240, 320)) * 255).astype(np.uint8) for _ in range(2))
    mask = np.ones((240, 320), bool)
    rect = Rectified(left, right, mask, mask, np.eye(3), np.zeros(3), 31.0, 100.0, (160.0, 160.0), 120.0)
    far_right = np.column_stack([np.linspace(15.0, 15.9, 20), np.zeros(20), np.full(20, 10.0)])
    assert matchable_columns(320, 306, 16) == -2
    assert np.isnan(match_pair(rect, far_right, num_threads=1)).all()
    # a tenth of the baseline: the same points at a disparity of 31 px, a window that fits
    short = Rectified(left, right, mask, mask, np.eye(3), np.zeros(3), 3.1, 100.0, (160.0, 160.0), 120.0)
    assert matchable_columns(320, 27, 16) > 0 and match_pair(short, far_right, num_threads=1).shape == (240, 320)
