"""`pvt simulate`: the run directory, true poses, schedule, faults and bad input."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from pvt_app.cli import main
from pvt_app.optwind.plan import load_plan, plan_to_dict
from pvt_app.optwind.value import score_plan
from pvt_app.planning.run import run_planner
from pvt_app.rover.runlog import pose_from_colmap, read_colmap_camera, read_colmap_images, read_run
from pvt_app.site import load_site
from pvt_app.world import build_world
from pvt_app.world.instance import world_instance

FAST = ["--pixels", "160x120", "--workers", "1", "--option", "detail=0.25", "-q"]


@pytest.fixture(scope="module")
def pit(tmp_path_factory: pytest.TempPathFactory):  # type: ignore[no-untyped-def]
    world = build_world(load_site("simple-pit"))
    inst = world_instance(world)
    plan = run_planner("greedy", inst).plan
    path = tmp_path_factory.mktemp("plan") / "greedy.json"
    path.write_text(json.dumps(plan_to_dict(plan, inst)))
    return world, inst, path


def simulate(plan: Path, out: Path, *extra: str) -> int:
    return main(["simulate", str(plan), "--site", "simple-pit", "-o", str(out), *FAST, *extra])


@pytest.fixture(scope="module")
def full_run(pit, tmp_path_factory: pytest.TempPathFactory) -> Path:  # type: ignore[no-untyped-def]
    """One complete run (9 pictures of 160x120) shared by the tests that only read it."""
    out = tmp_path_factory.mktemp("runs") / "run"
    assert simulate(pit[2], out) == 0
    return out


def test_simulate_writes_the_full_run(pit, full_run: Path) -> None:  # type: ignore[no-untyped-def]
    world, inst, plan_path = pit
    out = full_run
    run = read_run(out)
    meta = run.meta
    assert meta["format"] == "pvt-run/1" and meta["status"] == "complete" and meta["fault"] is None
    assert meta["driver"] == "sim" and meta["seed"] == 0 and meta["instance_hash"] == inst.hash
    assert Path(meta["site"]).is_absolute() and Path(meta["plan"]) == plan_path.resolve()
    assert meta["camera"]["model"] == "PINHOLE" and (meta["camera"]["width"], meta["camera"]["height"]) == (160, 120)
    assert (out / meta["truth"]).exists() and (out / "poses" / "points3D.txt").exists()
    plan = load_plan(plan_path, inst)
    assert meta["images"] == plan.n_views == len(run.captures) == len(list((out / "images").glob("*.png")))
    drives = [e for e in run.events if e["event"] == "drive"]
    assert [d["stop"] for d in drives] == list(range(len(plan.stops)))
    for cap in run.captures:
        with Image.open(out / cap["image"]) as im:
            assert im.size == (160, 120) and im.mode == "L"
            assert np.asarray(im).std() > 3.0  # a picture, not a blank


def test_capture_times_and_sun_follow_the_schedule(pit, full_run: Path) -> None:  # type: ignore[no-untyped-def]
    world, inst, plan_path = pit
    out = full_run
    score = score_plan(inst, load_plan(plan_path, inst))
    planned = [(k, v.face, v.start_s) for k, s in enumerate(score.stops) for v in s.views]
    run = read_run(out)
    assert [(c["stop"], c["face"]) for c in run.captures] == [(k, f) for k, f, _ in planned]
    assert np.allclose([c["t_s"] for c in run.captures], [t for _, _, t in planned])
    arrivals = [e["t_s"] for e in run.events if e["event"] == "drive"]
    assert np.allclose(arrivals, [s.arrival_s for s in score.stops])
    loaded = world.loaded
    times = np.array([c["t_s"] for c in run.captures])
    sun = loaded.sun_plugin.directions(loaded.sun_config, loaded.site, times)
    assert np.allclose([c["sun"] for c in run.captures], sun / np.linalg.norm(sun, axis=1, keepdims=True))
    for c in run.captures:  # the camera looks at the planned face from the planned position
        forward = np.array(c["R_cam_to_world"])[:, 2]
        to_face = world.faces.center[c["face"]] - np.array(c["center"])
        assert np.allclose(forward, to_face / np.linalg.norm(to_face))
        assert np.allclose(c["center"], world.cameras[c["position"]])


def test_colmap_pose_files_round_trip_to_the_log(full_run: Path) -> None:
    out = full_run
    run = read_run(out)
    poses = read_colmap_images(out / "poses" / "images.txt")
    assert read_colmap_camera(out / "poses" / "cameras.txt") == run.camera
    assert sorted(poses) == sorted(c["image"].removeprefix("images/") for c in run.captures)
    for c in run.captures:
        q, t = poses[c["image"].removeprefix("images/")]
        center, r = pose_from_colmap(q, t)
        assert np.allclose(center, c["center"], atol=1e-9) and np.allclose(r, c["R_cam_to_world"], atol=1e-12)
        x = np.array(c["center"]) + 20.0 * np.array(c["R_cam_to_world"])[:, 2]  # 20 m along the axis
        r_w2c = r.T
        p = r_w2c @ x + t  # COLMAP's projection: x_cam = R·X + t
        assert np.allclose(p, [0.0, 0.0, 20.0], atol=1e-9)


def test_a_drive_fault_keeps_everything_captured_so_far(pit, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    _, inst, plan_path = pit
    out = tmp_path / "run"
    assert simulate(plan_path, out, "--fault", "drive@2") == 0
    run = read_run(out)
    plan = load_plan(plan_path, inst)
    expected = sum(len(s.faces) for s in plan.stops[:2])
    assert run.meta["status"] == "fault" and run.meta["fault"]["kind"] == "drive" and run.meta["fault"]["stop"] == 2
    assert run.meta["images"] == expected == len(run.captures)
    assert {c["stop"] for c in run.captures} == {0, 1}
    assert [e["event"] for e in run.events][-1] == "fault"
    poses = read_colmap_images(out / "poses" / "images.txt")
    on_disk = sorted(p.name for p in (out / "images").glob("*.png"))
    assert on_disk == sorted(poses) == sorted(c["image"].removeprefix("images/") for c in run.captures)


def test_a_lost_image_is_skipped_and_the_run_goes_on(pit, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    _, inst, plan_path = pit
    out = tmp_path / "run"
    assert simulate(plan_path, out, "--fault", "image@1") == 0
    run = read_run(out)
    plan = load_plan(plan_path, inst)
    lost_face = plan.stops[1].faces[0]
    assert run.meta["status"] == "fault" and run.meta["fault"] == {
        "kind": "image", "stop": 1, "message": f"image of face {lost_face} lost (injected)", "face": lost_face}
    assert len(run.captures) == plan.n_views - 1
    assert (1, lost_face) not in {(c["stop"], c["face"]) for c in run.captures}
    assert max(c["stop"] for c in run.captures) == len(plan.stops) - 1
    assert len(read_colmap_images(out / "poses" / "images.txt")) == plan.n_views - 1


def test_bad_input_is_one_line(pit, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:  # type: ignore[no-untyped-def]
    _, _, plan_path = pit
    other = json.loads(plan_path.read_text())
    other["instance_hash"] = "0000000000000000"
    wrong = tmp_path / "wrong.json"
    wrong.write_text(json.dumps(other))
    assert simulate(wrong, tmp_path / "a") == 2
    assert "instance_hash: this plan was made for instance 0000000000000000" in capsys.readouterr().err
    assert simulate(plan_path, tmp_path / "b", "--fault", "crash@1") == 2
    assert "--fault: expected drive@K or image@K" in capsys.readouterr().err
    assert main(["simulate", str(plan_path), "-o", str(tmp_path / "c"), "--pixels", "big"]) == 2
    assert "--pixels: expected WIDTHxHEIGHT" in capsys.readouterr().err
    assert simulate(plan_path, tmp_path / "d", "--option", "ambient=2") == 2
    assert "--option ambient: expected ≤ 1.0" in capsys.readouterr().err
    assert simulate(plan_path, tmp_path / "e", "--truth", str(tmp_path / "none.ply")) == 2
    assert "none.ply: file not found" in capsys.readouterr().err
    assert not (tmp_path / "e").exists() or not any((tmp_path / "e").iterdir())  # nothing half-written
    (tmp_path / "full").mkdir()
    (tmp_path / "full" / "notes.txt").write_text("keep me")
    assert simulate(plan_path, tmp_path / "full") == 2
    assert "expected an empty folder" in capsys.readouterr().err


def test_a_user_truth_mesh_is_rendered_and_kept(pit, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    import trimesh

    world, _, plan_path = pit
    coarse = world.model.mesh.copy()
    user = tmp_path / "my-truth.ply"
    user.write_bytes(coarse.export(file_type="ply"))
    out = tmp_path / "run"
    assert simulate(plan_path, out, "--truth", str(user), "--fault", "drive@1") == 0  # 3 pictures
    run = read_run(out)
    assert run.meta["truth_source"] == str(user.resolve()) and run.meta["truth_spec"] is None
    kept = trimesh.load(out / "truth.ply", process=False, force="mesh")
    assert np.allclose(kept.vertices, coarse.vertices)
    assert len(run.captures) == 3 and all(
        np.asarray(Image.open(out / c["image"])).std() > 1.0 for c in run.captures)


def test_the_sim_driver_follows_the_protocols(pit, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    from pvt_app.plugins import PluginHost
    from pvt_app.rover.camera import PinholeCamera
    from pvt_app.rover.contract import RoverDriver, RoverDriverPlugin
    from pvt_app.rover.execute import planned_stops
    from pvt_app.rover.types import RoverFault, RoverMission

    world, inst, plan_path = pit
    plugin = PluginHost().get("rover_drivers", "sim")
    assert isinstance(plugin, RoverDriverPlugin)
    plan = load_plan(plan_path, inst)
    options = {o.name: o.default for o in plugin.options} | {"workers": 1, "detail": 0.25, "fault": "drive@1"}
    mission = RoverMission(world, inst, plan, score_plan(inst, plan), PinholeCamera.from_fov((60, 45), (32, 24)),
                           0, options, tmp_path)
    driver = plugin.open(mission)
    try:
        assert isinstance(driver, RoverDriver)
        first, second = planned_stops(mission)[:2]
        arrival = driver.drive(first.leg)
        assert arrival.t_s == pytest.approx(first.leg.planned_arrival_s) and driver.status().position == arrival.position
        shot = driver.capture(first.views[0])
        assert shot.pixels.shape == (24, 32) and driver.status().images == 1
        with pytest.raises(RoverFault) as fault:
            driver.drive(second.leg)
        assert fault.value.fault.kind == "drive" and driver.status().state == "faulted"
    finally:
        driver.close()
