"""Plan files into the app, and pictures only of the plan that was executed (issue 17,
defect 2): a run directory records the plan's digest; the rehearsal of another plan shows
no picture and says why."""

from __future__ import annotations

import json

import pytest

from pvt_app.files.atomic import write_json_atomic
from pvt_app.optwind.plan import plan_to_dict
from pvt_app.optwind.provenance import plan_digest, run_plan_problem
from pvt_app.planning.run import run_planner
from pvt_app.report.timeline import build_timeline
from tests.tui.conftest import SIZE, shown, wait_for, world_ready


@pytest.fixture(scope="module")
def simple_pit():
    from pvt_app.site import load_site
    from pvt_app.world import build_world
    from pvt_app.world.instance import world_instance

    world = build_world(load_site("simple-pit"))
    return world, world_instance(world)


def first_image(world, inst, result):
    tl = build_timeline(world, inst, result.plan, result.score)
    return next((k, e) for k, e in enumerate(tl.events) if e.kind == "image")


def test_the_digest_is_of_what_the_rover_does(simple_pit):
    _, inst = simple_pit
    a, b = run_planner("greedy", inst).plan, run_planner("tointrep", inst).plan
    assert plan_digest(a, inst) == plan_digest(a, inst) and plan_digest(a, inst) != plan_digest(b, inst)


def test_an_older_run_is_checked_by_its_plan_file(simple_pit, tmp_path):
    _, inst = simple_pit
    plan = run_planner("greedy", inst).plan
    write_json_atomic(tmp_path / "p.json", plan_to_dict(plan, inst))
    (tmp_path / "run.json").write_text(json.dumps({"format": "pvt-run/1", "plan": str(tmp_path / "p.json"),
                                                    "instance_hash": inst.hash}))
    assert run_plan_problem(tmp_path, plan, inst) == ("same", "")
    other = run_planner("tointrep", inst).plan
    verdict, why = run_plan_problem(tmp_path, other, inst)
    assert verdict == "other" and "executed another plan (p.json)" in why


async def test_imported_plans_and_pictures_of_the_executed_plan_only(make, tmp_path, simple_pit):
    world, inst = simple_pit
    greedy, tointrep = run_planner("greedy", inst), run_planner("tointrep", inst)
    for name, result in (("greedy", greedy), ("tointrep", tointrep)):
        write_json_atomic(tmp_path / f"{name}.json", plan_to_dict(result.plan, inst))
    foreign = plan_to_dict(greedy.plan, inst) | {"instance_hash": "0" * 16}
    write_json_atomic(tmp_path / "foreign.json", foreign)

    # The run executed greedy's plan: its run.json says so, and it pictured greedy's first image.
    _, g_first = first_image(world, inst, greedy)
    run = tmp_path / "run"
    (run / "images").mkdir(parents=True)
    from PIL import Image

    Image.new("RGB", (32, 24), (90, 90, 90)).save(run / "images" / "a.png")
    (run / "run.json").write_text(json.dumps({"format": "pvt-run/1", "plan": str(tmp_path / "greedy.json"),
                                               "instance_hash": inst.hash, "plan_sha256": plan_digest(greedy.plan, inst)}))
    t_k, t_first = first_image(world, inst, tointrep)
    lines = [{"event": "capture", "stop": e.stop, "face": e.face, "image": "images/a.png"} for e in (g_first, t_first)]
    (run / "capture.jsonl").write_text("".join(json.dumps(x) + "\n" for x in lines))

    plans = tuple(str(tmp_path / f"{n}.json") for n in ("greedy", "tointrep", "greedy", "foreign"))
    app = make("simple-pit", run_dir=run, plans=plans)
    async with app.run_test(size=SIZE) as pilot:
        await world_ready(pilot)
        ws = app.workspace
        await wait_for(pilot, lambda: len(ws.plans) == 3, what="the imported plans")
        assert [p.label for p in ws.plans] == ["greedy", "tointrep", "greedy #2"]  # unique labels
        assert ws.plans[1].plan.stops == tointrep.plan.stops
        assert any("foreign.json" in str(n.message) and "instance" in str(n.message) for n in app._notifications)

        ws.select(1)  # tointrep: not the plan the run executed
        await pilot.press("5")
        await wait_for(pilot, lambda: app.current_mode == "rehearse" and bool(app.screen.query("#picture-caption")))
        app.screen._go(t_k)
        await wait_for(pilot, lambda: "executed another plan (greedy.json)" in shown(app, "#picture-caption"),
                       what="the refusal to show another plan's picture")
        assert not app.screen.query(".picture-image")

        ws.select(0)  # greedy: the executed plan
        app.screen.refresh_view()
        g_k, _ = first_image(world, inst, greedy)
        app.screen._go(g_k)
        expected = f"picture of face {g_first.face} at stop {g_first.stop}"
        await wait_for(pilot, lambda: expected in shown(app, "#picture-caption"), what="the executed plan's picture")
        assert "another plan" not in shown(app, "#picture-caption")
