"""The time strip (issue 17): stepping the rehearsal, the strip marks the step's event at
its time, and the stop it names carries the scorer's own times; divisions and zoom keys;
undo/redo of edits; a broken rule is drawn red with its reason in hours."""

from __future__ import annotations

from pvt_app.tui.texts import in_hours
from pvt_app.tui.widgets.timestrip import LABEL, TimeStrip, day_view, local_solar_hours
from tests.tui.conftest import SIZE, run_planner_in_app, wait_for, world_ready


def strip(app) -> TimeStrip:
    return app.screen.query_one(TimeStrip)


def test_local_solar_time_from_the_sun():
    # Sun due south at the equator's noon → 12:00; rising in the east → 06:00; setting west → 18:00.
    assert abs(local_solar_hours(180.0, 60.0, 10.0) - 12.0) < 1e-9
    assert abs(local_solar_hours(90.0, 0.0, 0.0) - 6.0) < 1e-9
    assert abs(local_solar_hours(270.0, 0.0, 0.0) - 18.0) < 1e-9


async def test_stepping_the_strip_marks_each_event_and_its_stop(make):
    app = make("simple-pit")
    async with app.run_test(size=SIZE) as pilot:
        await world_ready(pilot)
        await run_planner_in_app(pilot, "tointrep")
        ws = app.workspace
        await pilot.press("5")
        await wait_for(pilot, lambda: app.current_mode == "rehearse" and bool(app.screen.query(TimeStrip)))
        tl, score = ws.timeline(), ws.current.score
        for step, event in enumerate(tl.events):
            if step:
                await pilot.press("n")
            await wait_for(pilot, lambda s=step: ws.step == s and strip(app).strip is not None
                           and f"step {s + 1}/{len(tl)}:" in strip(app).strip.text.plain, what=f"strip at {step}")
            shown = strip(app).strip
            col = shown.view.col(event.t_start_s)
            assert shown.marker_col == col is not None
            assert shown.text.plain.splitlines()[0][LABEL + col] == "▼"
            now = shown.text.plain.splitlines()[-1]
            assert f"t = {event.t_start_s / 3600:.2f} h" in now and event.summary in now
            if event.stop is not None:
                s = score.stops[event.stop]
                assert f"stop {event.stop}: arrive {s.arrival_s / 3600:.2f} h, start {s.start_s / 3600:.2f} h" in now
            assert "local solar time" in now  # simple-pit is on the Moon

        # Divisions: ] goes to the first event of a later division, [ back.
        await pilot.press("home")
        await wait_for(pilot, lambda: ws.step == 0)
        length = ws.inst.spec.divisions.length_s
        await pilot.press("right_square_bracket")
        await wait_for(pilot, lambda: ws.step > 0, what="the next division")
        k = ws.step
        assert tl.events[k].t_start_s // length > tl.events[k - 1].t_start_s // length
        await pilot.press("left_square_bracket")
        await wait_for(pilot, lambda: ws.step < k, what="the previous division")

        # Zoom: the view spans half the day, still around the current step.
        await pilot.press("z")
        await wait_for(pilot, lambda: strip(app).zoom == 2)
        await wait_for(pilot, lambda: strip(app).strip.view == day_view(tl, tl.events[ws.step].t_start_s,
                                                                          strip(app).strip.view.width, 2))
        await pilot.press("Z")
        await wait_for(pilot, lambda: strip(app).zoom == 1)


async def test_edit_strip_shows_the_broken_rule_and_undo_redo(make):
    from textual.widgets import DataTable

    app = make("simple-pit")
    async with app.run_test(size=SIZE) as pilot:
        await world_ready(pilot)
        await run_planner_in_app(pilot, "greedy")
        ws = app.workspace
        original = ws.current.plan.stops
        await pilot.press("4")
        await wait_for(pilot, lambda: app.current_mode == "edit" and bool(app.screen.query(TimeStrip)))
        table = app.screen.query_one("#stops", DataTable)
        await wait_for(pilot, lambda: table.row_count == len(original))
        # Swap the first two stops: later division first → the second one arrives too late.
        table.move_cursor(row=0)
        await pilot.press("right_square_bracket")
        await wait_for(pilot, lambda: ws.current.plan.stops[:2] == (original[1], original[0]), what="the swap")
        assert not ws.current.score.feasible
        await wait_for(pilot, lambda: "broken rule" in strip(app).strip.text.plain, what="the broken rule")
        assert in_hours(ws.current.score.violation) in strip(app).strip.text.plain
        assert "✗" in strip(app).strip.text.plain.splitlines()[2]  # on the windows lane
        await pilot.press("ctrl+z")
        await wait_for(pilot, lambda: ws.current.plan.stops == original, what="undo")
        assert ws.current.label == "greedy (edited)"
        await pilot.press("ctrl+y")
        await wait_for(pilot, lambda: ws.current.plan.stops[:2] == (original[1], original[0]), what="redo")
        await pilot.press("ctrl+z", "ctrl+z")
        await wait_for(pilot, lambda: any("Nothing to undo" in str(n.message) for n in app._notifications))
