"""The schedule rules planners share (DESIGN §6): `schedule.reach` and `can_finish` bind the
node windows, the image slots, the distance limit and the time budget exactly as the scorer
does; and no built-in planner returns a plan `score_plan` rejects, on random instances.

These were once caught only by `score_plan` at the end of a planner's run (a `reach` without
its window check let greedy and tointrep arrive 1,400 s late; slots off by one put four
images in a window for three)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from pvt_app.optwind.plan import Plan, Stop
from pvt_app.optwind.schedule import can_finish, reach
from pvt_app.optwind.value import score_plan
from pvt_app.planning.run import run_planner
from pvt_app.testing import grid_instance, optw_instance

TWO = [[0, 10], [10, 0]]  # a leg of 10 m at 1 m/s: 10 s


def one_node(open_s: float, close_s: float, service_s: float, **rover):
    return optw_instance(TWO, [(1, open_s, close_s, service_s, 1.0)], **rover)


def test_reach_refuses_a_window_closed_before_arrival():
    assert reach(one_node(0, 9.9, 2), 0, 0.0, 0.0, one_node(0, 9.9, 2).nodes[0]) is None
    inst = one_node(0, 10, 2)
    on_time = reach(inst, 0, 0.0, 0.0, inst.nodes[0])
    assert on_time is not None and (on_time.arrival_s, on_time.start_s, on_time.slots) == (10.0, 10.0, 1)
    late = reach(inst, 0, 0.5, 0.0, inst.nodes[0])  # half a second later it is shut
    assert late is None


def test_reach_waits_for_a_window_to_open():
    inst = one_node(25, 40, 5)
    arrival = reach(inst, 0, 0.0, 0.0, inst.nodes[0])
    assert arrival is not None and (arrival.leg_m, arrival.arrival_s, arrival.start_s) == (10.0, 10.0, 25.0)


@pytest.mark.parametrize("close_s, slots", [(24.0, 3), (23.9, 2), (20.0, 1), (25.9, 3), (26.0, 4)])
def test_slots_are_the_images_that_start_inside_the_window(close_s, slots):
    """Window [20, close], 2 s per image: images start at 20, 22, 24, … up to close."""
    inst = one_node(20, close_s, 2)
    assert reach(inst, 0, 0.0, 0.0, inst.nodes[0]).slots == slots


@pytest.mark.parametrize("close_s", [20.0, 23.9, 24.0, 26.0])
def test_the_scorer_accepts_exactly_the_slots_reach_counts(close_s):
    inst = one_node(20, close_s, 2)
    slots = reach(inst, 0, 0.0, 0.0, inst.nodes[0]).slots
    # plain OPTW scores a node once; repeating its face is allowed (earns 0), so image counts can grow
    fits, over = Plan((Stop(0, (0,) * slots),)), Plan((Stop(0, (0,) * (slots + 1)),))
    assert score_plan(inst, fits).feasible
    assert not score_plan(inst, over).feasible
    assert "after the window closes" in score_plan(inst, over).violation


def test_without_an_end_the_budget_limits_the_slots():
    inst = one_node(20, 40, 2, time_budget_s=23)
    assert reach(inst, 0, 0.0, 0.0, inst.nodes[0]).slots == 2  # 20 and 22; 24 is past the budget
    assert reach(one_node(20, 40, 2, time_budget_s=19.9), 0, 0.0, 0.0, inst.nodes[0]) is None


def test_the_distance_limit_binds():
    inst = one_node(0, 100, 2, total_distance_m=9.9)
    assert reach(inst, 0, 0.0, 0.0, inst.nodes[0]) is None
    inst = one_node(0, 100, 2, total_distance_m=25)
    assert reach(inst, 0, 0.0, 10.0, inst.nodes[0]) is not None
    assert reach(inst, 0, 0.0, 15.1, inst.nodes[0]) is None


def test_can_finish_needs_the_end_within_budget_and_distance():
    inst = optw_instance(TWO, [(1, 0, 100, 2, 1.0)], end=0, time_budget_s=80, total_distance_m=30)
    assert can_finish(inst, 1, 70.0, 0.0)  # back at 80 s exactly
    assert not can_finish(inst, 1, 70.1, 0.0)
    assert can_finish(inst, 1, 0.0, 20.0) and not can_finish(inst, 1, 0.0, 20.1)
    assert can_finish(optw_instance(TWO, [(1, 0, 100, 2, 1.0)], time_budget_s=80), 1, 500.0, 0.0)  # no end


# ------------------------------------------------------------------ planners on random instances

PLANNERS = ["greedy", "tointrep", "ils:iterations=150", "exact:workers=1"]  # pddl only encodes grid instances


@st.composite
def optw_instances(draw):
    """A few positions in a 50 m square, nodes with windows from instants to wide, 0–5 s
    service, a time budget, with or without an end position."""
    n_positions = draw(st.integers(2, 6))
    xy = np.array(draw(st.lists(st.tuples(st.integers(0, 50), st.integers(0, 50)), min_size=n_positions,
                                max_size=n_positions)), float)
    dist = np.hypot(*(xy[:, None, :] - xy[None, :, :]).transpose(2, 0, 1)).round(1).tolist()
    nodes = []
    for _ in range(draw(st.integers(2, 8))):
        opens = draw(st.integers(0, 80))
        width = draw(st.sampled_from([0, 2, 5, 10, 40]))
        service = draw(st.sampled_from([0.0, 2.0, 5.0]))
        nodes.append((draw(st.integers(0, n_positions - 1)), float(opens), float(opens + width), service,
                      float(draw(st.integers(1, 9)))))
    end = draw(st.sampled_from([None, 0]))
    budget = float(draw(st.integers(30, 200)))
    speed = draw(st.sampled_from([0.5, 1.0, 2.0]))
    limit = draw(st.sampled_from([None, 60.0, 150.0]))
    return optw_instance(dist, nodes, end=end, time_budget_s=budget, speed_mps=speed, total_distance_m=limit)


@pytest.mark.parametrize("planner", PLANNERS)
@settings(max_examples=25, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(inst=optw_instances())
def test_planners_never_return_a_plan_the_scorer_rejects(planner, inst):
    result = run_planner(planner, inst, time_limit_s=20, seed=1)
    score = score_plan(inst, result.plan)
    assert score.feasible, f"{planner}: {score.violation}"


@st.composite
def grid_instances(draw):
    """Divisions of 20 s × 3 positions × 2 faces, every view and sun in range, 4 s per image."""
    dist = [[0, 12, 30], [12, 0, 18], [30, 18, 0]]
    view = [[(draw(st.integers(-40, 40)), 0) for _ in range(2)] for _ in range(3)]
    sun = [[(draw(st.integers(0, 60)), 0) for _ in range(2)] for _ in range(draw(st.integers(2, 4)))]
    return grid_instance(view, sun, dist, division_s=20.0, service_s=4.0, speed_mps=draw(st.sampled_from([0.5, 1.0])),
                         end=draw(st.sampled_from([None, 0])), time_budget_s=float(draw(st.integers(30, 80))))


@pytest.mark.parametrize("planner", PLANNERS)  # pddl: 6 s an instance, too slow here
@settings(max_examples=15, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(inst=grid_instances())
def test_planners_on_grid_instances_never_break_a_window(planner, inst):
    result = run_planner(planner, inst, time_limit_s=20, seed=1)
    score = score_plan(inst, result.plan)
    assert score.feasible, f"{planner}: {score.violation}"
