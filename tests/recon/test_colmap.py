"""The pycolmap reconstructor: the whole chain at small size, a run cut short by a fault,
and SfM accuracy on a synthetic wall with exactly known poses."""

from __future__ import annotations

import json

import pytest

from pvt_app.cli import main
from pvt_app.plugins import PluginHost
from pvt_app.recon.evaluate import evaluate_model
from pvt_app.recon.synthetic import write_synthetic_run


@pytest.fixture(scope="module")
def faulted_run(tmp_path_factory):
    """simple-pit planned with tointrep, simulated at 480×360 with the drive to stop 3 failing:
    a partial run of the 7 pictures of stops 0–2 (of 10 planned)."""
    work = tmp_path_factory.mktemp("chain")
    assert main(["plan", "simple-pit", "-o", str(work / "plan.json")]) == 0
    assert main(["simulate", str(work / "plan.json"), "--site", "simple-pit", "-o", str(work / "run"),
                 "--pixels", "480x360", "--fault", "drive@3", "--workers", "1", "-q"]) == 0
    return work / "run"


def test_a_fault_leaves_a_partial_run_that_reconstructs(faulted_run, capsys):
    meta = json.loads((faulted_run / "run.json").read_text())
    assert meta["status"] == "fault" and meta["images"] == 7
    code = main(["reconstruct", str(faulted_run), "-o", str(faulted_run / "model"), "--route", "known-poses",
                 "--json"])
    recon = json.loads(capsys.readouterr().out)
    assert code == 0 and recon["input_images"] == 7 and recon["points"] > 20
    assert (faulted_run / "model" / "points.ply").is_file() and (faulted_run / "model" / "sparse").is_dir()


def test_the_whole_chain_gives_a_model_near_the_truth(faulted_run):
    """plan → simulate → reconstruct (known poses) → evaluate: the model points sit on the
    truth surface — median error under 0.3 m and 80 % within 1 m at ~100 m range."""
    model = faulted_run / "model"
    if not (model / "recon.json").is_file():
        main(["reconstruct", str(faulted_run), "-o", str(model), "--route", "known-poses"])
    result = evaluate_model(model, faulted_run / "truth.ply", (0.25, 1.0), spacing_m=0.25)
    assert result["median_error_m"] < 0.3
    assert result["precision"]["1"] >= 0.8
    assert sum(face["points"] for face in result["faces"]) > 20


@pytest.fixture(scope="module")
def wall_run(tmp_path_factory):
    return write_synthetic_run(tmp_path_factory.mktemp("wall") / "run", n_images=4, size=(320, 240))


def test_sfm_on_a_known_wall_registers_every_image_where_it_was(wall_run):
    reconstructor = PluginHost().registry("reconstructors")["colmap"]
    recon = reconstructor.reconstruct(str(wall_run), str(wall_run / "model"), route="sfm", max_features=2048)
    assert recon["registered_images"] == 4
    assert max(im["position_error_m"] for im in recon["images"]) < 0.02  # 2 cm at 5 m
    assert max(im["orientation_error_deg"] for im in recon["images"]) < 0.2
    result = evaluate_model(wall_run / "model", wall_run / "truth.ply", (0.02, 0.05), spacing_m=0.02)
    # one pixel covers 5 m / 288 px = 1.7 cm of the wall: the points sit within about a pixel of it
    assert result["median_error_m"] < 0.017 and result["precision"]["0.05"] > 0.95


def test_reconstruct_refuses_a_folder_that_is_not_a_run(tmp_path, capsys):
    assert main(["reconstruct", str(tmp_path)]) == 2
    assert "not a run directory: no run.json" in capsys.readouterr().err


def test_wide_baseline_matching_registers_the_wall_as_well(wall_run):
    """Affine-adapted SIFT with guided matching is an option, recorded in recon.json, and on
    the easy wall it places the images as well as plain SIFT does."""
    recon = PluginHost().registry("reconstructors")["colmap"].reconstruct(
        str(wall_run), str(wall_run / "model-wide"), route="sfm", max_features=2048, wide_baseline=True, dense=False)
    assert recon["wide_baseline"] is True and recon["registered_images"] == 4
    assert max(im["position_error_m"] for im in recon["images"]) < 0.02


def test_registered_images_without_points_are_no_model():
    """COLMAP can register pictures taken from one place (a pure turn) and triangulate
    nothing; that is reported as no model, with the reason."""
    import numpy as np
    from pvt_recon_colmap.pipeline import model_status

    assert model_status(12, np.zeros((2, 3))) == ("ok", None)
    status, why = model_status(0, np.array([[43.1, -24.9, 1.5]] * 3))
    assert status == "no points" and "one place" in why
    assert "no point could be triangulated" in model_status(0, np.array([[0.0, 0, 0], [1.0, 0, 0]]))[1]
