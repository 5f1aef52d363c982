"""Rendering the truth terrain by ray casting with embree (trimesh's embree intersector).

Per pixel: the primary ray's first hit; the hit triangle's normal (flat shading: the
truth mesh as it is; `Shading(smooth_normals=True)` interpolates vertex normals instead,
keeping creases sharper than 30°), turned toward the camera; a shadow ray toward the sun; Lambertian shading
`DN = 255 · albedo · (gain · max(0, n·s) · lit + ambient)`; Gaussian sensor noise; 8 bits.
Rays that hit nothing see black sky. The rays are split into chunks; with `workers > 1` the
chunks go to a pool: threads sharing one embree scene (embreex releases the GIL during a
query, and numpy during large array operations), or processes that each hold their own copy
of the scene. `pvt bench render` measures both (docs/benchmarks.md).
"""

from __future__ import annotations

from concurrent.futures import Executor, ProcessPoolExecutor, ThreadPoolExecutor
from dataclasses import dataclass

import numpy as np
import trimesh

from pvt_app.rover.camera import PinholeCamera
from pvt_rover_sim.truth import Albedo, TruthTerrain


@dataclass(frozen=True)
class Shading:
    """Exposure and sensor model. `gain`: DN fraction of full scale for albedo 1 lit head
    on; `ambient`: fraction for any surface (fill light scattered off the terrain);
    `noise_dn`: Gaussian sensor noise, DN (σ); `smooth_normals`: interpolate vertex normals
    (looks less faceted close up, but shades a smoother surface than the truth mesh is, and
    gives SIFT about half the verified matches: 269 against 541 on the pit-24 pair)."""

    ambient: float = 0.04
    gain: float = 0.9
    noise_dn: float = 1.5
    smooth_normals: bool = False


@dataclass(frozen=True)
class Render:
    """One picture: `image` uint8 [H, W]; `depth` float32 [H, W] metres along the ray (inf =
    sky); `lit` bool [H, W] (hit, facing the sun and not shadowed)."""

    image: np.ndarray
    depth: np.ndarray
    lit: np.ndarray


class Scene:
    """The truth mesh with its embree intersector and albedo, in one process."""

    def __init__(self, vertices: np.ndarray, faces: np.ndarray, albedo: Albedo, shading: Shading) -> None:
        if not trimesh.ray.has_embree:
            raise RuntimeError("embree is not available: install embreex (a hard dependency of pvt)")
        self.mesh = trimesh.Trimesh(vertices, faces, process=False)
        self.normals = np.asarray(self.mesh.face_normals)
        self.corner_normals = _corner_normals(self.mesh) if shading.smooth_normals else None
        self.intersector = trimesh.ray.ray_pyembree.RayMeshIntersector(self.mesh)
        self.albedo = albedo
        self.shading = shading
        self.offset = max(1e-3, 1e-6 * float(self.mesh.scale))
        # Build the BVH now (trimesh builds it lazily), before threads share the scene.
        self.intersector.intersects_any(np.zeros((1, 3)), np.array([[0.0, 0.0, 1.0]]))

    def shade(self, origin: np.ndarray, directions: np.ndarray, sun: np.ndarray,
              pixel_rad: float = 0.0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Radiance in DN (float, before noise), depth and lit flag for rays from `origin`
        along unit `directions` [N, 3] under the unit sun vector `sun` [3]. Each [N].
        `pixel_rad` (radians per pixel) band-limits the texture to what a pixel resolves."""
        n = len(directions)
        value = np.zeros(n)
        depth = np.full(n, np.inf)
        lit = np.zeros(n, bool)
        # Straight to embreex (through trimesh's scaling wrapper): the distance comes back
        # with the hit, so no locations need recomputing from triangles.
        embree = self.intersector._scene
        first = embree.run(np.broadcast_to(origin, (n, 3)), directions, output=1)
        ray = np.flatnonzero(first["primID"] >= 0)
        if len(ray) == 0:
            return value, depth, lit
        tri = first["primID"][ray]
        dist = first["tfar"][ray].astype(np.float64) / embree.scale
        depth[ray] = dist
        loc = origin + directions[ray] * dist[:, None]
        geometric = self.normals[tri]
        cos_view = np.einsum("ij,ij->i", geometric, directions[ray])
        side = np.where(cos_view > 0, -1.0, 1.0)[:, None]  # the side the camera sees
        geometric = geometric * side
        normal = geometric
        if self.corner_normals is not None:
            normal = _interpolate(self.corner_normals[tri], first["u"][ray], first["v"][ray]) * side
        cos_sun = normal @ sun
        sunlit = np.zeros(len(ray), bool)
        candidates = np.flatnonzero((cos_sun > 0) & (geometric @ sun > -0.2))
        if len(candidates):
            starts = loc[candidates] + geometric[candidates] * self.offset
            occluded = embree.run(starts, np.broadcast_to(sun, starts.shape), query="OCCLUDED") >= 0
            sunlit[candidates[~occluded]] = True
        direct = np.where(sunlit, cos_sun, 0.0)
        footprint = None
        if pixel_rad > 0:
            footprint = dist * pixel_rad / np.maximum(np.abs(cos_view), 0.25)
        s = self.shading
        value[ray] = 255.0 * self._albedo(loc, footprint) * (s.gain * direct + s.ambient)
        lit[ray] = sunlit
        return value, depth, lit

    def _albedo(self, points: np.ndarray, footprint: np.ndarray | None) -> np.ndarray:
        if footprint is not None and getattr(self.albedo, "band_limited", False):
            return self.albedo(points, footprint)  # type: ignore[call-arg]
        return self.albedo(points)


SMOOTH_MAX_DEG = 30.0  # corners sharper than this keep the face normal (creases stay sharp)


def _corner_normals(mesh: trimesh.Trimesh) -> np.ndarray:
    """Per triangle corner, the vertex normal (for smooth shading of the rough surfaces),
    or the face normal where they differ by more than SMOOTH_MAX_DEG. [F, 3, 3]"""
    face_n = np.asarray(mesh.face_normals)
    corner = np.asarray(mesh.vertex_normals)[np.asarray(mesh.faces)]
    crease = np.einsum("fck,fk->fc", corner, face_n) < np.cos(np.radians(SMOOTH_MAX_DEG))
    corner[crease] = np.repeat(face_n[:, None, :], 3, axis=1)[crease]
    return corner


def _interpolate(corners: np.ndarray, u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Unit normals from corner normals [N, 3, 3] at embree's barycentrics (u, v): the hit is
    (1 − u − v)·p0 + u·p1 + v·p2. [N, 3]"""
    u = u.astype(np.float64)[:, None]
    v = v.astype(np.float64)[:, None]
    n = (1.0 - u - v) * corners[:, 0] + u * corners[:, 1] + v * corners[:, 2]
    return n / np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-12)


_TASK_RENDERERS: list[tuple[TruthTerrain, Shading, Renderer]] = []
TASK_SCENES_KEPT = 2  # scenes a worker keeps (a long-lived worker serves run after run)


def render_task(truth: TruthTerrain, shading: Shading, camera: PinholeCamera, center: np.ndarray,
                r_cam_to_world: np.ndarray, sun: np.ndarray, noise_seed: int) -> np.ndarray:
    """One picture of a run as a task on the task runner: its image, uint8 [H, W]. The truth
    arrives once per worker (shared), and its scene is built once per worker."""
    renderer = next((r for t, s, r in _TASK_RENDERERS if t is truth and s == shading), None)
    if renderer is None:
        renderer = Renderer(truth, shading)
        _TASK_RENDERERS.append((truth, shading, renderer))
        del _TASK_RENDERERS[:-TASK_SCENES_KEPT]
    return renderer.render(camera, center, r_cam_to_world, sun, noise_seed).image


BACKENDS = ("thread", "process")
_WORKER_SCENE: Scene | None = None


def _init_worker(vertices: np.ndarray, faces: np.ndarray, albedo: Albedo, shading: Shading) -> None:
    global _WORKER_SCENE
    _WORKER_SCENE = Scene(vertices, faces, albedo, shading)


def _shade_in_worker(origin: np.ndarray, directions: np.ndarray, sun: np.ndarray, pixel_rad: float):  # type: ignore[no-untyped-def]
    assert _WORKER_SCENE is not None
    return _WORKER_SCENE.shade(origin, directions, sun, pixel_rad)


class Renderer:
    """Renders pictures of a truth terrain with `workers` threads (`backend="thread"`) or
    processes (`"process"`); one worker renders in the calling thread. Use as a context
    manager (or call `close`) so the pool ends with the run."""

    def __init__(self, truth: TruthTerrain, shading: Shading | None = None, workers: int = 1,
                 chunk_rays: int = 1 << 15, backend: str = "thread") -> None:
        if backend not in BACKENDS:
            raise ValueError(f"Renderer: backend must be one of {', '.join(BACKENDS)}, got {backend!r}")
        self.shading = shading or Shading()
        self.workers = max(1, int(workers))
        self.backend = backend if self.workers > 1 else "serial"
        self.chunk_rays = chunk_rays
        v, f = np.asarray(truth.mesh.vertices, float), np.asarray(truth.mesh.faces, np.int64)
        self.scene = Scene(v, f, truth.albedo, self.shading) if self.backend != "process" else None
        self.pool: Executor | None = None
        if self.backend == "thread":
            self.pool = ThreadPoolExecutor(self.workers, thread_name_prefix="pvt-render")
        elif self.backend == "process":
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
        value, depth, lit = self._shade_all(origin, directions, sun, 1.0 / max(camera.fx, camera.fy))
        if noise_seed is not None and self.shading.noise_dn > 0:
            value = value + np.random.default_rng(noise_seed).normal(0.0, self.shading.noise_dn, value.shape)
        shape = (camera.height, camera.width)
        image = np.clip(np.rint(value), 0, 255).astype(np.uint8).reshape(shape)
        return Render(image, depth.astype(np.float32).reshape(shape), lit.reshape(shape))

    def _shade_all(self, origin: np.ndarray, directions: np.ndarray, sun: np.ndarray, pixel_rad: float):  # type: ignore[no-untyped-def]
        chunks = [directions[i:i + self.chunk_rays] for i in range(0, len(directions), self.chunk_rays)]
        if self.pool is None or self.backend == "thread":
            scene = self.scene
            assert scene is not None
            if self.pool is None:
                parts = [scene.shade(origin, c, sun, pixel_rad) for c in chunks]
            else:
                parts = list(self.pool.map(lambda c: scene.shade(origin, c, sun, pixel_rad), chunks))
        else:
            k = len(chunks)
            parts = list(self.pool.map(_shade_in_worker, [origin] * k, chunks, [sun] * k, [pixel_rad] * k))
        return tuple(np.concatenate([p[k] for p in parts]) for k in range(3))
