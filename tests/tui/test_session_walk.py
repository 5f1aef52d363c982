"""Pilot tests that walk a session end to end, as a mission planner would."""

from __future__ import annotations

from textual.widgets import DataTable

from pvt_app.report.timeline import build_timeline
from pvt_app.tui.screens.rehearse import value_text
from tests.tui.conftest import SIZE, run_planner_in_app, wait_for, world_ready


def shown(app, selector: str) -> str:
    return str(app.screen.query_one(selector).render())


async def test_open_plan_compare_select_rehearse(make):
    app = make("simple-pit")
    async with app.run_test(size=SIZE) as pilot:
        await world_ready(pilot)
        assert "simple-pit" in shown(app, "#world-summary") and "J_max 5" in shown(app, "#world-summary")
        await run_planner_in_app(pilot, "greedy")
        await run_planner_in_app(pilot, "tointrep")
        ws = app.workspace
        assert [p.label for p in ws.plans] == ["greedy", "tointrep"]
        table = app.screen.query_one("#compare", DataTable)
        assert table.row_count == 2
        # Sort by value (best first): tointrep's 100 % above greedy's 90 %.
        app.screen.action_sort("value")
        await pilot.pause()
        assert table.get_row_at(0)[1] == "tointrep" and table.get_row_at(0)[2] == f"{ws.plans[1].score.value_pct:.1f}"
        # Select the row under the cursor (tointrep) with Enter.
        table.focus()
        table.move_cursor(row=0)
        await pilot.press("enter")
        await pilot.pause()
        assert ws.selected == 1 and "tointrep" in shown(app, "#selected-summary")

        await pilot.press("5")
        await wait_for(pilot, lambda: app.current_mode == "rehearse", what="rehearse screen")
        await pilot.pause()
        entry = ws.current
        tl = build_timeline(ws.world, ws.inst, entry.plan, entry.score)
        ends = {tl.last_event_of_stop(k): k for k in range(len(entry.score.stops))}
        running = 0.0
        for step, event in enumerate(tl.events):
            if step:
                await pilot.press("right")
                await pilot.pause()
            assert ws.step == step
            text = shown(app, "#rehearsal-value")
            assert text == value_text(event)
            if event.kind == "image":
                running += 100.0 * event.earned / entry.score.J_max
                assert f"value {running:.2f}%" in text
            if step in ends:
                k = ends[step]
                assert f"value {entry.score.stops[k].cumulative_value_pct:.2f}%" in text
            assert f"step {step + 1} of {len(tl)}" in shown(app, "#rehearsal-clock")
        assert f"value {entry.score.value_pct:.2f}%" in shown(app, "#rehearsal-value")
        await pilot.press("right")  # past the end: stays on the last step
        await pilot.pause()
        assert ws.step == len(tl) - 1


async def test_go_to_time_and_play(make):
    app = make("simple-pit")
    async with app.run_test(size=SIZE) as pilot:
        await world_ready(pilot)
        await run_planner_in_app(pilot, "tointrep")
        await pilot.press("5")
        await wait_for(pilot, lambda: app.current_mode == "rehearse")
        await pilot.pause()
        titles = {c.title for c in app.get_system_commands(app.screen)}
        assert {"Next", "Go to time", "Play/pause", "Save session", "Plan", "Help"} <= titles  # palette lists keys
        tl = app.workspace.timeline()
        target = tl.events[len(tl) // 2]
        await pilot.press("g")
        await pilot.pause()
        typed = f"{target.t_start_s / 3600 + 1e-4:.4f}"
        await pilot.press(*typed, "enter")
        await pilot.pause()
        assert app.workspace.step == tl.index_at(float(typed) * 3600) >= len(tl) // 2
        await pilot.press("home")
        await pilot.press("plus", "plus", "plus", "plus")  # 10 events per second
        await pilot.press("space")
        await wait_for(pilot, lambda: app.workspace.step == len(tl) - 1, timeout=10, what="play to the end")
        assert "sun azimuth" in shown(app, "#rehearsal-sun")
