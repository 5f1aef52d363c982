"""Planar view-target faces and their local frames (DESIGN §3, thesis §4.3)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

UP = np.array([0.0, 0.0, 1.0])


def face_frames(normals: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Local axes for unit normals [P, 3]: x = up × n (east for a horizontal face), y = n × x."""
    x = np.cross(UP, normals)
    norm = np.linalg.norm(x, axis=1)
    flat = norm < 1e-9  # horizontal faces: up × n vanishes
    x[flat] = np.array([1.0, 0.0, 0.0])
    norm[flat] = 1.0
    x /= norm[:, None]
    y = np.cross(normals, x)
    return x, y


@dataclass(frozen=True, eq=False)
class FaceSet:
    """P planar faces. Shapes: center/normal/x_axis/y_axis [P, 3], corners [P, 4, 3],
    width/height [P] metres. `column`/`row` give the (angular, vertical) index where the
    coarse model has that structure (-1 otherwise); `planarity` is the smallest over the
    middle eigenvalue of the points a face was fitted to (0 = flat; NaN when not fitted).
    """

    center: np.ndarray
    normal: np.ndarray
    corners: np.ndarray
    width: np.ndarray
    height: np.ndarray
    column: np.ndarray
    row: np.ndarray
    planarity: np.ndarray
    x_axis: np.ndarray = field(init=False)
    y_axis: np.ndarray = field(init=False)

    def __post_init__(self) -> None:
        p = len(self.center)
        for name, shape in (("center", (p, 3)), ("normal", (p, 3)), ("corners", (p, 4, 3))):
            if getattr(self, name).shape != shape:
                raise ValueError(f"FaceSet.{name}: expected shape {shape}, got {getattr(self, name).shape}")
        for name in ("width", "height", "column", "row", "planarity"):
            if getattr(self, name).shape != (p,):
                raise ValueError(f"FaceSet.{name}: expected shape ({p},)")
        if p and not np.allclose(np.linalg.norm(self.normal, axis=1), 1.0, atol=1e-6):
            raise ValueError("FaceSet.normal: expected unit vectors")
        x, y = face_frames(self.normal)
        object.__setattr__(self, "x_axis", x)
        object.__setattr__(self, "y_axis", y)

    def __len__(self) -> int:
        return len(self.center)

    @classmethod
    def from_quads(
        cls, corners: np.ndarray, normal: np.ndarray, column: np.ndarray | None = None,
        row: np.ndarray | None = None, planarity: np.ndarray | None = None,
    ) -> FaceSet:
        """Faces from corner quads [P, 4, 3] (in order around the face) and unit normals."""
        p = len(corners)
        center = corners.mean(axis=1)
        width = np.linalg.norm(corners[:, 1] - corners[:, 0], axis=1)
        height = np.linalg.norm(corners[:, 3] - corners[:, 0], axis=1)
        minus = np.full(p, -1)
        return cls(
            center, normal, corners, width, height,
            minus if column is None else column, minus if row is None else row,
            np.full(p, np.nan) if planarity is None else planarity,
        )

    def components(self, directions: np.ndarray) -> np.ndarray:
        """Unit directions [..., P, 3] in the site frame to (θx, θy) degrees [..., P, 2].

        θx = atan2(u·y_p, u·n_p) (rotation about x_p), θy = atan2(u·x_p, u·n_p).
        """
        un = np.einsum("...pk,pk->...p", directions, self.normal)
        ux = np.einsum("...pk,pk->...p", directions, self.x_axis)
        uy = np.einsum("...pk,pk->...p", directions, self.y_axis)
        return np.degrees(np.stack([np.arctan2(uy, un), np.arctan2(ux, un)], axis=-1))


@dataclass(frozen=True, eq=False)
class CoarseModel:
    """What a coarse-model plugin returns: faces to image, a mesh for rays, and the
    feature's footprint (a closed polygon [K, 2] in site metres, counterclockwise) that the
    rover keeps its minimum approach distance from (None: no keep-out). `rim` is the mesh's
    own top outline where it differs from the footprint (an N-gon inscribed in a circle);
    lines of sight across the feature graze it. `terrain` (a `pvt_app.geometry.terrain.Terrain`)
    is the ground around the feature where the model comes from a DEM: positions are set on
    it and paths are searched over it (A*, with the rover's slope limit)."""

    faces: FaceSet
    mesh: object  # trimesh.Trimesh; typed loosely so this module needs no trimesh import
    footprint: np.ndarray | None = None
    kind: str = ""
    rim: np.ndarray | None = None
    terrain: object | None = None

    @property
    def sight_rim(self) -> np.ndarray | None:
        return self.rim if self.rim is not None else self.footprint
