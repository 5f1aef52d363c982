"""The `ils` planner: at least greedy's value (the achievable maximum on the thesis pits),
reproducible with a seed and an iteration budget, locked stops kept, the expected-value
objective, and plain OPTW benchmark routes close to the best known."""

from __future__ import annotations

import csv
import random
from pathlib import Path

import pytest
from pvt_planner_ils.optw import additive_values
from pvt_planner_ils.views import ViewModel

from pvt_app.bench.optw_files import OPTW_DIR_ENV, locate_optw, read_optw
from pvt_app.optwind.instance import instance_from_dict
from pvt_app.optwind.plan import Plan, Stop
from pvt_app.optwind.value import score_plan
from pvt_app.planning.run import run_planner
from pvt_app.site import load_site
from pvt_app.world import build_world
from pvt_app.world.instance import world_instance
from tests.optwind.test_explicit_nodes import museum, optw

#: The OPTW benchmark folder: `$PVT_OPTW_DIR` if set, else ../shared/benchmarks/optw (None: absent).
OPTW = locate_optw(Path(__file__).resolve().parents[3] / "shared" / "benchmarks" / "optw")
NO_OPTW = f"OPTW benchmarks not found: set ${OPTW_DIR_ENV} or put them at ../shared/benchmarks/optw"


@pytest.fixture(scope="module", params=["simple-pit", "pit-24"])
def site(request):
    return world_instance(build_world(load_site(request.param)))


@pytest.fixture(scope="module")
def simple_pit():
    return world_instance(build_world(load_site("simple-pit")))


def tight(inst, metres: float):
    """The same site with a smaller distance budget: routing, not geometry, limits J."""
    doc = inst.to_json()
    doc["rover"]["total_distance_m"] = metres
    return instance_from_dict(doc, f"{inst.source} ({metres:g} m)")


# --- the thesis pits ----------------------------------------------------------------------


def test_reaches_the_achievable_maximum_from_every_start(site):
    """Both pits allow every face its pair: ILS gets all of it, greedy does not."""
    for start in range(site.n_positions):
        greedy = run_planner("greedy", site, start=start).score
        ils = run_planner("ils:iterations=200", site, start=start, seed=start).score
        assert ils.feasible, (start, ils.violation)
        assert ils.J >= greedy.J - 1e-9
        assert pytest.approx(ils.achievable_max) == ils.J, start


def test_beats_greedy_when_distance_binds(simple_pit):
    """With 100 m to drive, greedy spends it at once; the best plan waits at the start
    for a second division and drives one leg later (found by enumeration: J = 2.0)."""
    inst = tight(simple_pit, 100.0)
    greedy = run_planner("greedy", inst).score
    ils = run_planner("ils:iterations=300", inst, seed=1).score
    assert ils.feasible and greedy.J == 1.0
    assert pytest.approx(2.0) == ils.J


def test_end_position_and_time_budget_are_kept():
    """pit-24 ending at position 5 within 200 h and 300 m: fewer stops can mean more
    images later, so a shaken plan may break the budget; the search must step around it."""
    doc = world_instance(build_world(load_site("pit-24"))).to_json()
    doc["positions"]["end"] = 5
    doc["rover"].update(time_budget_s=200 * 3600.0, total_distance_m=300.0)
    inst = instance_from_dict(doc)
    greedy = run_planner("greedy", inst).score
    ils = run_planner("ils:iterations=40", inst, seed=4).score
    assert ils.feasible, ils.violation
    assert ils.J >= greedy.J


def test_walk_model_values_plans_as_score_plan_does(site):
    """The planner's fast walk is the value function: same J, expected J and feasibility."""
    vm = ViewModel(site)
    rng = random.Random(5)
    for _ in range(40):
        nodes = [rng.randrange(len(site.nodes)) for _ in range(rng.randint(1, 6))]
        nodes.sort(key=lambda n: site.nodes[n].open_s)
        walked = vm.walk(nodes)
        plan = Plan(tuple(Stop(n, f) for n, f in zip(nodes, walked.faces)))
        if walked.feasible:
            score = score_plan(site, plan)
            assert score.feasible, score.violation
            assert pytest.approx(walked.J) == score.J and score.expected_J == pytest.approx(walked.EJ)


def test_same_seed_and_iterations_give_the_same_plan(simple_pit):
    inst = tight(simple_pit, 150.0)  # the search does not stop early at the bound here
    runs = [run_planner("ils:iterations=40", inst, seed=7).plan.stops for _ in range(2)]
    assert runs[0] == runs[1]


def test_locked_stop_is_kept_unchanged(site):
    greedy = run_planner("greedy", site).plan
    lock = Stop(greedy.stops[1].node, greedy.stops[1].faces, locked=True)
    result = run_planner("ils:iterations=50", site, locked=(lock,), seed=2)
    kept = [s for s in result.plan.stops if s.locked]
    assert [(s.node, s.faces) for s in kept] == [(lock.node, lock.faces)]
    alone = score_plan(site, Plan((lock,)))
    assert result.score.feasible and result.score.J >= alone.J - 1e-9


def test_locked_stops_keep_their_order(simple_pit):
    greedy = run_planner("greedy", simple_pit).plan
    locks = tuple(Stop(s.node, s.faces, locked=True) for s in (greedy.stops[0], greedy.stops[2]))
    result = run_planner("ils:iterations=50", simple_pit, locked=locks, seed=3)
    assert [(s.node, s.faces) for s in result.plan.stops if s.locked] == [(s.node, s.faces) for s in locks]
    assert result.score.feasible


def test_expected_objective_raises_expected_value(simple_pit):
    for start in (0, 3):
        value = run_planner("ils:iterations=100", simple_pit, start=start).score
        expected = run_planner("ils:iterations=100:objective=expected", simple_pit, start=start).score
        assert expected.feasible
        assert expected.expected_J >= value.expected_J - 1e-9, start


def test_cancel_returns_a_feasible_plan_at_once(simple_pit):
    seen = []
    result = run_planner("ils", simple_pit, cancelled=lambda: True,
                         progress=lambda value, message: seen.append(value))
    assert result.score.feasible and result.seconds < 5.0
    assert seen  # the first solution is reported before the search stops


# --- explicit nodes ---------------------------------------------------------------------


def test_plain_optw_uses_the_route_model_and_finds_the_best_route():
    inst = optw()
    assert additive_values(inst) is not None
    result = run_planner("ils:iterations=50", inst)
    assert result.score.feasible and result.score.J == 14.0


def test_route_and_sequence_models_agree_on_a_small_optw():
    inst = optw(end=None)
    route = run_planner("ils:iterations=50:model=route", inst).score
    sequence = run_planner("ils:iterations=50:model=sequence", inst).score
    assert route.feasible and sequence.feasible and route.J == sequence.J


def test_locked_optw_visit_is_kept():
    inst = optw()
    lock = Stop(1, (1,), locked=True)  # customer 1 alone: 7, and nothing else fits after it
    result = run_planner("ils:iterations=20", inst, locked=(lock,))
    assert [(s.node, s.faces) for s in result.plan.stops if s.locked] == [(1, (1,))]
    assert result.score.feasible and result.score.J >= 7.0


def test_pairs_between_explicit_nodes_use_the_sequence_model():
    """§5.1's museum: two views of one painting pay only when they differ enough."""
    inst = museum()
    assert additive_values(inst) is None
    result = run_planner("ils:iterations=30", inst)
    assert result.score.feasible and result.score.J == 1.0


# --- OPTW benchmarks ----------------------------------------------------------------------


def _bks(name: str) -> float:
    assert OPTW is not None
    with open(OPTW / "bks.csv") as f:
        return next(float(r["bks"]) for r in csv.DictReader(f) if r["instance"] == name)


@pytest.mark.skipif(OPTW is None or not (OPTW / "bks.csv").exists(), reason=NO_OPTW)
@pytest.mark.parametrize("name", ["c101", "r101", "rc101"])
def test_solomon_route_is_near_the_best_known(name):
    assert OPTW is not None
    inst = read_optw(OPTW / "solomon" / f"{name}.txt")
    result = run_planner("ils:iterations=300", inst, seed=1)
    assert result.score.feasible, result.score.violation
    assert 0.97 * _bks(name) <= result.score.J


@pytest.mark.skipif(OPTW is None or not (OPTW / "bks.csv").exists(), reason=NO_OPTW)
def test_optw_run_is_reproducible():
    assert OPTW is not None
    inst = read_optw(OPTW / "solomon" / "r201.txt")
    runs = [run_planner("ils:iterations=25", inst, seed=9).plan.stops for _ in range(2)]
    assert runs[0] == runs[1]


def test_ils_beats_tointrep_where_routing_limits_the_value():
    """pit-24-tight (120 m in the whole mission): TO-INTReP converges on a plan worth 6 J
    from position 0; ils, on a fixed iteration budget (deterministic), finds more."""
    inst = world_instance(build_world(load_site("pit-24-tight")))
    tointrep = run_planner("tointrep", inst, start=0).score
    ils = run_planner("ils:iterations=100", inst, start=0, seed=0).score
    assert tointrep.feasible and ils.feasible, (tointrep.violation, ils.violation)
    assert ils.J > tointrep.J
