"""Explicit-node instances: how plain OPTW (and the §5.1 museum example) fit (DESIGN §6)."""

from __future__ import annotations

import pytest

from pvt_app.optwind.plan import Plan, Stop, plan_from_dict
from pvt_app.optwind.value import score_plan
from pvt_app.testing import optw_instance


def optw(end: int | None = 0):
    """A depot (position 0) and three customers; travel time = distance (speed 1).

    {0, 2} = 14 is the best route (nodes are customers 1, 2, 3 in order)."""
    d = [[0, 10, 20, 30], [10, 0, 10, 20], [20, 10, 0, 10], [30, 20, 10, 0]]
    customers = [(1, 0, 15, 2, 5.0), (2, 30, 40, 2, 7.0), (3, 0, 35, 2, 9.0)]
    return optw_instance(d, customers, end=end, time_budget_s=80)


def museum():
    """§5.1: a few paintings per movement, and they must differ: ratings make pairs.

    Node 0 and node 1 differ by 30° (a pair); node 0 and node 2 by 2° (not a pair)."""
    paintings = [(1, [0, 0]), (2, [0, 30]), (2, [0, 2])]
    return optw_instance(
        [[0, 1, 1], [1, 0, 1], [1, 1, 0]],
        [(position, 0, 100, None, [{"face": 0, "score": 0.5, "view": view}]) for position, view in paintings],
        faces=[{"step": 0.5, "cap": 1.0, "name": "impressionism"}],
        thresholds={"angle_mode": "vector", "relative_view_deg": [20, 45]},
    )


def test_optw_route_scores_once_per_node_and_returns_to_the_depot():
    inst = optw()
    score = score_plan(inst, Plan((Stop(0, (0,)), Stop(2, (2,)))))
    assert score.feasible, score.violation
    assert score.J == 14.0 and score.J_max == 21.0
    assert score.path_length_m == 60.0  # 10 out, 20 across, 30 back to the depot
    # all three: arrive 10, serve to 12; arrive 22, wait to 30, serve to 32; arrive 42 > 35
    greedy_route = score_plan(inst, Plan((Stop(0, (0,)), Stop(1, (1,)), Stop(2, (2,)))))
    assert [s.start_s for s in greedy_route.stops][:2] == [10.0, 30.0]
    assert greedy_route.violation == "stop 2: arrives at 42.0 s, after its window closes at 35 s"


def test_optw_window_and_budget_are_enforced():
    inst = optw()
    late = score_plan(inst, Plan((Stop(1, (1,)), Stop(2, (2,)))))
    assert late.violation == "stop 1: arrives at 42.0 s, after its window closes at 35 s"
    revisit = score_plan(inst, Plan((Stop(0, (0,)), Stop(0, (0,)))))
    assert revisit.J == 5.0 and revisit.stops[1].views[0].reason == "face complete"


def test_plan_stops_use_node_indices():
    inst = optw()
    plan = plan_from_dict({"stops": [{"node": 2, "faces": [2]}]}, inst)
    assert score_plan(inst, plan).J == 9.0
    from pvt_app.errors import InputError

    with pytest.raises(InputError, match="lists its nodes"):
        plan_from_dict({"stops": [{"division": 0, "position": 1, "faces": [0]}]}, inst)


def test_museum_example_needs_two_different_paintings():
    """§5.1: a few paintings per movement, and they must differ: ratings make pairs."""
    inst = museum()
    similar = score_plan(inst, Plan((Stop(0, (0,)), Stop(2, (0,)))))
    assert similar.J == 0.5 and similar.stops[1].views[0].reason == "pair angle out of range"
    assert score_plan(inst, Plan((Stop(0, (0,)), Stop(1, (0,))))).J == 1.0
    assert score_plan(inst, Plan(())).achievable_max == 1.0
