"""The truth terrain: a detailed, rough, textured mesh the planner never sees (DESIGN §8).

It is derived from the coarse model's mesh: subdivided to `edge_m`, displaced by a seeded
3D noise vector field scaled so that the RMS offset along the coarse surface normal is
`roughness_m`, with a talus apron at the foot of pit walls, scattered boulders, and a flat
ground around the feature out to beyond the rover positions. Albedo is a solid (3D)
texture evaluated at every ray hit (`AlbedoField`), so there is detail at every scale.

Built truths are cached under `$XDG_CACHE_HOME/pvt/truth` (or `~/.cache/pvt/truth`) keyed by
a hash of the coarse mesh, the ground extent, the seed and the detail settings and, for a
site's truth, of the site file, every file it references and the plugin versions
(`pvt_app.files.cache`); an entry that does not read back is rebuilt.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Protocol, cast

import numpy as np
import trimesh
from scipy.spatial import cKDTree

from pvt_app.geometry.faces import CoarseModel
from pvt_rover_sim.noise import fbm

if TYPE_CHECKING:
    from pvt_app.site.contract import LoadedSite

TRUTH_VERSION = 4  # bump when the construction changes: old cache entries no longer match


@dataclass(frozen=True)
class TruthSpec:
    """Detail settings, all in metres except where stated."""

    edge_m: float
    roughness_m: float
    wavelength_m: float
    talus_width_m: float
    talus_slope_deg: float = 32.0
    boulders: int = 40
    boulder_radius_m: float = 1.0
    ground_radius_m: float = 0.0  # 0: no ground disk

    @classmethod
    def for_model(cls, model: CoarseModel, positions: np.ndarray, boulders: int | None = None) -> TruthSpec:
        """Defaults scaled to the feature: size L = the coarse mesh's largest horizontal extent."""
        mesh: trimesh.Trimesh = model.mesh  # type: ignore[assignment]
        extent = mesh.bounds[1] - mesh.bounds[0]
        size = float(max(extent[0], extent[1]))
        depth = float(extent[2])
        pit = _is_pit(model)
        ground = 0.0
        if model.footprint is not None:
            reach = np.linalg.norm(positions[:, :2] - model.footprint.mean(axis=0), axis=1).max() if len(positions) else size
            ground = float(max(reach * 3.0, 2.0 * size))
        return cls(
            edge_m=size / 150, roughness_m=size / 400, wavelength_m=size / 25,
            talus_width_m=0.3 * depth if pit else 0.0,
            boulders=(40 if pit else 12) if boulders is None else boulders,
            boulder_radius_m=size / 80 if pit else size / 40, ground_radius_m=ground,
        )


class Albedo(Protocol):
    """An albedo texture: albedo at surface points [N, 3] (site metres), [N]. One that also
    takes a per-point pixel footprint (`footprint=` [N], metres) says so with a true
    `band_limited` attribute, as `AlbedoField` does."""

    def __call__(self, points: np.ndarray, /) -> np.ndarray: ...


@dataclass(frozen=True)
class AlbedoField:
    """Solid texture: albedo in [0.04, 0.96] at any point in site metres."""

    seed: int
    wavelength_m: float
    band_m: float
    band_limited = True  # accepts a per-point pixel footprint

    def __call__(self, points: np.ndarray, footprint: np.ndarray | None = None) -> np.ndarray:
        """Albedo at points [N, 3]; `footprint` [N] (metres per pixel) leaves out detail
        finer than a pixel resolves. [N]"""
        p = np.asarray(points, float)
        s = self.seed
        mottle = fbm(p, s + 11, self.wavelength_m, octaves=8, persistence=0.62, footprint=footprint)
        warp = fbm(p, s + 12, self.wavelength_m * 2, octaves=2)
        strata = np.sin(2 * np.pi * (p[:, 2] + 1.5 * self.band_m * warp) / self.band_m)
        speck = fbm(p, s + 13, self.wavelength_m / 12, octaves=2, footprint=footprint)
        spots = np.clip((np.abs(speck) - 0.25) * 2.5, 0.0, 1.0) * np.sign(speck)
        a = 0.42 + 0.55 * mottle + 0.06 * strata + 0.16 * spots
        return np.clip(a, 0.04, 0.96)


@dataclass(frozen=True, eq=False)
class TruthTerrain:
    mesh: trimesh.Trimesh
    albedo: Albedo
    spec: TruthSpec | None
    seed: int
    source: str  # "generated", "cache" or the user's file
    stats: dict

    @property
    def n_triangles(self) -> int:
        return len(self.mesh.faces)


def albedo_for(spec: TruthSpec | None, seed: int, size_m: float) -> AlbedoField:
    wavelength = spec.wavelength_m if spec is not None else size_m / 25
    return AlbedoField(seed, wavelength_m=wavelength, band_m=wavelength * 0.6)


def _is_pit(model: CoarseModel) -> bool:
    mesh: trimesh.Trimesh = model.mesh  # type: ignore[assignment]
    return model.footprint is not None and float(mesh.bounds[0, 2]) < -1e-6 * float(mesh.scale) - 1e-9


# ---------------------------------------------------------------------------------------
# Construction


def build_truth(model: CoarseModel, spec: TruthSpec, seed: int) -> tuple[trimesh.Trimesh, dict]:
    """The truth mesh (site metres) and statistics (the measured wall RMS offset)."""
    coarse: trimesh.Trimesh = model.mesh  # type: ignore[assignment]
    verts, tris, source = trimesh.remesh.subdivide_to_size(
        coarse.vertices, coarse.faces, spec.edge_m, max_iter=14, return_index=True)
    rough = trimesh.Trimesh(verts, tris, process=False)
    rough.merge_vertices()  # split edges leave duplicate midpoints
    tri_normals = np.asarray(coarse.face_normals)[source]
    normals = _coarse_normals(rough, tri_normals)
    on_wall = np.zeros(len(rough.vertices), bool)
    on_wall[np.asarray(rough.faces)[np.abs(tri_normals[:, 2]) < 0.7].ravel()] = True
    rms = _displace(rough, normals, spec, seed)
    if spec.talus_width_m > 0:
        _talus(rough, normals, on_wall, spec, seed)
    parts = [rough]
    if spec.ground_radius_m > 0 and model.footprint is not None:
        parts.append(_ground(model, spec, seed, hole=_is_pit(model)))
    parts.append(_boulders(rough, normals, parts[-1] if len(parts) > 1 else None, spec, seed, _is_pit(model)))
    mesh = _joined([p for p in parts if len(p.faces)])
    return mesh, {"wall_rms_m": rms, "triangles": int(len(mesh.faces))}


def _coarse_normals(fine: trimesh.Trimesh, face_normals: np.ndarray) -> np.ndarray:
    """Each fine vertex's normal from a coarse triangle it came from (`face_normals` [F, 3],
    per fine triangle), so displacement is measured against the coarse surface. [V, 3]"""
    out = np.zeros((len(fine.vertices), 3))
    out[np.asarray(fine.faces).ravel()] = np.repeat(face_normals, 3, axis=0)
    return out


def _noise_vectors(points: np.ndarray, seed: int, wavelength: float) -> np.ndarray:
    return np.stack([fbm(points, seed + k, wavelength, octaves=5, persistence=0.55) for k in range(3)], axis=1)


def _displace(mesh: trimesh.Trimesh, normals: np.ndarray, spec: TruthSpec, seed: int) -> float:
    """Move vertices by a noise vector field; the field is a function of position only, so
    coincident vertices move together. Walls (|n_z| < 0.7) get the full roughness, floors
    and tops half. Returns the RMS normal offset over wall vertices (metres)."""
    v = np.asarray(mesh.vertices, float).copy()
    field = _noise_vectors(v, seed + 101, spec.wavelength_m)
    wall = np.abs(normals[:, 2]) < 0.7
    along = np.einsum("ij,ij->i", field, normals)
    ref = float(np.sqrt(np.mean(along[wall] ** 2))) if wall.any() else float(np.sqrt(np.mean(along**2)))
    gain = spec.roughness_m / max(ref, 1e-12)
    weight = np.where(wall, 1.0, 0.5)
    v += field * (gain * weight)[:, None]
    mesh.vertices = v
    offset = np.einsum("ij,ij->i", field * gain, normals)
    return float(np.sqrt(np.mean(offset[wall] ** 2))) if wall.any() else 0.0


def _talus(mesh: trimesh.Trimesh, normals: np.ndarray, on_wall: np.ndarray, spec: TruthSpec, seed: int) -> None:
    """Raise floor vertices near the foot of the walls into a scree apron at the talus slope:
    height (width − d)·tan(slope) at horizontal distance d from the nearest wall foot.
    Vertices of wall triangles stay put (the wall runs on down behind the scree), so no wall
    triangle is stretched."""
    v = np.asarray(mesh.vertices, float).copy()
    wall = on_wall
    floor = (normals[:, 2] > 0.7) & ~on_wall
    if not wall.any() or not floor.any():
        return
    z_floor = float(np.median(v[floor, 2]))
    foot = wall & (v[:, 2] < z_floor + 2 * spec.edge_m)
    if not foot.any():
        return
    d, _ = cKDTree(v[foot, :2]).query(v[floor, :2])
    wobble = 1.0 + 0.35 * fbm(v[floor], seed + 202, spec.talus_width_m, octaves=3)
    height = np.clip(spec.talus_width_m * wobble - d, 0.0, None) * np.tan(np.radians(spec.talus_slope_deg))
    v[floor, 2] += height
    mesh.vertices = v


def _ground(model: CoarseModel, spec: TruthSpec, seed: int, hole: bool) -> trimesh.Trimesh:
    """Flat ground at z = 0 (gently rough) from the footprint out to `ground_radius_m`
    (an annulus round a pit), or a full disk (under a standing rock)."""
    assert model.footprint is not None
    rim = _resample_closed(np.asarray(model.footprint, float), spec.edge_m)
    centre = rim.mean(axis=0)
    radial = rim - centre
    r0 = np.linalg.norm(radial, axis=1)
    unit = radial / np.maximum(r0, 1e-9)[:, None]
    start = r0 if hole else np.zeros_like(r0)
    # Rings grow geometrically: fine at the rim, coarse far away where the ground is grazed.
    steps = [0.0]
    while steps[-1] < spec.ground_radius_m:
        steps.append(steps[-1] + spec.edge_m * (1.0 + steps[-1] / (8 * spec.edge_m)) ** 0.7)
    rings = np.array(steps)
    pts = centre + unit[None] * (start[None, :, None] + rings[:, None, None])
    n_rings, n = len(rings), len(rim)
    xyz = np.concatenate([pts.reshape(-1, 2), np.zeros((n_rings * n, 1))], axis=1)
    xyz[:, 2] += 0.25 * spec.roughness_m * fbm(xyz, seed + 303, spec.wavelength_m, octaves=5) / 0.3
    idx = np.arange(n_rings * n).reshape(n_rings, n)
    a, b = idx[:-1], np.roll(idx[:-1], -1, axis=1)
    c, d = idx[1:], np.roll(idx[1:], -1, axis=1)
    tris = np.concatenate([np.stack([a, b, d], -1).reshape(-1, 3), np.stack([a, d, c], -1).reshape(-1, 3)])
    ground = trimesh.Trimesh(xyz, tris, process=False)
    ground.fix_normals(multibody=False)
    if ground.face_normals[:, 2].mean() < 0:
        ground.invert()
    return ground


def _resample_closed(poly: np.ndarray, step: float) -> np.ndarray:
    closed = np.vstack([poly, poly[:1]])
    seg = np.linalg.norm(np.diff(closed, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    n = max(len(poly), int(np.ceil(s[-1] / step)))
    t = np.linspace(0.0, s[-1], n, endpoint=False)
    return np.column_stack([np.interp(t, s, closed[:, 0]), np.interp(t, s, closed[:, 1])])


def _boulders(rough: trimesh.Trimesh, normals: np.ndarray, ground: trimesh.Trimesh | None,
              spec: TruthSpec, seed: int, pit: bool) -> trimesh.Trimesh:
    """Lumpy flattened spheres sitting on the pit floor (pits) or the ground (rocks),
    half-buried; radii log-normal about `boulder_radius_m`."""
    rng = np.random.default_rng([seed, 404])
    if pit:
        candidates = np.asarray(rough.vertices)[normals[:, 2] > 0.7]
    elif ground is not None:
        candidates = np.asarray(ground.vertices)
    else:
        candidates = np.asarray(rough.vertices)[normals[:, 2] > 0.7]
    if spec.boulders <= 0 or len(candidates) == 0:
        return trimesh.Trimesh()
    base = trimesh.creation.icosphere(subdivisions=2)
    rocks = []
    for k in range(spec.boulders):
        centre = candidates[rng.integers(len(candidates))]
        radius = spec.boulder_radius_m * float(np.exp(rng.normal(0.0, 0.45)))
        v = np.asarray(base.vertices) * radius * np.array([1.0, rng.uniform(0.7, 1.0), rng.uniform(0.5, 0.8)])
        v = v @ trimesh.transformations.rotation_matrix(rng.uniform(0, 2 * np.pi), [0, 0, 1])[:3, :3].T
        lump = 1.0 + 0.6 * fbm(v / radius, seed + 500 + k, 0.9, octaves=3)
        v = v * lump[:, None] + centre + np.array([0.0, 0.0, 0.25 * radius])
        rocks.append(trimesh.Trimesh(v, base.faces, process=False))
    return _joined(rocks)


def _joined(meshes: list[trimesh.Trimesh]) -> trimesh.Trimesh:
    """One mesh of `meshes`. trimesh types `concatenate` as returning any Geometry; given
    Trimesh parts it returns a Trimesh."""
    return cast(trimesh.Trimesh, trimesh.util.concatenate(meshes))


def ply_bytes(mesh: trimesh.Trimesh) -> bytes:
    """`mesh` as binary PLY. trimesh types `export` as dict | bytes | str (it depends on the
    format); PLY is bytes."""
    return cast(bytes, mesh.export(file_type="ply"))


# ---------------------------------------------------------------------------------------
# Cache and loading


def cache_dir() -> Path:
    from pvt_app.files.cache import cache_root

    return cache_root("truth")


def truth_key(model: CoarseModel, spec: TruthSpec, seed: int, site: LoadedSite | None = None) -> str:
    """The cache key: the coarse mesh, the spec, the seed and the construction's version and,
    for a site's truth, the site file, every file it references and the plugin versions."""
    mesh: trimesh.Trimesh = model.mesh  # type: ignore[assignment]
    h = hashlib.sha256()
    h.update(np.ascontiguousarray(mesh.vertices, dtype=np.float64).tobytes())
    h.update(np.ascontiguousarray(mesh.faces, dtype=np.int64).tobytes())
    if model.footprint is not None:
        h.update(np.ascontiguousarray(model.footprint, dtype=np.float64).tobytes())
    h.update(json.dumps({"spec": asdict(spec), "seed": seed, "version": TRUTH_VERSION}, sort_keys=True).encode())
    if site is not None:
        from pvt_app.files.cache import product_key

        h.update(product_key(site, spec, spec=asdict(spec), seed=seed, version=TRUTH_VERSION).encode())
    return h.hexdigest()[:20]


def truth_terrain(model: CoarseModel, spec: TruthSpec, seed: int, use_cache: bool = True,
                  site: LoadedSite | None = None) -> TruthTerrain:
    """Build (or load from the cache) the truth terrain for a coarse model (of `site`, whose
    files then key the cache too). An entry that does not read back is rebuilt."""
    size = _size(model.mesh)  # type: ignore[arg-type]
    albedo = albedo_for(spec, seed, size)
    key = truth_key(model, spec, seed, site)
    path = cache_dir() / f"{key}.ply"
    meta_path = path.with_suffix(".json")
    if use_cache:
        cached = _cached(path, meta_path, key)
        if cached is not None:
            return TruthTerrain(cached[0], albedo, spec, seed, "cache", cached[1])
    mesh, stats = build_truth(model, spec, seed)
    if use_cache:
        from pvt_app.files.atomic import write_bytes_atomic, write_json_atomic

        write_bytes_atomic(path, ply_bytes(mesh))
        write_json_atomic(meta_path, {**stats, "spec": asdict(spec), "seed": seed, "key": key})
    return TruthTerrain(mesh, albedo, spec, seed, "generated", stats)


def _cached(path: Path, meta_path: Path, key: str) -> tuple[trimesh.Trimesh, dict] | None:  # type: ignore[type-arg]
    """The cached mesh and its stats, or None when missing, of another key, or corrupt."""
    try:
        meta = json.loads(meta_path.read_text())
        if not isinstance(meta, dict) or meta.pop("key", None) != key:
            return None
        # force="mesh" makes trimesh return a Trimesh (it types load() as any Geometry)
        mesh = trimesh.load(path, process=False, force="mesh")
    except Exception:  # missing, half-written or unreadable: rebuild, never trust
        return None
    if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0:
        return None
    return mesh, meta


def user_truth(path: str | Path, seed: int) -> TruthTerrain:
    """A truth mesh from the user's file (site metres); albedo is the procedural texture."""
    from pvt_app.errors import InputError

    p = Path(path)
    if not p.exists():
        raise InputError(p, None, "file not found (expected a mesh: .ply, .obj, .stl, …)")
    try:
        mesh = trimesh.load(p, process=False, force="mesh")
    except Exception as exc:  # trimesh raises many kinds on bad files
        raise InputError(p, None, f"expected a triangle mesh trimesh can read ({exc})") from None
    if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0:
        raise InputError(p, None, "expected a triangle mesh with at least one face")
    return TruthTerrain(mesh, albedo_for(None, seed, _size(mesh)), None, seed, str(p.resolve()), {})


def _size(mesh: trimesh.Trimesh) -> float:
    extent = mesh.bounds[1] - mesh.bounds[0]
    return float(max(extent[0], extent[1], 1e-6))
