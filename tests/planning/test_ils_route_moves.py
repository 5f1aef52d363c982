"""The route search's O(1) tests, its moves, and its parallel restarts (`ils:workers=N`).

The swap test (`Route.replacement_table`) must say exactly what rescheduling the swapped
route says, and the shortening step's travel change exactly what summing the moved route's
legs says; a run with workers keeps worker 0's plan unless another is better, so with a
seed and an iteration budget it is reproducible and never worse than one worker."""

from __future__ import annotations

import random
from pathlib import Path

import numpy as np
import pytest
from pvt_planner_ils.optw import Route, _moved, _moves, _travel_change, additive_values, shorten
from pvt_planner_ils.optw_search import RouteSearch, goes_back_to_best
from pvt_planner_ils.search import Objective

from pvt_app.bench.optw_files import OPTW_DIR_ENV, locate_optw, read_optw
from pvt_app.planning.run import run_planner

OPTW = locate_optw(Path(__file__).resolve().parents[3] / "shared" / "benchmarks" / "optw")
needs_optw = pytest.mark.skipif(OPTW is None, reason=f"OPTW benchmarks not found: set ${OPTW_DIR_ENV}")


def _search(name: str, folder: str = "solomon") -> RouteSearch:
    assert OPTW is not None
    inst = read_optw(OPTW / folder / f"{name}.txt")
    values = additive_values(inst)
    assert values is not None
    return RouteSearch(inst, values, Objective(), random.Random(0))


@needs_optw
@pytest.mark.parametrize("name", ["r101", "c201", "rc105"])
def test_swap_test_agrees_with_rescheduling_every_swap(name):
    search = _search(name)
    m = search.m
    checked = 0
    for power in (1.0, 3.0):
        route = search.construct(power=power)
        assert route.feasible
        out = np.ones(len(m.value), bool)
        out[route.pts] = False
        pool = m.free[out[m.free]]
        at = np.flatnonzero(search.is_free[route.pts])
        table = route.replacement_table(pool, at)
        for c, node in enumerate(pool.tolist()):
            for a, place in enumerate(at.tolist()):
                pts = list(route.pts)
                pts[place] = node
                assert bool(table[c, a]) == Route(m, pts).feasible, (node, place)
                checked += 1
        assert table.any() and not table.all()  # both verdicts occur
    assert checked > 1000


@needs_optw
def test_replace_keeps_the_route_feasible_and_never_loses_score():
    search = _search("r202")
    route = search.construct(power=1.0)
    before = route.score
    search.replace(route)
    assert route.feasible and route.score >= before


@needs_optw
def test_two_workers_are_reproducible_and_no_worse_than_one():
    assert OPTW is not None
    inst = read_optw(OPTW / "solomon" / "r201.txt")
    one = run_planner("ils:iterations=20", inst, seed=4).score
    runs = [run_planner("ils:iterations=20:workers=2", inst, seed=4) for _ in range(2)]
    assert runs[0].plan.stops == runs[1].plan.stops
    assert runs[0].score.feasible and runs[0].score.J >= one.J


def test_moves_relocate_and_reverse_as_named():
    pts = np.arange(6)
    kind, i, j = np.array([False, False, True]), np.array([1, 3, 1]), np.array([3, 1, 3])
    assert _moved(pts, kind, i, j).tolist() == [[0, 2, 3, 1, 4, 5], [0, 3, 1, 2, 4, 5], [0, 3, 2, 1, 4, 5]]


@pytest.mark.parametrize("k", [2, 3, 8, 30])
def test_travel_change_of_every_move_is_the_moved_routes_travel_less_the_old(k):
    rng = np.random.default_rng(k)
    travel = rng.random((k + 6, k + 6)) * 10.0  # asymmetric, so reversals count both ways
    pts = rng.permutation(k + 6)[: k + 2]
    kind, i, j = _moves(k, window=5)
    assert kind.any() and not kind.all()
    routes = _moved(pts, kind, i, j)
    assert all(sorted(r) == sorted(pts) for r in routes.tolist())  # the same visits, moved
    assert (routes[:, 0] == pts[0]).all() and (routes[:, -1] == pts[-1]).all()
    summed = travel[routes[:, :-1], routes[:, 1:]].sum(axis=1) - travel[pts[:-1], pts[1:]].sum()
    np.testing.assert_allclose(_travel_change(travel, pts, kind, i, j), summed, atol=1e-9)


@needs_optw
def test_shorten_keeps_visits_and_rules_and_cuts_travel():
    search = _search("r202")
    route = search.construct(power=1.0)
    route.pts = [route.pts[0], *reversed(route.pts[1:-1]), route.pts[-1]]
    route.update()
    if not route.feasible:  # reversed may break windows; then shorten the built route
        route = search.construct(power=3.0)
    m = search.m
    before_pts, before = sorted(route.pts), m.TT[route.pts[:-1], route.pts[1:]].sum()
    assert shorten(route, search.is_locked)
    assert route.feasible and sorted(route.pts) == before_pts
    assert m.TT[route.pts[:-1], route.pts[1:]].sum() < before



def test_a_regrown_route_is_not_sent_back_to_the_best_while_exploring():
    assert goes_back_to_best(30, 30, settled=False, regrown=False)  # before any regrowth: as always
    assert goes_back_to_best(60, 30, settled=True, regrown=True)  # intensifying: as always
    assert not goes_back_to_best(30, 30, settled=False, regrown=True)  # exploring a regrown route
    assert not goes_back_to_best(29, 30, settled=True, regrown=False)
    assert not goes_back_to_best(0, 30, settled=True, regrown=False)
