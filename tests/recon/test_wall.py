"""The wall-area scorer of the trajectory experiment against hand-computed cases: a flat
10 m × 4 m wall (x from 0 to 10 m, z from 0 to 4 m, in the plane y = 0, facing −y) in two
5 m faces, and a model covering exactly the 2 m × 4 m patch x ≤ 2 m."""

from __future__ import annotations

import numpy as np
import pytest

from pvt_app.recon.wall import WallSamples, covered_area_m2, target_wall, wall_coverage

TAU = 0.05  # 2τ = 10 cm
CELL = 0.05  # grid samples: one per 5 cm cell, at its centre


def _grid_wall() -> WallSamples:
    """200 × 80 cell-centred samples of 25 cm² each (40 m² in all); face 0 for x < 5 m."""
    x, z = np.meshgrid(np.arange(CELL / 2, 10, CELL), np.arange(CELL / 2, 4, CELL))
    points = np.column_stack([x.ravel(), np.zeros(x.size), z.ravel()])
    return WallSamples(points, np.full(len(points), CELL**2), (points[:, 0] >= 5).astype(int))


def _patch(off_wall_m: float = 0.0) -> np.ndarray:
    """Model points every 1 cm over x in [0, 2] m, z in [0, 4] m, `off_wall_m` in front."""
    x, z = np.meshgrid(np.linspace(0, 2, 201), np.linspace(0, 4, 401))
    return np.column_stack([x.ravel(), np.full(x.size, -off_wall_m), z.ravel()])


# lit [D=2, F=2]: face 1 is never lit; visible [P=3, F=2]: both faces seen from some position.
LIT = np.array([[True, False], [True, False]])
VISIBLE = np.array([[False, True], [True, False], [False, False]])


def test_the_patch_covers_its_area_and_the_strip_within_two_tau_of_its_edge():
    """Covered: the 40 sample columns of the patch and the two beyond its edge whose
    centres (2.025 m, 2.075 m) are within 10 cm of it — not the third (2.125 m): 42 × 80
    cells of 25 cm² = 8.4 m². Of the whole wall that is 21 %; of face 0 alone 42 %."""
    wall, patch = _grid_wall(), _patch()
    assert covered_area_m2(wall, patch, TAU) == pytest.approx(8.4, abs=1e-9)
    everything = target_wall(wall, np.array([True, True]), np.ones((1, 2), bool), np.ones((1, 2), bool))
    assert wall_coverage(wall, patch, TAU, everything) == pytest.approx(8.4 / 40, abs=1e-12)
    # both faces targeted, but face 1 is never lit: the target wall is face 0's 20 m²
    lit_target = target_wall(wall, np.array([True, True]), LIT, VISIBLE)
    assert wall.area_m2[lit_target].sum() == pytest.approx(20.0)
    assert wall_coverage(wall, patch, TAU, lit_target) == pytest.approx(8.4 / 20, abs=1e-12)
    # face 0 lit but seen from no position: no target wall, no coverage
    assert not target_wall(wall, np.array([True, False]), LIT, np.zeros((3, 2), bool)).any()
    assert wall_coverage(wall, patch, TAU, np.zeros(len(wall.face), bool)) == 0.0


def test_points_three_tau_off_the_wall_cover_nothing_and_one_and_a_half_tau_a_little_less():
    wall = _grid_wall()
    target = target_wall(wall, np.array([True, False]), LIT, VISIBLE)
    assert covered_area_m2(wall, _patch(3 * TAU), TAU) == 0.0
    assert wall_coverage(wall, _patch(3 * TAU), TAU, target) == 0.0
    # 7.5 cm in front: a column 2.5 cm beyond the edge is within 10 cm (7.9 cm), one at
    # 7.5 cm beyond is not (10.6 cm): 41 columns, 8.2 m²
    assert covered_area_m2(wall, _patch(1.5 * TAU), TAU) == pytest.approx(8.2, abs=1e-9)
    assert covered_area_m2(wall, np.zeros((0, 3)), TAU) == 0.0


def test_samples_of_a_flat_wall_mesh_give_the_same_area_and_share():
    """The wall as a mesh of 1 m squares, sampled area-uniformly every τ (16 000 samples):
    the patch dilated by 2τ along its one inner edge is 2.1 m × 4 m = 8.4 m²; with 16 000
    samples its measured area is within 0.4 m² (3 standard errors)."""
    import trimesh

    from pvt_app.geometry.faces import FaceSet

    x, z = np.meshgrid(np.arange(11.0), np.arange(5.0))
    vertices = np.column_stack([x.ravel(), np.zeros(x.size), z.ravel()])
    at = lambda i, j: j * 11 + i  # noqa: E731
    squares = [(at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)) for i in range(10) for j in range(4)]
    triangles = [t for a, b, c, d in squares for t in ((a, b, c), (a, c, d))]
    mesh = trimesh.Trimesh(vertices, triangles, process=False)
    corners = np.array([[[x0, 0, 0], [x0 + 5, 0, 0], [x0 + 5, 0, 4], [x0, 0, 4]] for x0 in (0.0, 5.0)])
    faces = FaceSet.from_quads(corners, np.array([[0.0, -1.0, 0.0]] * 2))
    wall = WallSamples.from_mesh(mesh, faces, TAU)
    assert wall.area_m2.sum() == pytest.approx(40.0)
    assert set(np.unique(wall.face)) == {0, 1} and np.all((wall.face == 1) == (wall.points[:, 0] > 5))
    assert covered_area_m2(wall, _patch(), TAU) == pytest.approx(8.4, abs=0.4)
    target = target_wall(wall, np.array([True, True]), LIT, VISIBLE)
    assert wall_coverage(wall, _patch(), TAU, target) == pytest.approx(0.42, abs=0.02)
    assert covered_area_m2(wall, _patch(3 * TAU), TAU) == 0.0


def _wall_under_a_ledge():
    """The flat wall as a 1 mm thick slab (no faces), and a 2 m ledge out from it along
    z = 2 m, which shades the wall below it from a sun 45° up in front: the samples, the
    mask of those on the wall's face (−y), and rays over the whole."""
    import trimesh

    from pvt_app.geometry.rays import RayCaster

    wall = trimesh.creation.box([10, 1e-3, 4], trimesh.transformations.translation_matrix([5, 5e-4, 2]))
    ledge = trimesh.creation.box([10, 2, 0.02], trimesh.transformations.translation_matrix([5, -1, 2]))
    mesh = trimesh.util.concatenate([wall, ledge])
    samples = WallSamples.from_mesh(mesh, None, 0.05)
    front = np.isclose(samples.points[:, 1], 0.0) & (samples.normal[:, 1] < -0.99)
    return samples, front, RayCaster(mesh)


def test_observable_keeps_the_wall_that_is_sunlit_and_in_sight_of_a_camera():
    """Sun 45° up in front: the ledge shades the wall below z = 2 m (a ray from height z
    toward the sun reaches y = −2 m at z + 2 m, under the ledge's 2 m reach until z = 2 m).
    A camera 20 m in front at 3 m height sees everything above the ledge. So the observable
    part is the upper half of the wall's 40 m²."""
    from pvt_app.recon.wall import observable

    samples, front, rays = _wall_under_a_ledge()
    sun = np.array([[0.0, -1.0, 1.0]]) / np.sqrt(2)
    camera = np.array([[5.0, -20.0, 3.0]])
    seen = observable(samples, front, rays, sun, camera)
    assert seen.sum() / front.sum() == pytest.approx(0.5, abs=0.02)
    assert np.all(samples.points[seen, 2] > 1.98) and np.all(samples.points[front & ~seen, 2] < 2.02)
    # a second, low sun (rising 0.1 m a metre) passes under the ledge's edge and lights the
    # wall below z = 1.8 m; the camera sees below z = 1.89 m under the ledge: 95 % observable
    low = np.array([[0.0, -1.0, 0.1]]) / np.linalg.norm([0.0, -1.0, 0.1])
    both = observable(samples, front, rays, np.vstack([sun, low]), camera)
    assert both.sum() / front.sum() == pytest.approx(0.95, abs=0.02) and np.all(both[seen])
    # a camera behind the wall, or a sun behind it, observes nothing
    assert not observable(samples, front, rays, sun, np.array([[5.0, 20.0, 3.0]])).any()
    assert not observable(samples, front, rays, -sun, camera).any()
    # only the samples asked about
    assert not observable(samples, np.zeros_like(front), rays, sun, camera).any()
