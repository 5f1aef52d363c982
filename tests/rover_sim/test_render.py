"""The renderer: pinhole projection, Lambertian shading, shadows, ambient, workers."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
from pvt_rover_sim.render import Renderer, Shading
from pvt_rover_sim.truth import TruthTerrain

from pvt_app.rover.camera import PinholeCamera, look_at


class Constant:
    """Albedo 0.5 everywhere (picklable, so the process pool can use it)."""

    def __call__(self, points: np.ndarray) -> np.ndarray:
        return np.full(len(points), 0.5)


def scene(*parts: trimesh.Trimesh) -> TruthTerrain:
    return TruthTerrain(trimesh.util.concatenate(list(parts)), Constant(), None, 0, "test", {})  # type: ignore[arg-type]


def plane(size: float = 40.0, z: float = 0.0) -> trimesh.Trimesh:
    h = size / 2
    v = np.array([[-h, -h, z], [h, -h, z], [h, h, z], [-h, h, z]])
    return trimesh.Trimesh(v, [[0, 1, 2], [0, 2, 3]], process=False)


FLAT = Shading(ambient=0.05, gain=0.9, noise_dn=0.0)
CAM = PinholeCamera.from_fov((60.0, 45.0), (160, 120))


def test_a_marker_renders_where_the_pinhole_model_puts_it() -> None:
    marker_at = np.array([1.3, 0.6, 0.5])
    box = trimesh.creation.box(extents=[0.3, 0.3, 0.3])
    box.apply_translation(marker_at - [0, 0, 0.15])  # top face centred on the marker point
    center = np.array([-4.0, -7.0, 9.0])
    r = look_at(center, np.array([0.0, 0.0, 0.0]))
    with Renderer(scene(plane(), box), FLAT) as renderer:
        out = renderer.render(CAM, center, r, np.array([0.0, 0.0, 1.0]), noise_seed=None)
    expected = CAM.project(((marker_at - center) @ r)[None])[0]
    # The box is the nearer surface: its pixels have a shorter depth than the plane behind it.
    dirs = CAM.pixel_directions() @ r.T
    plane_depth = (-center[2] / dirs[:, 2]).reshape(CAM.height, CAM.width)
    rows, cols = np.nonzero(out.depth < plane_depth - 0.05)
    assert len(rows) > 4
    row, col = int(expected[1]), int(expected[0])  # the pixel the point falls in
    hit = center + out.depth[row, col] * dirs[row * CAM.width + col]
    footprint = np.linalg.norm(marker_at - center) / CAM.fx  # metres per pixel there
    assert hit[2] == pytest.approx(0.5, abs=1e-3)  # on the marker's top face
    assert np.linalg.norm(hit - marker_at) < 1.5 * footprint
    assert abs(cols.mean() + 0.5 - expected[0]) < 1.5 and abs(rows.mean() + 0.5 - expected[1]) < 1.5


def test_each_pixel_ray_hits_where_geometry_says() -> None:
    center = np.array([0.0, -10.0, 5.0])
    r = look_at(center, np.zeros(3))
    with Renderer(scene(plane(200.0)), FLAT) as renderer:
        out = renderer.render(CAM, center, r, np.array([0.0, 0.0, 1.0]), noise_seed=None)
    dirs = (CAM.pixel_directions() @ r.T).reshape(CAM.height, CAM.width, 3)
    expected = np.where(dirs[..., 2] < 0, -center[2] / np.minimum(dirs[..., 2], -1e-12), np.inf)
    hit = np.isfinite(expected) & (expected < 150)
    assert np.allclose(out.depth[hit], expected[hit], rtol=1e-4)
    assert np.all(np.isinf(out.depth[dirs[..., 2] > 0]))  # above the horizon: sky


def _hits(center: np.ndarray, target: np.ndarray, parts: tuple, sun: np.ndarray):  # type: ignore[no-untyped-def]
    r = look_at(center, target)
    with Renderer(scene(*parts), FLAT) as renderer:
        out = renderer.render(CAM, center, r, sun, noise_seed=None)
    dirs = CAM.pixel_directions() @ r.T
    depth = out.depth.ravel()
    hits = center + dirs * np.where(np.isfinite(depth), depth, 0.0)[:, None]
    return hits, np.isfinite(depth), out.image.ravel().astype(float), out.lit.ravel()


def test_lambert_shadow_and_ambient() -> None:
    """Ground lit at 60° from the normal gives 255·0.5·(0.9·cos 60° + 0.05); ground in the
    shadow of a wall gives only the ambient 255·0.5·0.05; the wall face turned to the sun is
    brighter than the ground, the one turned away shows ambient only."""
    sun = np.array([np.sin(np.radians(60)), 0.0, np.cos(np.radians(60))])  # from the east, 30° up
    wall = trimesh.creation.box(extents=[1.0, 20.0, 6.0])
    wall.apply_translation([0.0, 0.0, 3.0])
    parts = (plane(80.0), wall)
    ambient_dn = 255 * 0.5 * 0.05
    hits, hit, img, lit = _hits(np.array([-18.0, -20.0, 14.0]), np.array([-4.0, 0.0, 0.0]), parts, sun)
    on_ground = hit & (np.abs(hits[:, 2]) < 1e-3) & (np.abs(hits[:, 1]) < 8)
    shadow = on_ground & (hits[:, 0] < -1.0) & (hits[:, 0] > -9.0)
    sunny = on_ground & (hits[:, 0] < -12.0)
    west_face = hit & (np.abs(hits[:, 0] + 0.5) < 1e-3) & (hits[:, 2] > 0.5)
    assert shadow.sum() > 20 and sunny.sum() > 20 and west_face.sum() > 20
    assert np.all(np.abs(img[shadow] - ambient_dn) <= 1)
    assert np.all(np.abs(img[west_face] - ambient_dn) <= 1)
    assert np.all(np.abs(img[sunny] - 255 * 0.5 * (0.9 * 0.5 + 0.05)) <= 1)
    assert not lit[shadow].any() and lit[sunny].all()

    hits, hit, img, lit = _hits(np.array([18.0, -20.0, 14.0]), np.array([4.0, 0.0, 0.0]), parts, sun)
    east_face = hit & (np.abs(hits[:, 0] - 0.5) < 1e-3) & (hits[:, 2] > 0.5)
    assert east_face.sum() > 20
    expected = 255 * 0.5 * (0.9 * np.sin(np.radians(60)) + 0.05)
    assert np.all(np.abs(img[east_face] - expected) <= 1)
    assert expected > 255 * 0.5 * (0.9 * 0.5 + 0.05)  # turned to the sun beats the ground


def test_two_worker_processes_render_the_same_picture() -> None:
    center = np.array([2.0, -9.0, 4.0])
    r = look_at(center, np.zeros(3))
    box = trimesh.creation.box(extents=[2.0, 2.0, 2.0])
    sun = np.array([0.3, -0.4, 0.866])
    with Renderer(scene(plane(), box), Shading(), workers=1, chunk_rays=3000) as one:
        a = one.render(CAM, center, r, sun, noise_seed=7)
    with Renderer(scene(plane(), box), Shading(), workers=2, chunk_rays=3000) as two:
        b = two.render(CAM, center, r, sun, noise_seed=7)
    assert np.array_equal(a.image, b.image)
    assert np.array_equal(a.lit, b.lit)


def test_smooth_shading_keeps_creases_and_blends_gentle_bends() -> None:
    """A box's corners are creases (its faces keep their own normals); a finely tessellated
    sphere shades smoothly: neighbouring pixels differ less than with flat facets."""
    sun = np.array([0.5, -0.5, 0.707])
    center = np.array([0.0, -6.0, 2.0])
    r = look_at(center, np.zeros(3))
    ball = trimesh.creation.icosphere(subdivisions=2, radius=1.5)
    flat_img, smooth_img = (
        Renderer(scene(ball), Shading(ambient=0.05, noise_dn=0.0, smooth_normals=s)).render(CAM, center, r, sun, None).image
        for s in (False, True)
    )
    hit = flat_img > 0
    jumps = [np.abs(np.diff(img.astype(float), axis=1))[hit[:, 1:] & hit[:, :-1]].mean() for img in (flat_img, smooth_img)]
    assert jumps[1] < jumps[0]
    box = trimesh.creation.box(extents=[2.0, 2.0, 2.0])
    flat_box, smooth_box = (
        Renderer(scene(box), Shading(ambient=0.05, noise_dn=0.0, smooth_normals=s)).render(CAM, center, r, sun, None).image
        for s in (False, True)
    )
    assert np.array_equal(flat_box, smooth_box)
