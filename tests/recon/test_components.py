"""Every SfM model, not only the largest: a run whose pictures form two groups that no
picture links gives two components, each aligned to the rover's poses on its own, and the
model is their union."""

from __future__ import annotations

import json

import numpy as np
import pytest
from pvt_recon_colmap.pipeline import reconstruct_run

from pvt_app.recon.evaluate import evaluate_model
from pvt_app.recon.plyio import read_points_ply
from pvt_app.recon.synthetic import write_synthetic_run


@pytest.fixture(scope="module")
def two_groups(tmp_path_factory):
    """Three pictures of the wall's left end and two of its right end (no shared wall)."""
    return write_synthetic_run(tmp_path_factory.mktemp("groups") / "run", n_images=5, size=(320, 240), groups=2)


@pytest.fixture(scope="module")
def recon(two_groups):
    return reconstruct_run(two_groups, two_groups / "model", route="sfm", max_features=2048, num_threads=1,
                           dense_stride=2)


def test_two_groups_are_two_components_and_every_image_counts(recon):
    assert recon["status"] == "ok" and recon["components"] == 2
    assert recon["registered_images"] == 5 and len(recon["images"]) == 5
    groups = sorted(sorted(model["images"]) for model in recon["models"])
    assert groups == [[f"images/s{k:03d}_f000.png" for k in (0, 1, 2)],
                      [f"images/s{k:03d}_f000.png" for k in (3, 4)]]
    assert {im["component"] for im in recon["images"]} == {0, 1}
    assert all(model["in_union"] for model in recon["models"])


def test_each_component_is_aligned_on_its_own_even_with_two_images(recon):
    """The mapper's components come out at arbitrary scales; each one's own similarity puts
    its cameras where the rover recorded them (2.5 m from the wall: within 5 mm), the
    two-image one too (its scale from the recorded baseline)."""
    assert max(im["position_error_m"] for im in recon["images"]) < 0.005
    assert max(im["orientation_error_deg"] for im in recon["images"]) < 0.2
    assert [model["alignment"]["cameras"] for model in recon["models"]] == [3, 2]
    assert recon["alignment"] == recon["models"][0]["alignment"]


def test_the_model_is_the_union_of_the_aligned_components(recon, two_groups):
    """points.ply holds both ends of the wall, on the truth surface; each component's COLMAP
    model is written (the largest in sparse/, the other in sparse/1/)."""
    points = read_points_ply(two_groups / "model" / "points.ply")
    assert (points[:, 0] < -1.0).sum() > 1000 and (points[:, 0] > 1.0).sum() > 1000
    assert not (np.abs(points[:, 0]) < 0.5).any()  # no picture sees the middle of the wall
    scored = evaluate_model(two_groups / "model", two_groups / "truth.ply", (0.02, 0.05), spacing_m=0.05)
    assert scored["precision"]["0.05"] > 0.95
    assert {p["component"] for p in recon["dense_pairs"] if p["points"]} == {0, 1}
    for sub in ("sparse", "sparse/1"):
        assert (two_groups / "model" / sub / "images.bin").is_file()
    assert json.loads((two_groups / "model" / "recon.json").read_text())["components"] == 2


@pytest.fixture(scope="module")
def three_and_three(tmp_path_factory):
    return write_synthetic_run(tmp_path_factory.mktemp("groups6") / "run", n_images=6, size=(320, 240), groups=2)


def test_with_pose_priors_both_groups_are_mapped_in_the_site_frame_at_metric_scale(three_and_three):
    """sfm-priors: the mapper holds each model to the recorded positions, so both components
    come out of it already in the site frame at the rover's scale (the similarity that
    follows is the identity to 0.1 %, a few centimetres of translation), where plain SfM
    leaves each at a scale of its own."""
    plain = reconstruct_run(three_and_three, three_and_three / "sfm", route="sfm", max_features=2048,
                            num_threads=1, dense=False)
    priors = reconstruct_run(three_and_three, three_and_three / "priors", route="sfm-priors", max_features=2048,
                             num_threads=1, dense=False)
    assert plain["components"] == priors["components"] == 2 and priors["registered_images"] == 6
    assert all(abs(m["alignment"]["scale"] - 1) > 0.5 for m in plain["models"])
    for model in priors["models"]:
        assert abs(model["alignment"]["scale"] - 1) < 1e-3
        assert np.linalg.norm(model["alignment"]["translation"]) < 0.1
    assert max(im["position_error_m"] for im in priors["images"]) < 0.005
    assert priors["priors"]["prior_sigma_m"] > 0


def test_an_image_in_two_components_is_registered_once():
    from pvt_recon_colmap.pipeline import registered_count

    records = [{"image": "a.png", "component": 0}, {"image": "b.png", "component": 0},
               {"image": "b.png", "component": 1}, {"image": "c.png", "component": 1}]
    assert registered_count(records) == 3
    assert registered_count([]) == 0


def test_pvt_evaluate_counts_an_image_in_two_components_once():
    from pvt_app.recon.evaluate import registration_check

    recon = {"input_images": 3, "images": [
        {"image": "a.png", "component": 0, "position_error_m": 0.1},
        {"image": "b.png", "component": 0, "position_error_m": 0.2},
        {"image": "b.png", "component": 1, "position_error_m": 4.0},
        {"image": "c.png", "component": 1, "position_error_m": 3.0}]}
    check = registration_check(recon, 1.0)
    assert check["registered_images"] == 3
    assert check["misplaced"] == ["b.png", "c.png"]
