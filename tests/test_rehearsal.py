"""The rehearsal timeline: every number from the scorer, events in time order."""

from __future__ import annotations

import json
from datetime import UTC, datetime

import pytest

from pvt_app.errors import InputError
from pvt_app.planning.run import run_planner
from pvt_app.report.timeline import build_timeline, load_captures, mission_start
from pvt_app.site import load_site
from pvt_app.world import build_world
from pvt_app.world.instance import world_instance


@pytest.fixture(scope="module")
def simple_pit():
    world = build_world(load_site("simple-pit"))
    return world, world_instance(world)


@pytest.mark.parametrize("planner", ["greedy", "tointrep"])
def test_cumulative_value_matches_the_scorer_at_every_stop(simple_pit, planner):
    world, inst = simple_pit
    result = run_planner(planner, inst)
    tl = build_timeline(world, inst, result.plan, result.score)
    for k, stop in enumerate(result.score.stops):
        event = tl.events[tl.last_event_of_stop(k)]
        assert event.cumulative_value_pct == stop.cumulative_value_pct
        assert event.cumulative_expected_pct == stop.cumulative_expected_pct
    assert tl.events[-1].kind == "end"
    assert tl.events[-1].cumulative_value_pct == pytest.approx(result.score.value_pct)
    images = [e for e in tl.events if e.kind == "image"]
    assert len(images) == result.score.n_views
    assert sum(e.earned for e in images) == pytest.approx(result.score.J)
    starts = [e.t_start_s for e in tl.events]
    assert starts == sorted(starts)


def test_a_view_that_earns_nothing_says_why(simple_pit):
    from pvt_app.optwind.plan import Plan, Stop

    world, inst = simple_pit
    # Face 3 of simple-pit is never lit (thesis §3.4): imaging it earns nothing.
    plan = Plan((Stop(inst.node_index(2, 0), (3,)),))
    from pvt_app.optwind.value import score_plan

    tl = build_timeline(world, inst, plan, score_plan(inst, plan))
    image = next(e for e in tl.events if e.kind == "image")
    assert image.outcome == "nothing"
    assert image.reason in ("unlit", "not visible", "too oblique")
    assert image.reason in image.summary


def test_sun_is_reported_at_each_event(simple_pit):
    world, inst = simple_pit
    result = run_planner("tointrep", inst)
    tl = build_timeline(world, inst, result.plan, result.score)
    assert tl.sun_az_deg.shape == tl.sun_el_deg.shape == (len(tl),)
    image = next(i for i, e in enumerate(tl.events) if e.kind == "image")
    assert 0.0 < tl.sun_el_deg[image] < 90.0  # the simple pit is imaged in daylight


def test_index_at_finds_the_event_under_way(simple_pit):
    world, inst = simple_pit
    result = run_planner("tointrep", inst)
    tl = build_timeline(world, inst, result.plan, result.score)
    k = len(tl) // 2
    assert tl.index_at(tl.events[k].t_start_s + 1e-6) >= k
    assert tl.index_at(-5.0) == 0


def test_mission_start_is_utc():
    class Mission:
        start = "2026-03-01T12:00:00"

    class Site:
        mission = Mission()

    assert mission_start(Site()) == datetime(2026, 3, 1, 12, tzinfo=UTC)
    Mission.start = "not a date"
    with pytest.raises(InputError, match="mission.start"):
        mission_start(Site())


def test_load_captures(tmp_path):
    (tmp_path / "capture.jsonl").write_text(
        json.dumps({"event": "drive", "stop": 0}) + "\n"
        + json.dumps({"event": "capture", "stop": 1, "face": 4, "image": "images/s1_f4.png"}) + "\n")
    assert load_captures(tmp_path) == {(1, 4): tmp_path / "images" / "s1_f4.png"}
    (tmp_path / "capture.jsonl").write_text('{"event": "capture", "stop": "x"}\n')
    with pytest.raises(InputError, match="line 1"):
        load_captures(tmp_path)
    with pytest.raises(InputError, match="capture.jsonl"):
        load_captures(tmp_path / "nowhere")
