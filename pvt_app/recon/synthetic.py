"""A small synthetic run for testing reconstructors without the simulated rover: a
textured relief wall (value-noise albedo, Lambertian shading, ray cast with embree) seen by
pinhole cameras strung along a nearly straight drive, written as a `pvt-run/1` directory
with its truth mesh. Not a substitute for `pvt simulate`; it exists so a reconstructor can
be tested on images whose true poses and surface are known exactly.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from pvt_app.files.atomic import write_json_atomic, write_text_atomic


def relief_wall(width_m: float = 8.0, height_m: float = 4.0, step_m: float = 0.05, seed: int = 0) -> object:
    """A wall in the x–z plane (y = relief, ±0.3 m), facing −y, top edge at z = 0."""
    import trimesh

    rng = np.random.default_rng(seed)
    xs = np.arange(-width_m / 2, width_m / 2 + 1e-9, step_m)
    zs = np.arange(-height_m, 1e-9, step_m)
    x, z = np.meshgrid(xs, zs)
    y = np.zeros_like(x)
    for _ in range(6):
        kx, kz, ph = rng.uniform(0.5, 2.5), rng.uniform(0.5, 2.5), rng.uniform(0, 2 * np.pi, 2)
        y += 0.05 * np.sin(kx * x + ph[0]) * np.cos(kz * z + ph[1])
    vertices = np.column_stack([x.ravel(), y.ravel(), z.ravel()])
    nx = len(xs)
    i, j = np.meshgrid(np.arange(len(zs) - 1), np.arange(nx - 1), indexing="ij")
    a = (i * nx + j).ravel()
    faces = np.concatenate([np.column_stack([a, a + nx, a + 1]), np.column_stack([a + 1, a + nx, a + nx + 1])])
    return trimesh.Trimesh(vertices, faces, process=False)


def albedo(points: np.ndarray, seed: int = 0) -> np.ndarray:
    """Value-noise albedo in [0.15, 0.95] at wall points [N, 3] (octaves 0.4 m down to 2.5 cm)."""
    rng = np.random.default_rng(seed + 1)
    u, v = points[:, 0], points[:, 2]
    total = np.zeros(len(points))
    for cell in (0.4, 0.2, 0.1, 0.05, 0.025):
        grid = rng.random((int(20 / cell) + 2, int(20 / cell) + 2))
        gu, gv = (u + 10) / cell, (v + 10) / cell
        i0, j0 = np.floor(gu).astype(int), np.floor(gv).astype(int)
        fu, fv = gu - i0, gv - j0
        total += (grid[i0, j0] * (1 - fu) * (1 - fv) + grid[i0 + 1, j0] * fu * (1 - fv)
                  + grid[i0, j0 + 1] * (1 - fu) * fv + grid[i0 + 1, j0 + 1] * fu * fv)
    total /= 5
    return 0.15 + 0.8 * np.clip((total - 0.3) / 0.4, 0, 1)


def look_at(center: np.ndarray, target: np.ndarray) -> np.ndarray:
    """Camera-to-world rotation [3, 3] (x right, y down, z forward) looking at `target`, level."""
    z = target - center
    z = z / np.linalg.norm(z)
    x = np.cross(z, [0.0, 0.0, 1.0])
    x = x / np.linalg.norm(x)
    return np.column_stack([x, np.cross(z, x), z])


def render(mesh: object, center: np.ndarray, rotation: np.ndarray, size: tuple[int, int], f_px: float,
           sun: np.ndarray, seed: int = 0) -> np.ndarray:
    """A grey image [H, W] uint8: Lambertian albedo under `sun` (unit, toward the sun); sky black."""
    from trimesh.ray.ray_pyembree import RayMeshIntersector

    w, h = size
    u, v = np.meshgrid(np.arange(w) + 0.5, np.arange(h) + 0.5)
    rays = np.column_stack([(u.ravel() - w / 2) / f_px, (v.ravel() - h / 2) / f_px, np.ones(w * h)]) @ rotation.T
    rays /= np.linalg.norm(rays, axis=1)[:, None]
    hits, ray_idx, tri = RayMeshIntersector(mesh).intersects_location(
        np.repeat(center[None], len(rays), axis=0), rays, multiple_hits=False)
    image = np.zeros(w * h)
    normals = mesh.face_normals[tri]  # type: ignore[attr-defined]
    normals *= np.sign(-(normals * rays[ray_idx]).sum(axis=1))[:, None]  # toward the camera
    image[ray_idx] = albedo(hits, seed) * np.clip(normals @ sun, 0.05, 1.0)
    return (255 * np.clip(image, 0, 1)).reshape(h, w).astype(np.uint8)


def camera_path(n_images: int, distance_m: float = 5.0, groups: int = 1) -> list[tuple[np.ndarray, np.ndarray]]:
    """(centre, camera-to-world rotation) of each picture. One group: a gently curving 3 m
    drive `distance_m` from the wall, looking at its middle. Two groups: two 1 m drives
    2.5 m from the wall, one before each end (x = ∓2.5 m), whose pictures share no part
    of the wall (each sees about 2.8 m of its 8 m)."""
    if groups not in (1, 2):
        raise ValueError(f"groups: expected 1 or 2, got {groups}")
    poses, per_group = [], (n_images + 1) // 2
    for k in range(n_images):
        if groups == 1:
            s = k / max(n_images - 1, 1)
            center = np.array([-1.5 + 3.0 * s, -distance_m + 0.3 * (s - 0.5) ** 2, -0.5])
            target = np.array([0.4 * (0.5 - s), 0.0, -2.0])
        else:
            group, at = divmod(k, per_group)
            s = at / max(per_group - 1, 1)
            x0 = -2.5 if group == 0 else 2.5
            center = np.array([x0 - 0.5 + 1.0 * s, -2.5 + 0.1 * (s - 0.5) ** 2, -1.0])
            target = np.array([x0 + 0.2 * (0.5 - s), 0.0, -2.0])
        poses.append((center, look_at(center, target)))
    return poses


def write_synthetic_run(out: str | Path, n_images: int = 6, size: tuple[int, int] = (480, 360),
                        distance_m: float = 5.0, seed: int = 0, fault_after: int | None = None,
                        groups: int = 1, pose_noise: tuple[float, float] = (0.0, 0.0)) -> Path:
    """Write a `pvt-run/1` directory of `n_images` views of the relief wall from the cameras
    of `camera_path` (`groups` 2: two sets of pictures no picture links); with
    `fault_after=k` the run stops with a fault event after k images. `pose_noise` (σ
    position m, σ heading °): the log records poses with that localisation error (each
    picture its own stop, seeded by `seed`) and the true ones beside them. Returns the
    directory."""
    from PIL import Image

    from pvt_app.rover.localisation import recorded_pose

    out = Path(out)
    (out / "images").mkdir(parents=True, exist_ok=True)
    mesh = relief_wall(seed=seed)
    mesh.export(out / "truth.ply")  # type: ignore[attr-defined]
    w, h = size
    f_px = 0.9 * w
    sun = np.array([0.3, -0.8, 0.5]) / np.linalg.norm([0.3, -0.8, 0.5])
    lines, count = [], n_images if fault_after is None else min(fault_after, n_images)
    for k, (center, rotation) in enumerate(camera_path(n_images, distance_m, groups)[:count]):
        name = f"images/s{k:03d}_f000.png"
        Image.fromarray(render(mesh, center, rotation, size, f_px, sun, seed)).save(out / name)
        record_c, record_r = recorded_pose(center, rotation, *pose_noise, seed, k)
        true = {} if pose_noise == (0.0, 0.0) else {"true_center": center.tolist(),
                                                    "true_R_cam_to_world": rotation.tolist()}
        lines.append({"event": "capture", "stop": k, "position": k, "face": 0, "image": name, "t_s": 60.0 * k,
                      "sun": sun.tolist(), "center": record_c.tolist(), "R_cam_to_world": record_r.tolist(), **true})
    if fault_after is not None:
        lines.append({"event": "fault", "stop": count, "t_s": 60.0 * count, "fault": "synthetic fault"})
    write_text_atomic(out / "capture.jsonl", "".join(json.dumps(e) + "\n" for e in lines))
    write_json_atomic(out / "run.json", {
        "format": "pvt-run/1", "site": None, "plan": None, "instance_hash": None, "driver": "synthetic",
        "seed": seed, "pose_noise": {"position_m": pose_noise[0], "heading_deg": pose_noise[1]}, "camera": {"model": "PINHOLE", "width": w, "height": h, "fx": f_px, "fy": f_px,
                                 "cx": w / 2, "cy": h / 2},
        "truth": "truth.ply", "status": "complete" if fault_after is None else "fault",
        "fault": None if fault_after is None else "synthetic fault", "images": count})
    return out
