"""Upper bounds (pvt_app/optwind/bounds.py) against the optimum found by brute force.

The enumerator below tries every plan up to a few stops — any node, any order, revisits and
stops that image nothing included — and keeps the best J that `score_plan` calls feasible.
Each bound must be ≥ it (and ≥ what every planner returns); on instances where the route,
not the timing, limits the value, the path relaxation must equal it.
"""

from __future__ import annotations

import itertools
import random

import numpy as np
import pytest

from pvt_app.optwind.bounds import best_bound, gap_pct, path_relaxation, routing_free, walk_bound
from pvt_app.optwind.instance import Instance
from pvt_app.optwind.plan import Plan, Stop
from pvt_app.optwind.value import check_view, score_plan
from pvt_app.planning.run import run_planner
from pvt_app.testing import grid_instance, optw_instance


def brute_force_optimum(inst: Instance, max_stops: int, every_valid_view: bool = False) -> float:
    """The best feasible J over all plans of at most `max_stops` stops.

    A stop images a subset of the faces valid at its node (an invalid view earns nothing
    and only costs time); the order of faces within a stop does not change J or the
    schedule, so subsets stand for all orders. Infeasible prefixes are cut: with a free
    end, a broken rule stays broken whatever follows. `every_valid_view` (only where images
    take no time): each stop takes all its node's valid views, as no subset earns more.
    """
    options = []
    for n in range(len(inst.nodes)):
        valid = [p for p in range(inst.n_faces) if not check_view(inst, n, p).reason]
        if every_valid_view:
            assert all(node.service_s == 0 for node in inst.nodes)
            options += [Stop(n, tuple(valid))] if valid else []
            continue
        for k in range(len(valid) + 1):
            options += [Stop(n, faces) for faces in itertools.combinations(valid, k)]
    best = 0.0
    frontier: list[tuple[Stop, ...]] = [()]
    for _ in range(max_stops):
        grown = []
        for stops in frontier:
            for option in options:
                plan = stops + (option,)
                score = score_plan(inst, Plan(plan))
                if score.feasible:
                    best = max(best, score.J)
                    grown.append(plan)
        frontier = grown
    return best


def random_grid(seed: int) -> Instance:
    """3 positions on a line, the rover in the middle one, 2 divisions, 2 faces; a distance
    budget that rarely reaches both ends makes the route matter."""
    rng = random.Random(seed)
    xs = [rng.uniform(-40.0, -5.0), 0.0, rng.uniform(5.0, 40.0)]
    dist = np.abs(np.subtract.outer(xs, xs))
    view = [[(rng.uniform(-40, 40), rng.uniform(-40, 40)) if rng.random() < 0.8 else None
             for _ in range(2)] for _ in range(3)]
    sun = [[(0.0, 20.0) if rng.random() < 0.7 else None for _ in range(2)] for _ in range(2)]
    return grid_instance(view, sun, dist, division_s=600.0, service_s=60.0, speed_mps=0.5, start=1,
                         total_distance_m=rng.uniform(20.0, 60.0))


def revisit_instance() -> Instance:
    """A plan must come back to node 0 to earn everything (DESIGN §6 allows it): node 0 at
    the start takes images until 25 s, node 1 a metre away only in [10, 11] s, 5 s each.
    Visiting each node once earns at most 4 (node 0 alone); going 0 → 1 → 0 earns 5."""
    faces = [{"step": 1.0, "cap": 1.0} for _ in range(5)]
    nodes = [(0, 0.0, 25.0, 5.0, [{"face": p, "score": 1.0} for p in range(4)]),
             (1, 10.0, 11.0, 5.0, [{"face": 4, "score": 1.0}])]
    return optw_instance([[0.0, 1.0], [1.0, 0.0]], nodes, faces=faces, time_budget_s=30.0)


SEEDS = range(12)


@pytest.fixture(scope="module")
def optima():
    return {seed: brute_force_optimum(random_grid(seed), max_stops=3) for seed in SEEDS}


@pytest.mark.parametrize("seed", SEEDS)
def test_bounds_hold_and_the_path_relaxation_is_the_optimum_on_small_grids(seed, optima):
    inst = random_grid(seed)
    free, path = routing_free(inst), path_relaxation(inst, time_limit_s=5.0)
    assert optima[seed] - 1e-9 <= free.J
    assert path.proven
    assert pytest.approx(optima[seed]) == path.J
    walked = walk_bound(inst, time_limit_s=30.0)
    assert walked is not None and optima[seed] - 1e-9 <= walked.J


def test_some_small_grids_need_the_route_to_be_bounded(optima):
    # seeds 6 and 11: the budget reaches either end but not both; routing-free can't see it
    over = [seed for seed in SEEDS if optima[seed] + 1e-9 < routing_free(random_grid(seed)).J]
    assert over == [6, 11]


def test_a_revisit_beats_every_visit_once_plan_and_the_bound_allows_it():
    inst = revisit_instance()
    optimum = brute_force_optimum(inst, max_stops=3)
    assert optimum == 5.0
    revisit = Plan((Stop(0, (0, 1)), Stop(1, (4,)), Stop(0, (2, 3))))
    assert score_plan(inst, revisit).J == 5.0 and score_plan(inst, revisit).feasible
    assert optimum <= best_bound(inst, 5.0).J


def test_exact_models_the_revisit_and_proves_the_optimum_over_all_plans():
    result = run_planner("exact:warm_start=", revisit_instance(), time_limit_s=20)
    meta = result.plan.meta
    assert result.score.feasible and result.score.J == 5.0
    assert [s.node for s in result.plan.stops] == [0, 1, 0]
    assert meta["status"] == "OPTIMAL" and meta["bound_J"] == pytest.approx(5.0)
    assert meta["revisits"].startswith("modelled: 5 node copies")


def test_exact_without_room_for_copies_does_not_claim_its_visit_once_optimum():
    # max_nodes=2 leaves no room for the 5 copies: the model stops at each node once
    result = run_planner("exact:warm_start=:max_nodes=2", revisit_instance(), time_limit_s=20)
    meta = result.plan.meta
    assert result.score.J == 4.0 and meta["bound_visit_once_J"] == pytest.approx(4.0)
    assert meta["status"] == "FEASIBLE" and "revisit may earn more" in meta["status_note"]
    assert meta["bound_J"] >= 5.0


@pytest.mark.parametrize("planner", ["greedy", "tointrep", "ils:iterations=50", "exact"])
def test_every_planner_stays_under_the_bound(planner):
    for seed in range(3):
        inst = random_grid(seed)
        bound = best_bound(inst, 5.0)
        result = run_planner(planner, inst, time_limit_s=5)
        assert result.score.J <= bound.J + 1e-9
        assert 0.0 <= gap_pct(result.score.J, bound.J) <= 100.0


def test_gap_is_percent_of_the_bound():
    assert gap_pct(9.0, 12.0) == pytest.approx(25.0)
    assert gap_pct(0.0, 0.0) == 0.0


def test_a_view_that_pairs_with_itself_counts_in_every_bound_explicit_form_too():
    # relative view floor 0: the same view taken twice is a stereo pair (DESIGN §5 as scored)
    th = {"angle_mode": "vector", "view_max_deg": 45, "illumination_deg": [0, 90],
          "relative_view_deg": [0, 10], "relative_illumination_max_deg": None}
    faces = [{"step": 0.5, "cap": 1.0}]
    nodes = [(0, 0.0, 100.0, 10.0, [{"face": 0, "score": 0.5, "view": (0.0, 5.0), "sun": (0.0, 10.0)}])]
    inst = optw_instance([[0.0]], nodes, faces=faces, thresholds=th, time_budget_s=100.0)
    twice = score_plan(inst, Plan((Stop(0, (0, 0)),)))
    assert twice.feasible and twice.J == 1.0
    assert twice.achievable_max == 1.0
    assert routing_free(inst).J == 1.0 and pytest.approx(1.0) == path_relaxation(inst, 5.0).J


def test_images_at_a_named_end_taken_on_the_way_count_in_the_path_relaxation():
    # end position 1 is imaged early (window [0, 10]), then the rover goes on to position 2
    # and comes back: the end's first arrival is not its last
    dist = [[0.0, 5.0, 12.0], [5.0, 0.0, 10.0], [12.0, 10.0, 0.0]]
    inst = optw_instance(dist, [(1, 0.0, 10.0, 0.0, 3.0), (2, 0.0, 100.0, 0.0, 4.0)], end=1,
                         time_budget_s=100.0)
    optimum = brute_force_optimum(inst, max_stops=2)
    assert optimum == 7.0
    assert pytest.approx(7.0) == path_relaxation(inst, 5.0).J


def tight_grid(seed: int, to_end: bool = False) -> Instance:
    """pit-24-tight in small: a division distance budget makes a leg take a good part of a
    division (v_eff = 15 m per division), faces lit in one or two divisions only, a total
    distance budget, images that take no time (so every stop takes all its valid views).
    Seeds below 16: 3 positions, divisions and faces; from 16 on, 4 of each. `to_end`: the
    same draws, then a named end, a distance budget that covers the way there and some, and
    on odd seeds a time budget by which the rover must be there (enough to drive there)."""
    size = 3 if seed < 16 else 4
    rng = random.Random(1000 + seed)
    xs = sorted([0.0] + [rng.uniform(-25.0, 25.0) for _ in range(size - 1)]) if size > 3 else \
        sorted([0.0, rng.uniform(5.0, 25.0), rng.uniform(-25.0, -5.0)])
    dist = np.abs(np.subtract.outer(xs, xs))
    view = [[(rng.uniform(-40, 40), rng.uniform(-40, 40)) if rng.random() < 0.7 else None
             for _ in range(size)] for _ in range(size)]
    lit = [rng.sample(range(size), rng.choice([1, 2])) for _ in range(size)]  # per face: its divisions
    sun = [[(0.0, 20.0) if t in lit[p] else None for p in range(size)] for t in range(size)]
    rover: dict[str, float] = {"total_distance_m": rng.uniform(15.0, 15.0 * size)}
    start, end = rng.randrange(size), None
    if to_end:
        end = rng.randrange(size)
        rover["total_distance_m"] = float(dist[start, end]) + rng.uniform(0.0, 10.0 * size)
        if seed % 2:  # time to drive there (at v_eff, 15 m per 1000 s) and some
            rover["time_budget_s"] = float(dist[start, end]) / 0.015 + rng.uniform(0.0, 0.5) * 1000.0 * size
    return grid_instance(view, sun, dist, division_s=1000.0, speed_mps=1.0, division_distance_m=15.0,
                         start=start, end=end, **rover)


TIGHT_SEEDS = [*range(16), *range(17, 23)]  # 16 and 23: the brute force takes 5–20 s


@pytest.fixture(scope="module")
def tight_optima():
    return {seed: brute_force_optimum(tight_grid(seed), max_stops=5, every_valid_view=True) for seed in TIGHT_SEEDS}


@pytest.mark.parametrize("seed", TIGHT_SEEDS)
def test_the_walk_bound_is_the_optimum_where_the_timing_limits_the_value(seed, tight_optima):
    # images take no time and no relative illumination limit applies: the walk search's
    # relaxation is the problem itself, so its bound must be the optimum, not only above it
    inst = tight_grid(seed)
    walked = walk_bound(inst, time_limit_s=30.0)
    assert walked is not None and walked.source == "walk search"
    assert pytest.approx(tight_optima[seed]) == walked.J
    if walked.J > 0:  # the walk it came from, as a plan, earns it (images take no time here)
        witness = score_plan(inst, Plan(walked.witness))
        assert witness.feasible and pytest.approx(walked.J) == witness.J
    assert tight_optima[seed] - 1e-9 <= path_relaxation(inst, 5.0).J
    assert tight_optima[seed] - 1e-9 <= best_bound(inst, 10.0).J


def test_some_tight_grids_need_the_time_to_be_bounded(tight_optima):
    # the path relaxation lets a view at a position passed early count in a later division
    loose = [seed for seed in TIGHT_SEEDS
             if tight_optima[seed] + 1e-9 < path_relaxation(tight_grid(seed), 5.0).J]
    assert loose, "no tight grid where only the walk bound is tight: the family tests nothing new"


def test_a_view_reached_as_its_window_closes_counts_in_the_walk_bound():
    # a 15 m leg takes exactly one division at v_eff: the rover reaches position 1 at the
    # close of division 0, the only one lit there (windows are closed, docs/optwind.md)
    view = [[None], [(0.0, 10.0)]]
    sun = [[(0.0, 20.0)], [None]]
    inst = grid_instance(view, sun, [[0.0, 15.0], [15.0, 0.0]], division_s=1000.0,
                         division_distance_m=15.0, total_distance_m=15.0)
    assert score_plan(inst, Plan((Stop(inst.node_index(0, 1), (0,)),))).J == 0.5
    walked = walk_bound(inst, 5.0)
    assert walked is not None and walked.J == 0.5


END_SEEDS = range(16)


@pytest.fixture(scope="module")
def end_optima():
    return {seed: brute_force_optimum(tight_grid(seed, to_end=True), max_stops=5, every_valid_view=True)
            for seed in END_SEEDS}


@pytest.mark.parametrize("seed", END_SEEDS)
def test_the_walk_bound_is_the_optimum_with_a_named_end(seed, end_optima):
    # the walk must be able to go on to the end within the distance budget, and by the time
    # budget where there is one (DESIGN §6); images take no time, so R is the problem itself
    inst = tight_grid(seed, to_end=True)
    walked = walk_bound(inst, time_limit_s=30.0)
    assert walked is not None and walked.source == "walk search"
    assert pytest.approx(end_optima[seed]) == walked.J
    if walked.J > 0:
        witness = score_plan(inst, Plan(walked.witness))
        assert witness.feasible and pytest.approx(walked.J) == witness.J
    assert end_optima[seed] - 1e-9 <= best_bound(inst, 10.0).J


def test_the_named_end_limits_some_of_the_small_grids(end_optima):
    # on these the same grid with a free end earns more: the end's way back and deadline bite
    # (otherwise the tests above could not tell a search that forgets the end)
    freer = [seed for seed in END_SEEDS
             if end_optima[seed] + 1e-9 < brute_force_optimum(_free_end(tight_grid(seed, to_end=True)),
                                                               max_stops=5, every_valid_view=True)]
    assert len(freer) >= 3, freer


def _free_end(inst: Instance) -> Instance:
    from pvt_app.optwind.instance import instance_from_dict

    doc = inst.to_json()
    doc["positions"]["end"] = None
    return instance_from_dict(doc)


@pytest.mark.parametrize("planner", ["greedy", "tointrep", "ils:iterations=50", "exact"])
def test_every_planner_stays_under_the_walk_bound_with_a_named_end(planner):
    for seed in range(0, 16, 3):
        inst = tight_grid(seed, to_end=True)
        walked = walk_bound(inst, time_limit_s=30.0)
        result = run_planner(planner, inst, time_limit_s=5)
        assert walked is not None and result.score.J <= walked.J + 1e-9


@pytest.mark.parametrize("bug", ["no way to the end", "no deadline at the end"])
def test_a_walk_search_that_forgets_the_end_is_caught(bug, monkeypatch, end_optima):
    # plant the bug, then look for the seeds where the equality test above would fail
    import pvt_app.optwind.walks as walks

    real = walks._Search.__init__

    def forgetful(self, inst, *args, **kwargs):  # type: ignore[no-untyped-def]
        real(self, inst, *args, **kwargs)
        budget, length = inst.rover.time_budget_s, inst.spec.divisions.length_s
        free = float(inst.n_divisions) if budget is None else min(float(inst.n_divisions), budget / length)
        self.last = [free] * len(self.last)
        if bug == "no way to the end":
            self.home = [0.0] * len(self.home)

    monkeypatch.setattr(walks._Search, "__init__", forgetful)
    found = {seed: walk_bound(tight_grid(seed, to_end=True), 30.0) for seed in END_SEEDS}
    caught = [seed for seed, bound in found.items() if bound is None or pytest.approx(end_optima[seed]) != bound.J]
    assert caught


def test_no_walk_counts_where_the_end_cannot_be_reached():
    # position 0 sees the face, but no leg leads from it to the end (and no distance budget)
    inst = grid_instance([[(0.0, 5.0)], [(0.0, 30.0)]], [[(0.0, 10.0)]], [[0.0, None], [None, 0.0]], end=1)
    assert not score_plan(inst, Plan(())).feasible
    walked = walk_bound(inst, 5.0)
    assert walked is not None and walked.J == 0.0


def test_the_walk_bound_proves_nothing_where_it_does_not_apply_or_runs_out_of_time():
    assert walk_bound(revisit_instance(), 5.0) is None  # explicit nodes
    assert walk_bound(tight_grid(0), 0.0) is None  # no time: not finished, no claim


def test_a_walk_search_that_goes_too_deep_claims_nothing(monkeypatch):
    import pvt_app.optwind.walks as walks

    monkeypatch.setattr(walks, "MAX_DEPTH", 0)  # no stay beyond the start
    deep = [seed for seed in TIGHT_SEEDS if walk_bound(tight_grid(seed), 5.0) is None]
    assert deep  # those that needed a second stay were not claimed


def test_exact_proves_its_warm_start_optimal_by_a_bound_over_every_plan(optima):
    # max_nodes=6 leaves no room for node copies, so the model's own bound would not cover
    # revisits: exact seeks a bound over every plan first, and ils's plan meets it
    inst = random_grid(11)
    result = run_planner("exact:max_nodes=6", inst, time_limit_s=10)
    meta = result.plan.meta
    assert result.score.feasible and pytest.approx(optima[11]) == result.score.J
    assert meta["status"] == "OPTIMAL" and meta["bound_source"] == "walk search"
    assert pytest.approx(optima[11]) == meta["bound_J"] and meta["gap_pct"] == 0.0
    assert meta["plan_from"].startswith("warm start (proven optimal")
