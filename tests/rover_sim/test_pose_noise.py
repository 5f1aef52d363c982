"""The rover's localisation error (site `rover.pose_noise`): the simulated rover records
noisy poses with the site's statistics, seeded, one error per stop, and logs the true pose
beside them; no noise records the true pose exactly."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import yaml

from pvt_app.cli import main
from pvt_app.optwind.plan import plan_to_dict
from pvt_app.planning.run import run_planner
from pvt_app.recon.runfile import load_run
from pvt_app.rover.localisation import recorded_pose, stop_error
from pvt_app.rover.runlog import pose_from_colmap, read_colmap_images
from pvt_app.site import load_site
from pvt_app.world import build_world
from pvt_app.world.instance import world_instance

FAST = ["--pixels", "160x120", "--workers", "1", "--option", "detail=0.25", "-q"]


def test_the_recorded_errors_have_the_sites_statistics():
    """Over many stops: per-axis position σ and heading σ as asked (within sampling error),
    mean zero; the same seed and stop give the same error, another seed another."""
    offsets, headings = zip(*(stop_error(0.05, 0.5, seed=3, stop=k) for k in range(4000)))
    offsets, headings = np.array(offsets), np.degrees(headings)
    assert np.allclose(offsets.std(axis=0), 0.05, rtol=0.05) and np.all(np.abs(offsets.mean(axis=0)) < 0.005)
    assert headings.std() == pytest.approx(0.5, rel=0.05) and abs(headings.mean()) < 0.05
    again = stop_error(0.05, 0.5, seed=3, stop=17)
    assert np.array_equal(again[0], offsets[17]) and np.degrees(again[1]) == pytest.approx(headings[17])
    assert not np.array_equal(stop_error(0.05, 0.5, seed=4, stop=17)[0], offsets[17])


def test_a_heading_error_turns_the_camera_about_the_vertical_only():
    rotation = np.linalg.qr(np.random.default_rng(0).normal(size=(3, 3)))[0]
    rotation *= np.sign(np.linalg.det(rotation))
    center, noisy = recorded_pose(np.zeros(3), rotation, 0.0, 2.0, seed=1, stop=0)
    assert np.array_equal(center, np.zeros(3))
    turn = noisy @ rotation.T
    assert np.allclose(turn[2], [0, 0, 1]) and np.allclose(turn[:, 2], [0, 0, 1])
    assert np.degrees(abs(np.arctan2(turn[1, 0], turn[0, 0]))) == pytest.approx(
        abs(np.degrees(stop_error(0.0, 2.0, seed=1, stop=0)[1])))


def test_zero_noise_records_the_true_pose_exactly():
    center, rotation = np.array([1.0, 2.0, 3.0]), np.eye(3)
    got = recorded_pose(center, rotation, 0.0, 0.0, seed=9, stop=4)
    assert np.array_equal(got[0], center) and np.array_equal(got[1], rotation)


def test_sites_say_their_noise_and_default_to_none():
    assert load_site("simple-pit").site.rover.pose_noise.zero
    kings = load_site("kings-bowl").site.rover.pose_noise
    assert (kings.position_m, kings.heading_deg) == (0.05, 0.5)


@pytest.fixture(scope="module")
def noisy_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """simple-pit with `pose_noise: {position_m: 0.5, heading_deg: 1}`, greedy plan, 160×120."""
    work = tmp_path_factory.mktemp("noisy")
    site = yaml.safe_load((Path(__file__).resolve().parents[2] / "sites" / "simple-pit.yaml").read_text())
    site["rover"]["pose_noise"] = {"position_m": 0.5, "heading_deg": 1.0}
    (work / "site.yaml").write_text(yaml.safe_dump(site))
    inst = world_instance(build_world(load_site(str(work / "site.yaml"))))
    (work / "plan.json").write_text(json.dumps(plan_to_dict(run_planner("greedy", inst).plan, inst)))
    assert main(["simulate", str(work / "plan.json"), "--site", str(work / "site.yaml"), "-o", str(work / "run"),
                 *FAST]) == 0
    return work / "run"


def test_the_simulated_rover_records_noisy_poses_and_keeps_the_true_ones(noisy_run: Path):
    """The log's pose is off by a per-stop error (pictures of one stop share it), the true
    pose is logged beside it, and poses/ (COLMAP text) holds the true poses."""
    run = load_run(noisy_run)
    assert run.meta["pose_noise"] == {"position_m": 0.5, "heading_deg": 1.0}
    offsets = {}
    for capture in run.captures:
        true_c, true_r = capture.truth
        offset = capture.center - true_c
        assert 0 < np.linalg.norm(offset) < 0.5 * 6  # 6σ of a 3-axis error
        assert np.allclose(offsets.setdefault(capture.stop, offset), offset)
        assert not np.allclose(capture.rotation, true_r)
        assert np.allclose((capture.rotation @ true_r.T)[2], [0, 0, 1])  # heading only
    assert len(offsets) >= 2 and len({tuple(np.round(o, 9)) for o in offsets.values()}) == len(offsets)
    colmap = read_colmap_images(noisy_run / "poses" / "images.txt")
    for capture in run.captures:
        center, rotation = pose_from_colmap(*colmap[capture.image.removeprefix("images/")])
        assert np.allclose(center, capture.truth[0]) and np.allclose(rotation, capture.truth[1])


def test_without_noise_the_log_has_no_separate_true_pose(tmp_path: Path):
    inst = world_instance(build_world(load_site("simple-pit")))
    (tmp_path / "plan.json").write_text(json.dumps(plan_to_dict(run_planner("greedy", inst).plan, inst)))
    assert main(["simulate", str(tmp_path / "plan.json"), "--site", "simple-pit", "-o", str(tmp_path / "run"),
                 "--fault", "drive@1", *FAST]) == 0
    events = [json.loads(line) for line in (tmp_path / "run" / "capture.jsonl").read_text().splitlines()]
    captures = [e for e in events if e["event"] == "capture"]
    assert captures and all("true_center" not in e for e in captures)
    assert all(np.array_equal(c.truth[0], c.center) for c in load_run(tmp_path / "run").captures)
