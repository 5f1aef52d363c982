"""The pycolmap pipeline: a run directory in, a model directory out.

Output (`out_dir`): `points.ply` (the model in site metres: the dense cloud when the dense
step ran and found points, else the sparse one; with several SfM components, the union of
all of them, each aligned to the rover's poses on its own), `sparse.ply` (the sparse points,
likewise the union), `sparse/` (COLMAP binary model of the largest component, site frame;
component k ≥ 1 in `sparse/<k>/`), `database.db` (features and matches), `recon.json`
(route, `components` and per-component `models`, registered images in any component, per-
image position / orientation error against the rover record, alignment residual, the dense
pairs, seconds). Everything runs on the CPU with `num_threads` threads and a fixed seed.
"""

from __future__ import annotations

import shutil
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from pvt_app.errors import InputError
from pvt_app.files.atomic import write_json_atomic
from pvt_app.recon.align import Similarity, align_poses, align_poses_robust, pose_errors
from pvt_app.recon.plyio import write_points_ply
from pvt_app.recon.runfile import Capture, Run, load_run
from pvt_recon_colmap.dense import MAX_TURN_DEG

PATCHMATCH_NOTE = ("COLMAP's dense PatchMatch stereo needs a CUDA build, which the CPU pycolmap wheel is not; "
                   "the dense points here come from OpenCV semi-global matching of posed image pairs instead")
ROUTES = ("sfm", "sfm-priors", "known-poses")
FUSIONS = ("pairs", "multi-view")
SPARSE_NOTE = ("dense PatchMatch stereo needs a CUDA build of COLMAP; the CPU pycolmap wheel has none, and the "
               "dense step was off, so this model is the sparse (or known-pose triangulated) point cloud")


def reconstruct_run(run_dir: str | Path, out_dir: str | Path, route: str = "sfm",
                    images: list[str] | None = None, num_threads: int = 2, seed: int = 0,
                    max_image_size: int = -1, max_features: int = 4096, quiet: bool = True,
                    also_known_poses: bool = False, dense: bool = True, dense_stride: int = 1,
                    wide_baseline: bool = False, pose_sigma_m: float | None = None, dense_fusion: str = "pairs",
                    min_views: int = 1, dense_max_turn_deg: float = MAX_TURN_DEG) -> dict[str, Any]:
    """Reconstruct the captures of a run (all, or those whose image names are in `images`);
    `route` is `sfm` (incremental mapping, then alignment to the rover poses), `sfm-priors`
    (incremental mapping with the recorded positions as pose priors, σ `pose_sigma_m` or the
    run's, so every model is mapped in the site frame at the rover's metric scale) or
    `known-poses` (triangulation from the recorded poses; with `pose_sigma_m` > 0, then
    bundle adjustment of poses and points from there, the recorded positions held as priors
    of that σ; by default the recorded poses are used as they are). `max_features`: SIFT features
    per image; `max_image_size`: longest side images are scaled to (−1: as they are).
    `also_known_poses` (with `sfm`): also triangulate the same matches from the recorded
    poses into `out_dir/known-poses/`. `dense`: match posed image pairs densely on the CPU
    (`pvt_recon_colmap.dense`; every `dense_stride`-th pixel each way), the pairs' clouds
    merged by voxel (`dense_fusion` `pairs`) or each point kept only when `min_views` other
    images' depth maps agree (`multi-view`, `pvt_recon_colmap.multiview`); a pair is matched
    only when neither camera turns more than `dense_max_turn_deg` to rectify it (a baseline
    closer to the line of sight than 90° minus that is left out). `wide_baseline`:
    affine-shape SIFT with domain-size pooling and guided matching, COLMAP's advice for
    pictures far apart in angle. Returns the `recon.json` dict."""
    import pycolmap

    if quiet:
        # COLMAP's per-step lines would drown the CLI output, and its one ERROR line (the
        # mapper made no model) says what `registered_images` and `status` say anyway.
        pycolmap.logging.minloglevel = 3

    if route not in ROUTES:
        raise InputError(None, "--route", f"expected one of {', '.join(ROUTES)}, got {route!r}")
    if dense_stride < 1:
        raise InputError(None, "--dense-stride", f"expected a whole number of pixels >= 1, got {dense_stride}")
    if dense_fusion not in FUSIONS:
        raise InputError(None, "--dense-fusion", f"expected one of {', '.join(FUSIONS)}, got {dense_fusion!r}")
    if min_views < 1:
        raise InputError(None, "--min-views", f"expected a whole number of views >= 1, got {min_views}")
    if not 0 < dense_max_turn_deg < 90:
        raise InputError(None, "--dense-max-turn", f"expected degrees between 0 and 90, got {dense_max_turn_deg}")
    dense_options = DenseOptions(dense, dense_stride, dense_fusion, min_views, float(dense_max_turn_deg))
    if pose_sigma_m is not None and not pose_sigma_m >= 0:
        raise InputError(None, "--pose-sigma", f"expected metres >= 0, got {pose_sigma_m}")
    started = time.perf_counter()
    run = load_run(run_dir)
    captures = _select(run, images)
    sigma = recorded_sigma(run) if pose_sigma_m is None else float(pose_sigma_m)  # sfm-priors' σ
    # known-poses refines only when asked: on kings-bowl (61 pictures, σ 5 cm) it made the
    # poses worse than the record (docs/benchmarks.md), on a small wall better.
    refine_sigma = 0.0 if pose_sigma_m is None else float(pose_sigma_m)
    out = Path(out_dir)
    if out.exists():
        shutil.rmtree(out)
    (out / "sparse").mkdir(parents=True)
    pycolmap.set_random_seed(seed)
    database = out / "database.db"
    _extract_and_match(run, captures, database, num_threads, max_image_size, max_features, wide_baseline)
    if route == "sfm":
        models = _incremental(database, run, out, num_threads, seed)
    elif route == "sfm-priors":
        sigma = prior_sigma(captures, sigma)
        write_position_priors(database, {c.image: c for c in captures}, sigma)
        models = _incremental(database, run, out, num_threads, seed, priors=True)
    else:
        models = [_triangulate_known(database, run, captures, out, num_threads, seed, refine_sigma)]
    result = _finish(run, captures, models, out, route, dense_options, num_threads)
    if route == "known-poses":
        result["refinement"] = _refinement_record(refine_sigma)
    if route == "sfm-priors":
        result["priors"] = {"prior_sigma_m": sigma, "how": "the recorded camera positions as pycolmap pose "
                            "priors (use_prior_position): the mapper's bundle adjustments hold each model to them "
                            "and it aligns every model of 3 or more images to them; each model is then aligned "
                            "to the recorded poses (centres and orientations) as on the sfm route"}
    result.update({"seconds": time.perf_counter() - started, "max_features": max_features,
                   "wide_baseline": wide_baseline,
                   "num_threads": num_threads, "seed": seed})
    if also_known_poses and route == "sfm":
        known = out / "known-poses"
        (known / "sparse").mkdir(parents=True)
        begun = time.perf_counter()
        extra = _finish(run, captures, [_triangulate_known(database, run, captures, known, num_threads, seed,
                                                            refine_sigma)],
                        known, "known-poses", dense_options, num_threads)
        extra["refinement"] = _refinement_record(refine_sigma)
        extra["seconds"] = time.perf_counter() - begun
        write_json_atomic(known / "recon.json", extra)
        result["known_poses"] = {"points": extra["points"], "dir": "known-poses"}
    write_json_atomic(out / "recon.json", result)
    return result


def _select(run: Run, images: list[str] | None) -> list[Capture]:
    captures = list(run.captures)
    if images is not None:
        wanted = set(images)
        captures = [c for c in captures if c.image in wanted]
        missing = wanted - {c.image for c in captures}
        if missing:
            raise InputError(str(run.root / "capture.jsonl"), "image", f"no capture of {sorted(missing)}")
    if len(captures) < 2:
        raise InputError(str(run.root), None, f"{len(captures)} captured image(s); a model needs at least 2")
    return captures


def _extract_and_match(run: Run, captures: list[Capture], database: Path, num_threads: int,
                       max_image_size: int, max_features: int, wide_baseline: bool) -> None:
    import pycolmap

    width, height, fx, fy, cx, cy = run.intrinsics()
    reader = pycolmap.ImageReaderOptions()
    reader.camera_model = "PINHOLE"
    reader.camera_params = f"{fx},{fy},{cx},{cy}"
    extraction = pycolmap.FeatureExtractionOptions()
    extraction.num_threads = num_threads
    extraction.max_image_size = max_image_size
    extraction.sift.max_num_features = max_features
    if wide_baseline:  # COLMAP's advice for pictures far apart in angle (CPU only)
        extraction.sift.estimate_affine_shape = True
        extraction.sift.domain_size_pooling = True
    pycolmap.extract_features(database, run.root, image_names=[c.image for c in captures],
                              camera_mode=pycolmap.CameraMode.SINGLE, reader_options=reader,
                              extraction_options=extraction, device=pycolmap.Device.cpu)
    matching = pycolmap.FeatureMatchingOptions()
    matching.num_threads = num_threads
    matching.guided_matching = wide_baseline
    verification = pycolmap.TwoViewGeometryOptions()
    verification.ransac.random_seed = 1
    pycolmap.match_exhaustive(database, matching_options=matching, verification_options=verification,
                              device=pycolmap.Device.cpu)


def _pipeline_options(num_threads: int, seed: int) -> Any:
    import pycolmap

    opts = pycolmap.IncrementalPipelineOptions()
    opts.num_threads = num_threads
    opts.random_seed = seed
    opts.min_model_size = 2  # a planned stereo pair is a model
    # Every model the mapper can make, not only the first: pictures of walls that no picture
    # links give separate models, and each is aligned to the rover's poses on its own.
    opts.multiple_models = True
    opts.max_num_models = 1000
    opts.ba_refine_focal_length = False  # the rover's camera is calibrated
    opts.ba_refine_extra_params = False
    opts.ba_refine_principal_point = False
    # COLMAP's default of 100 inliers for the initial pair suits large photo collections;
    # a rover's stereo pair of one face may have far fewer correct matches and still be a model.
    opts.mapper.init_min_num_inliers = 30
    opts.mapper.num_threads = num_threads
    opts.mapper.random_seed = seed
    opts.triangulation.random_seed = seed
    # COLMAP skips points seen by only two images; in a two-image model every point is one.
    opts.triangulation.ignore_two_view_tracks = False
    return opts


def _incremental(database: Path, run: Run, out: Path, num_threads: int, seed: int,
                 priors: bool = False) -> list[Any]:
    """The mapper's models with at least two registered images, largest first; `priors`:
    with the database's pose priors (`write_position_priors`)."""
    import pycolmap

    work = out / "mapper"
    work.mkdir()
    options = _pipeline_options(num_threads, seed)
    options.use_prior_position = priors
    models = pycolmap.incremental_mapping(database, run.root, work, options=options)
    shutil.rmtree(work, ignore_errors=True)
    ranked = sorted(models.items(), key=lambda kv: (-kv[1].num_reg_images(), -kv[1].num_points3D(), kv[0]))
    return [model for _, model in ranked if model.num_reg_images() >= 2]


def recorded_sigma(run: Run) -> float:
    """σ (m) of the run's recorded positions: its `pose_noise.position_m` (0 when the run
    records none: the poses are taken as exact)."""
    noise = run.meta.get("pose_noise") or {}
    try:
        return max(float(noise.get("position_m", 0.0)), 0.0)
    except (TypeError, ValueError):
        raise InputError(str(run.root / "run.json"), "pose_noise.position_m", "expected metres") from None


def recorded_heading_deg(run: Run) -> float:
    """σ (°) of the run's recorded headings: its `pose_noise.heading_deg`, else 0."""
    noise = run.meta.get("pose_noise") or {}
    try:
        return max(float(noise.get("heading_deg", 0.0)), 0.0)
    except (TypeError, ValueError):
        raise InputError(str(run.root / "run.json"), "pose_noise.heading_deg", "expected degrees") from None


def _refinement_record(sigma: float) -> dict[str, Any]:
    if sigma > 0:
        return {"refined": True, "prior_sigma_m": sigma,
                "how": "bundle adjustment of poses and points from the recorded poses, the recorded positions "
                       "held as priors of this σ (intrinsics fixed), after triangulation and again after "
                       "re-triangulating from the refined poses"}
    return {"refined": False, "prior_sigma_m": 0.0, "how": "the recorded poses are used as they are (σ 0)"}


def _triangulate_known(database: Path, run: Run, captures: list[Capture], out: Path,
                       num_threads: int, seed: int, sigma: float = 0.0) -> Any:
    """A reconstruction with the recorded poses (site frame), then COLMAP point triangulation;
    with `sigma` > 0 the poses are refined by bundle adjustment (`_refine`)."""
    import pycolmap

    db = pycolmap.Database.open(str(database))
    try:
        db_images = {im.name: im for im in db.read_all_images()}
        camera = db.read_all_cameras()[0]
    finally:
        db.close()
    rec = pycolmap.Reconstruction()
    rec.add_camera_with_trivial_rig(camera)
    by_name = {c.image: c for c in captures}
    for name, db_image in sorted(db_images.items(), key=lambda kv: kv[1].image_id):
        capture = by_name[name]
        image = pycolmap.Image(name=name, camera_id=camera.camera_id, image_id=db_image.image_id)
        world_from_cam = capture.rotation
        rec.add_image_with_trivial_frame(image, pycolmap.Rigid3d(
            pycolmap.Rotation3d(world_from_cam.T), -world_from_cam.T @ capture.center))
    work = out / "triangulation"
    work.mkdir()
    options = _pipeline_options(num_threads, seed)
    model = pycolmap.triangulate_points(rec, database, run.root, work, clear_points=True, options=options)
    if sigma > 0:
        heading = recorded_heading_deg(run)
        _refine(model, by_name, sigma, num_threads, heading)
        # Tracks the noisy poses split or lost join again under the refined ones.
        model = pycolmap.triangulate_points(model, database, run.root, work, clear_points=True, options=options)
        _refine(model, by_name, sigma, num_threads, heading)
    shutil.rmtree(work, ignore_errors=True)
    return model


def prior_sigma(captures: list[Capture], sigma: float) -> float:
    """σ (m) of the position priors: `sigma`, or for a record taken as exact (σ 0) 1 % of the
    recorded centres' spread — tight, but in the run's own scale (a pose prior needs σ > 0)."""
    if sigma > 0:
        return sigma
    centers = np.array([c.center for c in captures])
    spread = float(np.sqrt(np.mean(np.sum((centers - centers.mean(axis=0)) ** 2, axis=1))))
    return 0.01 * spread if spread > 0 else 1e-3


def write_position_priors(database: Path, by_name: dict[str, Capture], sigma: float) -> None:
    """Store each image's recorded centre in the database as a pose prior, covariance σ²·I."""
    import pycolmap

    db = pycolmap.Database.open(str(database))
    try:
        for image in db.read_all_images():
            db.write_pose_prior(_prior(image, by_name[image.name].center, sigma))
    finally:
        db.close()


def _prior(image: Any, center: np.ndarray, sigma: float) -> Any:
    import pycolmap

    corr = pycolmap.data_t(pycolmap.sensor_t(pycolmap.SensorType.CAMERA, image.camera_id), image.image_id)
    return pycolmap.PosePrior(corr_data_id=corr, position=np.asarray(center, float),
                              position_covariance=np.eye(3) * sigma**2,
                              coordinate_system=pycolmap.PosePriorCoordinateSystem.CARTESIAN)


def position_priors(model: Any, by_name: dict[str, Capture], sigma: float) -> list[Any]:
    """One pycolmap position prior per image of `model`: its recorded centre, covariance σ²·I."""
    return [_prior(image, by_name[image.name].center, sigma) for image in model.images.values()]


def record_axes_weight(centers: np.ndarray, sigma_m: float, heading_deg: float) -> float:
    """How much more the recorded camera axes are trusted than the directions of the recorded
    centres from their mean, for `align_poses`: the ratio of their angular variances,
    (σ_position / spread)² / σ_heading² (clipped to 10⁻³…10³; a heading known exactly, 10³)."""
    spread = float(np.sqrt(np.mean(np.sum((centers - centers.mean(axis=0)) ** 2, axis=1))))
    if spread <= 0:
        return 1.0
    if heading_deg <= 0:
        return 1e3
    return float(np.clip((sigma_m / spread) ** 2 / np.radians(heading_deg) ** 2, 1e-3, 1e3))


def _refine(model: Any, by_name: dict[str, Capture], sigma: float, num_threads: int,
            heading_deg: float = 0.0) -> None:
    """Bundle-adjust poses and points of `model` in place, each camera's recorded position a
    prior of σ `sigma` (which also holds the model in the site frame); intrinsics fixed."""
    import pycolmap

    options = pycolmap.BundleAdjustmentOptions()
    options.refine_focal_length = False
    options.refine_principal_point = False
    options.refine_extra_params = False
    options.ceres.solver_options.num_threads = num_threads
    config = pycolmap.BundleAdjustmentConfig()
    for image_id in model.images:
        if model.images[image_id].has_pose:
            config.add_image(image_id)
    for camera_id in model.cameras:
        config.set_constant_cam_intrinsics(camera_id)
    prior_options = pycolmap.PosePriorBundleAdjustmentOptions()
    adjuster = pycolmap.create_pose_prior_bundle_adjuster(options, prior_options, config,
                                                          position_priors(model, by_name, sigma), model)
    adjuster.solve()
    # Position priors alone leave the roll about a nearly straight drive free (the adjuster
    # aligns to them first): the recorded orientations pin it, as in `align_poses`, each
    # weighted by how well the rover knows it.
    poses = camera_poses(model)
    names = sorted(poses)
    record_c = np.array([by_name[n].center for n in names])
    sim = align_poses(np.array([poses[n][0] for n in names]), np.array([poses[n][1] for n in names]),
                      record_c, np.array([by_name[n].rotation for n in names]),
                      axes_weight=record_axes_weight(record_c, sigma, heading_deg))
    model.transform(pycolmap.Sim3d(sim.scale, pycolmap.Rotation3d(sim.rotation), sim.translation))


def camera_poses(model: Any) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Image name → (centre [3], camera-to-world rotation [3, 3]) in the model's frame."""
    poses = {}
    for image in model.images.values():
        if not image.has_pose:
            continue
        cam_from_world = image.cam_from_world()
        r = np.asarray(cam_from_world.rotation.matrix())
        poses[image.name] = (-r.T @ np.asarray(cam_from_world.translation), r.T)
    return poses


@dataclass(frozen=True)
class DenseOptions:
    """The dense step: on or off, every `stride`-th pixel, `fusion` `pairs` or `multi-view`
    with `min_views` other views agreeing, pairs rectified with turns up to `max_turn_deg`."""

    on: bool
    stride: int = 1
    fusion: str = "pairs"
    min_views: int = 1
    max_turn_deg: float = MAX_TURN_DEG


@dataclass
class Component:
    """One SfM model (a component of the image set) and its alignment to the rover poses:
    the registered image names (sorted), their model-frame centres / rotations, the recorded
    ones, the similarity, its inlier mask, and why its points are left out of the union
    (None: they are in)."""

    model: Any
    names: list[str]
    src_c: np.ndarray
    src_r: np.ndarray
    tgt_c: np.ndarray
    tgt_r: np.ndarray
    sim: Similarity
    inliers: np.ndarray
    left_out: str | None
    true_c: np.ndarray
    true_r: np.ndarray


def _component(model: Any, by_name: dict[str, Capture], route: str, noise: tuple[float, float]) -> Component:
    """Align one model to the recorded poses of its own images (known poses: already there).
    Two images align too (scale from their recorded baseline, rotation from their centres
    and orientations); images all recorded at one place give no scale, so that component's
    points stay out of the union."""
    poses = camera_poses(model)
    names = sorted(poses)
    src_c = np.array([poses[n][0] for n in names]).reshape(-1, 3)
    src_r = np.array([poses[n][1] for n in names]).reshape(-1, 3, 3)
    tgt_c = np.array([by_name[n].center for n in names]).reshape(-1, 3)
    tgt_r = np.array([by_name[n].rotation for n in names]).reshape(-1, 3, 3)
    left_out = None
    if route == "known-poses":
        sim, inliers = Similarity(1.0, np.eye(3), np.zeros(3)), np.ones(len(names), bool)
    else:
        # A record with localisation error: its orientations weighed by how well it knows them.
        weight = record_axes_weight(tgt_c, *noise) if max(noise) > 0 else 1.0
        sim, inliers = align_poses_robust(src_c, src_r, tgt_c, tgt_r, axes_weight=weight)
        if float(np.ptp(tgt_c, axis=0).max()) < 1e-6:
            left_out = "its images were all recorded at one place: no baseline gives the model a scale"
    true_c = np.array([by_name[n].truth[0] for n in names]).reshape(-1, 3)
    true_r = np.array([by_name[n].truth[1] for n in names]).reshape(-1, 3, 3)
    return Component(model, names, src_c, src_r, tgt_c, tgt_r, sim, inliers, left_out, true_c, true_r)


def _finish(run: Run, captures: list[Capture], models: list[Any], out: Path, route: str, dense: DenseOptions,
            num_threads: int) -> dict[str, Any]:
    import pycolmap

    base: dict[str, Any] = {
        "format": "pvt-model/1", "run": str(run.root.resolve()), "site": run.site or None, "route": route,
        "reconstructor": "colmap", "pycolmap": pycolmap.__version__, "input_images": len(captures),
        "dense": PATCHMATCH_NOTE if dense.on else SPARSE_NOTE,
        "dense_fusion": {"fusion": dense.fusion, "min_views": dense.min_views, "max_turn_deg": dense.max_turn_deg}
        if dense.on else None,
    }
    by_name = {c.image: c for c in captures}
    noise = (recorded_sigma(run), recorded_heading_deg(run))
    parts = [part for part in (_component(m, by_name, route, noise) for m in models) if len(part.names) >= 2]
    if not parts:
        write_points_ply(out / "points.ply", np.zeros((0, 3)))
        write_points_ply(out / "sparse.ply", np.zeros((0, 3)))
        registered = max((len(camera_poses(m)) for m in models), default=0)
        return {**base, "status": "no model", "problem": "fewer than two images registered",
                "registered_images": registered, "components": 0, "models": [], "points": 0, "sparse_points": 0,
                "images": [], "alignment": None, "dense_pairs": [], "dense_seconds": 0.0}
    sparse: list[np.ndarray] = []
    colors: list[np.ndarray] = []
    dense_clouds: list[np.ndarray] = []
    pairs: list[dict[str, Any]] = []
    records: list[dict[str, Any]] = []
    dense_s = 0.0
    fusion_counts = {"candidates": 0, "kept": 0}
    for k, part in enumerate(parts):
        sim = part.sim
        part.model.transform(pycolmap.Sim3d(sim.scale, pycolmap.Rotation3d(sim.rotation), sim.translation))
        target = out / "sparse" / (str(k) if k else "")
        target.mkdir(parents=True, exist_ok=True)
        part.model.write(target)
        xyz = np.array([pt.xyz for pt in part.model.points3D.values()]).reshape(-1, 3)
        records.append(_component_record(k, part, len(xyz)))
        if part.left_out:
            continue
        sparse.append(xyz)
        colors.append(np.array([pt.color for pt in part.model.points3D.values()]).reshape(-1, 3))
        if dense.on:
            begun = time.perf_counter()
            cloud, done, counts = _dense(run, part.model, num_threads, dense)
            for key in fusion_counts:
                fusion_counts[key] += counts[key]
            dense_s += time.perf_counter() - begun
            dense_clouds.append(cloud)
            pairs.extend({**pair, "component": k} for pair in done)
    sparse_xyz = np.concatenate(sparse or [np.zeros((0, 3))])
    sparse_rgb = np.concatenate(colors or [np.zeros((0, 3))])
    write_points_ply(out / "sparse.ply", sparse_xyz, sparse_rgb)
    points = np.concatenate(dense_clouds or [np.zeros((0, 3))])
    if len(points):
        write_points_ply(out / "points.ply", points)
    else:
        write_points_ply(out / "points.ply", sparse_xyz, sparse_rgb)
        points = sparse_xyz
    images = [image for k, part in enumerate(parts) for image in _image_records(k, part)]
    status, problem = model_status(len(sparse_xyz), np.concatenate([part.tgt_c for part in parts]))
    return {
        **base, "status": status, "problem": problem, "registered_images": registered_count(images),
        "components": len(parts), "models": records, "points": int(len(points)),
        "sparse_points": int(len(sparse_xyz)), "dense_pairs": pairs, "dense_seconds": dense_s,
        "dense_candidates": fusion_counts["candidates"], "dense_kept": fusion_counts["kept"],
        "images": sorted(images, key=lambda im: im["image"]), "alignment": records[0]["alignment"],
        "pose_error_vs_truth": truth_errors(parts),
    }


def registered_count(images: list[dict[str, Any]]) -> int:
    """Distinct images registered in any component: COLMAP's mapper may register one image
    in two of its models, and `images` has a record per (image, component)."""
    return len({im["image"] for im in images})


def _image_records(k: int, part: Component) -> list[dict[str, Any]]:
    """Per image: errors against the recorded pose and against the true one (the same when
    the run logs no true pose)."""
    pos, ang = pose_errors(part.sim, part.src_c, part.src_r, part.tgt_c, part.tgt_r)
    true_pos, true_ang = pose_errors(part.sim, part.src_c, part.src_r, part.true_c, part.true_r)
    return [{"image": n, "component": k, "position_error_m": float(p), "orientation_error_deg": float(a),
             "true_position_error_m": float(tp), "true_orientation_error_deg": float(ta), "inlier": bool(i)}
            for n, p, a, tp, ta, i in zip(part.names, pos, ang, true_pos, true_ang, part.inliers)]


def truth_errors(parts: list[Component]) -> dict[str, float]:
    """RMS position (m) and orientation (°) errors against the true poses, of the rover's
    record and of the model (aligned), over the images of the components in the union (a
    component left out has no scale, so no meaningful position)."""
    parts = [p for p in parts if p.left_out is None] or parts
    identity = Similarity(1.0, np.eye(3), np.zeros(3))
    rec = [pose_errors(identity, p.tgt_c, p.tgt_r, p.true_c, p.true_r) for p in parts]
    mod = [pose_errors(p.sim, p.src_c, p.src_r, p.true_c, p.true_r) for p in parts]

    def rms(errors: list[tuple[np.ndarray, np.ndarray]], i: int) -> float:
        return float(np.sqrt(np.mean(np.concatenate([e[i] for e in errors]) ** 2)))

    return {"recorded_rms_m": rms(rec, 0), "recorded_rms_deg": rms(rec, 1),
            "model_rms_m": rms(mod, 0), "model_rms_deg": rms(mod, 1)}


def _component_record(k: int, part: Component, sparse_points: int) -> dict[str, Any]:
    """recon.json's `models[k]`: the component's images, points and alignment."""
    sim = part.sim
    pos, ang = pose_errors(sim, part.src_c, part.src_r, part.tgt_c, part.tgt_r)
    inliers = part.inliers
    return {
        "component": k, "images": part.names, "registered_images": len(part.names), "sparse_points": sparse_points,
        "in_union": part.left_out is None, "left_out": part.left_out,
        "alignment": {"scale": sim.scale, "rotation": sim.rotation.tolist(), "translation": sim.translation.tolist(),
                      "cameras": len(part.names), "inliers": int(inliers.sum()),
                      "residual_m": float(np.sqrt(np.mean(pos[inliers] ** 2))),
                      "residual_deg": float(np.sqrt(np.mean(ang[inliers] ** 2)))},
    }


def model_status(points: int, centers: np.ndarray) -> tuple[str, str | None]:
    """`ok`, or `no points` and why, for a model of `points` sparse points whose registered
    images were recorded at `centers` [N, 3]."""
    if points > 0:
        return "ok", None
    if float(np.ptp(centers, axis=0).max()) < 1e-6:
        return "no points", "the registered images were all taken from one place: no baseline, nothing to triangulate"
    return "no points", "no point could be triangulated from the registered images"


def _dense(run: Run, model: Any, num_threads: int,
           dense: DenseOptions) -> tuple[np.ndarray, list[dict[str, Any]], dict[str, int]]:
    """Dense points of a posed model (site frame), the record of each pair matched, and (multi-
    view fusion) how many candidate points there were and how many other views confirmed."""
    from pvt_recon_colmap.dense import PosedImage, choose_pairs, fuse, pair_clouds
    from pvt_recon_colmap.multiview import fuse_views

    width, height, fx, fy, cx, cy = run.intrinsics()
    K = np.array([[fx, 0.0, cx], [0.0, fy, cy], [0.0, 0.0, 1.0]])
    poses = camera_poses(model)
    name_of = {image.image_id: image.name for image in model.images.values() if image.name in poses}
    shared: dict[tuple[str, str], list[np.ndarray]] = {}
    for point in model.points3D.values():
        seen = sorted({name_of[e.image_id] for e in point.track.elements if e.image_id in name_of})
        for i, a in enumerate(seen):
            for b in seen[i + 1:]:
                shared.setdefault((a, b), []).append(np.asarray(point.xyz))
    sparse_of = {pair: np.array(xyz) for pair, xyz in shared.items()}
    pairs = choose_pairs(poses, sparse_of)
    images = {name: PosedImage(run.root / name, c, r) for name, (c, r) in poses.items()}
    clouds, records = pair_clouds(images, K, pairs, sparse_of, num_threads, dense.stride, dense.max_turn_deg)
    if not clouds:
        return np.zeros((0, 3)), records, {"candidates": 0, "kept": 0}
    if dense.fusion == "multi-view":
        points, counts = fuse_views(clouds, poses, K, (height, width), dense.min_views)
        return points, records, counts
    footprints = [float(np.median(np.linalg.norm(cloud - poses[a][0], axis=1))) / fx for (a, _), cloud in clouds.items()]
    candidates = int(sum(len(c) for c in clouds.values()))
    return fuse(list(clouds.values()), float(np.median(footprints))), records, {"candidates": candidates,
                                                                                 "kept": candidates}
