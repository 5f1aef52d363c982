"""The experiment of thesis §7.1 in simulation: whole trajectories reconstructed together.

For each trial t (0 … trials − 1):

1. Plan the site with every planner spec of `planners` (seed `seed + t`; options pass
   through, e.g. `ils:iterations=200`), one task per plan. A deterministic planner gives
   the same plan every trial, and since every task is keyed by its inputs, that plan is
   simulated and reconstructed once. The *reference* trajectory is the first planner listed.
2. Random image sets (Fig. 7.6), one per `random_light` choice, of as many pictures as the
   reference plan takes that trial: each picture a (division, position) node and a face
   aimed at, drawn uniformly from every triple where the face is visible from the position
   and ("lit") lit in the division or ("any") in sun or shade, as the thesis's random
   photographs were (the world's `visible` and `lit`, as `seeing_nodes`), without regard to
   the view, illumination and stereo limits; distinct triples while there are enough of
   them. Seeded by (`seed`, t).
3. Render every image set as one task on the task runner (the planned ones by executing the
   plan with the rover driver, the random ones with its `render_view`), all with the
   driver seed `seed`, so that every set looks at the same truth terrain; then
   reconstruct every image set as one task (incremental SfM of all its pictures, aligned
   to the recorded poses, and the dense step of `pvt reconstruct`); then score every model
   as one task. Scoring is a task of its own so that another τ rescoring kept models
   reconstructs nothing. All the steps share one cluster (`SharedCluster`).
4. Score each model against the truth (`pvt_app.recon.wall`):

   - `covered_area_m2`: m² of the truth surface within 2τ of a model point;
   - the *target wall*: the faces the reference trajectory of trial 0 aims a picture at,
     where they are lit in some division and visible from some position — one target wall
     for every row, random ones included; `wall_coverage` is its share (by area) within 2τ;
   - `f_score` at 2τ: precision is the share of the model points near the target wall
     (assigned to a target face within the faces' band, as the pair experiment assigns
     points to faces) that lie within 2τ of the truth surface, estimated on a seeded
     random `PRECISION_POINTS` of them when there are more (its standard error is then
     below 0.2 points); recall is `wall_coverage`;
   - `observable_coverage`: the covered share of the target wall's part sunlit and in
     sight in the truth (`pvt_app.recon.wall.observable`);
   - `registered`: images in any model; `components`: the models the reconstructor made
     (its `components`, or null when it does not report them).

τ is the site's `camera.target_resolution_m`, else eq. 4.1 at the reference plan's median
range (`default_tau`); `tau_m` overrides it. Workers reopen the site by its file and find
the rover driver and the reconstructor by name in their default plugin host.
"""

from __future__ import annotations

import contextlib
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, cast

import numpy as np

from pvt_app.errors import InputError
from pvt_app.plugins import RECONSTRUCTORS
from pvt_app.recon.experiment import Backends, default_tau, files_hash, serial_options
from pvt_app.recon.wall import WallSamples, covered, target_wall
from pvt_app.rover.contract import RENDER_VIEW, TRUTH_MESH
from pvt_app.tasks.runner import ResultStore, RunnerOptions, SharedCluster, Task, run_tasks, task_key

if TYPE_CHECKING:
    from pvt_app.planning.run import PlanResult
    from pvt_app.world.project import Project

Progress = Callable[[str], None] | None
#: The planners of thesis §7.1: the time-window planner, greedy, and ILS.
DEFAULT_PLANNERS = ("ils:objective=model", "tointrep", "greedy", "ils")
#: Planner plugins whose trajectories are rows of kind "greedy" (the rest are "planned").
GREEDY_PLANNERS = frozenset({"greedy"})
PLAN_TIME_LIMIT_S = 60.0
#: Row fields whose medians over trials are reported.
#: How random pictures are drawn: of faces lit in the division, or of any visible face.
RANDOM_LIGHT = ("lit", "any")
#: Model points near the target wall that F's precision is measured on, at most.
PRECISION_POINTS = 100_000
MEDIAN_FIELDS = ("images", "registered", "misplaced", "components", "covered_area_m2", "wall_coverage",
                 "observable_coverage", "f_score")


@dataclass(frozen=True)
class Planned:
    """One planner's plan of one trial, written where the render task reads it."""

    spec: str
    kind: str
    trial: int
    result: PlanResult
    path: Path
    digest: str


def planner_kind(spec: str) -> str:
    """"greedy" for a greedy planner's spec (any options), else "planned"."""
    return "greedy" if spec.split(":", 1)[0].strip() in GREEDY_PLANNERS else "planned"


def check_arguments(specs: tuple[str, ...], trials: int, pixels: str | None, host: Any) -> tuple[int, int] | None:
    """Refuse, in one line, what no run could use (before any site is opened): no trial,
    a bad picture size, a planner spec that `host` has no planner or option for. Returns
    the picture size."""
    from pvt_app.planning.run import parse_spec
    from pvt_app.rover.execute import parse_pixels

    if trials < 1:
        raise InputError(None, "--trials", f"expected at least 1, got {trials}")
    size = parse_pixels(pixels)
    if not specs:
        raise InputError(None, "--planners", "expected at least one planner spec such as tointrep,greedy")
    for spec in specs:
        parse_spec(spec, host)
    return size


def random_views(world: Any, count: int, rng: np.random.Generator, light: str = "lit") -> list[tuple[int, int, int]]:
    """`count` (face, division, position) views drawn uniformly from every triple where the
    face is visible from the position and, with `light` "lit", lit in the division ("any":
    in sun or shade, as the thesis's random photographs were); distinct while the triples
    last (a larger set repeats some, drawn with replacement)."""
    lit, visible = np.asarray(world.lit, bool), np.asarray(world.visible, bool)  # [D, F], [P, F]
    if light not in RANDOM_LIGHT:
        raise InputError(None, "--random-light", f"expected one of {', '.join(RANDOM_LIGHT)}, got {light!r}")
    if light == "any":
        lit = np.ones_like(lit)
    triples = np.argwhere(lit[:, None, :] & visible[None, :, :])  # rows (division, position, face)
    if len(triples) == 0:
        raise InputError(None, "site", "no face is both lit in a division and visible from a position: there "
                         "is nothing to draw random pictures of")
    picked = rng.choice(len(triples), count, replace=count > len(triples))
    return [(int(f), int(t), int(p)) for t, p, f in triples[picked]]


def row_name(row: dict[str, Any]) -> str:
    """How a row is called in progress lines, the table and the figure: its planner spec,
    or "random lit" / "random any"."""
    return row["planner"] or f"random {row.get('light', '')}".strip()


def random_lights(text: str) -> tuple[str, ...]:
    """`--random-light`: a comma list of RANDOM_LIGHT choices, each a row of its own."""
    lights = tuple(dict.fromkeys(part.strip() for part in text.split(",") if part.strip()))
    for light in lights or ("",):
        if light not in RANDOM_LIGHT:
            raise InputError(None, "--random-light", f"expected a comma list of {', '.join(RANDOM_LIGHT)}, "
                             f"got {text!r}")
    return lights


def target_faces(result: PlanResult) -> list[int]:
    """The faces the plan aims a picture at."""
    return sorted({view.face for stop in result.score.stops for view in stop.views})


def plan_images(result: PlanResult) -> int:
    """Pictures the plan takes."""
    return sum(len(stop.views) for stop in result.score.stops)


# --- tasks: each runs in a worker, which reopens the site and finds plugins by name ---------


def plan_task(site: str, spec: str, seed: int, time_limit_s: float, instance_hash: str,
              plans_dir: str) -> dict[str, Any]:
    """Plan the site with `spec` and write the plan to `plans_dir`/<digest>.json."""
    from pvt_app.files.atomic import write_json_atomic
    from pvt_app.optwind.plan import plan_to_dict
    from pvt_app.optwind.provenance import plan_digest
    from pvt_app.planning.run import run_planner
    from pvt_app.world.project import open_world

    project = open_world(site)
    inst = project.instance
    if inst.hash != instance_hash:  # the site file changed under the run
        raise InputError(site, None, "the site changed during the run: its instance is not the one being planned")
    result = run_planner(spec, inst, seed=seed, time_limit_s=time_limit_s, host=project.host)
    digest = plan_digest(result.plan, inst)
    path = Path(plans_dir) / f"{digest[:16]}.json"
    write_json_atomic(path, plan_to_dict(result.plan, result.instance))
    return {"plan": path.name, "digest": digest, "seconds": result.seconds}


def render_planned_task(site: str, plan_path: str, out: str, driver: str, seed: int,
                        pixels: tuple[int, int] | None) -> dict[str, Any]:
    """Execute the plan at `plan_path` with the rover driver into the run directory `out`."""
    from pvt_app.optwind.plan import load_plan
    from pvt_app.recon.runfile import load_run
    from pvt_app.rover.execute import simulate
    from pvt_app.world.project import open_world

    project = open_world(site)
    simulate(project, load_plan(plan_path, project.instance), out, plan_path=plan_path, driver_name=driver, seed=seed,
             pixels=pixels, overwrite=True, options=serial_options(Backends(project, driver)))
    return {"run": out, "images": [c.image for c in load_run(out).captures]}


def render_random_task(site: str, plan_path: str, out: str, driver: str, seed: int, pixels: tuple[int, int] | None,
                       views: list[tuple[int, int, int]]) -> dict[str, Any]:
    """Render (face, division, position) views with the driver's `render_view` into `out`
    (the plan only gives the mission its context: the pictures do not depend on it)."""
    from pvt_app.optwind.plan import load_plan
    from pvt_app.optwind.value import score_plan
    from pvt_app.recon.experiment import render_random_views
    from pvt_app.world.project import open_world

    project = open_world(site)
    plan = load_plan(plan_path, project.instance)
    names = render_random_views(Backends(project, driver), plan, score_plan(project.instance, plan), seed, pixels,
                                [(f, t, p) for f, t, p in views], Path(out), None,
                                meta={"experiment": "trajectories"})
    return {"run": out, "images": names}


class WallScorer:
    """The truth's wall samples (every τ), the target wall among them, and the scores of
    a model's points: covered area, wall coverage and F at 2τ."""

    def __init__(self, truth_path: Path, faces: Any, tau_m: float, targets: list[int], lit_any: list[bool],
                 visible_any: list[bool], suns: list[list[float]], cameras: list[list[float]]) -> None:
        from pvt_app.geometry.rays import RayCaster
        from pvt_app.recon.faces import default_band_m
        from pvt_app.recon.plyio import read_truth_mesh
        from pvt_app.recon.wall import observable

        self.faces, self.tau, self.band = faces, tau_m, default_band_m(faces)
        self.mesh = cast(Any, read_truth_mesh(truth_path))  # a trimesh.Trimesh
        self.samples = WallSamples.from_mesh(around_faces(self.mesh, faces), faces, tau_m, self.band)
        wanted = np.zeros(len(lit_any), bool)
        wanted[targets] = True
        self.wanted = wanted & np.asarray(lit_any, bool) & np.asarray(visible_any, bool)  # [F]
        self.target = target_wall(self.samples, wanted, np.asarray(lit_any, bool)[None],
                                  np.asarray(visible_any, bool)[None])
        self.observable = observable(self.samples, self.target, RayCaster(self.mesh), np.asarray(suns, float),
                                     np.asarray(cameras, float))

    @property
    def observable_area_m2(self) -> float:
        return float(self.samples.area_m2[self.observable].sum())

    @property
    def target_area_m2(self) -> float:
        return float(self.samples.area_m2[self.target].sum())

    def score(self, points: np.ndarray) -> tuple[dict[str, Any], np.ndarray]:
        """The scores of model `points` [N, 3] and the covered-sample mask."""
        from pvt_app.recon.faces import assign_to_faces
        from pvt_app.recon.metrics import distances_to_mesh, f_score

        points = np.asarray(points, float).reshape(-1, 3)
        hit = covered(self.samples.points, points, self.tau)
        area = self.samples.area_m2
        target_area = area[self.target].sum()
        coverage = float(area[hit & self.target].sum() / target_area) if target_area else 0.0
        seeable = self.observable_area_m2
        observable_coverage = float(area[hit & self.observable].sum() / seeable) if seeable else 0.0
        face = assign_to_faces(points, self.faces, self.band) if len(points) else np.zeros(0, int)
        near = points[(face >= 0) & self.wanted[np.maximum(face, 0)]]
        measured = precision_sample(near)
        precision = float(np.mean(distances_to_mesh(self.mesh, measured) <= 2 * self.tau)) if len(near) else 0.0
        return {"covered_area_m2": float(area[hit].sum()), "wall_coverage": coverage,
                "observable_coverage": observable_coverage, "precision": precision,
                "points_near_wall": int(len(near)), "precision_points": int(len(measured)),
                "f_score": f_score(precision, coverage)}, hit


def precision_sample(points: np.ndarray, limit: int = PRECISION_POINTS) -> np.ndarray:
    """`points` [N, 3] when N ≤ `limit`, else a random `limit` of them (seed 0, so a rerun
    scores the same)."""
    if len(points) <= limit:
        return points
    return points[np.random.default_rng(0).choice(len(points), limit, replace=False)]


#: The truth scored: within the coarse faces' bounding box grown by this share of its largest side.
AROUND_FACES = 0.5


def around_faces(mesh: Any, faces: Any) -> Any:
    """The truth triangles whose centroid lies in the faces' bounding box grown on every
    side by `AROUND_FACES` of its largest side: the pit with its rim and floor, not the
    plain the simulator builds around it (which would take most of the samples)."""
    corners = np.asarray(faces.corners, float).reshape(-1, 3)
    lo, hi = corners.min(axis=0), corners.max(axis=0)
    grow = AROUND_FACES * float((hi - lo).max())
    centroids = np.asarray(mesh.triangles_center)
    inside = np.all((centroids >= lo - grow) & (centroids <= hi + grow), axis=1)
    return mesh.submesh([np.flatnonzero(inside)], append=True)


_WALLS: dict[tuple[Any, ...], WallScorer] = {}


def wall_scorer(truth: str, faces: Any, tau_m: float, targets: list[int], lit_any: list[bool],
                visible_any: list[bool], suns: list[list[float]], cameras: list[list[float]]) -> WallScorer:
    """The scorer for these inputs, built once per process."""
    key = (truth, tau_m, tuple(targets), tuple(lit_any), tuple(visible_any), repr(suns), repr(cameras))
    if key not in _WALLS:
        _WALLS[key] = WallScorer(Path(truth), faces, tau_m, targets, lit_any, visible_any, suns, cameras)
    return _WALLS[key]


def misplaced_images(recon: dict[str, Any]) -> int:
    """Registered images the model puts farther than `pvt evaluate`'s limit from where the
    rover recorded them (registered is not the same as right); an image in two components
    counts once, misplaced if either puts it wrong."""
    from pvt_app.recon.evaluate import DEFAULT_MAX_POSITION_ERROR_M, registration_check

    return len(registration_check(recon, DEFAULT_MAX_POSITION_ERROR_M)["misplaced"])


def reconstruct_set_task(reconstructor: str, run_dir: str, images: list[str], model_dir: str,
                         how: dict[str, Any]) -> dict[str, Any]:
    """One image set reconstructed together (`how`: the reconstructor's options, route and
    dense fusion among them). One thread: the task is one core of the runner."""
    from pvt_app.errors import PluginFault
    from pvt_app.recon.reconstruct import ReconstructionError, run_reconstructor

    out = Path(model_dir)
    try:
        recon = run_reconstructor(reconstructor, Path(run_dir), out, None, images=images, num_threads=1, **how)
    except ReconstructionError as exc:  # it ran and made no model
        recon = {"status": "no model", "problem": str(exc), "registered_images": 0, "points": 0}
    except PluginFault as exc:  # one image set that crashes the reconstructor is a row that says so
        recon = {"status": "plugin fault", "problem": exc.message, "registered_images": 0, "points": 0}
    components = recon.get("components")
    return {"images": len(images), "registered": int(recon.get("registered_images", 0)),
            "misplaced": misplaced_images(recon),
            "components": None if components is None else int(components), "points": int(recon.get("points", 0)),
            "status": recon.get("status"), "problem": recon.get("problem")}


def score_model_task(model_dir: str, ok: bool, score_dir: str, truth: str, faces: Any, tau_m: float,
                     targets: list[int], lit_any: list[bool], visible_any: list[bool], suns: list[list[float]],
                     cameras: list[list[float]]) -> dict[str, Any]:
    """The wall scores of one model (no points when `ok` is false); the covered-sample
    mask is kept in `score_dir`/covered.npy for the figure."""
    from pvt_app.recon.plyio import read_points_ply

    ply = Path(model_dir) / "points.ply"
    points = read_points_ply(ply) if ok and ply.is_file() else np.zeros((0, 3))
    scorer = wall_scorer(truth, faces, tau_m, targets, lit_any, visible_any, suns, cameras)
    scores, hit = scorer.score(points)
    out = Path(score_dir)
    out.mkdir(parents=True, exist_ok=True)
    np.save(out / "covered.npy", np.packbits(hit))
    return {"target_area_m2": scorer.target_area_m2, "observable_area_m2": scorer.observable_area_m2, **scores}


# --- the experiment ---------------------------------------------------------------------------


def trajectories(project: Project, planners: tuple[str, ...] = DEFAULT_PLANNERS, trials: int = 1, seed: int = 1,
                 pixels: str | None = None, workdir: str | None = None, max_features: int = 4096,
                 tau_m: float | None = None, progress: Progress = None, driver: str = "sim",
                 reconstructor: str = "colmap", runner: RunnerOptions | None = None,
                 figure: str | None = None, route: str = "sfm", dense_fusion: str = "pairs",
                 dense_max_turn_deg: float | None = None,
                 random_light: tuple[str, ...] = RANDOM_LIGHT) -> dict[str, Any]:
    """Run the experiment (module docstring) on an opened site; returns the JSON of
    `pvt experiment trajectories`. With a `workdir`, every finished render and model is
    kept in `workdir/tasks` and a rerun resumes; `figure` writes the covered-wall PNG;
    `route`, `dense_fusion` and `dense_max_turn_deg` (None: the reconstructor's default)
    are the reconstructor's (`pvt reconstruct --route`, `--dense-fusion`,
    `--dense-max-turn`), the same for every image set."""
    started = time.perf_counter()
    size = check_arguments(planners, trials, pixels, project.host)
    backends = Backends(project, driver, reconstructor)
    backends.driver_plugin((RENDER_VIEW, TRUTH_MESH), "the trajectories experiment")
    project.host.one(RECONSTRUCTORS, reconstructor, None, "--reconstructor")
    runner = runner or RunnerOptions(quiet=progress is None)
    how: dict[str, Any] = {"max_features": max_features, "route": route, "dense_fusion": dense_fusion}
    if dense_max_turn_deg is not None:  # only when given: the default's models keep their keys
        how["dense_max_turn_deg"] = dense_max_turn_deg
    with contextlib.ExitStack() as stack:
        work = Path(workdir) if workdir else Path(stack.enter_context(tempfile.TemporaryDirectory(
            prefix="pvt-trajectories-")))
        cluster = stack.enter_context(SharedCluster(runner))  # one for every step; stopped before the folder goes
        return _experiment(backends, planners, trials, seed, size, work, how, tau_m, progress, cluster, figure,
                           started, random_light)


def _plan_all(backends: Backends, planners: tuple[str, ...], trials: int, seed: int, work: Path, site_path: str,
              cluster: SharedCluster, say: Callable[[str], None]) -> list[Planned]:
    """Every planner's plan of every trial, written to `work/plans/<digest>.json`, one task
    each on the task runner (key: the instance, the spec, the seed and the time limit). A
    plan made before in this work folder is read back instead of planned again: a planner
    under a time limit need not repeat itself, and a resumed run must render the pictures
    it rendered before."""
    from pvt_app.optwind.plan import load_plan
    from pvt_app.optwind.value import score_plan
    from pvt_app.planning.run import PlanResult

    inst = backends.project.instance
    store = ResultStore(work / "tasks")
    runs = [(trial, spec) for trial in range(trials) for spec in planners]
    tasks = [Task(task_key("plan", inst.hash, spec, seed + trial, PLAN_TIME_LIMIT_S), plan_task,
                  (site_path, spec, seed + trial, PLAN_TIME_LIMIT_S, inst.hash, str(work / "plans")),
                  f"plan {spec} trial {trial}") for trial, spec in runs]
    kept = set()
    for t in tasks:
        found = store.get(t.key)
        if found is not None and (work / "plans" / found["plan"]).is_file():
            kept.add(t.key)
        else:  # a result whose plan file is gone is planned again
            store.path(t.key).unlink(missing_ok=True)
    if todo := {t.key for t in tasks} - kept:
        say(f"planning {len(todo)} plans on the task runner")
    out = []
    for (trial, spec), t, done in zip(runs, tasks, run_tasks(tasks, store, cluster.options, "plans", cluster=cluster),
                                      strict=True):
        path = work / "plans" / done["plan"]
        plan = load_plan(path, inst)
        result = PlanResult(spec, inst.spec.positions.start, plan, score_plan(inst, plan), float(done["seconds"]), inst)
        say(f"trial {trial}: {spec} plans {plan_images(result)} pictures, value {result.score.value_pct:.1f} %"
            + (" (kept from an earlier run)" if t.key in kept else ""))
        out.append(Planned(spec, planner_kind(spec), trial, result, path, done["digest"]))
    return out


def _experiment(backends: Backends, planners: tuple[str, ...], trials: int, seed: int, size: tuple[int, int] | None,
                work: Path, how: dict[str, Any], tau_m: float | None, progress: Progress, cluster: SharedCluster,
                figure: str | None, started: float, random_light: tuple[str, ...]) -> dict[str, Any]:
    import hashlib

    say = progress or (lambda _m: None)
    project = backends.project
    world = project.world
    site_path = str(Path(project.loaded.path).resolve())
    site_hash = hashlib.sha256(Path(site_path).read_bytes()).hexdigest()
    plans = _plan_all(backends, planners, trials, seed, work, site_path, cluster, say)
    reference = {p.trial: p for p in plans if p.spec == planners[0]}
    targets = target_faces(reference[0].result)
    common = (backends.driver, seed, size)
    sets: list[dict[str, Any]] = []  # one per row: kind, planner, trial, render task
    for p in plans:
        key = task_key("render-planned", site_hash, project.instance.hash, p.digest, *common)
        task = Task(key, render_planned_task, (site_path, str(p.path), str(work / "runs" / key), *common),
                    f"render {p.spec} trial {p.trial}", plan_images(p.result))
        sets.append({"kind": p.kind, "planner": p.spec, "trial": p.trial, "render": task})
    for trial in range(trials):
        ref = reference[trial]
        for light in random_light:
            views = random_views(world, plan_images(ref.result), np.random.default_rng([seed, trial]), light)
            key = task_key("render-random", site_hash, project.instance.hash, views, *common)
            task = Task(key, render_random_task, (site_path, str(ref.path), str(work / "runs" / key), *common, views),
                        f"render random {light} trial {trial}", len(views))
            sets.append({"kind": "random", "planner": None, "light": light, "trial": trial, "render": task,
                         "views": views})
    say(f"rendering {len({s['render'].key for s in sets})} image sets on the task runner")
    store = ResultStore(work / "tasks")
    renders = run_tasks([s["render"] for s in sets], store, cluster.options, "renders", cluster=cluster)
    from pvt_app.recon.runfile import load_run

    truth = str(load_run(renders[0]["run"]).truth)  # of the reference trajectory of trial 0
    tau = tau_m or _tau(world, reference[0].result, size)
    lit_any = [bool(x) for x in np.asarray(world.lit, bool).any(axis=0).ravel()]
    visible_any = [bool(x) for x in np.asarray(world.visible, bool).any(axis=0).ravel()]
    recon_tasks = []
    for s, rendered in zip(sets, renders, strict=True):
        run_dir, images = Path(rendered["run"]), rendered["images"]
        key = task_key("model", backends.reconstructor, files_hash(run_dir, images), sorted(how.items()))
        recon_tasks.append(Task(key, reconstruct_set_task, (backends.reconstructor, str(run_dir), images,
                                                            str(work / "models" / key), how),
                                f"{row_name(s)} trial {s['trial']}", len(images)))
    say(f"reconstructing {len({t.key for t in recon_tasks})} image sets on the task runner")
    models = run_tasks(recon_tasks, store, cluster.options, "reconstructions", cluster=cluster)
    suns, cameras = np.asarray(world.sun, float).tolist(), np.asarray(world.cameras, float).tolist()
    wall = (truth, world.faces, tau, targets, lit_any, visible_any, suns, cameras)
    score_tasks = []
    for s, t, m in zip(sets, recon_tasks, models, strict=True):
        key = task_key("wall-score", t.key, m["status"], truth, tau, targets, lit_any, visible_any, suns, cameras)
        score_tasks.append(Task(key, score_model_task, (str(work / "models" / t.key), m["status"] == "ok",
                                                        str(work / "scores" / key), *wall),
                                f"score {row_name(s)} trial {s['trial']}"))
    scores = run_tasks(score_tasks, store, cluster.options, "scores", cluster=cluster)
    rows = [{"kind": s["kind"], "planner": s["planner"], **({"light": s["light"]} if "light" in s else {}),
             "trial": s["trial"], **m, **sc, "run": r["run"], "model": str(work / "models" / t.key),
             "covered": str(work / "scores" / st.key / "covered.npy")}
            for s, r, t, m, st, sc in zip(sets, renders, recon_tasks, models, score_tasks, scores, strict=True)]
    result = {
        "site": project.name, "driver": backends.driver, "reconstructor": backends.reconstructor,
        "planners": list(planners), "reference": planners[0], "random_light": list(random_light), "trials": trials,
        "seed": seed, "tau_m": tau,
        "pixels": list(size) if size else list(world.site.camera.pixels), **how,
        # every score task measured the same wall: the areas are any row's (no scorer built here
        # unless a figure needs one: with more workers than one it would be built once more)
        "target_wall": {"faces": targets, "area_m2": scores[0]["target_area_m2"],
                        "observable_area_m2": scores[0]["observable_area_m2"],
                        "lit_and_visible_faces": [f for f in targets if lit_any[f] and visible_any[f]]},
        "trajectories": rows, "medians": medians(rows), "seconds": time.perf_counter() - started,
    }
    if figure:
        write_figure(result, wall_scorer(*wall), world, Path(figure))
    return result


def _tau(world: Any, reference: PlanResult, size: tuple[int, int] | None) -> float:
    ranges = [float(world.range[stop.position, view.face]) for stop in reference.score.stops for view in stop.views]
    width = size[0] if size else int(world.site.camera.pixels[0])
    return default_tau(world, ranges or [1.0], width)


def medians(rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Per (kind, planner, random light), in row order: the median over trials of each
    `MEDIAN_FIELDS` (components null when any trial's is)."""
    groups: dict[tuple[str, str | None, str | None], list[dict[str, Any]]] = {}
    for row in rows:
        groups.setdefault((row["kind"], row["planner"], row.get("light")), []).append(row)
    out = []
    for (kind, planner, light), group in groups.items():
        stats: dict[str, Any] = {"kind": kind, "planner": planner, **({"light": light} if light else {}),
                                 "trials": len(group)}
        for name in MEDIAN_FIELDS:
            values = [r.get(name) for r in group]
            known = [float(v) for v in values if v is not None]
            stats[name] = float(np.median(known)) if len(known) == len(values) else None
        out.append(stats)
    return out


def write_figure(result: dict[str, Any], scorer: WallScorer, world: Any, path: Path) -> None:
    """The covered wall of trial 0 of each trajectory (one panel row each)."""
    from pvt_app.files.atomic import write_bytes_atomic
    from pvt_app.report.figures import covered_wall_png

    samples = scorer.samples
    n = len(samples.points)
    wall = samples.face >= 0  # the samples on a coarse face: the wall, not the plain around it
    panels = []
    for row in result["trajectories"]:
        if row["trial"] == 0:
            hit = np.unpackbits(np.load(row["covered"]), count=n).astype(bool)
            panels.append((f"{row_name(row)} ({row['kind']}): {row['registered']}/{row['images']} "
                           f"registered, {row['wall_coverage']:.0%} of the target wall", hit[wall]))
    centre = np.asarray(world.faces.center, float)[:, :2].mean(axis=0)
    write_bytes_atomic(path, covered_wall_png(samples.points[wall], scorer.target[wall], panels, centre,
                                              scorer.observable[wall]))


def trajectories_text(result: dict[str, Any]) -> str:
    """A table like thesis §7.1's: one line per reconstructed image set, then the medians."""
    tw = result["target_wall"]
    lines = [f"site {result['site']}  trials {result['trials']}  seed {result['seed']}  τ {result['tau_m']:.4g} m  "
             f"reference {result['reference']}",
             f"target wall: faces {', '.join(map(str, tw['faces']))}, {tw['area_m2']:.1f} m² lit and visible, "
             f"of which {tw['observable_area_m2']:.1f} m² sunlit and in sight in the truth", "",
             f"{'trajectory':<26} {'trial':>5} {'pictures':>8} {'registered':>10} {'misplaced':>9} {'components':>10} "
             f"{'covered m²':>10} {'coverage':>8} {'of seen':>8} {'F':>5}"]

    def line(name: str, trial: str, r: dict[str, Any]) -> str:
        comp = "n/a" if r["components"] is None else f"{r['components']:g}"
        off = "n/a" if r.get("misplaced") is None else f"{r['misplaced']:g}"
        return (f"{name:<26} {trial:>5} {r['images']:>8g} {r['registered']:>10g} {off:>9} {comp:>10} "
                f"{r['covered_area_m2']:>10.1f} {r['wall_coverage']:>8.2f} {r['observable_coverage']:>8.2f} "
                f"{r['f_score']:>5.2f}")

    for r in result["trajectories"]:
        lines.append(line(f"{row_name(r)} ({r['kind']})", str(r["trial"]), r))
    for r in result["trajectories"]:
        if r["status"] != "ok":
            lines.append(f"  {row_name(r)} trial {r['trial']}: {r['status']}: {r['problem']}")
    lines.append("")
    for m in result["medians"]:
        lines.append(line(f"{row_name(m)} ({m['kind']})", "med.", m))
    lines.append(f"{result['seconds']:.0f} s")
    return "\n".join(lines)
