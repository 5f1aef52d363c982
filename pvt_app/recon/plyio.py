"""Point clouds as PLY files (site metres), written atomically."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from pvt_app.errors import InputError
from pvt_app.files.atomic import write_bytes_atomic


def write_points_ply(path: str | Path, points: np.ndarray, colors: np.ndarray | None = None) -> Path:
    """Write points [N, 3] (and optional RGB colours [N, 3], 0–255) as a binary PLY."""
    points = np.asarray(points, float).reshape(-1, 3)
    fields = [("x", "<f8"), ("y", "<f8"), ("z", "<f8")]
    header = ["ply", "format binary_little_endian 1.0", f"element vertex {len(points)}",
              "property double x", "property double y", "property double z"]
    if colors is not None:
        fields += [("red", "u1"), ("green", "u1"), ("blue", "u1")]
        header += ["property uchar red", "property uchar green", "property uchar blue"]
    rows = np.zeros(len(points), dtype=fields)
    rows["x"], rows["y"], rows["z"] = points.T
    if colors is not None:
        rgb = np.asarray(colors, np.uint8).reshape(-1, 3)
        rows["red"], rows["green"], rows["blue"] = rgb.T
    return write_bytes_atomic(path, ("\n".join(header + ["end_header"]) + "\n").encode() + rows.tobytes())


def read_points_ply(path: str | Path) -> np.ndarray:
    """Points [N, 3] of a PLY point cloud (or a mesh's vertices)."""
    import trimesh

    path = Path(path)
    if not path.is_file():
        raise InputError(str(path), None, "missing; expected a PLY point cloud")
    try:
        loaded = trimesh.load(path, process=False)
    except Exception as exc:
        raise InputError(str(path), None, f"not a readable PLY file ({exc})") from None
    vertices = getattr(loaded, "vertices", None)
    return np.zeros((0, 3)) if vertices is None else np.asarray(vertices, float).reshape(-1, 3)


def read_truth_mesh(path: str | Path) -> object:
    """The truth surface as a trimesh.Trimesh (site metres)."""
    import trimesh

    path = Path(path)
    if not path.is_file():
        raise InputError(str(path), None, "missing; expected the truth mesh (PLY/OBJ/STL)")
    try:
        mesh = trimesh.load(path, force="mesh", process=False)
    except Exception as exc:
        raise InputError(str(path), None, f"not a readable mesh ({exc})") from None
    if len(getattr(mesh, "faces", [])) == 0:
        raise InputError(str(path), None, "has no triangles; expected a surface mesh")
    return mesh
