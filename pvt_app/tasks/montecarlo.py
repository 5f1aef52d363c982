"""`pvt rehearse PLAN --monte-carlo N`: the plan executed N times with faults drawn at
random, no pictures rendered; the distribution of the value achieved beside eq. 3.11's
expected value.

Each trial walks the plan with the schedule rules and earns what `PlanWalk` (the value
function's own walk) gives for the views actually taken. Fault models:

- `rover-loss` — the failure model eq. 3.9–3.12 assumes: the rover is lost once, for
  good, at a mission time T ~ Exp(λt per hour) or a driven distance D ~ Exp(λd per metre),
  whichever comes first (T and D independent). A view at time t_i after δ_i metres is taken
  when T > t_i and D > δ_i, with probability exp(−λt·t_i)·exp(−λd·δ_i): eq. 3.11's weight,
  so the mean achieved value converges to the expected value.
- `image-loss` — each picture is lost on its own with that same probability
  1 − exp(−λt·t_i − λd·δ_i) and the rover goes on; a lost picture is no earlier view for a
  later stereo pair, and a later view may earn what the lost one would have. Eq. 3.11 does
  not model this, and the difference is the point.
- `--drive-noise CV` (either model): each leg takes its planned time × (1 + CV·ε), ε
  standard normal (no faster than instantly); a view whose window has closed when the rover
  gets there is not taken. Sites give no drive-time noise, so none unless asked for.

Trials run as tasks of `CHUNK` trials each on the task runner, each chunk with its own seed
(from the command's seed and the chunk's index), so the numbers do not depend on how many
workers there are.
"""

from __future__ import annotations

import argparse
import math
import time
from pathlib import Path
from typing import Any

import numpy as np

from pvt_app.tasks.inputs import SiteBundle, cached_world, site_bundle
from pvt_app.tasks.runner import ResultStore, RunnerOptions, Task, add_runner_arguments, run_tasks, task_key

FAULT_MODELS = ("rover-loss", "image-loss")
CHUNK = 500  # trials per task
Z95 = 1.959963984540054


def achieved_J(inst: Any, plan: Any, rng: np.random.Generator, model: str, drive_cv: float) -> float:
    """J of one execution of `plan` with faults drawn from `rng` (see the module docstring)."""
    from pvt_app.optwind.value import PlanWalk

    lam_t, lam_d = inst.spec.failure.lambda_t_per_h, inst.spec.failure.lambda_d_per_m
    lost_at_h = rng.exponential(1.0 / lam_t) if lam_t > 0 and model == "rover-loss" else math.inf
    lost_at_m = rng.exponential(1.0 / lam_d) if lam_d > 0 and model == "rover-loss" else math.inf
    walk = PlanWalk(inst)
    for stop in plan.stops:
        node = inst.nodes[stop.node]
        before = walk.clock
        walk.drive_to(node.position, "")
        if drive_cv > 0:
            walk.clock = before + (walk.clock - before) * max(0.0, 1.0 + drive_cv * rng.standard_normal())
        start = max(walk.clock, node.open_s)
        for k, face in enumerate(stop.faces):
            t = start + k * node.service_s
            if t >= lost_at_h * 3600.0 or walk.driven >= lost_at_m:
                return float(walk.earned.sum())  # the rover is gone: nothing more is earned
            if t > node.close_s + 1e-9:
                continue  # late: the window closed before this picture
            if model == "image-loss" and rng.random() >= math.exp(-lam_t * t / 3600.0 - lam_d * walk.driven):
                continue  # this picture lost; the rover goes on
            walk.view(stop.node, face, t)
        walk.clock = start + len(stop.faces) * node.service_s
    return float(walk.earned.sum())


def trials_task(bundle: SiteBundle, plan_doc: dict[str, Any], start: int | None, model: str, drive_cv: float,
                seed: int, chunk: int, trials: int) -> dict[str, Any]:
    """`trials` executions (chunk `chunk` of the command's seed): their J values."""
    from pvt_app.optwind.plan import plan_from_dict
    from pvt_app.planning.run import with_start

    _, inst = cached_world(bundle)
    inst = with_start(inst, start)
    plan = plan_from_dict(plan_doc, inst)
    rng = np.random.default_rng(np.random.SeedSequence([seed, chunk]))
    return {"J": [achieved_J(inst, plan, rng, model, drive_cv) for _ in range(trials)]}


def monte_carlo(site: str, plan_path: str, start: int | None, n: int, model: str, drive_cv: float, seed: int,
                out: Path, options: RunnerOptions) -> dict[str, Any]:
    """Run the trials on the runner and summarise them against eq. 3.11."""
    from pvt_app.files.atomic import read_json
    from pvt_app.optwind.plan import plan_from_dict
    from pvt_app.optwind.value import score_plan
    from pvt_app.planning.run import with_start

    clock = time.perf_counter()
    bundle = site_bundle(site)
    plan_doc = read_json(plan_path)
    _, inst = cached_world(bundle)
    inst = with_start(inst, start)
    score = score_plan(inst, plan_from_dict(plan_doc, inst, str(plan_path)))
    sizes = [min(CHUNK, n - i) for i in range(0, n, CHUNK)]
    tasks = [Task(task_key("montecarlo", bundle.hash, plan_doc, start, model, drive_cv, seed, k, size),
                  trials_task, (bundle, plan_doc, start, model, drive_cv, seed, k, size), f"chunk {k}")
             for k, size in enumerate(sizes)]
    values = np.array([j for r in run_tasks(tasks, ResultStore(out), options, "monte carlo") for j in r["J"]])
    return summarise(values, score, model, drive_cv, seed) | {"site": site, "plan": str(plan_path),
                                                             "seconds": time.perf_counter() - clock}


def summarise(values: np.ndarray, score: Any, model: str, drive_cv: float, seed: int) -> dict[str, Any]:
    """Mean achieved value with its 95 % interval (normal approximation), percentiles, and
    eq. 3.11's expected value; percentages of J_max."""
    pct = 100.0 * values / score.J_max if score.J_max > 0 else np.zeros_like(values)
    mean = float(pct.mean())
    half = Z95 * float(pct.std(ddof=1)) / math.sqrt(len(pct)) if len(pct) > 1 else math.inf
    expected = score.expected_value_pct
    return {
        "trials": int(len(pct)), "fault_model": model, "drive_noise_cv": drive_cv, "seed": seed,
        "planned_value_pct": score.value_pct, "expected_value_pct": expected,
        "mc_mean_value_pct": mean, "mc_ci95_pct": [mean - half, mean + half], "mc_ci95_half_width_pct": half,
        "difference_pct": mean - expected, "expected_within_ci": bool(abs(mean - expected) <= half),
        "percentiles_pct": {str(q): float(np.percentile(pct, q)) for q in (5, 25, 50, 75, 95)},
        "histogram": _histogram(pct),
    }


def _histogram(pct: np.ndarray) -> dict[str, list[float]]:
    counts, edges = np.histogram(pct, bins=10, range=(0.0, max(100.0, float(pct.max(initial=0.0)))))
    return {"edges_pct": [float(e) for e in edges], "counts": [int(c) for c in counts]}


def monte_carlo_text(r: dict[str, Any]) -> str:
    lo, hi = r["mc_ci95_pct"]
    noise = f", drive-time noise CV {r['drive_noise_cv']:g}" if r["drive_noise_cv"] else ""
    verdict = "within" if r["expected_within_ci"] else "outside"
    lines = [f"{r['trials']} executions of {r['plan']} on {r['site']}, faults: {r['fault_model']}{noise}, seed {r['seed']}",
             f"planned value          {r['planned_value_pct']:7.2f} %",
             f"expected value (3.11)  {r['expected_value_pct']:7.2f} %",
             f"Monte Carlo mean       {r['mc_mean_value_pct']:7.2f} %  95% CI [{lo:.2f}, {hi:.2f}]",
             f"difference             {r['difference_pct']:+7.2f} %  (eq. 3.11 {verdict} the interval)",
             "percentiles  " + "  ".join(f"p{q} {v:.1f}" for q, v in r["percentiles_pct"].items()),
             "achieved value %   trials"]
    h = r["histogram"]
    top = max(h["counts"]) or 1
    for a, b, c in zip(h["edges_pct"], h["edges_pct"][1:], h["counts"]):
        lines.append(f"{a:6.1f} – {b:6.1f}  {c:7d} {'#' * round(40 * c / top)}")
    lines.append(f"{r['seconds']:.1f} s")
    return "\n".join(lines)


def add_monte_carlo_arguments(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("Monte Carlo rehearsal")
    g.add_argument("--monte-carlo", type=int, metavar="N", help="execute the plan N times with random faults "
                   "(no rendering): achieved value against eq. 3.11's expected value")
    g.add_argument("--fault-model", choices=FAULT_MODELS, default="rover-loss",
                   help="rover-loss: lost for good at the site's failure rates (eq. 3.11's model, the default); "
                        "image-loss: each picture lost on its own at the same rates")
    g.add_argument("--drive-noise", type=float, default=0.0, metavar="CV",
                   help="relative standard deviation of each leg's drive time (default 0)")
    g.add_argument("--seed", type=int, default=0, help="seed of the fault draws (default 0)")
    g.add_argument("-o", "--out", metavar="DIR", help="finished trial chunks (a rerun resumes); default: not kept")
    g.add_argument("--json", action="store_true", help="the summary as JSON; no progress")
    add_runner_arguments(p)
