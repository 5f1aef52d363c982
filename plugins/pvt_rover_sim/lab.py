"""The Appendix A lab in silico: one patch of truth terrain under a grid of view and sun
angles, SIFT features counted on the face, matched between pictures, eq. 4.3 and the
§4.4.2 detectability surface fitted.

The patch is a horizontal square of the rover simulator's truth terrain (pvt_rover_sim:
seeded fBm displacement and solid albedo texture), rendered with its embree renderer
(Lambertian, cast shadows, sensor noise, fixed exposure — the lab used a fixed 15 s). The
face is its central square; as in App. A.4/A.5 the face mask is known from the geometry
(here: the rendered depth), features are counted inside it and divided by its pixel area.

Features: pycolmap's SIFT. Matches: nearest neighbours of L2-normalised descriptors with
Lowe's ratio test (0.8) and a mutual check — COLMAP's CPU matcher rule, done in numpy
because pycolmap's single-pair matcher costs ~1 s a pair here — then kept only when each
keypoint reprojects, through the true depth, within 2.5 px of the other (ground truth
replaces Bundler's RANSAC). A pair's percentage is matches over the features of the image
with fewer features (App. A.5).

Everything heavy is imported inside the functions: the core never imports the renderer.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from pvt_app.thresholds.coverage import MatchDecay, fit_match_decay
from pvt_app.thresholds.detectability import DetectabilityFit, fit_detectability

RATIO = 0.8
REPROJECTION_PX = 2.5
DETECTABILITY_MIN_PICTURES = 10


@dataclass(frozen=True)
class LabGrid:
    """View angles (deg, tilted toward `view_azimuth_deg`), illumination angles (deg) at
    each sun azimuth (deg from +x, counterclockwise), picture size (px, square), viewing
    distance (m), face half-width (m), field of view (deg)."""

    view_deg: tuple[float, ...] = (0.0, 3.0, 6.0, 10.0, 15.0, 20.0, 30.0, 40.0, 50.0)
    illum_deg: tuple[float, ...] = (0.0, 10.0, 20.0, 30.0, 40.0, 50.0, 60.0, 70.0, 80.0)
    sun_azimuth_deg: tuple[float, ...] = (90.0, 180.0)
    view_azimuth_deg: float = 0.0
    pixels: int = 256
    distance_m: float = 1.35
    face_half_m: float = 0.12
    fov_deg: float = 16.0
    mixed_pairs: int = 1500

    def suns(self) -> list[tuple[float, float]]:
        """(illumination, azimuth) pairs; an overhead sun only once."""
        out: list[tuple[float, float]] = []
        for illum in self.illum_deg:
            for az in self.sun_azimuth_deg[: 1 if illum == 0 else None]:
                out.append((illum, az))
        return out


GRIDS = {
    "default": LabGrid(),
    "quick": LabGrid(view_deg=(0.0, 5.0, 10.0, 20.0, 35.0), illum_deg=(10.0, 30.0, 50.0, 70.0),
                     sun_azimuth_deg=(90.0,), pixels=192),
    "tiny": LabGrid(view_deg=(0.0, 8.0, 30.0), illum_deg=(30.0, 60.0), sun_azimuth_deg=(90.0,), pixels=128),
}


@dataclass(frozen=True)
class Terrain:
    """The patch's texture knobs: RMS relief (m), relief wavelength (m), albedo contrast
    (1 = the rover simulator's solid texture, 0 = uniform grey), mesh cell (m), patch half-width (m)."""

    relief_m: float = 0.003
    wavelength_m: float = 0.02
    albedo_contrast: float = 0.35
    cell_m: float = 0.0025
    half_m: float = 0.36


@dataclass(frozen=True)
class Picture:
    """One rendered picture: its angles (deg), unit face→camera and face→sun vectors, the
    face's mask area (px) and the SIFT keypoints on the face: `xy` [N, 2] px, `desc` [N, 128]
    float32 (L2-normalised), `points` [N, 3] their true surface points (m)."""

    view_deg: float
    illum_deg: float
    sun_azimuth_deg: float
    view_dir: np.ndarray
    sun_dir: np.ndarray
    mask_px: int
    xy: np.ndarray
    desc: np.ndarray
    points: np.ndarray
    center: np.ndarray = field(repr=False)
    r_cam_to_world: np.ndarray = field(repr=False)

    @property
    def n_features(self) -> int:
        return len(self.xy)

    @property
    def features_per_px(self) -> float:
        return self.n_features / self.mask_px if self.mask_px else 0.0


@dataclass(frozen=True)
class PairResult:
    """A pair of pictures: relative view and illumination angles (deg), matches, percent."""

    a: int
    b: int
    relative_view_deg: float
    relative_illum_deg: float
    matches: int
    match_pct: float


@dataclass(frozen=True)
class LabResult:
    grid: LabGrid
    terrain: Terrain
    seed: int
    pictures: list[Picture]
    pairs: list[PairResult]
    decay: MatchDecay
    detectability: DetectabilityFit | None  # None with fewer than 10 pictures


@dataclass(frozen=True)
class _ContrastAlbedo:
    """The simulator's albedo with its variation about the mean scaled (picklable)."""

    base: object
    contrast: float
    mean: float = 0.42
    band_limited = True  # passes the renderer's pixel footprint on, as the simulator's field does

    def __call__(self, points: np.ndarray, footprint: np.ndarray | None = None) -> np.ndarray:
        limited = getattr(self.base, "band_limited", False)
        a = self.base(points, footprint) if limited else self.base(points)  # type: ignore[operator]
        return np.clip(self.mean + self.contrast * (a - self.mean), 0.02, 0.98)


def patch_truth(terrain: Terrain, seed: int):  # type: ignore[no-untyped-def]
    """The rover simulator's truth terrain for a flat square patch (normal +z, at z = 0)."""
    import trimesh

    from pvt_app.geometry.faces import CoarseModel, FaceSet
    from pvt_rover_sim.truth import TruthSpec, truth_terrain

    n = int(round(2 * terrain.half_m / terrain.cell_m))
    axis = np.linspace(-terrain.half_m, terrain.half_m, n + 1)
    gx, gy = np.meshgrid(axis, axis, indexing="ij")
    verts = np.column_stack([gx.ravel(), gy.ravel(), np.zeros(gx.size)])
    idx = np.arange(gx.size).reshape(n + 1, n + 1)
    a, b, c, d = idx[:-1, :-1], idx[1:, :-1], idx[1:, 1:], idx[:-1, 1:]
    tris = np.concatenate([np.stack([a, b, c], -1).reshape(-1, 3), np.stack([a, c, d], -1).reshape(-1, 3)])
    mesh = trimesh.Trimesh(verts, tris, process=False)
    h = terrain.half_m
    face = FaceSet(center=np.zeros((1, 3)), normal=np.array([[0.0, 0.0, 1.0]]),
                   corners=np.array([[[-h, -h, 0], [h, -h, 0], [h, h, 0], [-h, h, 0]]], float),
                   width=np.array([2 * h]), height=np.array([2 * h]), column=np.array([-1]), row=np.array([-1]),
                   planarity=np.array([np.nan]))
    # A horizontal surface gets half the simulator's roughness (it treats it as a floor).
    spec = TruthSpec(edge_m=terrain.cell_m * 1.5, roughness_m=2 * terrain.relief_m,
                     wavelength_m=terrain.wavelength_m, talus_width_m=0.0, boulders=0)
    truth = truth_terrain(CoarseModel(face, mesh, None, "lab-patch"), spec, seed, use_cache=False)
    return replace(truth, albedo=_ContrastAlbedo(truth.albedo, terrain.albedo_contrast))


def unit(angle_deg: float, azimuth_deg: float) -> np.ndarray:
    """Unit vector at `angle_deg` from +z toward azimuth `azimuth_deg` (from +x)."""
    t, a = math.radians(angle_deg), math.radians(azimuth_deg)
    return np.array([math.sin(t) * math.cos(a), math.sin(t) * math.sin(a), math.cos(t)])


def run_lab(grid: LabGrid = GRIDS["default"], terrain: Terrain = Terrain(), seed: int = 0, workers: int = 1,
            progress=None) -> LabResult:  # type: ignore[no-untyped-def]
    """Render every (view, sun) picture, count features, match all pairs, fit."""
    from pvt_app.rover.camera import PinholeCamera, look_at
    from pvt_rover_sim.render import Renderer

    truth = patch_truth(terrain, seed)
    camera = PinholeCamera.from_fov((grid.fov_deg, grid.fov_deg), (grid.pixels, grid.pixels))
    extractor = _sift()
    pictures: list[Picture] = []
    jobs = [(v, s) for v in grid.view_deg for s in grid.suns()]
    with Renderer(truth, workers=workers) as renderer:
        for k, (view, (illum, az)) in enumerate(jobs):
            view_dir, sun_dir = unit(view, grid.view_azimuth_deg), unit(illum, az)
            center = grid.distance_m * view_dir
            rot = look_at(center, np.zeros(3))
            shot = renderer.render(camera, center, rot, sun_dir, noise_seed=seed * 100003 + k)
            pictures.append(_picture(shot, camera, center, rot, grid, view, illum, az, view_dir, sun_dir, extractor))
            if progress:
                progress(f"picture {k + 1}/{len(jobs)}: view {view:g}°, sun {illum:g}° @ {az:g}°: "
                         f"{pictures[-1].n_features} features")
    pairs = [match_pair(pictures, i, j, camera) for i, j in lab_pairs(pictures, grid.mixed_pairs, seed)]
    decay = fit_match_decay(np.array([p.relative_view_deg for p in pairs]),
                            np.array([p.relative_illum_deg for p in pairs]), np.array([p.match_pct for p in pairs]))
    detect = None
    if len(pictures) >= DETECTABILITY_MIN_PICTURES:
        detect = fit_detectability(np.array([p.view_deg for p in pictures]), np.array([p.illum_deg for p in pictures]),
                                   np.array([p.features_per_px for p in pictures]))
    return LabResult(grid, terrain, seed, pictures, pairs, decay, detect)


def _sift():  # type: ignore[no-untyped-def]
    import pycolmap

    pycolmap.logging.minloglevel = max(int(pycolmap.logging.minloglevel), 1)  # no INFO lines per extractor
    opts = pycolmap.FeatureExtractionOptions()
    opts.sift.max_num_features = 8192
    opts.num_threads = 1
    return pycolmap.FeatureExtractor.create(opts, device=pycolmap.Device.cpu)


def _picture(shot, camera, center, rot, grid: LabGrid, view: float, illum: float, az: float,  # type: ignore[no-untyped-def]
             view_dir: np.ndarray, sun_dir: np.ndarray, extractor) -> Picture:
    import pycolmap

    rays = camera.pixel_directions() @ rot.T
    hits = center + rays * shot.depth.reshape(-1, 1).astype(float)
    on_face = (np.isfinite(shot.depth.ravel()) & (np.abs(hits[:, 0]) <= grid.face_half_m)
               & (np.abs(hits[:, 1]) <= grid.face_half_m))
    keypoints, descriptors = extractor.extract(pycolmap.Bitmap.from_array(np.ascontiguousarray(shot.image)))
    xy = np.array([[kp.x, kp.y] for kp in keypoints], float).reshape(-1, 2)
    desc = np.asarray(descriptors.data, np.float32).reshape(len(xy), -1)
    col = np.clip(xy[:, 0].astype(int), 0, camera.width - 1)
    row = np.clip(xy[:, 1].astype(int), 0, camera.height - 1)
    flat = row * camera.width + col
    keep = on_face[flat]
    desc = desc[keep]
    desc /= np.maximum(np.linalg.norm(desc, axis=1, keepdims=True), 1e-12)
    return Picture(view, illum, az, view_dir, sun_dir, int(on_face.sum()), xy[keep], desc, hits[flat[keep]],
                   center, rot)


def lab_pairs(pictures: list[Picture], mixed: int, seed: int) -> list[tuple[int, int]]:
    """Pairs (i < j) to match: all that share a view or a sun, plus `mixed` others at random."""
    shared: list[tuple[int, int]] = []
    other: list[tuple[int, int]] = []
    for i in range(len(pictures)):
        for j in range(i + 1, len(pictures)):
            a, b = pictures[i], pictures[j]
            same_sun = a.illum_deg == b.illum_deg and (a.illum_deg == 0 or a.sun_azimuth_deg == b.sun_azimuth_deg)
            (shared if a.view_deg == b.view_deg or same_sun else other).append((i, j))
    if len(other) > mixed:
        keep = np.random.default_rng([seed, 77]).choice(len(other), mixed, replace=False)
        other = [other[k] for k in sorted(keep)]
    return shared + other


def match_pair(pictures: list[Picture], i: int, j: int, camera) -> PairResult:  # type: ignore[no-untyped-def]
    """Ratio-test mutual matches between pictures i and j that the true geometry confirms."""
    a, b = pictures[i], pictures[j]
    rel_view = math.degrees(math.acos(float(np.clip(a.view_dir @ b.view_dir, -1, 1))))
    rel_illum = math.degrees(math.acos(float(np.clip(a.sun_dir @ b.sun_dir, -1, 1))))
    fewer = min(a.n_features, b.n_features)
    if fewer < 2:
        return PairResult(i, j, rel_view, rel_illum, 0, 0.0)
    ia, ib = _mutual_ratio_matches(a.desc, b.desc)
    good = (np.linalg.norm(_reprojection_px(a.points[ia], b, camera) - b.xy[ib], axis=1) <= REPROJECTION_PX) & \
           (np.linalg.norm(_reprojection_px(b.points[ib], a, camera) - a.xy[ia], axis=1) <= REPROJECTION_PX)
    n = int(np.count_nonzero(good))
    return PairResult(i, j, rel_view, rel_illum, n, 100.0 * n / fewer)


def _mutual_ratio_matches(da: np.ndarray, db: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Indices of descriptor pairs that are each other's nearest neighbour and pass the ratio test."""
    sim = da @ db.T  # cosine similarity; distance = sqrt(2 − 2·sim) falls as it grows
    rows = np.arange(len(da))
    best_ba = np.argmax(sim, axis=0)
    best_ab = np.argmax(sim, axis=1)
    first = sim[rows, best_ab]
    sim[rows, best_ab] = -np.inf
    second = sim.max(axis=1) if sim.shape[1] > 1 else np.full(len(da), -1.0)
    d1, d2 = (np.sqrt(np.maximum(2.0 - 2.0 * x, 0.0)) for x in (first, second))
    passes = d1 < RATIO * d2
    mutual = best_ba[best_ab] == rows
    keep = passes & mutual
    return rows[keep], best_ab[keep]


def _reprojection_px(points: np.ndarray, pic: Picture, camera) -> np.ndarray:  # type: ignore[no-untyped-def]
    """Pixel coordinates [N, 2] of world points [N, 3] in picture `pic`."""
    cam = (points - pic.center) @ pic.r_cam_to_world
    return camera.project(cam)
