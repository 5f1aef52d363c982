"""TO-INTReP, the Time Opportunity and Inter-Node Target Relationship Planner (thesis §6.3.1,
Algorithm 1), all of it: node weights, the widening search for a first feasible trajectory,
then AddNodesSetDifference, ReduceTravelDistance (which the thesis left out) and
AddNodesMeetConstraints, repeated until the trajectory stops changing. With `failure-rate`
insertions are judged by expected value (§6.3.2)."""

from __future__ import annotations

from pvt_app.hookspecs import Register, hookimpl
from pvt_app.optwind.contract import Option, PlannerPlugin
from pvt_planner_tointrep.search import ToIntrep


class ToIntrepPlanner:
    name = "tointrep"
    description = "Thesis Algorithm 1: weights by rarity, feasible skeleton, then insert/reduce/insert to convergence."
    options = (
        Option("failure_rate", bool, False, "judge insertions by expected value (eq. 3.11) instead of value"),
        Option("max_iterations", int, 50, "cap on the insert/reduce/insert rounds", minimum=1, maximum=10000),
        Option("candidates", int, 40, "nodes tried per insertion step, best first", minimum=1, maximum=100000),
    )

    def plan(self, instance, request):  # type: ignore[no-untyped-def]
        return ToIntrep(instance, request).run()


@hookimpl
def pvt_register_planners(register: Register[PlannerPlugin]) -> None:
    register(ToIntrepPlanner())
