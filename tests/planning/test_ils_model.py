"""`ils:objective=model` and `ils:views_per_face=k` on toy instances (docs/optwind.md,
"The model objective"): the plan's thesis value J is still what is reported."""

from __future__ import annotations

import numpy as np

from pvt_app.optwind.overlap import OverlapGraph, model_value, plan_pictures
from pvt_app.planning.run import run_planner
from pvt_app.testing import grid_instance
from tests.optwind.test_view_overlap import LINKS, VIEWS, toy, with_overlap


def _pictures(inst, plan):
    return sorted((p.position, p.face) for p in plan_pictures(inst, plan))


def test_model_objective_prefers_the_connected_plan_and_plain_ils_the_thesis_one():
    """All four views earn J = 2, but the face-1 view at position 4 links to nothing: two
    components of one section (model value 2 − 1 = 1). Leaving it out: J = 1.5, one
    component (model value 1.5)."""
    inst = with_overlap(toy(), VIEWS, LINKS)
    thesis = run_planner("ils:iterations=30", inst, seed=1)
    assert thesis.score.J == 2.0
    assert _pictures(inst, thesis.plan) == [(1, 0), (2, 0), (3, 1), (4, 1)]
    model = run_planner("ils:objective=model:iterations=30", inst, seed=1)
    assert model.score.J == 1.5  # reported with the thesis value
    assert _pictures(inst, model.plan) == [(1, 0), (2, 0), (3, 1)]
    assert OverlapGraph(inst).report(plan_pictures(inst, model.plan)).components == 1
    # a weight below the lone picture's half step: it is worth taking again
    cheap = run_planner("ils:objective=model:link_weight=0.25:iterations=30", inst, seed=1)
    assert cheap.score.J == 2.0


def test_model_objective_without_the_section_is_refused_in_one_line():
    result = run_planner_error("ils:objective=model:iterations=5", toy())
    assert "view_overlap" in result and "\n" not in result


def run_planner_error(spec, inst) -> str:
    from pvt_app.errors import PlanError

    try:
        run_planner(spec, inst)
    except PlanError as exc:
        return str(exc)
    raise AssertionError("expected a PlanError")


def _three_views():
    """Face 0 seen from positions 1, 2, 3 at 0°, 25°, 44°: pairs 1–2 (25°) and 1–3 (44°) are
    within the §3.3 relative limit [20°, 45°], 2–3 (19°) is not; all three views linked."""
    view = [[None], [(0.0, 0.0)], [(25.0, 0.0)], [(44.0, 0.0)]]
    inst = grid_instance(view, [[(0.0, 0.0)]], np.ones((4, 4)) - np.eye(4))
    return with_overlap(inst, [[1, 0], [2, 0], [3, 0]], [[0, 1, 1.0], [1, 2, 1.0], [0, 2, 1.0]])


def test_k_views_per_face_keep_earning_and_the_thesis_value_is_still_reported():
    inst = _three_views()
    two = run_planner("ils:objective=model:iterations=30", inst, seed=0)
    assert len(plan_pictures(inst, two.plan)) == 2 and two.score.J == 1.0
    three = run_planner("ils:objective=model:views_per_face=3:iterations=30", inst, seed=0)
    assert _pictures(inst, three.plan) == [(1, 0), (2, 0), (3, 0)]
    assert three.score.J == 1.0  # the thesis value: a face earns at most its cap
    mv = model_value(inst, three.plan, views_per_face=3)
    assert (mv.J_k, mv.report.components, mv.value) == (1.5, 1, 1.5)
    # plain ils with k views too (the value objective with raised caps)
    plain = run_planner("ils:views_per_face=3:iterations=30", inst, seed=0)
    assert len(plan_pictures(inst, plain.plan)) == 3


def test_model_objective_bridges_components_with_a_picture_that_earns_nothing():
    """Faces 0 and 1 each get a pair (J = 2), but the pairs do not link; position 5 sees
    face 0 too obliquely to earn (60° > 45°), yet its picture links to both pairs: the
    plan that adds it is one model."""
    view = [[None, None], [(0.0, 0.0), None], [(30.0, 0.0), None], [None, (0.0, 0.0)],
            [None, (30.0, 0.0)], [(60.0, 0.0), None]]
    inst = grid_instance(view, [[(0.0, 0.0), (0.0, 0.0)]], np.ones((6, 6)) - np.eye(6))
    views = [[1, 0], [2, 0], [3, 1], [4, 1], [5, 0]]
    links = [[0, 1, 0.9], [2, 3, 0.9], [1, 4, 0.6], [2, 4, 0.6]]
    inst = with_overlap(inst, views, links)
    plain = run_planner("ils:iterations=30", inst, seed=0)
    assert OverlapGraph(inst).report(plan_pictures(inst, plain.plan)).components == 2
    model = run_planner("ils:objective=model:iterations=30", inst, seed=0)
    assert model.score.J == 2.0
    assert (5, 0) in _pictures(inst, model.plan)
    assert OverlapGraph(inst).report(plan_pictures(inst, model.plan)).components == 1
    assert not any(s.locked for s in model.plan.stops)  # a bridge stop is not a locked one
