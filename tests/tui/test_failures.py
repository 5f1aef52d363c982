"""A planner that raises, or is cancelled, leaves the app usable and says what happened."""

from __future__ import annotations

from pvt_app.tui.widgets.job_control import JobControl
from tests.tui.conftest import SIZE, run_planner_in_app, status_text, wait_for, world_ready


def notices(app) -> list[str]:
    return [str(n.message) for n in app._notifications]


async def test_a_raising_planner_is_reported_and_the_app_goes_on(make):
    # Thread mode fails the same way (tests/planning/test_job.py); the app's part is the same.
    app = make("simple-pit", planner_mode="process")
    async with app.run_test(size=SIZE) as pilot:
        await world_ready(pilot)
        await run_planner_in_app(pilot, "exploding")
        assert "exploding: failed — planner 'exploding': raised RuntimeError: boom" in status_text(app)
        assert any("RuntimeError: boom" in n for n in notices(app))
        assert app.workspace.plans == []
        await run_planner_in_app(pilot, "greedy")  # still usable
        assert [p.label for p in app.workspace.plans] == ["greedy"]


async def test_cancel_keeps_the_best_plan_and_a_stubborn_one_is_stopped_hard(make):
    app = make("simple-pit", planner_mode="process")
    async with app.run_test(size=SIZE) as pilot:
        await world_ready(pilot)
        from textual.widgets import Select

        await pilot.press("3")
        await wait_for(pilot, lambda: app.current_mode == "plan")
        control = app.screen.query_one(JobControl)
        for name, expected in (("patient", "kept the best plan so far"), ("stubborn", "stopped hard")):
            app.screen.query_one("#planner-select", Select).value = name
            await wait_for(pilot, lambda n=name: bool(app.screen.query("#options-form"))
                           and app.screen.query_one("#options-form").planner.name == n)
            await pilot.press("r")
            await wait_for(pilot, lambda: control.running is not None)
            await pilot.press("c")
            await wait_for(pilot, lambda: control.running is None, timeout=15)
            await wait_for(pilot, lambda n=name, e=expected: f"{n}: cancelled" in status_text(app) and e in status_text(app),
                           what="the cancel status")
        # The patient planner's plan was kept, marked as cancelled; the stubborn one gave none.
        assert [p.label for p in app.workspace.plans] == ["patient"]
        assert "cancelled" in app.workspace.plans[0].note
        await pilot.press("c")
        await wait_for(pilot, lambda: any("No planner is running" in n for n in notices(app)), what="the notice")
