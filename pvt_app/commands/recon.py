"""`pvt reconstruct`, `pvt evaluate`, `pvt experiment planned-vs-random`,
`pvt experiment trajectories` and `pvt bench recon`: argument parsing and printing; the work is in the modules they call."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from pvt_app.commands.common import open_project
from pvt_app.commands.output import emit_result
from pvt_app.errors import InputError
from pvt_app.hookspecs import CommandRegister
from pvt_app.recon.reconstruct import ReconstructionError, run_reconstructor

__all__ = ["ReconstructionError", "add_commands", "run_reconstructor"]


def parse_thresholds(text: str, source: str = "--thresholds") -> tuple[float, ...]:
    try:
        values = tuple(float(x) for x in text.split(",") if x.strip())
    except ValueError:
        raise InputError(None, source, f"expected distances in metres such as 0.05,0.1,0.2, got {text!r}") from None
    if not values or min(values) <= 0:
        raise InputError(None, source, f"expected positive distances in metres, got {text!r}")
    return values


def reconstruction_text(result: dict[str, Any], out_dir: str) -> str:
    models = result.get("components", 1)
    lines = [f"route {result['route']}: {result['registered_images']} of {result['input_images']} images "
             f"registered{f' in {models} components' if models > 1 else ''}, {result['points']} points, "
             f"{result['seconds']:.1f} s"]
    align = result.get("alignment")
    if align:
        lines.append(f"alignment to the rover poses{' (largest component)' if models > 1 else ''}: "
                     f"scale {align['scale']:.4g}, residual "
                     f"{align['residual_m']:.3f} m / {align['residual_deg']:.2f}°")
        worst = max(result["images"], key=lambda im: im["position_error_m"])
        lines.append(f"worst image {worst['image']}: {worst['position_error_m']:.3f} m, "
                     f"{worst['orientation_error_deg']:.2f}°")
    refinement = result.get("refinement")
    if refinement and refinement["refined"]:
        lines.append(f"recorded poses refined by bundle adjustment (position priors σ {refinement['prior_sigma_m']} m)")
    truth = result.get("pose_error_vs_truth")
    if truth and truth["recorded_rms_m"] > 0:
        lines.append(f"pose error against the true poses: recorded {truth['recorded_rms_m']:.3f} m / "
                     f"{truth['recorded_rms_deg']:.2f}°, model {truth['model_rms_m']:.3f} m / {truth['model_rms_deg']:.2f}°")
    if result.get("problem"):
        lines.append(f"no model: {result['problem']}")
    pairs = result.get("dense_pairs", [])
    if pairs:
        used = sum(1 for p in pairs if p["points"])
        lines.append(f"dense: {used} of {len(pairs)} image pairs matched, {result['points']} points "
                     f"(sparse {result['sparse_points']})")
    lines.append(f"note: {result['dense']}")
    lines.append(f"wrote {out_dir}/points.ply, sparse.ply, sparse/, recon.json")
    return "\n".join(lines)


def reconstruct_extras(args: argparse.Namespace) -> dict[str, Any]:
    """Options passed on only when given, so a reconstructor without them still works."""
    extras: dict[str, Any] = {} if args.pose_sigma is None else {"pose_sigma_m": args.pose_sigma}
    if args.dense_fusion != "pairs" or args.min_views != 1:
        extras.update(dense_fusion=args.dense_fusion, min_views=args.min_views)
    if args.dense_max_turn is not None:
        extras["dense_max_turn_deg"] = args.dense_max_turn
    return extras


def cmd_reconstruct(args: argparse.Namespace) -> int:
    out = args.output or str(Path(args.run) / "model")
    try:
        result = run_reconstructor(args.reconstructor, args.run, out, route=args.route,
                                   num_threads=args.threads, seed=args.seed, max_features=args.max_features,
                                   dense=args.dense, dense_stride=args.dense_stride,
                                   wide_baseline=args.wide_baseline, **reconstruct_extras(args))
    except ReconstructionError as exc:
        print(f"pvt: reconstruction failed: {exc}", file=sys.stderr)
        return 1
    emit_result(result, lambda: reconstruction_text(result, out), as_json=args.json)
    return 0 if result.get("status") == "ok" else 1


def cmd_evaluate(args: argparse.Namespace) -> int:
    from pvt_app.recon.evaluate import evaluate_model, evaluation_text, read_recon

    truth = args.truth
    if truth is None:
        run = read_recon(args.model).get("run")
        truth = str(Path(run) / "truth.ply") if run else None
        if truth is None:
            raise InputError(args.model, "recon.json", "names no run; give --truth")
    result = evaluate_model(args.model, truth, parse_thresholds(args.thresholds), criterion_m=args.criterion,
                            max_position_error_m=args.max_position_error, spacing_m=args.spacing)
    emit_result(result, lambda: evaluation_text(result), as_json=args.json, output=args.output, announce=False)
    return 0


def cmd_experiment(args: argparse.Namespace) -> int:
    from pvt_app.recon.experiment import experiment_text, planned_vs_random
    from pvt_app.tasks.runner import RunnerOptions

    result = planned_vs_random(open_project(args.site), driver=args.driver, reconstructor=args.reconstructor,
                               trials=args.trials, seed=args.seed, planner=args.planner,
                               pixels=args.pixels, workdir=args.workdir, max_features=args.max_features,
                               tau_m=args.tau, progress=None if args.json else lambda m: print(m, file=sys.stderr),
                               runner=RunnerOptions.from_args(args))
    emit_result(result, lambda: experiment_text(result), as_json=args.json, output=args.output, announce=False)
    return 0


def cmd_trajectories(args: argparse.Namespace) -> int:
    from pvt_app.plugins import default_host
    from pvt_app.recon.trajectories import check_arguments, random_lights, trajectories, trajectories_text
    from pvt_app.tasks.runner import RunnerOptions

    planners = tuple(p.strip() for p in args.planners.split(",") if p.strip())
    check_arguments(planners, args.trials, args.pixels, default_host())  # before the site is opened
    lights = random_lights(args.random_light)
    result = trajectories(open_project(args.site), planners=planners, trials=args.trials, seed=args.seed,
                          pixels=args.pixels, workdir=args.workdir, max_features=args.max_features, tau_m=args.tau,
                          progress=None if args.json else lambda m: print(m, file=sys.stderr), driver=args.driver,
                          reconstructor=args.reconstructor, runner=RunnerOptions.from_args(args),
                          figure=args.figure, route=args.route, dense_fusion=args.dense_fusion,
                          dense_max_turn_deg=args.dense_max_turn, random_light=lights)
    emit_result(result, lambda: trajectories_text(result), as_json=args.json, output=args.output, announce=False)
    return 0


def cmd_bench_recon(args: argparse.Namespace) -> int:
    from pvt_app.recon.bench import bench_recon, bench_recon_text

    result = bench_recon(open_project(args.site), [int(n) for n in args.images.split(",")], args.pixels, args.repeat,
                         args.workdir, max_features=args.max_features, driver=args.driver,
                         reconstructor=args.reconstructor)
    emit_result(result, lambda: bench_recon_text(result), as_json=args.json, output=args.output, announce=False)
    return 0


def cmd_bench_trajectories(args: argparse.Namespace) -> int:
    from pvt_app.recon.bench_trajectories import (
        bench_trajectories,
        bench_trajectories_text,
        experiment_options,
    )

    options = experiment_options(args.experiment)
    counts = tuple(parse_counts(args.workers_list))
    if args.repeat < 1:
        raise InputError(None, "--repeat", f"expected at least 1, got {args.repeat}")
    plans_from = Path(args.plans_from) if args.plans_from else None
    if plans_from is not None and not (plans_from / "plans").is_dir():
        raise InputError(args.plans_from, "--plans-from", "expected an experiment's work folder (with plans/ in it)")
    result = bench_trajectories(args.site, options, counts, args.repeat, plans_from,
                                progress=None if args.json else lambda m: print(m, file=sys.stderr, flush=True))
    emit_result(result, lambda: bench_trajectories_text(result), as_json=args.json, output=args.output,
                announce=False)
    return 0


def parse_counts(text: str) -> list[int]:
    """`--workers-list`: distinct worker counts of at least 1, in the order given."""
    try:
        counts = [int(n) for n in text.split(",") if n.strip()]
    except ValueError:
        counts = []
    if not counts or min(counts) < 1 or len(set(counts)) != len(counts):
        raise InputError(None, "--workers-list", f"expected distinct worker counts such as 1,2, got {text!r}")
    return counts


def add_commands(commands: CommandRegister) -> None:
    """Register the reconstruction commands on the `pvt` parser."""
    sp = commands.add("reconstruct", cmd_reconstruct, "build a 3D model from a rover run (pycolmap), in the site frame")
    sp.add_argument("run", help="a run directory written by `pvt simulate`")
    sp.add_argument("-o", "--output", help="model directory (default RUN/model); replaced if it exists")
    sp.add_argument("--route", choices=("sfm", "sfm-priors", "known-poses"), default="sfm",
                    help="sfm: incremental mapping, each model aligned to the rover poses; sfm-priors: the same "
                         "with the recorded positions as pose priors of the mapper (site frame, metric scale); "
                         "known-poses: triangulate from the rover's recorded poses (--pose-sigma: and refine "
                         "them by bundle adjustment)")
    sp.add_argument("--pose-sigma", type=float, metavar="M",
                    help="σ (m) of the recorded positions, held as priors (known-poses: refine the recorded "
                         "poses by bundle adjustment with this σ; by default they are used as they are. "
                         "sfm-priors: the mapper's priors; default the run's pose_noise.position_m, else 1%% of "
                         "the positions' spread)")
    sp.add_argument("--reconstructor", default="colmap", help="reconstructor plugin (default colmap)")
    sp.add_argument("--max-features", type=int, default=4096, help="SIFT features per image (default 4096)")
    sp.add_argument("--threads", type=int, default=2, help="threads (default 2, for reproducibility)")
    sp.add_argument("--seed", type=int, default=0)
    sp.add_argument("--no-dense", dest="dense", action="store_false",
                    help="stop at the sparse model (no semi-global matching of image pairs)")
    sp.add_argument("--dense-fusion", choices=("pairs", "multi-view"), default="pairs",
                    help="pairs: each pair's points, merged one per voxel (default); multi-view: a pair's point is "
                         "kept only when other images' depth maps agree with it")
    sp.add_argument("--min-views", type=int, default=1,
                    help="multi-view: other images that must agree with a point (default 1)")
    sp.add_argument("--dense-max-turn", type=float, metavar="DEG",
                    help="match a pair only when neither camera turns more than DEG to rectify it, i.e. its "
                         "baseline is at least 90 − DEG degrees off the line of sight (colmap: default 45)")
    sp.add_argument("--dense-stride", type=int, default=1,
                    help="keep every Nth dense pixel each way (default 1: all)")
    sp.add_argument("--wide-baseline", action="store_true",
                    help="affine-adapted, domain-size-pooled SIFT and guided matching, for pictures taken far "
                         "apart in angle (slower)")
    sp.add_argument("--json", action="store_true")

    sp = commands.add("evaluate", cmd_evaluate, "score a model against the truth terrain (precision, recall, F, voxels, faces)")
    sp.add_argument("model", help="a model directory written by `pvt reconstruct`")
    sp.add_argument("--truth", help="truth mesh (default: the run's truth.ply)")
    sp.add_argument("--thresholds", default="0.05,0.1,0.2", help="distances in metres (default 0.05,0.1,0.2)")
    sp.add_argument("--criterion", type=float,
                    help="a face is reconstructed when half its truth surface is within this many metres of a "
                         "model point (default 2 × the largest threshold)")
    sp.add_argument("--max-position-error", type=float, default=1.0,
                    help="flag registered images farther than this (m) from the rover's record (default 1)")
    sp.add_argument("--spacing", type=float, default=0.07,
                    help="truth surface sampling (m; default 0.07, at most half the 0.2 m voxel)")
    sp.add_argument("--json", action="store_true")
    sp.add_argument("-o", "--output", help="also write the JSON here")

    commands.add("experiment", None, "experiments of the thesis (§7.1, §7.2)")
    sp = commands.add("planned-vs-random", cmd_experiment, "thesis §7.2: each face's planned pair vs random pairs",
                      group="experiment")
    sp.add_argument("site", help="site file or built-in name")
    sp.add_argument("--trials", type=int, default=10, help="random pairs per face (default 10)")
    sp.add_argument("--planner", default="tointrep")
    _experiment_arguments(sp, "3D resolution τ (m); a face is reconstructed when half its truth surface is within "
                          "2τ of a model point (default: see docs/experiments.md)",
                          "keep runs and models here (default a temporary folder); finished reconstructions are "
                          "kept in WORKDIR/tasks and a rerun resumes from them")

    _trajectories_command(commands)

    bp = commands.add("recon", cmd_bench_recon, "reconstruction time for N images of a simulated run", group="bench")
    bp.add_argument("--site", default="simple-pit")
    bp.add_argument("--images", default="16,32", help="image counts (default 16,32)")
    bp.add_argument("--pixels", default="1024x768")
    bp.add_argument("--repeat", type=int, default=1, help="runs per count; medians are reported")
    bp.add_argument("--max-features", type=int, default=4096)
    bp.add_argument("--workdir")
    _backend_arguments(bp)
    bp.add_argument("--json", action="store_true")
    bp.add_argument("-o", "--output")
    bt = commands.add("trajectories", cmd_bench_trajectories, "wall time of `pvt experiment trajectories` on one "
                      "worker against more, each run a whole process in a fresh work folder", group="bench")
    bt.add_argument("site", help="site file or built-in name")
    bt.add_argument("--experiment", default="", metavar="OPTIONS",
                    help="the experiment's options, one string (e.g. \"--planners tointrep,greedy --pixels 320x240\"); "
                         "the bench sets --workers, --workdir and the output")
    bt.add_argument("--workers-list", default="1,2", help="worker counts, run in turn each round (default 1,2)")
    bt.add_argument("--repeat", type=int, default=3, help="rounds; medians are reported (default 3)")
    bt.add_argument("--plans-from", metavar="WORKDIR",
                    help="seed every run's work folder with the plans kept in this earlier --workdir, so every "
                         "run reconstructs the same pictures")
    bt.add_argument("--json", action="store_true")
    bt.add_argument("-o", "--output")


def _trajectories_command(commands: CommandRegister) -> None:
    from pvt_app.recon.trajectories import DEFAULT_PLANNERS

    sp = commands.add("trajectories", cmd_trajectories, "thesis §7.1: whole planned, greedy and random image sets "
                      "reconstructed and scored on one truth", group="experiment")
    sp.add_argument("site", help="site file or built-in name")
    sp.add_argument("--planners", default=",".join(DEFAULT_PLANNERS),
                    help="comma list of planner specs such as ils:iterations=200; the first is the reference "
                         f"(default {','.join(DEFAULT_PLANNERS)})")
    sp.add_argument("--trials", type=int, default=1, help="random image sets, and plans of seed + trial (default 1)")
    sp.add_argument("--figure", metavar="PATH.png", help="write the covered wall of trial 0 of each trajectory")
    sp.add_argument("--route", choices=("sfm", "sfm-priors", "known-poses"), default="sfm",
                    help="the reconstructor's route for every image set, as `pvt reconstruct --route` (default sfm)")
    sp.add_argument("--dense-fusion", choices=("pairs", "multi-view"), default="pairs",
                    help="the dense step's fusion, as `pvt reconstruct --dense-fusion` (default pairs)")
    sp.add_argument("--dense-max-turn", type=float, metavar="DEG",
                    help="the dense step's rectification limit, as `pvt reconstruct --dense-max-turn` "
                         "(default the reconstructor's)")
    sp.add_argument("--random-light", default="lit,any",
                    help="random image sets: of faces lit in their division (lit), of any visible face in sun "
                         "or shade, as the thesis's random photographs were (any), or one of each (default lit,any)")
    _experiment_arguments(sp, "3D resolution τ (m): a sample is covered within 2τ of the model (default: the "
                          "site's camera.target_resolution_m, else eq. 4.1)",
                          "keep plans, runs and models here (default a temporary folder); finished renders and "
                          "reconstructions are kept in WORKDIR/tasks and a rerun resumes from them")


def _experiment_arguments(sp: argparse.ArgumentParser, tau_help: str, workdir_help: str) -> None:
    """What both experiments take: seed, picture size, features, τ, work folder, the
    backends, the output and the task runner."""
    from pvt_app.tasks.runner import add_runner_arguments

    sp.add_argument("--seed", type=int, default=1)
    sp.add_argument("--pixels", help="WIDTHxHEIGHT (default the site camera's)")
    sp.add_argument("--max-features", type=int, default=4096)
    sp.add_argument("--tau", type=float, help=tau_help)
    sp.add_argument("--workdir", help=workdir_help)
    _backend_arguments(sp)
    sp.add_argument("--json", action="store_true")
    sp.add_argument("-o", "--output", help="also write the JSON here")
    add_runner_arguments(sp)


def _backend_arguments(sp: argparse.ArgumentParser) -> None:
    """`--driver` and `--reconstructor`: plugins of the host, chosen by name."""
    sp.add_argument("--driver", default="sim",
                    help="rover driver that takes the pictures (default sim); it must render views off the plan "
                         "and give its truth mesh")
    sp.add_argument("--reconstructor", default="colmap", help="reconstructor plugin (default colmap)")
