"""Rendering the truth terrain by ray casting with embree (trimesh's embree intersector).

Per pixel: the primary ray's first hit; the hit triangle's normal (turned toward the
camera); a shadow ray toward the sun; Lambertian shading
`DN = 255 · albedo · (gain · max(0, n·s) · lit + ambient)`; Gaussian sensor noise; 8 bits.
Rays that hit nothing see black sky. The rays are split into chunks; with `workers > 1` the
chunks go to a process pool whose workers each hold their own copy of the scene (embreex
keeps the GIL during a query, so threads would not run in parallel — see
docs/benchmarks.md).
"""

from __future__ import annotations

from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass

import numpy as np
import trimesh

from pvt_app.rover.camera import PinholeCamera
from pvt_rover_sim.truth import AlbedoField, TruthTerrain


@dataclass(frozen=True)
class Shading:
    """Exposure and sensor model. `gain`: DN fraction of full scale for albedo 1 lit head
    on; `ambient`: fraction for any surface (fill light scattered off the terrain);
    `noise_dn`: Gaussian sensor noise, DN (σ)."""

    ambient: float = 0.04
    gain: float = 0.9
    noise_dn: float = 1.5


@dataclass(frozen=True)
class Render:
    """One picture: `image` uint8 [H, W]; `depth` float32 [H, W] metres along the ray (inf =
    sky); `lit` bool [H, W] (hit, facing the sun and not shadowed)."""

    image: np.ndarray
    depth: np.ndarray
    lit: np.ndarray


class Scene:
    """The truth mesh with its embree intersector and albedo, in one process."""

    def __init__(self, vertices: np.ndarray, faces: np.ndarray, albedo: AlbedoField, shading: Shading) -> None:
        if not trimesh.ray.has_embree:
            raise RuntimeError("embree is not available: install embreex (a hard dependency of pvt)")
        self.mesh = trimesh.Trimesh(vertices, faces, process=False)
        self.normals = np.asarray(self.mesh.face_normals)
        self.intersector = trimesh.ray.ray_pyembree.RayMeshIntersector(self.mesh)
        self.albedo = albedo
        self.shading = shading
        self.offset = max(1e-3, 1e-6 * float(self.mesh.scale))

    def shade(self, origin: np.ndarray, directions: np.ndarray, sun: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Radiance in DN (float, before noise), depth and lit flag for rays from `origin`
        along unit `directions` [N, 3] under the unit sun vector `sun` [3]. Each [N]."""
        n = len(directions)
        origins = np.broadcast_to(origin, (n, 3))
        tri, ray, loc = self.intersector.intersects_id(origins, directions, multiple_hits=False, return_locations=True)
        value = np.zeros(n)
        depth = np.full(n, np.inf)
        lit = np.zeros(n, bool)
        if len(ray) == 0:
            return value, depth, lit
        depth[ray] = np.einsum("ij,ij->i", loc - origin, directions[ray])
        normal = self.normals[tri]
        facing_away = np.einsum("ij,ij->i", normal, directions[ray]) > 0
        normal[facing_away] *= -1.0
        cos_sun = normal @ sun
        candidates = np.flatnonzero(cos_sun > 0)
        sunlit = np.zeros(len(ray), bool)
        if len(candidates):
            starts = loc[candidates] + normal[candidates] * self.offset
            blocked = self.intersector.intersects_any(starts, np.broadcast_to(sun, starts.shape))
            sunlit[candidates[~blocked]] = True
        direct = np.where(sunlit, cos_sun, 0.0)
        s = self.shading
        value[ray] = 255.0 * self.albedo(loc) * (s.gain * direct + s.ambient)
        lit[ray] = sunlit
        return value, depth, lit


_WORKER_SCENE: Scene | None = None


def _init_worker(vertices: np.ndarray, faces: np.ndarray, albedo: AlbedoField, shading: Shading) -> None:
    global _WORKER_SCENE
    _WORKER_SCENE = Scene(vertices, faces, albedo, shading)


def _shade_in_worker(origin: np.ndarray, directions: np.ndarray, sun: np.ndarray):  # type: ignore[no-untyped-def]
    assert _WORKER_SCENE is not None
    return _WORKER_SCENE.shade(origin, directions, sun)


class Renderer:
    """Renders pictures of a truth terrain. Use as a context manager (or call `close`) so
    the worker processes end with the run."""

    def __init__(self, truth: TruthTerrain, shading: Shading | None = None, workers: int = 1,
                 chunk_rays: int = 1 << 16) -> None:
        self.shading = shading or Shading()
        self.workers = max(1, int(workers))
        self.chunk_rays = chunk_rays
        v, f = np.asarray(truth.mesh.vertices, float), np.asarray(truth.mesh.faces, np.int64)
        self.scene = Scene(v, f, truth.albedo, self.shading) if self.workers == 1 else None
        self.pool: ProcessPoolExecutor | None = None
        if self.workers > 1:
            import multiprocessing

            # spawn, not fork: embree's own threads do not survive a fork.
            self.pool = ProcessPoolExecutor(
                self.workers, mp_context=multiprocessing.get_context("spawn"),
                initializer=_init_worker, initargs=(v, f, truth.albedo, self.shading),
            )

    def __enter__(self) -> Renderer:
        return self

    def __exit__(self, *_: object) -> None:
        self.close()

    def close(self) -> None:
        if self.pool is not None:
            self.pool.shutdown(wait=True, cancel_futures=True)
            self.pool = None

    def render(self, camera: PinholeCamera, center: np.ndarray, r_cam_to_world: np.ndarray,
               sun: np.ndarray, noise_seed: int | None = 0) -> Render:
        """Picture from a camera at `center` (site metres) with rotation `r_cam_to_world`
        [3, 3] (COLMAP axes) under the unit sun vector `sun` [3]. `noise_seed=None`: no noise."""
        directions = camera.pixel_directions() @ np.asarray(r_cam_to_world, float).T
        origin = np.asarray(center, float)
        sun = np.asarray(sun, float) / np.linalg.norm(sun)
        value, depth, lit = self._shade_all(origin, directions, sun)
        if noise_seed is not None and self.shading.noise_dn > 0:
            value = value + np.random.default_rng(noise_seed).normal(0.0, self.shading.noise_dn, value.shape)
        shape = (camera.height, camera.width)
        image = np.clip(np.rint(value), 0, 255).astype(np.uint8).reshape(shape)
        return Render(image, depth.astype(np.float32).reshape(shape), lit.reshape(shape))

    def _shade_all(self, origin: np.ndarray, directions: np.ndarray, sun: np.ndarray):  # type: ignore[no-untyped-def]
        chunks = [directions[i:i + self.chunk_rays] for i in range(0, len(directions), self.chunk_rays)]
        if self.pool is None:
            assert self.scene is not None
            parts = [self.scene.shade(origin, c, sun) for c in chunks]
        else:
            parts = list(self.pool.map(_shade_in_worker, [origin] * len(chunks), chunks, [sun] * len(chunks)))
        return tuple(np.concatenate([p[k] for p in parts]) for k in range(3))
