"""Line of sight and shadow on a hand-built scene: a face, a camera, and a block that may
stand between them (thesis §3.2: a face is visible when the line of sight to it is clear of
the coarse model, lit when the ray toward the sun is)."""

from __future__ import annotations

import numpy as np
import trimesh

from pvt_app.geometry.faces import FaceSet
from pvt_app.geometry.rays import RayCaster
from pvt_app.site.schema import Camera
from pvt_app.world.illumination import lit_faces
from pvt_app.world.visibility import visible_faces


def wall_face() -> FaceSet:
    """A 2 m square face in the plane x = 0, centred 1 m up, facing east (+x)."""
    corners = np.array([[[0.0, -1.0, 0.0], [0.0, 1.0, 0.0], [0.0, 1.0, 2.0], [0.0, -1.0, 2.0]]])
    return FaceSet.from_quads(corners, np.array([[1.0, 0.0, 0.0]]))


def scene(block_at: tuple[float, float, float] | None) -> RayCaster:
    """The wall (a thin slab behind the face) and, optionally, a 1 m block centred at `block_at`."""
    wall = trimesh.creation.box(extents=(0.2, 4.0, 4.0))
    wall.apply_translation((-0.1, 0.0, 1.0))
    parts = [wall]
    if block_at is not None:
        block = trimesh.creation.box(extents=(1.0, 1.0, 1.0))
        block.apply_translation(block_at)
        parts.append(block)
    return RayCaster(trimesh.util.concatenate(parts))


CAMERA = np.array([[10.0, 0.0, 1.0]])  # due east of the face, at its centre's height


def test_a_face_in_clear_view_is_visible():
    visible, angle, _, _ = visible_faces(CAMERA, wall_face(), Camera(), scene(None))
    assert visible[0, 0] and angle[0, 0] == 0.0


def test_a_block_between_camera_and_face_hides_it():
    visible, angle, xy, _ = visible_faces(CAMERA, wall_face(), Camera(), scene((5.0, 0.0, 1.0)))
    assert not visible[0, 0] and np.isinf(angle[0, 0]) and np.isinf(xy[0, 0]).all()


def test_a_block_beside_the_line_of_sight_does_not():
    visible, _, _, _ = visible_faces(CAMERA, wall_face(), Camera(), scene((5.0, 3.0, 1.0)))
    assert visible[0, 0]


def test_a_block_between_face_and_sun_shades_it():
    sun = np.array([[1.0, 0.0, 1.0]]) / np.sqrt(2.0)  # 45° up in the east
    assert lit_faces(wall_face(), sun, scene(None))[0, 0]
    assert not lit_faces(wall_face(), sun, scene((3.0, 0.0, 4.0)))[0, 0]
    assert lit_faces(wall_face(), sun, scene((3.0, 3.0, 4.0)))[0, 0]
