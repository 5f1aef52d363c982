"""Editing a plan by hand: value and feasibility follow each edit; a planner completes the
plan around the locked stops."""

from __future__ import annotations

from textual.widgets import DataTable, Input

from pvt_app.optwind.value import score_plan
from tests.tui.conftest import SIZE, run_planner_in_app, wait_for, world_ready


def score_line(app) -> str:
    return str(app.screen.query_one("#edit-score").render())


async def test_edit_lock_and_complete(make):
    app = make("simple-pit")
    async with app.run_test(size=SIZE) as pilot:
        await world_ready(pilot)
        await run_planner_in_app(pilot, "greedy")
        ws = app.workspace
        original = ws.current
        await pilot.press("4")
        await wait_for(pilot, lambda: app.current_mode == "edit" and bool(app.screen.query("#stops")))
        table = app.screen.query_one("#stops", DataTable)
        await wait_for(pilot, lambda: table.row_count == len(original.plan.stops), what="the stops table")

        # Delete the first stop: an "(edited)" copy is made and rescored at once.
        await pilot.press("d")
        await wait_for(pilot, lambda: len(ws.plans) == 2, what="the edited copy")
        edited = ws.current
        assert edited.label == "greedy (edited)" and len(ws.plans) == 2
        assert edited.plan.stops == original.plan.stops[1:]
        fresh = score_plan(ws.inst, edited.plan)
        assert (edited.score.J, edited.score.expected_J, edited.score.stops) == (fresh.J, fresh.expected_J, fresh.stops)
        await wait_for(pilot, lambda: f"value {edited.score.value_pct:.1f}%" in score_line(app), what="the score line")

        # Add a stop whose window has passed: infeasible, and the reason is shown.
        last = edited.plan.stops[-1]
        t_last = last.node // ws.inst.n_positions
        table.move_cursor(row=table.row_count - 1)
        await pilot.press("a")
        await wait_for(pilot, lambda: bool(app.screen.query("#stop-division")), what="the add dialog")
        dialog = app.screen
        dialog.query_one("#stop-division", Input).value = str(max(0, t_last - 1))
        dialog.query_one("#stop-position", Input).value = "0"
        dialog.query_one("#stop-faces", Input).value = "0"
        await wait_for(pilot, lambda: "valid views here" in str(dialog.query_one("#stop-hint").render()), what="the hint")
        dialog.query_one("#stop-faces", Input).focus()
        await pilot.press("enter")
        await wait_for(pilot, lambda: len(ws.current.plan.stops) == len(edited.plan.stops) + 1, what="the added stop")
        late = ws.current
        assert len(late.plan.stops) == len(edited.plan.stops) + 1
        assert not late.score.feasible and "window closes" in late.score.violation
        await wait_for(pilot, lambda: "INFEASIBLE" in score_line(app) and "window closes" in score_line(app),
                       what="the infeasible score line")
        await pilot.press("d")  # take it out again
        await wait_for(pilot, lambda: ws.current.score.feasible, what="a feasible plan again")

        # Lock the first stop, then let tointrep complete the plan around it.
        table.move_cursor(row=0)
        await pilot.press("l")
        await wait_for(pilot, lambda: ws.current.plan.stops[0].locked and "🔒" in table.get_row_at(0)[1], what="the lock")
        locked = ws.current.plan.stops[0]
        assert locked.locked and "🔒" in table.get_row_at(0)[1]
        await pilot.press("c")
        await wait_for(pilot, lambda: app.screen is not None and app.screen.__class__.__name__ != "EditScreen",
                       what="the complete dialog")
        await pilot.press("enter")  # tointrep, 10 s: the dialog's defaults
        await wait_for(pilot, lambda: ws.current.label.startswith("tointrep around 1 locked"), timeout=30)
        done = ws.current
        assert any((s.node, s.faces) == (locked.node, locked.faces) for s in done.plan.stops)
        assert done.score.feasible and done.score.value_pct >= ws.plans[1].score.value_pct
