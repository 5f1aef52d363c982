"""`ils` on an instance with no feasible plan says so, instead of blaming locked stops."""

from __future__ import annotations

import pytest

from pvt_app.errors import PlanError
from pvt_app.optwind.plan import Stop
from pvt_app.planning.run import run_planner
from pvt_app.testing import grid_instance, optw_instance

UNREACHABLE_END = "ils: the instance has no feasible plan: even staying put breaks a schedule rule"


def _optw_end_too_far():
    # the end position is 100 m away and the budget is 50 s at 1 m/s
    return optw_instance([[0.0, 100.0, 10.0], [100.0, 0.0, 95.0], [10.0, 95.0, 0.0]],
                         [(2, 0.0, 50.0, 0.0, 5.0)], end=1, time_budget_s=50.0)


def _grid_end_too_far():
    return grid_instance([[(0.0, 0.0)], [(0.0, 0.0)]], [[(0.0, 10.0)]], [[0.0, 100.0], [100.0, 0.0]],
                         end=1, total_distance_m=50.0)


@pytest.mark.parametrize("model", ["route", "sequence"])
def test_no_feasible_plan_is_named_as_such(model):
    with pytest.raises(PlanError) as err:
        run_planner(f"ils:iterations=5:model={model}", _optw_end_too_far())
    assert str(err.value).startswith(UNREACHABLE_END)
    assert "locked" not in str(err.value)
    assert "past the time budget 50 s" in str(err.value)


def test_no_feasible_plan_on_a_grid_instance_names_the_distance_budget():
    with pytest.raises(PlanError, match="no feasible plan.*exceeds the budget 50 m"):
        run_planner("ils:iterations=5", _grid_end_too_far())


def test_locked_stops_that_break_a_rule_are_still_blamed():
    inst = optw_instance([[0.0, 10.0], [10.0, 0.0]], [(1, 0.0, 5.0, 0.0, 5.0)], time_budget_s=50.0)
    with pytest.raises(PlanError, match="the locked stops alone break a schedule rule"):
        run_planner("ils:iterations=5", inst, locked=(Stop(0, (0,), locked=True),))
