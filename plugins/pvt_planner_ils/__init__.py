"""The `ils` planner: iterated local search for the OPTWIND, and for the plain OPTW.

Two searches behind one plugin:

- the general OPTWIND (grid instances, or explicit nodes whose faces can be seen from more
  than one node): `general.SequenceSearch` over node sequences, valued exactly by
  `views.ViewModel` (pairs make a node's value depend on the nodes before it);
- the plain OPTW (explicit nodes, each face at exactly one node, so scores add up):
  `optw_search.RouteSearch` on `optw.RouteModel`, a classic route with start times, waits
  and MaxShift slack, numpy insertion (score^power / shift), shake by removing a run of
  visits, route shortening and swaps, restarts from the best and regrowth of stuck routes;
  `workers=N` runs N of them with different seeds in parallel (`workers.py`).

Whatever the search returns is re-scored with `score_plan`; an infeasible result falls
back to the best feasible plan seen (at worst the locked stops alone).
"""

from __future__ import annotations

import math
import random
import tempfile
import time
from pathlib import Path

from pvt_app.errors import PlanError
from pvt_app.hookspecs import Register, hookimpl
from pvt_app.optwind.contract import Option, PlannerPlugin, PlanRequest
from pvt_app.optwind.instance import Instance
from pvt_app.optwind.overlap import DEFAULT_LINK_WEIGHT, OverlapGraph, with_views_per_face
from pvt_app.optwind.plan import Plan, Stop
from pvt_app.optwind.value import achievable_max, score_plan
from pvt_planner_ils import workers
from pvt_planner_ils.general import Entry, SequenceSearch
from pvt_planner_ils.model import ModelObjective, model_search
from pvt_planner_ils.optw import Additive, additive_values
from pvt_planner_ils.optw_search import RouteSearch
from pvt_planner_ils.search import Budget, Objective
from pvt_planner_ils.views import ViewModel

WORKER_GRACE_S = 0.5  # how long after the time limit a worker's answer is still awaited


class IlsPlanner:
    name = "ils"
    description = ("Iterated local search: shake a run of stops, re-insert by gain²/cost, "
                   "keep the best; a fast route model for plain OPTW.")
    options: tuple[Option, ...] = (
        Option("iterations", int, 0, "stop after this many iterations (0: run until the time limit, "
               "10 s by default); with a seed this makes runs reproducible", minimum=0),
        Option("objective", str, "value", "maximise the value J, the expected value (eq. 3.11), "
               "or `model`: J less link_weight per extra connected component of the pictures of "
               "a wall section (needs the instance's view_overlap; beyond the thesis, "
               "docs/optwind.md)", choices=("value", "expected", "model")),
        Option("views_per_face", int, 0, "let each face earn its step for up to this many paired "
               "views (0: the instance's caps, two views by default); the plan is still "
               "reported with the thesis value", minimum=0, maximum=100),
        Option("link_weight", float, DEFAULT_LINK_WEIGHT, "objective=model: J given up per extra "
               "component of a section's pictures", minimum=0.0),
        Option("anchors", bool, True, "also image valid views that earn nothing yet, so that a "
               "later view can pair with them (general OPTWIND only)"),
        Option("restart", int, 30, "go back to the best solution after this many iterations "
               "without improvement", minimum=1, maximum=100000),
        Option("model", str, "auto", "search model: auto (route model when scores add up), "
               "route, or sequence", choices=("auto", "route", "sequence")),
        Option("workers", int, 1, "independent route searches (seeds seed, seed + 1, ...) run "
               "in parallel subprocesses within the time limit; the best plan is kept (route "
               "model only)", minimum=1, maximum=16),
    )

    def plan(self, instance: Instance, request: PlanRequest) -> Plan:
        opts = request.options
        objective = _objective(instance, opts)
        budget = Budget.of(int(opts.get("iterations", 0)), request.time_limit_s,
                           request.cancelled, request.progress)
        rng = random.Random(request.seed)
        locked = tuple(request.locked)
        _check_locked(instance, locked)
        _check_some_plan_is_feasible(instance, locked)
        values = additive_values(instance)
        model = opts.get("model", "auto")
        if model == "route" and values is None:
            raise PlanError("ils: model=route needs an instance whose scores add up (plain OPTW)")
        if isinstance(objective, ModelObjective) and model == "route":
            raise PlanError("ils: objective=model needs the sequence model (model=auto or sequence)")
        if values is not None and model != "sequence" and type(objective) is Objective:
            stops = _route_search(instance, values, objective, rng, locked, budget, request)
        else:
            stops = self._sequence(instance, locked, objective, budget, rng, opts)
        return _checked(instance, stops, locked, self.name)

    def _sequence(self, inst: Instance, locked: tuple[Stop, ...], objective: Objective,
                  budget: Budget, rng: random.Random, opts: dict) -> tuple[Stop, ...]:
        k = int(opts.get("views_per_face", 0))
        vm = ViewModel(with_views_per_face(inst, k), anchors=bool(opts.get("anchors", True)))
        search = SequenceSearch(vm, objective, rng, int(opts.get("restart", 30)))
        start: list[Entry] = [(s.node, tuple(s.faces)) for s in locked]
        if not search.walk(start).feasible:
            raise PlanError("ils: the locked stops alone break a schedule rule; "
                            "score them to see which")
        bridged: set[int] = set()
        if isinstance(objective, ModelObjective):
            entries, walked, bridged = model_search(vm, objective, rng, int(opts.get("restart", 30)),
                                                    start, budget)
        else:
            # the thesis bound stops the search early; it does not bound J_k
            upper = achievable_max(inst) if not k else None
            entries, walked = search.run(start, budget, upper)
        return tuple(
            Stop(node, faces_, locked=fixed is not None and i not in bridged)
            for i, ((node, fixed), faces_) in enumerate(zip(entries, walked.faces))
        )


def _objective(inst: Instance, opts: dict) -> Objective:
    name = opts.get("objective", "value")
    if name != "model":
        return Objective(expected=name == "expected")
    if inst.explicit:
        raise PlanError("ils: objective=model needs a grid instance with a view_overlap section")
    return ModelObjective(graph=OverlapGraph(inst), weight=float(opts.get("link_weight", DEFAULT_LINK_WEIGHT)),
                          n_positions=inst.n_positions)


def _route_search(inst: Instance, values: Additive, objective: Objective, rng: random.Random,
                  locked: tuple[Stop, ...], budget: Budget, request: PlanRequest) -> tuple[Stop, ...]:
    """The route search here, and `workers - 1` more in subprocesses; the best plan."""
    opts = request.options
    restart, n_workers = int(opts.get("restart", 30)), int(opts.get("workers", 1))
    search = RouteSearch(inst, values, objective, rng, locked, restart)
    if n_workers <= 1:
        return search.run(budget)
    deadline = None if request.time_limit_s is None else time.time() + request.time_limit_s
    seeds = [request.seed + k for k in range(1, n_workers)]
    with tempfile.TemporaryDirectory(prefix="pvt-ils-") as folder:
        procs = workers.start_workers(inst, seeds, objective, locked, restart, budget.iterations,
                                      deadline, Path(folder))
        try:
            mine = search.run(budget)
            if request.cancelled and request.cancelled():
                return mine
            grace = None if deadline is None else max(0.0, deadline - time.time()) + WORKER_GRACE_S
            found = [mine, *workers.collect(procs, grace)]
        finally:
            workers.stop_workers(procs)
    return max(found, key=lambda stops: _plan_key(inst, stops, objective))


def _plan_key(inst: Instance, stops: tuple[Stop, ...], objective: Objective) -> tuple[float, float]:
    """Objective order of a plan (an infeasible one last); ties go to the earliest."""
    s = score_plan(inst, Plan(stops))
    if not s.feasible:
        return (-math.inf, -math.inf)
    return (s.expected_J, s.J) if objective.expected else (s.J, s.expected_J)


def _check_locked(inst: Instance, locked: tuple[Stop, ...]) -> None:
    for s in locked:
        if not 0 <= s.node < len(inst.nodes):
            raise PlanError(f"ils: locked stop at node {s.node}: expected a node index < {len(inst.nodes)}")


def _check_some_plan_is_feasible(inst: Instance, locked: tuple[Stop, ...]) -> None:
    """With nothing locked, the empty plan is the least a feasible plan can be: if it
    breaks a rule (the end position out of reach), no plan keeps them all."""
    if locked:
        return
    empty = score_plan(inst, Plan(()))
    if not empty.feasible:
        raise PlanError(f"ils: the instance has no feasible plan: even staying put breaks a "
                        f"schedule rule ({empty.violation})")


def _checked(inst: Instance, stops: tuple[Stop, ...], locked: tuple[Stop, ...], name: str) -> Plan:
    """The plan as score_plan sees it; never an infeasible one if a feasible one exists."""
    plan = Plan(stops, planner=name)
    if score_plan(inst, plan).feasible:
        return plan
    fallback = Plan(tuple(Stop(s.node, tuple(s.faces), locked=True) for s in locked), planner=name)
    return fallback


@hookimpl
def pvt_register_planners(register: Register[PlannerPlugin]) -> None:
    register(IlsPlanner())
