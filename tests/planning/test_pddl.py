"""The `pddl` planner: the OPTWIND as PDDL, solved by unified-planning's engines, read back
and scored by our value function (DESIGN §7)."""

from __future__ import annotations

import argparse
import importlib.util
import shutil
from functools import cache

import pytest
from pvt_planner_pddl import PddlPlanner, plan_from_actions  # noqa: E402
from pvt_planner_pddl.export import add_export_pddl_arguments, cmd_export_pddl, export_pddl  # noqa: E402

from pvt_app.errors import PlanError
from pvt_app.files.atomic import write_json_atomic
from pvt_app.optwind.contract import PlanRequest
from pvt_app.optwind.value import score_plan
from pvt_app.planning.run import PlanResult, run_planner
from pvt_app.testing import chord_distances, grid_instance, optw_instance
from tests.optwind.test_worked_example import AZ, view_angle, worked_example  # noqa: E402  (the §3.4 instance)


def tiny_pair():  # type: ignore[no-untyped-def]
    """One face, two positions 30° apart around it, two divisions: a stereo pair is 100 %."""
    return grid_instance([[[0.0, 0.0]], [[0.0, 30.0]]], [[[0.0, 10.0]], [[0.0, 10.0]]],
                         [[0, 10], [10, 0]], division_s=100.0)


# --- which engines this machine has --------------------------------------------------
MODULES = {"fast-downward": "up_fast_downward", "enhsp": "up_enhsp", "tamer": "up_tamer", "lpg": "up_lpg"}


def missing(engine: str) -> str | None:
    if importlib.util.find_spec(MODULES[engine]) is None:
        return f"{MODULES[engine]} is not installed"
    if engine == "enhsp" and shutil.which("java") is None:
        return "ENHSP needs Java (java is not on PATH)"
    return None


def engine_param(engine: str, *more: str):  # type: ignore[no-untyped-def]
    reason = missing(engine)
    marks = [pytest.mark.skip(reason=reason)] if reason else []
    return pytest.param(engine, *more, marks=marks, id=engine)


@cache
def solved(spec: str, which: str = "worked") -> PlanResult:
    inst = worked_example() if which == "worked" else tiny_pair()
    return run_planner(spec, inst, time_limit_s=60)


# --- engines on the worked example ---------------------------------------------------


@pytest.mark.parametrize("engine", [engine_param("fast-downward"), engine_param("enhsp"), engine_param("lpg")])
def test_each_engine_plans_the_worked_example_feasibly(engine: str) -> None:
    result = solved(f"pddl:engine={engine}")
    assert result.score.feasible, result.score.violation
    assert result.score.value_pct > 0
    assert result.plan.meta["engine"] == engine
    # The plan is scored by our value function, not by the engine's metric.
    assert score_plan(result.instance, result.plan).J == result.score.J


@pytest.mark.parametrize("engine", [engine_param("fast-downward"), engine_param("enhsp")])
def test_the_oversubscription_planner_reaches_full_value_on_the_worked_example(engine: str) -> None:
    result = solved(f"pddl:engine={engine}:encoding=discrete")
    assert result.plan.meta["goals"] == "oversubscription"
    assert result.score.value_pct == pytest.approx(100.0)


@pytest.mark.parametrize("engine", [engine_param("tamer")])
def test_tamer_solves_a_small_temporal_instance(engine: str) -> None:
    # TAMER does not solve the worked example's temporal encoding within a minute (docs/pddl.md).
    result = solved("pddl:engine=tamer", "tiny")
    assert result.score.feasible and result.score.value_pct == pytest.approx(100.0)


@pytest.mark.parametrize("engine", [engine_param("fast-downward")])
def test_a_stereo_pair_respects_the_relative_illumination_limit(engine: str) -> None:
    # Table 7.1: relative illumination ≤ 15°. The sun is 40°, 60°, 45° off the face normal
    # in divisions 0–2, and position 1 is first reached in division 1: pairing (0, 0) with
    # (1, 1) would be 20° apart and earn nothing; (0, 0)+(2, 1) or (1, 0)+(2, 1) earn 100 %.
    inst = grid_instance([[[0.0, 0.0]], [[0.0, 10.0]]], [[[0.0, 40.0]], [[0.0, 60.0]], [[0.0, 45.0]]],
                         [[0, 150], [150, 0]], division_s=100.0, thresholds="table-7.1")
    result = run_planner(f"pddl:engine={engine}", inst, time_limit_s=60)
    assert result.score.value_pct == pytest.approx(100.0)


# --- reading a plan back -------------------------------------------------------------


def test_images_become_stops_in_time_order_grouped_by_node() -> None:
    inst = worked_example()
    actions = [
        ["image-pair", ["l4", "p0", "t1", "l3", "v1", "v2"], 3700.0],
        ["image-first", ["l3", "p0", "t0", "v1"], 60.0],
        ["move", ["l0", "l3"], 0.0],
        ["image-first", ["l3", "p1", "t0", "v1"], 61.0],
    ]
    plan = plan_from_actions(inst, actions, "lpg")
    assert [(divmod(s.node, 6), s.faces) for s in plan.stops] == [((0, 3), (0, 1)), ((1, 4), (0,))]
    assert score_plan(inst, plan).value_pct == pytest.approx(30.0)


def test_a_stop_the_schedule_rules_reject_is_dropped_and_counted() -> None:
    inst = worked_example()
    # Division 2 then division 0: the second window has closed by the time it is reached.
    actions = [["image-first", ["l3", "p0", "t2", "v1"], 0.0], ["image-first", ["l4", "p1", "t0", "v1"], 1.0]]
    plan = plan_from_actions(inst, actions, "fast-downward")
    assert [divmod(s.node, 6) for s in plan.stops] == [(2, 3)]
    assert plan.meta["dropped_views"] == 1
    assert score_plan(inst, plan).feasible


def test_stops_are_dropped_from_the_end_until_the_end_position_is_within_the_budget() -> None:
    # Fast Downward's ticks clock does not encode the distance budget: the plan is cut here.
    view = [[view_angle(p, f) for f in AZ] for p in AZ]
    sun = [[[0.0, 10.0]] * 6] * 5
    inst = grid_instance(view, sun, chord_distances(AZ, 50.0), end=3, total_distance_m=250)
    actions = [["image-first", ["l3", "p0", "t0", "v1"], 0.0], ["image-first", ["l0", "p2", "t1", "v1"], 1.0]]
    plan = plan_from_actions(inst, actions, "fast-downward")
    assert [divmod(s.node, 6) for s in plan.stops] == [(0, 3)]  # 100 m out, 100 back, 100 to the end: too far
    assert plan.meta["dropped_views"] == 1
    assert score_plan(inst, plan).feasible


# --- failures are PlanErrors that say what happened ------------------------------------


@pytest.mark.parametrize("engine", [engine_param("lpg")])
def test_an_engine_that_cannot_take_the_encoding_gives_a_plan_error(engine: str) -> None:
    with pytest.raises(PlanError, match="lpg"):
        run_planner("pddl:engine=lpg:encoding=discrete", worked_example(), time_limit_s=30)


def test_no_time_left_gives_a_plan_error_naming_the_engine() -> None:
    with pytest.raises(PlanError, match=r"fast-downward.*timeout"):
        run_planner("pddl:engine=fast-downward", worked_example(), time_limit_s=0.1)


def test_cancelling_stops_the_engine_with_a_plan_error() -> None:
    request = PlanRequest(options={"engine": "fast-downward", "encoding": "discrete", "clock": "ticks",
                                   "goals": "auto"}, time_limit_s=60, cancelled=lambda: True)
    with pytest.raises(PlanError, match="cancelled"):
        PddlPlanner().plan(worked_example(), request)


def test_too_many_goals_for_the_oversubscription_planner_is_refused_with_the_way_out() -> None:
    view = [[[0.0, 0.0]] * 8, [[0.0, 30.0]] * 8]
    inst = grid_instance(view, [[[0.0, 10.0]] * 8], [[0, 10], [10, 0]])  # 8 faces: 16 soft goals
    with pytest.raises(PlanError, match="goals=compiled"):
        run_planner("pddl:goals=oversubscription", inst, time_limit_s=30)


def test_explicit_node_instances_are_not_encoded() -> None:
    inst = optw_instance([[0]], [(0, 0, 10, None, [{"face": 0, "score": 1}])], faces=[{}])
    with pytest.raises(PlanError, match="grid instances"):
        run_planner("pddl", inst, time_limit_s=30)


# --- export --------------------------------------------------------------------------


@pytest.mark.parametrize("encoding,clock", [("temporal", "ticks"), ("discrete", "ticks"), ("discrete", "numeric")])
def test_exported_pddl_reads_back_with_unified_planning(tmp_path, encoding: str, clock: str) -> None:  # type: ignore[no-untyped-def]
    from unified_planning.io import PDDLReader

    paths = export_pddl(worked_example(), tmp_path, encoding, clock=clock)
    assert [p.name for p in paths] == ["domain.pddl", "problem.pddl"]
    problem = PDDLReader().parse_problem(str(paths[0]), str(paths[1]))
    assert {a.name for a in problem.actions} >= {"image-first", "image-pair"}
    assert {o.name for o in problem.objects(problem.user_type("position"))} == {f"l{i}" for i in range(6)}
    if encoding == "temporal":
        assert problem.timed_effects  # windows and lighting as timed initial literals
    else:
        assert problem.quality_metrics  # soft goals compiled into action costs


def test_export_pddl_command_writes_both_files(tmp_path, capsys) -> None:  # type: ignore[no-untyped-def]
    source = write_json_atomic(tmp_path / "worked.optwind.json", worked_example().to_json())
    parser = argparse.ArgumentParser()
    add_export_pddl_arguments(parser)
    args = parser.parse_args([str(source), "-o", str(tmp_path / "out"), "--encoding", "temporal"])
    assert cmd_export_pddl(args) == 0
    assert (tmp_path / "out" / "domain.pddl").read_text().startswith("(define (domain")
    assert "(:durative-action move" in (tmp_path / "out" / "domain.pddl").read_text()
    assert "temporal encoding" in capsys.readouterr().out
