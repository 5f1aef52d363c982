"""TO-INTReP (thesis Algorithm 1, §6.3): the thesis's results on its two pit scenarios."""

from __future__ import annotations

import pytest
from pvt_planner_tointrep.search import ToIntrep, node_weights

from pvt_app.optwind.contract import PlanRequest
from pvt_app.optwind.plan import Stop
from pvt_app.planning.run import run_planner, with_start
from pvt_app.site import load_site
from pvt_app.world import build_world
from pvt_app.world.instance import world_instance


@pytest.fixture(scope="module", params=["simple-pit", "pit-24"])
def site_instance(request):
    return world_instance(build_world(load_site(request.param)))


def test_full_value_from_every_start(site_instance):
    """§6.3.3: 100 % model value from each starting position, on both scenarios."""
    for start in range(site_instance.n_positions):
        plain = run_planner("tointrep", site_instance, start=start)
        assert plain.score.feasible and plain.score.value_pct == pytest.approx(100.0), start


def test_failure_rate_raises_expected_value(site_instance):
    """Table 6.1: with the failure-rate heuristic the expected value is higher from the same
    start (the thesis also lost value, 90 %; here the value stays at 100 %)."""
    for start in range(0, site_instance.n_positions, 3):
        plain = run_planner("tointrep", site_instance, start=start).score
        risky = run_planner("tointrep:failure-rate", site_instance, start=start).score
        assert risky.expected_value_pct >= plain.expected_value_pct - 1e-9, start
        assert risky.value_pct >= 90.0


def test_rare_faces_weigh_more():
    """Val(n) divides by how often a face can be seen: a node seeing a face visible in only
    one division outweighs one seeing a face visible in all of them."""
    from pvt_app.testing import grid_instance

    view = [[[0, 0], None], [None, [0, 0]]]
    sun = [[[0, 0], [0, 0]], [[0, 0], None], [[0, 0], None]]  # face 1 lit only in division 0
    inst = grid_instance(view, sun, [[0, 1], [1, 0]])
    groups = [[0, 1], [2, 3], [4, 5]]
    val = node_weights(inst, groups)
    assert val[1] == pytest.approx(1.0) and val[0] == pytest.approx(1 / 3)


def test_reduce_travel_distance_keeps_value_and_shortens(site_instance):
    inst = with_start(site_instance, 0)
    search = ToIntrep(inst, PlanRequest(options={}))
    path = search.initial_path()
    path = search.add_nodes_meet_constraints(path)
    before = search.realize(path)
    after = search.realize(search.reduce_travel_distance(path))
    assert after.J >= before.J - 1e-12 and after.driven_m <= before.driven_m + 1e-9


def test_locked_stops_are_kept(site_instance):
    greedy = run_planner("greedy", site_instance)
    locked = (Stop(greedy.plan.stops[1].node, greedy.plan.stops[1].faces, locked=True),)
    result = run_planner("tointrep", site_instance, locked=locked)
    assert locked[0] in result.plan.stops
    assert result.score.feasible and result.score.value_pct >= 90.0
