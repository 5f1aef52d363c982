"""Pits as prisms: a cylinder (an inscribed N-gon) or a closed outline, projected down to a
depth, cut into `angular × vertical` planar wall faces (thesis §3.2, Fig. 3.4).

Faces are ordered counterclockwise seen from above, starting at north, top row first.
Normals point out of the rock into the pit. The mesh for rays is the walls and a floor.
"""

from __future__ import annotations

from typing import Annotated

import numpy as np
import trimesh
from pydantic import BaseModel, ConfigDict, Field, model_validator

from pvt_app.geometry.faces import CoarseModel, FaceSet
from pvt_app.site.loader import LoadedSite

Positive = Annotated[float, Field(gt=0.0)]


class CylinderConfig(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)
    radius_m: Positive
    depth_m: Positive


class OutlineConfig(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)
    points_m: Annotated[list[tuple[float, float]], Field(min_length=3)]
    depth_m: Positive

    @model_validator(mode="after")
    def _has_area(self) -> OutlineConfig:
        if abs(signed_area(np.array(self.points_m, float))) < 1e-6:
            raise ValueError("points_m: expected a closed polygon with non-zero area")
        return self


def signed_area(poly: np.ndarray) -> float:
    x, y = poly[:, 0], poly[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def wall_faces(rim: np.ndarray, depth: float, vertical: int) -> tuple[FaceSet, trimesh.Trimesh]:
    """Faces and mesh of a prism whose rim is the counterclockwise polygon `rim` [N, 2];
    face column j spans rim[j] → rim[j+1]."""
    n = len(rim)
    a, b = rim, np.roll(rim, -1, axis=0)
    edge = b - a
    inward = np.stack([-edge[:, 1], edge[:, 0]], axis=1)  # left of a CCW edge is inside
    inward /= np.linalg.norm(inward, axis=1, keepdims=True)
    dz = depth / vertical
    corners, normals, cols, rows = [], [], [], []
    for r in range(vertical):
        top, bottom = -r * dz, -(r + 1) * dz
        for j in range(n):
            corners.append([[*a[j], bottom], [*b[j], bottom], [*b[j], top], [*a[j], top]])
            normals.append([inward[j, 0], inward[j, 1], 0.0])
            cols.append(j)
            rows.append(r)
    quads = np.array(corners, float)
    faces = FaceSet.from_quads(quads, np.array(normals), np.array(cols), np.array(rows))
    return faces, prism_mesh(rim, depth)


def prism_mesh(rim: np.ndarray, depth: float) -> trimesh.Trimesh:
    """Walls (normals inward) and a floor fanned from the centroid (normal up). The floor
    only closes the pit: every ray pvt casts into a pit stays above it."""
    n = len(rim)
    top = np.column_stack([rim, np.zeros(n)])
    bottom = np.column_stack([rim, np.full(n, -depth)])
    centre = np.array([[*rim.mean(axis=0), -depth]])
    vertices = np.vstack([top, bottom, centre])
    tris = []
    for j in range(n):
        k = (j + 1) % n
        # quad bottom-a, bottom-b, top-b, top-a wound so the normal points inward
        tris += [[n + j, k, n + k], [n + j, j, k], [2 * n, n + j, n + k]]
    return trimesh.Trimesh(vertices, np.array(tris), process=False)


def circle(radius: float, n: int) -> np.ndarray:
    """n points counterclockwise from the north-most vertex pair straddling north."""
    phi = (np.arange(n) - 0.5) * 2 * np.pi / n  # face j is centred at j·2π/n from north
    return np.column_stack([-radius * np.sin(phi), radius * np.cos(phi)])


class CylinderModel:
    name = "cylinder"
    config = CylinderConfig

    def build(self, config: CylinderConfig, loaded: LoadedSite) -> CoarseModel:
        grid = loaded.site.faces
        rim = circle(config.radius_m, grid.angular)
        faces, mesh = wall_faces(rim, config.depth_m, grid.vertical)
        return CoarseModel(faces, mesh, footprint=rim, kind="cylinder")


class OutlineModel:
    name = "outline"
    config = OutlineConfig

    def build(self, config: OutlineConfig, loaded: LoadedSite) -> CoarseModel:
        outline = np.array(config.points_m, float)
        if signed_area(outline) < 0:
            outline = outline[::-1]
        rim = resample_from_north(outline, loaded.site.faces.angular)
        faces, mesh = wall_faces(rim, config.depth_m, loaded.site.faces.vertical)
        return CoarseModel(faces, mesh, footprint=rim, kind="outline")


def resample_from_north(outline: np.ndarray, n: int) -> np.ndarray:
    """n points equally spaced by arc length along a CCW outline, placed so that the first
    chord is centred where the outline crosses north of its centroid."""
    closed = np.vstack([outline, outline[:1]])
    seg = np.linalg.norm(np.diff(closed, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    total = s[-1]
    s_north = _arc_position_north(closed, s)
    targets = (s_north + (np.arange(n) - 0.5) * total / n) % total
    x = np.interp(targets, s, closed[:, 0])
    y = np.interp(targets, s, closed[:, 1])
    return np.column_stack([x, y])


def _arc_position_north(closed: np.ndarray, s: np.ndarray) -> float:
    c = closed[:-1].mean(axis=0)
    best = (np.inf, 0.0)
    for i in range(len(closed) - 1):
        p, q = closed[i] - c, closed[i + 1] - c
        if (p[0] <= 0 < q[0]) or (q[0] <= 0 < p[0]):  # the edge crosses the line x = 0
            f = p[0] / (p[0] - q[0])
            y = p[1] + f * (q[1] - p[1])
            if y > 0 and y < best[0]:
                best = (y, s[i] + f * (s[i + 1] - s[i]))
    return best[1]
