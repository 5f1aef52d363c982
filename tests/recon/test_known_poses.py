"""The recorded-pose route with a rover that knows its poses only roughly: triangulated from
the noisy record, then refined by bundle adjustment with the recorded positions as priors,
its camera poses end closer to the true ones than the record was."""

from __future__ import annotations

import pytest
from pvt_recon_colmap.pipeline import reconstruct_run

from pvt_app.cli import main
from pvt_app.recon.synthetic import write_synthetic_run


@pytest.fixture(scope="module")
def noisy_wall(tmp_path_factory):
    """Six pictures of the wall from 5 m, each pose recorded with σ 5 cm per axis and 0.5° heading."""
    return write_synthetic_run(tmp_path_factory.mktemp("noisy") / "run", n_images=6, size=(320, 240),
                               pose_noise=(0.05, 0.5))


def _known(run, name, **options):
    return reconstruct_run(run, run / name, route="known-poses", max_features=2048, dense=False, num_threads=1,
                           **options)


def test_refinement_brings_the_poses_closer_to_the_truth(noisy_wall):
    recon = _known(noisy_wall, "refined", pose_sigma_m=0.05)
    assert recon["refinement"]["refined"] and recon["refinement"]["prior_sigma_m"] == 0.05
    truth = recon["pose_error_vs_truth"]
    assert truth["recorded_rms_m"] > 0.05  # the record is off by about σ·√3
    assert truth["model_rms_m"] < 0.8 * truth["recorded_rms_m"]
    assert truth["model_rms_deg"] < 0.5 * truth["recorded_rms_deg"]
    assert recon["registered_images"] == 6 and recon["sparse_points"] > 1000


@pytest.mark.parametrize("sigma", [None, 0.0], ids=["default", "zero"])
def test_by_default_or_with_sigma_zero_the_recorded_poses_are_kept(noisy_wall, sigma):
    """Refinement is asked for, not assumed: on kings-bowl it made the poses worse."""
    recon = _known(noisy_wall, f"as-recorded-{sigma}", **({} if sigma is None else {"pose_sigma_m": sigma}))
    assert not recon["refinement"]["refined"]
    assert max(im["position_error_m"] for im in recon["images"]) < 1e-9
    truth = recon["pose_error_vs_truth"]
    assert truth["model_rms_m"] == pytest.approx(truth["recorded_rms_m"])


def test_a_run_without_pose_noise_is_not_refined(tmp_path):
    """Today's runs (no pose noise recorded) keep today's known-pose route."""
    run = write_synthetic_run(tmp_path / "run", n_images=3, size=(240, 180))
    recon = _known(run, "model")
    assert not recon["refinement"]["refined"] and recon["pose_error_vs_truth"]["recorded_rms_m"] == 0.0
    assert max(im["position_error_m"] for im in recon["images"]) < 1e-9


def test_pose_sigma_must_not_be_negative(noisy_wall, capsys):
    assert main(["reconstruct", str(noisy_wall), "--route", "known-poses", "--pose-sigma", "-1"]) == 2
    assert "--pose-sigma" in capsys.readouterr().err


def test_sfm_aligned_to_a_noisy_record_is_closer_to_the_truth_than_the_record(noisy_wall):
    """The similarity onto a noisy record averages its errors (orientations weighed by how
    well the rover knows them), so the SfM poses end nearer the true ones than the record."""
    recon = reconstruct_run(noisy_wall, noisy_wall / "sfm", route="sfm", max_features=2048, dense=False,
                            num_threads=1)
    truth = recon["pose_error_vs_truth"]
    assert recon["registered_images"] == 6
    assert truth["model_rms_m"] < truth["recorded_rms_m"] and truth["model_rms_deg"] < truth["recorded_rms_deg"]
