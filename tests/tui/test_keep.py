"""No lost work (issue 17, defect 4): quitting or opening a session with unsaved plans asks
first; the session is autosaved and offered back on the next start."""

from __future__ import annotations

from pvt_app.tui.keep import Confirm
from tests.tui.conftest import SIZE, run_planner_in_app, wait_for, world_ready


def asking(app) -> bool:
    return isinstance(app.screen, Confirm) and bool(app.screen.query("#confirm-question"))


def question(app) -> str:
    return str(app.screen.query_one("#confirm-question").render())


async def test_quit_with_unsaved_plans_asks_and_no_stays(make, tmp_path):
    app = make("simple-pit")
    async with app.run_test(size=SIZE) as pilot:
        await world_ready(pilot)
        await run_planner_in_app(pilot, "greedy")
        await pilot.press("q")
        await wait_for(pilot, lambda: asking(app), what="the quit question")
        assert question(app) == "Quit with 1 unsaved plan(s)?"
        await pilot.press("n")
        await wait_for(pilot, lambda: not isinstance(app.screen, Confirm), what="the question gone")
        assert app.is_running and [p.label for p in app.workspace.plans] == ["greedy"]

        # Opening a session would replace the plan: asked too, and "no" keeps it.
        app.open_session(str(tmp_path / "other.pvt-session.json"))
        await wait_for(pilot, lambda: asking(app), what="the open question")
        assert "replace 1 unsaved plan(s)" in question(app)
        await pilot.press("escape")
        await wait_for(pilot, lambda: not isinstance(app.screen, Confirm))
        assert len(app.workspace.plans) == 1

        # Saved: quitting asks nothing.
        app.save_session(str(tmp_path / "day.pvt-session.json"))
        assert app.workspace.unsaved == 0
        await pilot.press("q")
        await wait_for(pilot, lambda: not app.is_running or app._exit, what="the app to quit")
        assert not isinstance(app.screen, Confirm)


async def test_yes_quits_and_the_autosave_is_offered_next_time(make, tmp_path):
    app = make("simple-pit")
    async with app.run_test(size=SIZE) as pilot:
        await world_ready(pilot)
        await run_planner_in_app(pilot, "greedy")
        await run_planner_in_app(pilot, "tointrep")
        autosave = tmp_path / "data" / "autosave.pvt-session.json"
        await wait_for(pilot, lambda: autosave.is_file() and "tointrep" in autosave.read_text(), what="the autosave")
        await pilot.press("q")
        await wait_for(pilot, lambda: asking(app))
        await pilot.press("y")
        await wait_for(pilot, lambda: not app.is_running or app._exit, what="the app to quit")

    again = make("simple-pit")
    async with again.run_test(size=SIZE) as pilot:
        await wait_for(pilot, lambda: asking(again), what="the restore offer")
        assert question(again) == "Restore the autosaved session (2 plan(s) of simple-pit.yaml)?"
        await pilot.press("y")
        await wait_for(pilot, lambda: [p.label for p in again.workspace.plans] == ["greedy", "tointrep"],
                       what="the restored plans")
        assert again.workspace.unsaved == 0
