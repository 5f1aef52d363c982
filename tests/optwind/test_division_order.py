"""Division order at a shared window end (DESIGN §6: windows are closed intervals).

Decision: a plan need not move forward in division order. Its stops are in time order and
the clock never runs back; the instant (t+1)·Δ belongs to both division t and t+1, so at
that instant a stop of either division is inside its window, in any order. Once the clock
has passed (t+1)·Δ, division t is closed: "stepping back" is then a broken rule, named by
the validator, and `schedule.reach` gives no arrival.
"""

from __future__ import annotations

from pvt_app.optwind.plan import Plan, Stop
from pvt_app.optwind.schedule import reach
from pvt_app.optwind.value import score_plan
from pvt_app.testing import grid_instance

DIVISION_S = 3600.0
SERVICE_S = 60.0


def one_face_two_divisions(service_s: float = SERVICE_S):
    """One position, one face in view and lit in both divisions."""
    return grid_instance([[(0.0, 0.0)]], [[(0.0, 10.0)], [(0.0, 10.0)]], [[0.0]],
                         division_s=DIVISION_S, service_s=service_s)


def test_a_stop_of_the_earlier_division_at_the_shared_end_is_inside_its_window():
    inst = one_face_two_divisions()
    # wait for division 1 to open (imaging nothing), then image in division 0 at its close
    back = Plan((Stop(inst.node_index(1, 0), ()), Stop(inst.node_index(0, 0), (0,))))
    score = score_plan(inst, back)
    assert score.feasible, score.violation
    assert score.stops[1].start_s == DIVISION_S
    assert score.J == 0.5


def test_stepping_back_after_time_has_passed_the_shared_end_is_refused():
    inst = one_face_two_divisions()
    late = Plan((Stop(inst.node_index(1, 0), (0,)), Stop(inst.node_index(0, 0), (0,))))
    score = score_plan(inst, late)
    assert not score.feasible
    assert score.violation == "stop 1: arrives at 3660.0 s, after its window closes at 3600 s"


def test_reach_agrees_one_image_may_start_at_the_shared_end_and_none_after():
    inst = one_face_two_divisions()
    earlier = inst.nodes[inst.node_index(0, 0)]
    at_end = reach(inst, 0, DIVISION_S, 0.0, earlier)
    assert at_end is not None and at_end.start_s == DIVISION_S and at_end.slots == 1
    assert reach(inst, 0, DIVISION_S + 1.0, 0.0, earlier) is None


def test_with_no_service_time_a_node_is_revisited_across_the_shared_end():
    inst = one_face_two_divisions(service_s=0.0)
    d0, d1 = inst.node_index(0, 0), inst.node_index(1, 0)
    forward = score_plan(inst, Plan((Stop(d0, ()), Stop(d1, (0,)), Stop(d0, (0,)))))
    assert forward.feasible, forward.violation
    assert [s.start_s for s in forward.stops] == [0.0, DIVISION_S, DIVISION_S]
