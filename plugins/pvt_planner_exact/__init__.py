"""The `exact` planner (DESIGN §7): a CP-SAT model of the OPTWIND that returns the optimum, or
its best plan with a proven bound, so that heuristics' gaps are measured, not guessed.

The formulation, its integer scaling and what it leaves out are in `model.py`. The plan's
`meta` says how far the search got: `status` (OPTIMAL, FEASIBLE, INFEASIBLE, UNKNOWN),
`objective_J`, `bound_J` and `gap_pct`.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import replace
from typing import Any

from ortools.sat.python import cp_model

from pvt_app.errors import InputError, PlanError
from pvt_app.hookspecs import Register, hookimpl
from pvt_app.optwind.contract import Option, PlannerPlugin, PlanRequest
from pvt_app.optwind.instance import Instance
from pvt_app.optwind.plan import Plan, Stop
from pvt_app.optwind.value import score_plan

from .model import ExactModel

DEFAULT_TIME_LIMIT_S = 60.0
DEFAULT_WARM_START = "greedy"
MIN_SOLVE_S = 0.5  # even past the limit, time to read the warm start back as a solution
# Building the model is quadratic in nodes and does not watch the clock: on fig-3-5-pit
# (1,200 nodes) it took minutes against a 30 s limit. A few hundred nodes is what it is for.
DEFAULT_MAX_NODES = 600


class ExactPlanner:
    name = "exact"
    description = "CP-SAT (OR-Tools) model: the optimum, or the best plan found with a proven bound."
    options: tuple[Option, ...] = (
        Option("workers", int, 1, "CP-SAT workers; 1 is deterministic, more search in parallel and may differ run to run",
               minimum=1, maximum=64),
        Option("max_nodes", int, DEFAULT_MAX_NODES, "refuse instances with more nodes than this", minimum=1),
        Option("warm_start", str, DEFAULT_WARM_START,
               "planner whose plan seeds the search ('' for none); its time counts against the limit"),
    )

    def plan(self, instance: Instance, request: PlanRequest) -> Plan:
        clock = time.perf_counter()
        limit = int(request.options.get("max_nodes", DEFAULT_MAX_NODES))
        if len(instance.nodes) > limit:
            raise PlanError(
                f"exact: the instance has {len(instance.nodes)} nodes, more than max_nodes={limit}; "
                "use greedy, tointrep or ils, or raise max_nodes"
            )
        model = ExactModel(instance, request.locked)
        warm = _warm_start(instance, request)
        hinted = warm is not None and model.hint(warm.stops)
        solver = _solver(request, time.perf_counter() - clock)
        with _stop_when_cancelled(solver, request.cancelled):
            status = solver.solve(model.model, _Progress(request, model.units))
        meta = _meta(solver, status, model, request.options.get("warm_start") if hinted else None)
        stops: tuple[Stop, ...] = ()
        meta["plan_from"] = "cp-sat"
        if status in (cp_model.OPTIMAL, cp_model.FEASIBLE):
            stops = without_idle_images(instance, model.stops(solver))
        elif warm is not None and score_plan(instance, warm).feasible:
            # CP-SAT ran out of time before it even read the hint back (a large model on a
            # loaded machine): the warm start is still the best plan known, so return it.
            stops, meta["plan_from"] = warm.stops, "warm start (CP-SAT found no solution in time)"
        return Plan(stops, planner=self.name, meta=meta)


def _solver(request: PlanRequest, spent_s: float) -> cp_model.CpSolver:
    """A solver for what is left of the time limit once the model and warm start are built."""
    solver = cp_model.CpSolver()
    params = solver.parameters
    left = float(request.time_limit_s or DEFAULT_TIME_LIMIT_S) - spent_s
    params.max_time_in_seconds = max(left, MIN_SOLVE_S)
    params.num_workers = workers = int(request.options.get("workers", 1))
    params.random_seed = int(request.seed) % (2**31)
    # One worker: interleave the portfolio (LNS included) in one thread, deterministically;
    # without it a single worker runs one plain search and rarely improves a warm start.
    # There max_lp's long tasks hold the thread for seconds at a time: leave it out.
    params.interleave_search = workers == 1
    if workers == 1:
        params.ignore_subsolvers.append("max_lp")
    # On a few hundred nodes (tens of thousands of arcs) probing, symmetry detection and
    # repeated presolve cost seconds and buy little (measured on pit-24).
    params.cp_model_probing_level = 0
    params.symmetry_level = 0
    params.max_presolve_iterations = 1
    return solver


def _meta(solver: cp_model.CpSolver, status: Any, model: ExactModel, warm: str | None) -> dict[str, Any]:
    meta: dict[str, Any] = {
        "status": solver.status_name(status),
        "nodes": len(model.route.nodes),
        "arcs": len(model.arcs),
        "views": len(model.view_vars),
        "warm_start": warm,
        "wall_s": round(solver.wall_time, 3),
    }
    if status in (cp_model.OPTIMAL, cp_model.FEASIBLE):
        objective = solver.objective_value / model.units
        bound = max(solver.best_objective_bound / model.units, objective)
        meta.update(objective_J=objective, bound_J=bound,
                    gap_pct=100.0 * (bound - objective) / bound if bound > 0 else 0.0)
    return meta


class _Progress(cp_model.CpSolverSolutionCallback):
    """Reports each better plan's J; stops the search when the caller cancels."""

    def __init__(self, request: PlanRequest, units: int) -> None:
        super().__init__()
        self.request, self.units = request, units

    def on_solution_callback(self) -> None:
        if self.request.progress:
            best, bound = self.objective_value / self.units, self.best_objective_bound / self.units
            self.request.progress(best, f"J {best:g}, bound {bound:g}")
        if self.request.cancelled and self.request.cancelled():
            self.stop_search()


@contextmanager
def _stop_when_cancelled(solver: cp_model.CpSolver, cancelled: Callable[[], bool] | None) -> Iterator[None]:
    """Poll `cancelled` while the solver runs: the search may go long without a solution."""
    if cancelled is None:
        yield
        return
    done = threading.Event()

    def watch() -> None:
        while not done.wait(0.1):
            if cancelled():
                solver.stop_search()
                return

    watcher = threading.Thread(target=watch, name="exact-cancel", daemon=True)
    watcher.start()
    try:
        yield
    finally:
        done.set()
        watcher.join()


def _warm_start(instance: Instance, request: PlanRequest) -> Plan | None:
    """The plan of the planner named by `warm_start`; None for '' (or the default greedy
    when it is blocked). A name that is not installed is an InputError."""
    name = str(request.options.get("warm_start", "") or "")
    if not name or name == "exact":
        return None
    from pvt_app.planning.run import with_defaults

    planner = request.planners.get(name)  # the planners of the host that called this one
    if planner is None:
        if name == DEFAULT_WARM_START:
            return None
        known = ", ".join(sorted(request.planners)) or "none"
        raise InputError(None, "exact: option warm_start", f"unknown planner {name!r}; installed: {known}")
    sub = PlanRequest(with_defaults(planner, {}), request.start, request.seed,
                      request.time_limit_s, None, request.cancelled, request.locked, request.planners)
    try:
        return planner.plan(instance, sub)
    except PlanError:
        return None


def without_idle_images(instance: Instance, stops: tuple[Stop, ...]) -> tuple[Stop, ...]:
    """Drop images (and then stops) that the value function says add nothing.

    The model is free to take an image that earns nothing; taking fewer only makes the rover
    earlier, so the plan stays feasible, and each removal is kept only if J is unchanged.
    """
    best = score_plan(instance, Plan(stops)).J
    current = list(stops)
    for i in range(len(current)):
        if current[i].locked:
            continue
        for face in list(current[i].faces):
            trial = list(current)
            faces = list(trial[i].faces)
            faces.remove(face)
            trial[i] = replace(trial[i], faces=tuple(faces))
            if _same_value(instance, trial, best):
                current = trial
    kept = [s for s in current if s.faces or s.locked]
    return tuple(kept) if _same_value(instance, kept, best) else tuple(current)


def _same_value(instance: Instance, stops: list[Stop], target: float) -> bool:
    score = score_plan(instance, Plan(tuple(stops)))
    earned = score.J
    return score.feasible and earned >= target - 1e-9


@hookimpl
def pvt_register_planners(register: Register[PlannerPlugin]) -> None:
    register(ExactPlanner())
