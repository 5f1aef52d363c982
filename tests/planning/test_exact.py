"""The `exact` planner (CP-SAT): it proves optima, its objective is the value function's J,
and no small plan beats it."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from pvt_app.errors import InputError, PlanError
from pvt_app.optwind.instance import instance_from_dict
from pvt_app.optwind.plan import Plan, Stop
from pvt_app.optwind.value import absolute_ratings, score_plan
from pvt_app.planning.run import run_planner
from pvt_app.site import load_site
from pvt_app.testing import chord_distances, grid_instance
from pvt_app.world import build_world
from pvt_app.world.instance import world_instance
from tests.optwind.test_explicit_nodes import museum, optw
from tests.optwind.test_worked_example import AZ, view_angle, worked_example

WITH_SUN_LIMIT = {
    "angle_mode": "vector", "view_max_deg": 50, "illumination_deg": [0, 85],
    "relative_view_deg": [15, 50], "relative_illumination_max_deg": 40,
}
COMPONENTS = {"angle_mode": "components", "view_max_deg": [40, 40], "illumination_min_deg": 0,
              "illumination_max_deg": [80, 80], "relative_view_deg": [15, 60],
              "relative_view_max_deg": [50, 50], "relative_illumination_max_deg": None}


def test_worked_example_reaches_full_value_and_proves_it():
    result = run_planner("exact", worked_example(), time_limit_s=20)
    assert result.score.feasible, result.score.violation
    assert result.score.value_pct == pytest.approx(100.0)
    meta = result.plan.meta
    assert meta["status"] == "OPTIMAL"
    assert meta["bound_J"] == pytest.approx(meta["objective_J"]) == pytest.approx(result.score.J)
    assert meta["gap_pct"] == pytest.approx(0.0)


def test_simple_pit_optimum_is_at_least_greedy():
    inst = world_instance(build_world(load_site("simple-pit")))
    exact = run_planner("exact", inst, time_limit_s=30)
    greedy = run_planner("greedy", inst)
    assert exact.plan.meta["status"] == "OPTIMAL"
    assert exact.score.feasible, exact.score.violation
    assert exact.score.J >= greedy.score.J - 1e-9
    assert pytest.approx(exact.plan.meta["bound_J"]) == exact.score.J


# ---------------------------------------------------------------------------------------
# The model and the value function agree; no plan of up to three stops does better


def random_instance(seed: int):
    """3–5 positions, 3 divisions, 4 faces; random angles, points, service and budgets."""
    rng = np.random.default_rng(seed)
    n_pos = int(rng.integers(3, 6))

    def angles(rows: int, spread: float) -> list[list[list[float] | None]]:
        return [[None if rng.random() < 0.2 else list(rng.uniform(-spread, spread, 2)) for _ in range(4)]
                for _ in range(rows)]

    points = rng.uniform(0, 100, (n_pos, 2))
    dist = np.linalg.norm(points[:, None] - points[None], axis=-1)
    thresholds = ["section-3.3", WITH_SUN_LIMIT, COMPONENTS][seed % 3]
    rover = {"total_distance_m": 180.0} if seed % 2 else {"time_budget_s": 150.0}
    return grid_instance(angles(n_pos, 60), angles(3, 80), dist, division_s=60.0, thresholds=thresholds,
                         service_s=float(rng.choice([0.0, 10.0, 25.0])), cap=[1.0, 0.5][seed % 4 == 3],
                         start=int(rng.integers(n_pos)), **rover)


def best_small_plan(inst, max_stops: int = 3) -> float:
    """Brute force: every sequence of up to `max_stops` distinct nodes, every set of valid
    faces at each, scored by `score_plan`. Shortcuts that lose nothing: the schedule
    depends on how many faces a stop images, not which, and more views never earn less; so
    when one set of k faces breaks a rule every set of k does, the last stop takes only
    the largest sets that fit, and a prefix whose open faces could not beat the best so
    far even at full cap is not extended."""
    ratings = absolute_ratings(inst)
    valid = [tuple(np.flatnonzero(ratings.view_ok[l] & ratings.sun_ok[t]).tolist())
             for t in range(inst.n_divisions) for l in range(inst.n_positions)]
    open_cap = inst.cap * (ratings.view_ok.any(axis=0) & ratings.sun_ok.any(axis=0))
    best = 0.0

    def extend(stops: tuple[Stop, ...]) -> None:
        nonlocal best
        used = {s.node for s in stops}
        last = len(stops) + 1 == max_stops
        for node, faces in enumerate(valid):
            if node in used:
                continue
            for k in range(len(faces), 0, -1):
                plans = [stops + (Stop(node, c),) for c in itertools.combinations(faces, k)]
                if not score_plan(inst, Plan(plans[0])).feasible:
                    continue
                for plan in plans:
                    score = score_plan(inst, Plan(plan))
                    best = max(best, score.J)
                    if not last and score.J + float(np.sum(open_cap - score.face_scores)) > best + 1e-9:
                        extend(plan)
                if last:
                    break

    extend(())
    return best


@pytest.mark.parametrize("seed", range(8))
def test_model_objective_is_the_value_and_no_small_plan_beats_it(seed):
    inst = random_instance(seed)
    result = run_planner("exact", inst, time_limit_s=30, seed=seed)
    meta = result.plan.meta
    assert meta["status"] == "OPTIMAL"
    assert result.score.feasible, result.score.violation
    assert pytest.approx(meta["objective_J"]) == result.score.J
    brute = best_small_plan(inst)
    assert brute <= result.score.J + 1e-9
    if len(result.plan.stops) <= 3:
        assert brute == pytest.approx(result.score.J)


def test_without_a_warm_start_the_optimum_is_the_same():
    for seed in (1, 2):
        inst = random_instance(seed)
        warm = run_planner("exact", inst, time_limit_s=30)
        cold = run_planner("exact:warm_start=", inst, time_limit_s=30)
        assert cold.plan.meta["warm_start"] is None and warm.plan.meta["warm_start"] == "ils"
        assert pytest.approx(warm.score.J) == cold.score.J


# ---------------------------------------------------------------------------------------
# Explicit nodes


@pytest.mark.parametrize(("make", "optimum", "nodes"), [(optw, 14.0, {0, 2}), (museum, 1.0, {0, 1})])
def test_explicit_instance_gets_its_known_optimum(make, optimum, nodes):
    result = run_planner("exact", make(), time_limit_s=20)
    assert result.plan.meta["status"] == "OPTIMAL"
    assert result.score.feasible, result.score.violation
    assert pytest.approx(optimum) == result.score.J
    assert {s.node for s in result.plan.stops} == nodes


def test_views_of_one_face_with_different_scores_are_refused():
    doc = optw().to_json()
    doc["nodes"][1]["views"] = [{"face": 0, "score": 3.0}]
    with pytest.raises(PlanError, match="same score; face 0 has 3, 5"):
        run_planner("exact", instance_from_dict(doc))


# ---------------------------------------------------------------------------------------
# What exact refuses, and how it runs


def test_a_face_needing_three_views_is_refused():
    view = [[view_angle(p, f) for f in AZ] for p in AZ]
    sun = [[[0.0, 10.0]] * 6] * 5
    inst = grid_instance(view, sun, chord_distances(AZ, 50.0), cap=1.5)
    with pytest.raises(PlanError, match="exact supports faces that need at most two views"):
        run_planner("exact", inst)


def test_an_instance_above_max_nodes_is_refused_with_advice_when_asked():
    with pytest.raises(PlanError, match="30 nodes, more than max_nodes=10; use greedy"):
        run_planner("exact:max_nodes=10:above_max_nodes=refuse", worked_example())


def test_above_max_nodes_the_plan_comes_from_ils_with_a_proven_bound():
    result = run_planner("exact:max_nodes=10", worked_example(), time_limit_s=4)
    meta = result.plan.meta
    assert meta["plan_from"].startswith("ils")
    assert result.score.feasible and meta["objective_J"] == pytest.approx(result.score.J)
    assert meta["bound_J"] == pytest.approx(5.0)  # J_max of the §3.4 example
    assert meta["status"] == ("OPTIMAL" if result.score.J >= 5.0 - 1e-9 else "FEASIBLE")


def test_the_same_plan_twice_with_one_worker():
    inst = random_instance(5)
    first = run_planner("exact:workers=1", inst, seed=7, time_limit_s=30)
    second = run_planner("exact:workers=1", inst, seed=7, time_limit_s=30)
    assert first.plan.stops == second.plan.stops


def test_a_face_imaged_twice_at_one_stop_pairs_when_the_floor_is_zero():
    th = {"angle_mode": "vector", "view_max_deg": 45, "illumination_deg": [0, 90],
          "relative_view_deg": [0, 10], "relative_illumination_max_deg": None}
    inst = grid_instance([[[0.0, 5.0]]], [[[0.0, 10.0]]], [[0.0]], thresholds=th, service_s=10.0)
    result = run_planner("exact", inst, time_limit_s=10)
    assert pytest.approx(1.0) == result.score.J
    assert result.plan.stops == (Stop(0, (0, 0)),)


def test_locked_stops_are_kept_in_order():
    inst = worked_example()
    locked = (Stop(inst.node_index(1, 4), (0, 1, 2), locked=True), Stop(inst.node_index(3, 5), (2,), locked=True))
    result = run_planner("exact", inst, locked=locked, time_limit_s=20)
    assert result.score.feasible, result.score.violation
    kept = [s for s in result.plan.stops if s.locked]
    assert kept == list(locked)
    assert result.plan.meta["status"] == "OPTIMAL"


def test_progress_is_reported_and_cancelling_returns_a_feasible_plan():
    inst = world_instance(build_world(load_site("simple-pit")))
    seen: list[float] = []
    result = run_planner("exact", inst, progress=lambda j, _: seen.append(j), time_limit_s=30)
    assert seen and seen[-1] == pytest.approx(result.score.J)
    cancelled = run_planner("exact:warm_start=", inst, cancelled=lambda: True, time_limit_s=30)
    assert cancelled.score.feasible
    assert cancelled.plan.meta["status"] in {"OPTIMAL", "FEASIBLE", "UNKNOWN"}


def test_an_unreachable_end_gives_an_empty_plan_that_says_so():
    inst = grid_instance([[[0.0, 5.0]], [[0.0, 30.0]]], [[[0.0, 10.0]]], [[0.0, None], [None, 0.0]], end=1)
    result = run_planner("exact", inst, time_limit_s=10)
    assert result.plan.stops == ()
    assert result.plan.meta["status"] == "INFEASIBLE"


def test_a_warm_start_planner_that_is_not_installed_is_named():
    with pytest.raises(InputError, match="unknown planner 'gredy'"):
        run_planner("exact:warm_start=gredy", worked_example())


def test_out_of_time_before_any_solution_returns_the_warm_start(monkeypatch):
    """On a large model and a loaded machine CP-SAT may stop before it has read the hint
    back; the warm start is then still the best plan known, and the plan says so."""
    import pvt_planner_exact

    real = pvt_planner_exact._solver

    def starved(request, spent_s):  # type: ignore[no-untyped-def]
        solver = real(request, spent_s)
        solver.parameters.max_time_in_seconds = 0.0
        return solver

    monkeypatch.setattr(pvt_planner_exact, "_solver", starved)
    # Before its search, exact seeks a bound over every plan; on pit-24-tight the walk search
    # proves the optimum on a quiet machine and exact returns without CP-SAT (so this test
    # depended on the load). Here that step finds only the routing-free bound, which the
    # greedy warm start does not meet, so CP-SAT runs and is starved.
    from pvt_app.optwind.bounds import routing_free

    monkeypatch.setattr(pvt_planner_exact, "_bound_first", lambda instance, request, warm: routing_free(instance))
    inst = world_instance(build_world(load_site("pit-24-tight")))
    greedy = run_planner("greedy", inst, start=12)
    exact = run_planner("exact:warm_start=greedy", inst, start=12, time_limit_s=5)
    assert exact.plan.meta["status"] == "UNKNOWN"
    assert exact.plan.meta["plan_from"].startswith("warm start")
    assert greedy.score.J > 0
    assert exact.score.feasible and pytest.approx(greedy.score.J) == exact.score.J


def test_a_plan_that_meets_a_bound_over_every_plan_is_optimal_even_if_cp_sat_stopped_short():
    from pvt_planner_exact import _proved_by_bound

    meta = {"status": "FEASIBLE", "objective_J": 9.0, "bound_J": 9.0}
    _proved_by_bound(meta)
    assert meta["status"] == "OPTIMAL" and meta["gap_pct"] == 0.0 and "upper bound" in meta["status_note"]
    short = {"status": "FEASIBLE", "objective_J": 8.0, "bound_J": 10.0}
    _proved_by_bound(short)
    assert short["status"] == "FEASIBLE" and short["gap_pct"] == pytest.approx(20.0)


# ---------------------------------------------------------------------------------------
# The build watches the clock (no test here is timed: the clock is moved by hand)


class LateClock:
    """A clock for `pvt_planner_exact._now`: 0 for its first `on_time` readings, then far
    past any time limit."""

    def __init__(self, on_time: int) -> None:
        self.on_time, self.readings = on_time, 0

    def __call__(self) -> float:
        self.readings += 1
        return 0.0 if self.readings <= self.on_time else 1e9


def test_a_deadline_passed_before_the_build_returns_the_warm_start_with_a_bound(monkeypatch):
    import pvt_planner_exact

    from tests.optwind.test_bounds import brute_force_optimum, random_grid

    inst = random_grid(11)  # node copies for revisits; the routing-free bound is above the optimum
    monkeypatch.setattr(pvt_planner_exact, "_now", LateClock(on_time=1))  # the plan's start only
    result = run_planner("exact", inst, time_limit_s=10)
    meta = result.plan.meta
    assert meta["status"] == "UNKNOWN" and "while building the CP-SAT model" in meta["status_note"]
    assert meta["plan_from"].startswith("warm start") and meta["warm_start"] == "ils"
    assert result.score.feasible and result.score.J > 0
    assert pytest.approx(meta["objective_J"]) == result.score.J
    # the bound holds for every plan, the optimum included, and is not claimed as met
    optimum = brute_force_optimum(inst, max_stops=3)
    assert meta["bound_J"] >= optimum - 1e-9 and meta["bound_J"] > result.score.J + 1e-9
    assert meta["gap_pct"] > 0


def test_out_of_time_while_building_without_a_warm_start_returns_no_plan_and_a_bound(monkeypatch):
    import pvt_planner_exact

    monkeypatch.setattr(pvt_planner_exact, "_now", LateClock(on_time=1))
    result = run_planner("exact:warm_start=", random_instance(1), time_limit_s=10)
    meta = result.plan.meta
    assert result.plan.stops == () and meta["status"] == "UNKNOWN"
    assert meta["plan_from"].startswith("nothing") and meta["bound_J"] > 0


class StopAt:
    """A build's `stop`: False for its first `k` looks, True from then on; counts them."""

    def __init__(self, k: float) -> None:
        self.k, self.looks = k, 0

    def __call__(self) -> bool:
        self.looks += 1
        return self.looks > self.k


def full_build_checks(inst) -> int:  # type: ignore[no-untyped-def]
    from pvt_planner_exact.model import ExactModel

    never = StopAt(math.inf)
    ExactModel(inst, stop=never)
    return never.looks


@pytest.mark.parametrize("seed", [0, 3])
def test_a_build_stopped_at_any_point_leaves_nothing_behind(seed, monkeypatch):
    import pvt_planner_exact.model as model
    from pvt_planner_exact.model import ExactModel, OutOfTime

    monkeypatch.setattr(model, "CHECK_EVERY", 1)  # a look at the clock at every arc and view
    inst = random_instance(seed)
    untouched = str(ExactModel(inst).model.proto)  # the model in text form
    checks = full_build_checks(inst)
    assert checks > 20  # the build looks often, in every part
    for k in range(checks):
        with pytest.raises(OutOfTime):
            ExactModel(inst, stop=StopAt(k))
        assert str(ExactModel(inst).model.proto) == untouched


def test_a_plan_whose_build_ran_out_of_time_half_way_does_not_spoil_the_next(monkeypatch):
    import pvt_planner_exact
    import pvt_planner_exact.model as model

    inst = random_instance(3)
    fresh = run_planner("exact", inst, time_limit_s=30)
    assert fresh.plan.meta["status"] == "OPTIMAL"
    with monkeypatch.context() as patch:
        patch.setattr(model, "CHECK_EVERY", 1)
        half = full_build_checks(inst) // 2
        patch.setattr(pvt_planner_exact, "_now", LateClock(on_time=1 + half))
        stopped = run_planner("exact", inst, time_limit_s=30)
    assert stopped.plan.meta["plan_from"] == "warm start (the time ran out while building the CP-SAT model)"
    assert stopped.score.feasible and stopped.plan.meta["bound_J"] >= fresh.score.J - 1e-9
    again = run_planner("exact", inst, time_limit_s=30)
    assert again.plan.meta["status"] == "OPTIMAL"
    assert again.plan.stops == fresh.plan.stops and pytest.approx(fresh.score.J) == again.score.J


def test_a_build_that_ends_too_late_for_a_search_returns_the_best_plan_known(monkeypatch):
    import pvt_planner_exact
    from pvt_planner_exact.model import ExactModel

    from tests.optwind.test_bounds import random_grid

    class Unwatched(ExactModel):  # a build that never looks at the clock, so it ends late
        def __init__(self, inst, locked=(), stop=None):  # type: ignore[no-untyped-def]
            super().__init__(inst, locked)

    searches: list[object] = []
    monkeypatch.setattr(pvt_planner_exact, "ExactModel", Unwatched)
    monkeypatch.setattr(pvt_planner_exact, "_solver", lambda *args: searches.append(args))
    monkeypatch.setattr(pvt_planner_exact, "_now", LateClock(on_time=1))
    result = run_planner("exact", random_grid(11), time_limit_s=10)
    meta = result.plan.meta
    assert not searches  # no CP-SAT search was started
    assert meta["plan_from"] == "warm start (no time was left for a CP-SAT search once the model was built)"
    assert meta["status"] == "UNKNOWN" and result.score.feasible and result.score.J > 0
    assert meta["bound_J"] >= result.score.J and meta["revisits"].startswith("modelled")
