"""The experiment of thesis §7.2: for each face, its two planned views versus two views
drawn at random from the nodes that see it, each pair reconstructed on its own.

1. Plan the site (`--planner`), execute the plan once with the rover driver (`--driver`,
   default the simulated rover; it must render views off the plan and give its truth mesh).
2. Target faces: faces the plan images twice as a valid stereo pair (a view scored
   "stereo pair"); the planned pair is that view and the face's first view.
3. For each target face and each of `trials` trials, draw two distinct nodes (division,
   position) uniformly from those where the face is visible from the position (the world's
   visibility: facing, in the field of view, in range, clear line of sight) and lit in the
   division (sun on the face at any illumination angle) — without regard to the view,
   illumination and stereo limits. Render them with the rover's renderer at the division's
   centre time.
4. Reconstruct every pair on its own (incremental SfM, aligned to the recorded poses, then
   the CPU dense step of `pvt reconstruct`) and the whole planned trajectory together, and
   score the target face against the truth.

A face is *reconstructed* when at least half of its truth surface samples lie within 2τ of
a model point, τ being the site's `camera.target_resolution_m` or, when unset, the 3D
resolution the camera gives at the planned range by eq. 4.1: τ = p_ratio × range ×
2 tan(fov_x / 2) / pixels_x, with the median range of the planned views and the width of
the pictures taken. Each pair's matches are also triangulated from the recorded poses
(reported under `known_poses`), which separates what the poses cost from what the matches
give. The face's truth surface is sampled every τ; `observable` is the share of those
samples that both pictures of a pair frame, see unoccluded and see directly lit — a guide
to what the pair offered (coverage can pass it a little: shadow under ambient light can
still be matched, and a sample counts when a point is within 2τ of it). The per-face F-score is at 2τ over
the face's truth samples and the model points on the face. An *SfM
failure* is a pair for which COLMAP's mapper registers fewer than two images or
triangulates no point (two pictures from one place register but give no model).
"""

from __future__ import annotations

import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from pvt_app.errors import InputError, PlanError
from pvt_app.plugins import RECONSTRUCTORS, ROVER_DRIVERS
from pvt_app.recon.faces import assign_to_faces, default_band_m, near_face
from pvt_app.recon.metrics import distances_to_points, f_score
from pvt_app.recon.plyio import read_points_ply
from pvt_app.recon.refine import refine_onto_truth
from pvt_app.rover.contract import (
    RENDER_VIEW,
    TRUTH_MESH,
    RoverDriverPlugin,
    ViewRenderer,
    require_capabilities,
)
from pvt_app.tasks.runner import ResultStore, RunnerOptions, Task, run_tasks, task_key

if TYPE_CHECKING:
    from pvt_app.world.project import Project

Progress = Callable[[str], None] | None
#: ICP reach for the refined score, in τ: takes out misplacements of a few τ, no more.
REFINE_REACH_TAU = 5.0
#: A face is reconstructed when at least this share of its truth samples is within 2τ.
RECONSTRUCTED_SHARE = 0.5


def is_reconstructed(coverage: float) -> bool:
    """The pair experiment's rule: coverage at 2τ of at least `RECONSTRUCTED_SHARE`."""
    return coverage >= RECONSTRUCTED_SHARE


def planned_pairs(score: Any) -> dict[int, tuple[int, int]]:
    """Face → (stop of its first view, stop of the view that completed a stereo pair)."""
    first: dict[int, int] = {}
    pairs: dict[int, tuple[int, int]] = {}
    for k, stop in enumerate(score.stops):
        for view in stop.views:
            if view.earned > 0 and view.face not in first:
                first[view.face] = k
            elif view.reason == "stereo pair" and view.face in first and view.face not in pairs:
                pairs[view.face] = (first[view.face], k)
    return pairs


def seeing_nodes(world: Any, face: int) -> list[tuple[int, int]]:
    """(division, position) pairs where `face` is visible from the position and lit."""
    positions = np.flatnonzero(world.visible[:, face])
    divisions = np.flatnonzero(world.lit[:, face])
    return [(int(t), int(pos)) for t in divisions for pos in positions]


def draw_pairs(world: Any, face: int, trials: int, rng: np.random.Generator) -> list[tuple[tuple[int, int], ...]]:
    """`trials` pairs of distinct nodes drawn uniformly from `seeing_nodes(world, face)`."""
    nodes = seeing_nodes(world, face)
    return [tuple(nodes[i] for i in rng.choice(len(nodes), 2, replace=False)) for _ in range(trials)]


def default_tau(world: Any, ranges_m: list[float], width_px: int) -> float:
    """τ (m): the site's target resolution, or eq. 4.1's resolution at the median range for
    images `width_px` wide (the pictures actually taken)."""
    cam = world.site.camera
    if cam.target_resolution_m:
        return float(cam.target_resolution_m)
    gsd = float(np.median(ranges_m)) * 2 * np.tan(np.radians(cam.fov_deg[0]) / 2) / width_px
    return float(cam.p_ratio * gsd)


class FaceScorer:
    """Scores model points on one face of the truth: coverage and F at 2τ."""

    def __init__(self, truth_path: Path, faces: Any, tau_m: float) -> None:
        from pvt_app.recon.evaluate import Truth

        self.faces, self.tau = faces, tau_m
        self.band = default_band_m(faces)
        # The target surface sampled every τ, so that coverage at 2τ is measured finely
        # enough on a 5 cm rock face as on a 50 m wall.
        self.truth = Truth.load(truth_path, spacing_m=tau_m)
        target, self.truth_face = self.truth.target(faces, self.band)
        self.samples = target.points
        _, nearest = self.truth.centroid_tree().query(self.samples, workers=1)
        mesh: Any = self.truth.mesh
        self.normals = np.asarray(mesh.face_normals)[nearest]  # of the triangle under each sample

    def score(self, points: np.ndarray, face: int) -> dict[str, Any]:
        """Coverage, precision and F at 2τ of `points` on `face` as the poses placed them,
        and the same under `refined` after a rigid ICP of the face's neighbourhood onto the
        truth (`pvt_app.recon.refine`, reach 5τ)."""
        points = np.asarray(points, float).reshape(-1, 3)
        placed = self._score(points, face)
        local = points[near_face(points, self.faces, face, self.band)]
        fit = refine_onto_truth(local, self.truth.mesh, REFINE_REACH_TAU * self.tau, self.truth.centroid_tree())
        refined = self._score(fit.apply(points), face) if len(local) else dict(placed)
        refined.update({"moved_m": fit.moved_m, "turned_deg": fit.turned_deg})
        return {**placed, "refined": refined}

    def observable(self, face: int, views: list[Any], intrinsics: tuple[int, int, float, float, float, float]) -> float:
        """Share of `face`'s truth samples that every one of `views` (captures with centre,
        rotation and sun) has in its frame, in clear line of sight, and directly lit: what
        those pictures offer of the face."""
        samples = self.samples[self.truth_face == face]
        if len(samples) == 0:
            return 0.0
        normals = self.normals[self.truth_face == face]
        seen = np.ones(len(samples), bool)
        for view in views:
            seen &= _seen_and_lit(self._rays, samples, normals, view, intrinsics, self.tau)
        return float(seen.mean())

    @cached_property
    def _rays(self) -> Any:
        """An embree ray intersector over the truth mesh, made on first use."""
        from trimesh.ray.ray_pyembree import RayMeshIntersector

        return RayMeshIntersector(self.truth.mesh)

    def _score(self, points: np.ndarray, face: int) -> dict[str, Any]:
        d = 2 * self.tau
        on_face = points[assign_to_faces(points, self.faces, self.band) == face]
        samples = self.samples[self.truth_face == face]
        to_model = distances_to_points(samples, on_face)
        to_truth = self.truth.distances(on_face)
        coverage = float(np.mean(to_model <= d)) if len(samples) else 0.0
        precision = float(np.mean(to_truth <= d)) if len(on_face) else 0.0
        return {"points_on_face": int(len(on_face)), "coverage": coverage, "precision": precision,
                "f_score": f_score(precision, coverage), "reconstructed": is_reconstructed(coverage)}


def _seen_and_lit(rays: Any, samples: np.ndarray, normals: np.ndarray, view: Any,
                  intrinsics: tuple[int, int, float, float, float, float], tau: float) -> np.ndarray:
    """Mask [N]: truth samples [N, 3] (surface normals [N, 3], either winding) inside the
    picture of `view`, with nothing nearer on the line of sight (3τ of slack for the
    samples' relief), and lit: the sun on the camera's side of the surface and no shadow."""
    width, height, fx, fy, cx, cy = intrinsics
    cam = (samples - view.center) @ view.rotation
    ahead = cam[:, 2] > 0
    z = np.where(ahead, cam[:, 2], 1.0)
    u, v = fx * cam[:, 0] / z + cx, fy * cam[:, 1] / z + cy
    inside = ahead & (u >= 0) & (u < width) & (v >= 0) & (v < height)
    ray = samples - view.center
    distance = np.linalg.norm(ray, axis=1)
    hits, index, _ = rays.intersects_location(np.repeat(view.center[None], len(samples), axis=0),
                                              ray / distance[:, None], multiple_hits=False)
    first = np.full(len(samples), np.inf)
    first[index] = np.linalg.norm(hits - view.center, axis=1)
    clear = first >= distance - 3 * tau
    if view.sun is None:
        return inside & clear
    sun = np.asarray(view.sun, float)
    toward_camera = normals * np.sign(np.sum(normals * (view.center - samples), axis=1))[:, None]
    facing = toward_camera @ sun > 0
    shadowed = rays.intersects_any(samples + 2 * tau * sun, np.repeat(sun[None], len(samples), axis=0))
    return inside & clear & facing & ~shadowed


@dataclass(frozen=True)
class Backends:
    """The project (site, world, instance, host) and the driver and reconstructor names."""

    project: Project
    driver: str = "sim"
    reconstructor: str = "colmap"

    def driver_plugin(self, needs: tuple[str, ...], purpose: str) -> RoverDriverPlugin:
        """The driver, refused in one line unless it has the capabilities `needs`."""
        plugin = self.project.host.one(ROVER_DRIVERS, self.driver, None, "--driver")
        require_capabilities(plugin, needs, purpose)
        return plugin


def reconstruct_images(reconstructor: str, run_dir: Path, images: list[str], out: Path,
                      max_features: int) -> dict[str, Any]:
    """One model from `images` of a run: SfM, and the known-pose triangulation beside it.
    It runs in a task, so the reconstructor is found by name in this process's default host
    (the plugins installed where the worker runs). One thread: each reconstruction is one
    task on the runner, and the runner's workers are one core each (a reconstructor ignores
    the options it does not use)."""
    from pvt_app.recon.reconstruct import run_reconstructor

    return run_reconstructor(reconstructor, run_dir, out, None, route="sfm", images=images,
                             max_features=max_features, also_known_poses=True, num_threads=1)


_SCORERS: dict[tuple[str, float], FaceScorer] = {}


def pair_task(reconstructor: str, run_dir: str, images: list[str], model_dir: str, max_features: int, truth: str,
              faces: Any, tau_m: float, face: int, views: list[Any], intrinsics: Any) -> dict[str, Any]:
    """One pair on the task runner: reconstruct `images` of the run into `model_dir`, score
    `face` (and what the pictures offered of it). The scorer is built once per worker."""
    scorer = _SCORERS.get((truth, tau_m))
    if scorer is None:
        scorer = _SCORERS[(truth, tau_m)] = FaceScorer(Path(truth), faces, tau_m)
    out = Path(model_dir)
    outcome = _outcome(reconstruct_images(reconstructor, Path(run_dir), images, out, max_features), scorer, out, face)
    outcome["observable"] = scorer.observable(face, views, intrinsics)
    return outcome


def whole_task(reconstructor: str, run_dir: str, images: list[str], model_dir: str, max_features: int, truth: str,
               faces: Any, tau_m: float, targets: list[int]) -> dict[str, Any]:
    """The whole planned trajectory reconstructed together, each target face scored.
    `registered_images` counts images in any of the reconstructor's components (each
    aligned to the rover poses on its own), and the points are their union."""
    scorer = FaceScorer(Path(truth), faces, tau_m)
    out = Path(model_dir)
    recon = reconstruct_images(reconstructor, Path(run_dir), images, out, max_features)
    points = read_points_ply(out / "points.ply") if recon["registered_images"] >= 2 else np.zeros((0, 3))
    return {"registered_images": recon["registered_images"], "input_images": recon["input_images"],
            "points": recon["points"], "faces": {str(face): scorer.score(points, face) for face in targets}}


def files_hash(run_dir: Path, images: list[str]) -> str:
    """What a reconstruction's result depends on in the run: the pictures and the truth."""
    import hashlib

    h = hashlib.sha256()
    for name in [*images, "truth.ply"]:
        h.update(name.encode() + hashlib.sha256((run_dir / name).read_bytes()).digest())
    return h.hexdigest()


def _outcome(recon: dict[str, Any], scorer: FaceScorer, model_dir: Path, face: int) -> dict[str, Any]:
    """The SfM model's result (`sfm`, `registered`, coverage, F, `reconstructed`) and, under
    `known_poses`, the same matches triangulated from the recorded poses."""
    sfm_ok = recon["status"] == "ok"  # two or more images registered, and points triangulated
    points = read_points_ply(model_dir / "points.ply") if sfm_ok else np.zeros((0, 3))
    scored = scorer.score(points, face)
    errors = [im["position_error_m"] for im in recon.get("images", [])]
    known_file = model_dir / "known-poses" / "points.ply"  # a reconstructor may not write one
    known = read_points_ply(known_file) if known_file.is_file() else np.zeros((0, 3))
    return {"sfm": sfm_ok, "registered": recon["registered_images"], "points": recon["points"],
            "max_position_error_m": max(errors) if errors else None, **scored,
            "known_poses": {"points": int(len(known)), **scorer.score(known, face)}}


def serial_options(backends: Backends) -> dict[str, Any]:
    """The driver's `workers` option at 1, when it has one: the experiment's own tasks are
    the reconstructions, and the rover renders in the command process."""
    plugin = backends.project.host.one(ROVER_DRIVERS, backends.driver, None, "--driver")
    return {"workers": 1} if any(o.name == "workers" for o in plugin.options) else {}


def render_random_views(backends: Backends, plan: Any, score: Any, seed: int, pixels: Any,
                        views: list[tuple[int, int, int]], out: Path, progress: Progress,
                        meta: dict[str, Any] | None = None) -> list[str]:
    """Render (face, division, position) views with the driver's `render_view` into a run
    directory `out`; returns the image names in order."""
    from pvt_app.rover.execute import checked_options, site_camera, truth_record, utc_at
    from pvt_app.rover.runlog import RunLogWriter
    from pvt_app.rover.types import RoverMission, View, vec3

    plugin = backends.driver_plugin((RENDER_VIEW,), "views off the plan")
    world, inst = backends.project.world, backends.project.instance
    camera = site_camera(world.site, pixels)
    writer = RunLogWriter(out, overwrite=True)
    mission = RoverMission(world, inst, plan, score, camera, seed, checked_options(plugin, serial_options(backends)),
                           writer.dir)
    driver = plugin.open(mission)
    names = []
    try:
        if not isinstance(driver, ViewRenderer):
            raise InputError(None, "--driver", f"rover driver {plugin.name!r} declares render_view, but its run has "
                             "no render_view(view) method")
        writer.begin({"site": str(Path(world.loaded.path).resolve()), "plan": None, "instance_hash": inst.hash,
                      "driver": plugin.name, "seed": seed, "experiment": "planned-vs-random", **driver.describe(),
                      **truth_record(driver, writer.dir), **(meta or {})}, camera)
        for k, (face, division, position) in enumerate(views):
            t = float(np.mean(world.division_bounds(division)))
            view = View(k, position, face, t, vec3(world.cameras[position]), vec3(world.faces.center[face]),
                        vec3(world.faces.normal[face]))
            names.append(writer.capture(driver.render_view(view), utc_at(world.site, t)))
            if progress:
                progress(f"rendered random view {k + 1}/{len(views)}: face {face}, division {division}, position {position}")
        writer.finish("complete")
    finally:
        driver.close()
    return names


def planned_vs_random(project: Project, trials: int = 10, seed: int = 1, planner: str = "tointrep",
                      pixels: str | None = None, workdir: str | None = None, max_features: int = 4096,
                      tau_m: float | None = None, progress: Progress = None, driver: str = "sim",
                      reconstructor: str = "colmap", runner: RunnerOptions | None = None) -> dict[str, Any]:
    """Run the experiment on an opened site with the project host's `driver` and
    `reconstructor`; see the module docstring. Returns the JSON of
    `pvt experiment planned-vs-random`. The reconstructions (one per pair, and the whole
    trajectory) are tasks on the task runner (`runner`; default a local cluster); with a
    `workdir`, finished ones are kept in `workdir/tasks` and a rerun resumes. Workers read
    the pictures from the work folder (a remote cluster needs it on a shared filesystem)
    and find the reconstructor by name among the plugins installed where they run."""
    started = time.perf_counter()
    runner = runner or RunnerOptions(quiet=progress is None)
    backends = Backends(project, driver, reconstructor)
    backends.driver_plugin((RENDER_VIEW, TRUTH_MESH), "the planned-vs-random experiment")  # refused up front
    project.host.one(RECONSTRUCTORS, reconstructor, None, "--reconstructor")  # an unknown name: before any work
    if workdir is None:
        with tempfile.TemporaryDirectory(prefix="pvt-experiment-") as tmp:
            return _experiment(backends, trials, seed, planner, pixels, Path(tmp), max_features, tau_m, progress,
                               started, runner)
    return _experiment(backends, trials, seed, planner, pixels, Path(workdir), max_features, tau_m, progress, started,
                       runner)


def _experiment(backends: Backends, trials: int, seed: int, planner: str, pixels: str | None, work: Path,
                max_features: int, tau_m: float | None, progress: Progress, started: float,
                runner: RunnerOptions) -> dict[str, Any]:
    from pvt_app.files.atomic import write_json_atomic
    from pvt_app.optwind.plan import load_plan, plan_to_dict
    from pvt_app.planning.run import run_planner
    from pvt_app.recon.runfile import load_run
    from pvt_app.rover.execute import parse_pixels, simulate

    say = progress or (lambda _m: None)
    project = backends.project
    site, world, inst = project.name, project.world, project.instance
    result = run_planner(planner, inst, seed=seed, time_limit_s=60, host=project.host)
    plan_path = work / "plan.json"
    write_json_atomic(plan_path, plan_to_dict(result.plan, result.instance))
    size = parse_pixels(pixels)
    if not planned_pairs(result.score):
        raise PlanError(f"{site}: the {result.label} plan (value {result.score.value_pct:.1f} %) images no face "
                        "as a valid stereo pair, so there is nothing to compare; check the site's relative view "
                        "limits against its positions (`pvt world` reports the achievable value)")
    say(f"planned with {result.label}: value {result.score.value_pct:.1f} %; simulating")
    simulate(project, load_plan(plan_path, inst), work / "planned", plan_path=plan_path, driver_name=backends.driver,
             seed=seed, pixels=size, overwrite=True, options=serial_options(backends))
    run = load_run(work / "planned")
    pairs = planned_pairs(result.score)
    stops = result.score.stops
    ranges = [float(world.range[stops[k].position, face]) for face, ks in pairs.items() for k in ks]
    image_of = {(c.stop, c.face): c.image for c in run.captures}
    tau = tau_m or default_tau(world, ranges, run.intrinsics()[0])
    rng = np.random.default_rng(seed)
    draws = {}
    for face in sorted(pairs):
        draws[face] = draw_pairs(world, face, trials, rng)
    flat = [(face, t, pos) for face in sorted(draws) for pair in draws[face] for (t, pos) in pair]
    random_names = render_random_views(backends, result.plan, result.score, seed, size, flat, work / "random",
                                       progress)
    captures = {"planned": {c.image: c for c in run.captures},
                "random": {c.image: c for c in load_run(work / "random").captures}}
    intrinsics = run.intrinsics()
    common = (max_features, str(run.truth), world.faces, tau)

    def pair(kind: str, face: int, names: list[str], model: str) -> Task:
        run_dir = run.root if kind == "planned" else work / "random"
        args = (backends.reconstructor, str(run_dir), names, str(work / "models" / model), *common, face,
                [captures[kind][n] for n in names], intrinsics)
        return Task(task_key("pair", backends.reconstructor, files_hash(run_dir, names), model, max_features, tau,
                             face), pair_task, args, f"face {face} {model}")

    planned_tasks: dict[int, tuple[list[str], Task]] = {}
    random_tasks: dict[int, list[Task]] = {}
    for i, face in enumerate(sorted(pairs)):
        names = [image_of[(k, face)] for k in pairs[face] if (k, face) in image_of]
        if len(names) < 2:  # the rover lost one of the planned pictures: no planned pair to test
            continue
        planned_tasks[face] = (names, pair("planned", face, names, f"planned_f{face:03d}"))
        random_tasks[face] = [pair("random", face, random_names[2 * (i * trials + t):2 * (i * trials + t) + 2],
                                   f"random_f{face:03d}_t{t:02d}") for t in range(trials)]
    everything = [c.image for c in run.captures]
    whole_task_ = Task(task_key("whole", backends.reconstructor, files_hash(run.root, everything), max_features, tau,
                                sorted(pairs)),
                       whole_task, (backends.reconstructor, str(run.root), everything, str(work / "models" / "whole"),
                                    *common, sorted(pairs)), "whole trajectory")
    tasks = [whole_task_, *(t for _, t in planned_tasks.values()), *(t for ts in random_tasks.values() for t in ts)]
    say(f"reconstructing {len(tasks)} models on the task runner")
    done = dict(zip((t.key for t in tasks), run_tasks(tasks, ResultStore(work / "tasks"), runner, "experiment")))
    rows: list[dict[str, Any]] = []
    for face, (names, task) in planned_tasks.items():
        randoms = [{"trial": trial, "nodes": [list(n) for n in draws[face][trial]], **done[t.key]}
                   for trial, t in enumerate(random_tasks[face])]
        rows.append({"face": face, "planned_views": names, "planned": done[task.key], "random": randoms})
    whole = done[whole_task_.key]
    return {
        "site": site, "driver": backends.driver, "reconstructor": backends.reconstructor, "planner": result.label, "trials": trials, "seed": seed, "tau_m": tau,
        "criterion": (f"reconstructed: >= 50% of the face's truth surface within 2*tau = {2 * tau:.4g} m of a model "
                      f"point; refined: after rigid ICP of the face's neighbourhood onto the truth "
                      f"(reach {REFINE_REACH_TAU:g} tau)"),
        "pixels": list(run.intrinsics()[:2]), "max_features": max_features,
        "planned": _totals([r["planned"] for r in rows]),
        "random": _totals([t for r in rows for t in r["random"]]),
        "faces": rows, "whole_trajectory": whole, "seconds": time.perf_counter() - started,
    }


def _summary(scores: list[dict[str, Any]]) -> dict[str, Any]:
    def mean(key: str) -> float:
        return float(np.mean([o[key] for o in scores])) if scores else 0.0

    return {"faces_reconstructed": sum(o["reconstructed"] for o in scores), "mean_f_score": mean("f_score"),
            "mean_coverage": mean("coverage"), "mean_points_on_face": mean("points_on_face")}


def _totals(outcomes: list[dict[str, Any]]) -> dict[str, Any]:
    """Totals over pairs: as the SfM poses placed the model (top level), after the rigid
    refinement (`refined`), and for the known-pose route (`known_poses`, with its own
    `refined`)."""
    known = [o["known_poses"] for o in outcomes]
    return {
        "pairs": len(outcomes), "faces_targeted": len(outcomes),
        "sfm_failures": sum(not o["sfm"] for o in outcomes),
        "mean_observable": float(np.mean([o.get("observable", np.nan) for o in outcomes])) if outcomes else 0.0,
        **_summary(outcomes), "refined": _summary([o["refined"] for o in outcomes]),
        "known_poses": {**_summary(known), "refined": _summary([k["refined"] for k in known])},
    }


def experiment_text(result: dict[str, Any]) -> str:
    """Per-face table shaped like thesis Table 7.2, then the totals. Each count is given as
    placed by the poses / after the rigid refinement; known poses in brackets."""
    lines = [f"site {result['site']}  planner {result['planner']}  trials {result['trials']}  seed {result['seed']}  "
             f"τ {result['tau_m']:.4g} m", result["criterion"], "",
             "reconstructed as placed by the SfM poses / after rigid refinement onto the truth "
             "[the same with the recorded poses]",
             f"{'face':>4}  {'planned':<24} {'F':>4} {'obs.':>5}  {'random: no SfM':>14} {'reconstructed':>20} "
             f"{'mean F':>11} {'obs.':>5}"]
    yes = {True: "yes", False: "no"}
    for row in result["faces"]:
        p, r, kp = row["planned"], row["random"], row["planned"]["known_poses"]
        state = ("no SfM" if not p["sfm"] else
                 f"{yes[p['reconstructed']]}/{yes[p['refined']['reconstructed']]} "
                 f"[{yes[kp['reconstructed']]}/{yes[kp['refined']['reconstructed']]}]")
        no_sfm = sum(not t["sfm"] for t in r)
        counts = (f"{sum(t['reconstructed'] for t in r)}/{sum(t['refined']['reconstructed'] for t in r)} "
                  f"[{sum(t['known_poses']['reconstructed'] for t in r)}/"
                  f"{sum(t['known_poses']['refined']['reconstructed'] for t in r)}]")
        mean_f = f"{np.mean([t['f_score'] for t in r]):.2f} [{np.mean([t['known_poses']['f_score'] for t in r]):.2f}]"
        obs = np.mean([t.get("observable", np.nan) for t in r])
        lines.append(f"{row['face']:>4}  {state:<24} {p['f_score']:>4.2f} {p.get('observable', np.nan):>5.2f}  "
                     f"{no_sfm:>14} {counts:>20} {mean_f:>11} {obs:>5.2f}")
    for label in ("planned", "random"):
        t = result[label]
        k = t["known_poses"]
        lines.append(f"{label:<8} {t['faces_reconstructed']}/{t['refined']['faces_reconstructed']} of "
                     f"{t['faces_targeted']} reconstructed [{k['faces_reconstructed']}/"
                     f"{k['refined']['faces_reconstructed']}], {t['sfm_failures']} SfM failures, mean F "
                     f"{t['mean_f_score']:.2f}/{t['refined']['mean_f_score']:.2f} [{k['mean_f_score']:.2f}], mean "
                     f"points on the face {t['mean_points_on_face']:.0f} [{k['mean_points_on_face']:.0f}], mean "
                     f"observable {t['mean_observable']:.2f}")
    w = result["whole_trajectory"]
    done = sum(f["reconstructed"] for f in w["faces"].values())
    refined = sum(f["refined"]["reconstructed"] for f in w["faces"].values())
    lines.append(f"whole trajectory: {w['registered_images']} of {w['input_images']} images registered, "
                 f"{w['points']} points, {done}/{refined} of {len(w['faces'])} target faces reconstructed")
    lines.append(f"{result['seconds']:.0f} s")
    return "\n".join(lines)
