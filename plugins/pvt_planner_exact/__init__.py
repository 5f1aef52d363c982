"""The `exact` planner (DESIGN §7): a CP-SAT model of the OPTWIND that returns the optimum, or
its best plan with a proven bound, so that heuristics' gaps are measured, not guessed.

The formulation, its integer scaling and what it leaves out are in `model.py`. The plan's
`meta` says how far the search got: `status` (OPTIMAL, FEASIBLE, INFEASIBLE, UNKNOWN),
`objective_J`, `bound_J` and `gap_pct`. `bound_J` holds for every plan DESIGN §6 allows,
revisits included; OPTIMAL means optimal among all of them.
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
from pvt_app.optwind.bounds import Bound, best_bound, gap_pct, routing_free, visit_once_suffices
from pvt_app.optwind.contract import Option, PlannerPlugin, PlanRequest
from pvt_app.optwind.instance import Instance
from pvt_app.optwind.plan import Plan, Stop
from pvt_app.optwind.value import score_plan

from .model import ExactModel, OutOfTime
from .revisits import Copies, order_copies, with_copies

DEFAULT_TIME_LIMIT_S = 60.0
DEFAULT_WARM_START = "ils"
WARM_SHARE = 0.25  # of the time limit, at most, for the warm start
WARM_ILS_ITERATIONS = 300  # an iteration budget keeps the warm start (and so exact) reproducible
MIN_SOLVE_S = 0.5  # even past the limit, time to read the warm start back as a solution
# Building the model is quadratic in nodes (it stops when the clock runs out, returning the
# best plan known, but then it proves nothing): a few hundred nodes is what it is for; on
# fig-3-5-pit (1,200 nodes) the build alone took minutes.
DEFAULT_MAX_NODES = 600
LARGE_PLANNER = "ils"  # its plan above max_nodes
REVISIT_BOUND_S = 5.0  # bounds.best_bound's time when the model's own bound does not hold
BOUND_SHARE = 0.25  # of the time limit, at most, for that bound when it is sought first


class ExactPlanner:
    name = "exact"
    description = "CP-SAT (OR-Tools) model: the optimum, or the best plan found with a proven bound."
    options: tuple[Option, ...] = (
        Option("workers", int, 1, "CP-SAT workers; 1 is deterministic, more search in parallel and may differ run to run",
               minimum=1, maximum=64),
        Option("max_nodes", int, DEFAULT_MAX_NODES, "refuse instances with more nodes than this", minimum=1),
        Option("warm_start", str, DEFAULT_WARM_START,
               "planner whose plan seeds the search ('' for none); its time counts against the limit"),
        Option("above_max_nodes", str, "bound",
               "above max_nodes: 'bound' returns ils's plan (half the time) with a bound proved by "
               "the path relaxation (the other half); 'refuse' refuses", choices=("bound", "refuse")),
    )

    def plan(self, instance: Instance, request: PlanRequest) -> Plan:
        clock = _now()
        limit = int(request.options.get("max_nodes", DEFAULT_MAX_NODES))
        if len(instance.nodes) > limit:
            if request.options.get("above_max_nodes", "bound") == "refuse" or request.locked:
                raise PlanError(
                    f"exact: the instance has {len(instance.nodes)} nodes, more than max_nodes={limit}; "
                    "use greedy, tointrep or ils, or raise max_nodes"
                )
            return self._beyond_the_model(instance, request, clock)
        copies = None
        if not request.locked and not visit_once_suffices(instance):
            copies = with_copies(instance, limit)
        warm = _warm_start(instance, request)
        known = None
        if copies is None and not visit_once_suffices(instance):
            # the model's own bound will not cover revisits: seek one that does first, and
            # where the warm start already meets it, that is the proof (no search needed)
            known = _bound_first(instance, request, warm)
            if known.witness and (warm is None or _value(instance, Plan(known.witness)) > _value(instance, warm)):
                warm = Plan(known.witness, planner="walk search")  # the walk the bound came from
            if warm is not None and _value(instance, warm) >= known.J - 1e-9:
                return _met_by(instance, request, warm, known, clock)
        try:
            model = ExactModel(copies.instance if copies else instance, request.locked, _build_stop(request, clock))
            if copies is not None:
                order_copies(model, copies)
        except OutOfTime:
            return _best_known(instance, request, warm, known, copies, clock,
                               "the time ran out while building the CP-SAT model")
        seed = None if warm is None else (copies.there(warm.stops) if copies else warm.stops)
        hinted = seed is not None and model.hint(seed)
        if _build_stop(request, clock)():
            # the build ended inside the limit's last half second (or the caller cancelled):
            # a search that short on a model this large does not even read the hint back
            return _best_known(instance, request, warm, known, copies, clock,
                               "no time was left for a CP-SAT search once the model was built")
        solver = _solver(request, _now() - clock)
        with _stop_when_cancelled(solver, request.cancelled):
            status = solver.solve(model.model, _Progress(request, model.units))
        meta = _meta(solver, status, model, request.options.get("warm_start") if hinted else None)
        meta["revisits"] = _revisits_note(instance, copies)
        if "bound_J" in meta:
            if copies is None and not visit_once_suffices(instance):
                meta["bound_J"] = _bound_with_revisits(instance, meta, meta["objective_J"], meta["bound_J"], known)
            else:  # both bounds hold for every plan: keep the tighter
                meta["bound_J"] = max(min(meta["bound_J"], routing_free(instance).J), meta["objective_J"])
            _proved_by_bound(meta)
        stops: tuple[Stop, ...] = ()
        meta["plan_from"] = "cp-sat"
        if status in (cp_model.OPTIMAL, cp_model.FEASIBLE):
            found = model.stops(solver)
            stops = without_idle_images(instance, copies.back(found) if copies else found)
        elif warm is not None and score_plan(instance, warm).feasible:
            # CP-SAT ran out of time before it even read the hint back (a large model on a
            # loaded machine): the warm start is still the best plan known, so return it.
            stops, meta["plan_from"] = warm.stops, "warm start (CP-SAT found no solution in time)"
            _bound_beside(meta, instance, warm, known)
        return Plan(stops, planner=self.name, meta=meta)

    def _beyond_the_model(self, instance: Instance, request: PlanRequest, clock: float) -> Plan:
        """Too many nodes for the route model (building it is quadratic: in the time limit it
        would prove nothing): the best plan ils finds in half the time, and a bound over every
        plan from bounds.best_bound in the rest. OPTIMAL only when the two meet."""
        limit = float(request.time_limit_s or DEFAULT_TIME_LIMIT_S)
        plan = _sub_plan(instance, request, LARGE_PLANNER, limit / 2)
        J = score_plan(instance, plan).J if plan is not None and score_plan(instance, plan).feasible else 0.0
        left = limit - (_now() - clock)
        bound = best_bound(instance, max(left, MIN_SOLVE_S), lower_J=J)
        bound_J = max(bound.J, J)
        meta: dict[str, Any] = {
            "status": "OPTIMAL" if bound_J - 1e-9 <= J else "FEASIBLE",
            "nodes": len(instance.nodes),
            "objective_J": J, "bound_J": bound_J, "gap_pct": gap_pct(J, bound_J),
            "bound_source": bound.source,
            "plan_from": f"{LARGE_PLANNER} (the instance has more than max_nodes nodes: no CP-SAT route model)",
            "wall_s": round(_now() - clock, 3),
        }
        stops = plan.stops if plan is not None and J > 0 else ()
        return Plan(stops, planner=self.name, meta=meta)


def _now() -> float:
    """The planner's clock (one place, so that tests can move it)."""
    return time.perf_counter()


def _build_stop(request: PlanRequest, clock: float) -> Callable[[], bool]:
    """When the model build must give up: once too little of the limit is left for the
    solver to read a plan back (MIN_SOLVE_S), or when the caller cancels."""
    deadline = clock + float(request.time_limit_s or DEFAULT_TIME_LIMIT_S) - MIN_SOLVE_S
    cancelled = request.cancelled
    return lambda: _now() > deadline or (cancelled is not None and cancelled())


def _best_known(instance: Instance, request: PlanRequest, warm: Plan | None, known: Bound | None,
                copies: Copies | None, clock: float, why: str) -> Plan:
    """No CP-SAT search ran (`why`): the best plan known (the warm start, or the walk the
    bound came from), beside the best bound known that holds for every plan. OPTIMAL only
    where the plan meets that bound."""
    plan = warm if warm is not None and score_plan(instance, warm).feasible else None
    meta: dict[str, Any] = {
        "status": "UNKNOWN", "status_note": f"no CP-SAT search: {why}", "nodes": len(instance.nodes),
        "warm_start": None if plan is None else (plan.planner or request.options.get("warm_start")),
        "revisits": _revisits_note(instance, copies),
        "plan_from": f"warm start ({why})" if plan is not None else f"nothing ({why}, and no warm start)",
    }
    _bound_beside(meta, instance, plan, known)
    meta["wall_s"] = round(_now() - clock, 3)
    stops = without_idle_images(instance, plan.stops) if plan is not None else ()
    return Plan(stops, planner="exact", meta=meta)


def _bound_beside(meta: dict[str, Any], instance: Instance, plan: Plan | None, known: Bound | None) -> None:
    """A plan CP-SAT did not find: its value and a bound over every plan (`known`, else the
    routing-free one, which costs no search); OPTIMAL where they meet (a proof)."""
    J = 0.0 if plan is None else _value(instance, plan)
    bound = known if known is not None else routing_free(instance)
    meta.update(objective_J=J, bound_J=max(bound.J, J), gap_pct=gap_pct(J, max(bound.J, J)), bound_source=bound.source)
    if J >= bound.J - 1e-9:
        meta["status"] = "OPTIMAL"
        meta["status_note"] = "the plan meets an upper bound over every plan (pvt_app.optwind.bounds)"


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


def _proved_by_bound(meta: dict[str, Any]) -> None:
    """The gap to the bound, and OPTIMAL when the plan meets a bound CP-SAT did not prove."""
    meta["gap_pct"] = gap_pct(meta["objective_J"], meta["bound_J"])
    if meta["status"] == "FEASIBLE" and meta["objective_J"] >= meta["bound_J"] - 1e-9:
        meta["status"] = "OPTIMAL"
        meta["status_note"] = "the plan meets an upper bound over every plan (pvt_app.optwind.bounds)"


def _value(instance: Instance, plan: Plan) -> float:
    score = score_plan(instance, plan)
    return score.J if score.feasible else 0.0


def _bound_first(instance: Instance, request: PlanRequest, warm: Plan | None) -> Bound:
    """A bound over every plan (bounds.best_bound) in at most BOUND_SHARE of the limit."""
    limit = float(request.time_limit_s or DEFAULT_TIME_LIMIT_S) * BOUND_SHARE
    return best_bound(instance, max(limit, MIN_SOLVE_S), lower_J=0.0 if warm is None else _value(instance, warm))


def _met_by(instance: Instance, request: PlanRequest, warm: Plan, bound: Bound, clock: float) -> Plan:
    """The warm start meets a bound over every plan: it is optimal, proven without a search."""
    J = _value(instance, warm)
    if request.progress:
        request.progress(J, f"J {J:g}, bound {bound.J:g}")
    meta: dict[str, Any] = {
        "status": "OPTIMAL", "nodes": len(instance.nodes),
        "warm_start": warm.planner or request.options.get("warm_start"),
        "objective_J": J, "bound_J": max(bound.J, J), "gap_pct": 0.0, "bound_source": bound.source,
        "status_note": "the warm start meets an upper bound over every plan (pvt_app.optwind.bounds)",
        "revisits": _revisits_note(instance, None), "plan_from": "warm start (proven optimal by the bound)",
        "wall_s": round(_now() - clock, 3),
    }
    return Plan(without_idle_images(instance, warm.stops), planner="exact", meta=meta)


def _revisits_note(inst: Instance, copies: Copies | None) -> str:
    if copies is not None:
        return f"modelled: {len(copies.original)} node copies for {len(inst.nodes)} nodes"
    if visit_once_suffices(inst):
        return "not needed: no plan earns more by coming back to a node"
    return "not modelled (too many copies, or locked stops): bound_J comes from pvt_app.optwind.bounds"


def _bound_with_revisits(inst: Instance, meta: dict[str, Any], objective: float, once: float,
                         known: Bound | None = None) -> float:
    """The model stops at each node once, so its bound covers only such plans when a revisit
    could earn more (bounds.visit_once_suffices): report that one as `bound_visit_once_J`,
    and as `bound_J` a bound over every plan (`known`, or bounds.best_bound's). OPTIMAL
    stands only if the two meet."""
    meta["bound_visit_once_J"] = once
    bound = known if known is not None else best_bound(inst, REVISIT_BOUND_S, lower_J=objective)
    valid = bound.J
    meta["bound_source"] = bound.source
    if meta["status"] == "OPTIMAL" and objective < valid - 1e-9:
        meta["status"] = "FEASIBLE"
        meta["status_note"] = "optimal among plans that stop at each node once; a revisit may earn more"
    return max(valid, objective)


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
    limit = float(request.time_limit_s or DEFAULT_TIME_LIMIT_S) * WARM_SHARE
    options = {"iterations": WARM_ILS_ITERATIONS} if name == "ils" else {}
    return _sub_plan(instance, request, name, limit, options)


def _sub_plan(instance: Instance, request: PlanRequest, name: str, time_limit_s: float | None,
              options: dict[str, Any] | None = None) -> Plan | None:
    """Another planner's plan (None if it fails, or if the default greedy is blocked); a
    name that is not installed is an InputError."""
    from pvt_app.planning.run import with_defaults

    planner = request.planners.get(name)  # the planners of the host that called this one
    if planner is None:
        if name in ("greedy", DEFAULT_WARM_START, LARGE_PLANNER):
            return None
        known = ", ".join(sorted(request.planners)) or "none"
        raise InputError(None, "exact: option warm_start", f"unknown planner {name!r}; installed: {known}")
    sub = PlanRequest(with_defaults(planner, options or {}), request.start, request.seed,
                      time_limit_s, None, request.cancelled, request.locked, request.planners)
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
