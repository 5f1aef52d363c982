"""Monte Carlo rehearsal: eq. 3.11's expected value is the mean of the rover-loss model."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from pvt_app.cli import main


def _plan(site: str, tmp_path: Path) -> Path:
    from pvt_app.files.atomic import write_json_atomic
    from pvt_app.optwind.plan import plan_to_dict
    from pvt_app.planning.run import run_planner
    from pvt_app.tasks.inputs import cached_world, site_bundle

    _, inst = cached_world(site_bundle(site))
    result = run_planner("tointrep", inst, time_limit_s=30)
    return write_json_atomic(tmp_path / f"{site}.plan.json", plan_to_dict(result.plan, inst))


@pytest.mark.parametrize("site", ["simple-pit", "pit-24"])
def test_monte_carlo_mean_agrees_with_eq_3_11(site: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from pvt_app.site import load_site

    failure = load_site(site).site.failure
    assert failure.lambda_t_per_h > 0 and failure.lambda_d_per_m > 0  # the built-in rates are non-zero
    plan = _plan(site, tmp_path)
    assert main(["rehearse", str(plan), "--site", site, "--monte-carlo", "3000", "--seed", "7",
                 "--workers", "2", "--json"]) == 0
    r = json.loads(capsys.readouterr().out)
    lo, hi = r["mc_ci95_pct"]
    assert r["trials"] == 3000
    assert r["expected_value_pct"] < r["planned_value_pct"] - 5  # the failures matter on this plan
    assert lo <= r["expected_value_pct"] <= hi
    assert hi - lo < 3.0  # an interval narrow enough to mean something
    assert r["expected_within_ci"]


def test_without_faults_each_execution_earns_the_planned_value() -> None:
    from pvt_app.optwind.value import score_plan
    from pvt_app.planning.run import run_planner
    from pvt_app.tasks.inputs import cached_world, site_bundle
    from pvt_app.tasks.montecarlo import achieved_J

    _, inst = cached_world(site_bundle("pit-24", {"failure.lambda_t_per_h": 0, "failure.lambda_d_per_m": 0}))
    plan = run_planner("tointrep", inst, time_limit_s=30).plan
    score = score_plan(inst, plan)
    rng = np.random.default_rng(0)
    for model in ("rover-loss", "image-loss"):
        assert achieved_J(inst, plan, rng, model, 0.0) == pytest.approx(score.J)


def test_slow_drives_lose_views_whose_window_closed() -> None:
    from pvt_app.optwind.value import score_plan
    from pvt_app.planning.run import run_planner
    from pvt_app.tasks.inputs import cached_world, site_bundle
    from pvt_app.tasks.montecarlo import achieved_J

    _, inst = cached_world(site_bundle("pit-24", {"failure.lambda_t_per_h": 0, "failure.lambda_d_per_m": 0}))
    plan = run_planner("tointrep", inst, time_limit_s=30).plan
    planned = score_plan(inst, plan).J
    rng = np.random.default_rng(3)
    noisy = [achieved_J(inst, plan, rng, "rover-loss", 3.0) for _ in range(200)]
    assert max(noisy) <= planned + 1e-9
    assert min(noisy) < planned  # with drives up to several times slower, some windows are missed


def test_other_fault_model_reports_its_difference(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    plan = _plan("pit-24", tmp_path)
    out = tmp_path / "mc"
    argv = ["rehearse", str(plan), "--site", "pit-24", "--monte-carlo", "1000", "--fault-model", "image-loss",
            "--drive-noise", "2.0", "--workers", "1", "--json", "-o", str(out)]
    assert main(argv) == 0
    r = json.loads(capsys.readouterr().out)
    assert r["fault_model"] == "image-loss" and r["drive_noise_cv"] == 2.0
    assert r["difference_pct"] == pytest.approx(r["mc_mean_value_pct"] - r["expected_value_pct"])
    assert r["mc_mean_value_pct"] < r["expected_value_pct"]  # slow drives miss windows eq. 3.11 counts on
    written = (out / "written.jsonl").read_text().splitlines()
    assert main(argv) == 0  # resumed from the kept chunks: the same numbers, nothing recomputed
    assert json.loads(capsys.readouterr().out)["mc_mean_value_pct"] == r["mc_mean_value_pct"]
    assert (out / "written.jsonl").read_text().splitlines() == written


def test_monte_carlo_needs_two_executions(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    plan = _plan("simple-pit", tmp_path)
    assert main(["rehearse", str(plan), "--site", "simple-pit", "--monte-carlo", "1"]) == 2
    assert "--monte-carlo: expected at least 2" in capsys.readouterr().err
