"""Similarity alignment from camera centres and orientations, on near-collinear poses."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from pvt_app.recon.align import Similarity, align_poses, align_poses_robust, pose_errors


def rover_arc(n: int, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """Cameras along a nearly straight 20 m drive (1 cm of wobble), each looking roughly sideways."""
    centers = np.column_stack([np.linspace(0, 20, n), rng.normal(0, 0.01, n), 1.5 + rng.normal(0, 0.01, n)])
    rots = Rotation.from_euler("zyx", np.column_stack([rng.uniform(-40, 40, n), rng.normal(0, 5, n),
                                                       -90 + rng.normal(0, 5, n)]), degrees=True).as_matrix()
    return centers, rots


def model_frame(centers, rots, sim: Similarity):
    """The same cameras as an SfM model would have them: in an arbitrary similarity frame."""
    inv_r = sim.rotation.T
    return ((centers - sim.translation) @ sim.rotation) / sim.scale, np.einsum("ij,njk->nik", inv_r, rots)


@pytest.mark.parametrize("n", [2, 3, 8])
def test_near_collinear_cameras_align_exactly(n):
    rng = np.random.default_rng(n)
    centers, rots = rover_arc(n, rng)
    true = Similarity(0.137, Rotation.random(random_state=n).as_matrix(), np.array([4.0, -7.0, 2.0]))
    src_c, src_r = model_frame(centers, rots, true)
    sim = align_poses(src_c, src_r, centers, rots)
    assert sim.scale == pytest.approx(true.scale, rel=1e-9)
    assert np.allclose(sim.rotation, true.rotation, atol=1e-9)
    pos, ang = pose_errors(sim, src_c, src_r, centers, rots)
    assert pos.max() < 1e-6 and ang.max() < 1e-4


def test_orientations_fix_the_roll_about_the_drive_that_centres_cannot():
    rng = np.random.default_rng(5)
    centers, rots = rover_arc(2, rng)
    true = Similarity(2.0, Rotation.random(random_state=3).as_matrix(), np.zeros(3))
    src_c, src_r = model_frame(centers, rots, true)
    # Roll the model about its own baseline: the centres do not move, the orientations do.
    axis = (src_c[1] - src_c[0]) / np.linalg.norm(src_c[1] - src_c[0])
    roll = Rotation.from_rotvec(axis * np.radians(30)).as_matrix()
    rolled_c, rolled_r = (src_c - src_c[0]) @ roll.T + src_c[0], np.einsum("ij,njk->nik", roll, src_r)
    assert np.allclose(rolled_c, src_c)
    plain, rolled = align_poses(src_c, src_r, centers, rots), align_poses(rolled_c, rolled_r, centers, rots)
    for sim, (c, r) in ((plain, (src_c, src_r)), (rolled, (rolled_c, rolled_r))):
        assert pose_errors(sim, c, r, centers, rots)[1].max() < 1e-4
    between = np.degrees(Rotation.from_matrix(plain.rotation.T @ rolled.rotation).magnitude())
    assert between == pytest.approx(30.0, abs=1e-6)


def test_noisy_poses_and_one_wrong_image():
    rng = np.random.default_rng(7)
    centers, rots = rover_arc(10, rng)
    true = Similarity(3.0, Rotation.random(random_state=4).as_matrix(), np.array([1.0, 2.0, 3.0]))
    src_c, src_r = model_frame(centers, rots, true)
    src_c = src_c + rng.normal(0, 0.003, src_c.shape)  # 1 cm in the rover frame
    src_c[4] += np.array([1.0, 1.0, 0.0])  # one image registered 4 m off
    sim, inliers = align_poses_robust(src_c, src_r, centers, rots)
    assert not inliers[4] and inliers.sum() == 9
    pos, ang = pose_errors(sim, src_c, src_r, centers, rots)
    assert np.median(pos[inliers]) < 0.05 and pos[4] > 3.0 and ang.max() < 1.0
    assert sim.scale == pytest.approx(3.0, rel=0.01)
