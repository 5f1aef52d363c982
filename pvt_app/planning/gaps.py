"""Each plan's gap to the best upper bound known for its instance (issue 14).

The bound is the tighter of `pvt_app.optwind.bounds.best_bound` and any bound a planner
proved on the way (`meta.bound_J`, which `exact` reports for every plan DESIGN §6 allows).
`gap_pct = 100·(bound − J)/bound`: 0 means the plan is proven optimal.
"""

from __future__ import annotations

from typing import Any

from pvt_app.optwind.bounds import DEFAULT_TIME_LIMIT_S, Bound, best_bound, gap_pct, routing_free
from pvt_app.optwind.instance import Instance
from pvt_app.optwind.value import j_max

_KNOWN: dict[str, Bound] = {}  # by instance hash: each run re-derives the instance for its start


def bound_for(inst: Instance, J: float = 0.0, time_limit_s: float = DEFAULT_TIME_LIMIT_S) -> Bound:
    """The best bound known for `inst` in this process. When J already meets the
    routing-free bound, the relaxation has nothing to add and is not run."""
    known = _KNOWN.get(inst.hash)
    if known is not None:
        return known
    free = routing_free(inst)
    if J >= free.J - 1e-9:
        return free
    _KNOWN[inst.hash] = found = best_bound(inst, time_limit_s, lower_J=J)
    return found


def tighten(inst: Instance, J: float, planner: str, meta: dict[str, Any] | None) -> Bound:
    """The best bound known after a plan of value J, taking a planner's proven `bound_J`
    into account (exact's holds for every plan)."""
    known = bound_for(inst, J)
    claimed = (meta or {}).get("bound_J")
    if isinstance(claimed, int | float) and claimed < known.J - 1e-9:
        known = Bound(float(claimed), planner, 0.0, True)
        _KNOWN[inst.hash] = known
    return known


def bound_fields(inst: Instance, J: float, bound: Bound) -> dict[str, Any]:
    """The JSON a score carries: the bound in value percent (like value_pct), in J, where
    it came from, and the plan's gap to it."""
    jm = j_max(inst)
    return {
        "bound": 100.0 * bound.J / jm if jm > 0 else 0.0,
        "bound_J": bound.J,
        "bound_source": bound.source,
        "gap_pct": gap_pct(J, bound.J),
    }


def result_bound_fields(result: Any) -> dict[str, Any]:
    """`bound_fields` for a PlanResult (pvt plan --json's `score.bound`, `score.gap_pct`);
    an infeasible plan counts as J = 0."""
    J = result.score.J if result.score.feasible else 0.0
    bound = tighten(result.instance, J, result.label, result.plan.meta)
    return bound_fields(result.instance, J, bound)
