"""Pinhole model, look-at poses and COLMAP quaternions."""

from __future__ import annotations

import numpy as np
import pytest

from pvt_app.rover.camera import (
    PinholeCamera,
    look_at,
    quaternion_to_rotation,
    rotation_to_quaternion,
    world_to_camera,
)
from pvt_app.rover.runlog import colmap_pose, pose_from_colmap


def test_fov_gives_focal_lengths() -> None:
    cam = PinholeCamera.from_fov((90.0, 60.0), (200, 100))
    assert cam.fx == pytest.approx(100.0)
    assert cam.fy == pytest.approx(50.0 / np.tan(np.radians(30.0)))
    assert (cam.cx, cam.cy) == (100.0, 50.0)


def test_pixel_ray_projects_back_to_its_pixel_centre() -> None:
    cam = PinholeCamera.from_fov((60.0, 45.0), (64, 48))
    rays = cam.pixel_directions().reshape(48, 64, 3)
    uv = cam.project(rays[[0, 10, 47], [0, 33, 63]] * 7.0)
    assert np.allclose(uv, [[0.5, 0.5], [33.5, 10.5], [63.5, 47.5]])


def test_look_at_axes_follow_colmap() -> None:
    r = look_at(np.zeros(3), np.array([0.0, 10.0, 0.0]))  # looking north
    assert np.allclose(r[:, 0], [1, 0, 0])  # x right = east
    assert np.allclose(r[:, 1], [0, 0, -1])  # y down
    assert np.allclose(r[:, 2], [0, 1, 0])  # z forward
    down = look_at(np.zeros(3), np.array([0.0, 0.0, -5.0]))
    assert np.allclose(down.T @ down, np.eye(3)) and np.allclose(down[:, 2], [0, 0, -1])
    with pytest.raises(ValueError, match="camera centre"):
        look_at(np.ones(3), np.ones(3))


def test_target_lands_at_the_principal_point() -> None:
    cam = PinholeCamera.from_fov((60.0, 45.0), (640, 480))
    center, target = np.array([3.0, -2.0, 1.5]), np.array([-20.0, 31.0, -9.0])
    r = look_at(center, target)
    uv = cam.project(world_to_camera(center, r, target[None]))
    assert np.allclose(uv, [[320.0, 240.0]])


@pytest.mark.parametrize("seed", range(5))
def test_quaternion_round_trip(seed: int) -> None:
    rng = np.random.default_rng(seed)
    r = look_at(rng.normal(size=3), rng.normal(size=3) * 10)
    q = rotation_to_quaternion(r)
    assert q[0] >= 0 and np.isclose(np.linalg.norm(q), 1.0)
    assert np.allclose(quaternion_to_rotation(q), r)
    center = rng.normal(size=3) * 30
    q2, t = colmap_pose(center, r)
    c_back, r_back = pose_from_colmap(q2, t)
    assert np.allclose(c_back, center) and np.allclose(r_back, r)
