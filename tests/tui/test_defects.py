"""The defects found by trying the app as a new user would (issue 17, defects 3, 5, 6, 7, 9),
each checked the way the user met it."""

from __future__ import annotations

import re
import subprocess
import sys

from textual.widgets import DataTable, Footer, Input, Label, Markdown

from pvt_app.optwind.contract import Option
from pvt_app.tui.screens.help import HelpScreen
from pvt_app.tui.texts import in_hours, outcome_line, progress_line, unique_label, violation_stop
from pvt_app.tui.widgets.options_form import option_bounds
from tests.tui.conftest import SIZE, run_planner_in_app, shown, wait_for, world_ready


def notices(app) -> list[str]:
    return [str(n.message) for n in app._notifications]


def test_planner_messages_read_once_and_say_how_the_run_ended():
    assert progress_line("exact", 17, "J 17, bound 18") == "running exact: J = 17, bound 18"
    assert progress_line("ils", 3, "iteration 4") == "running ils: J = 3, iteration 4"
    assert outcome_line("done", "finished in 30.10 s", 30.1, 30.0).startswith("stopped at its time limit (30 s)")
    assert outcome_line("done", "finished in 1.20 s", 1.2, 30.0) == "done — finished in 1.20 s"
    assert option_bounds(Option("k", int, 1, "", minimum=0)) == "int ≥ 0"
    assert option_bounds(Option("k", int, 1, "", maximum=9)) == "int ≤ 9"
    assert option_bounds(Option("k", float, 1, "", minimum=0, maximum=1)) == "float in [0, 1]"
    assert unique_label("greedy", ["greedy", "greedy #2"]) == "greedy #3"


def test_broken_rules_read_in_hours_and_name_their_stop():
    text = "stop 3: arrives at 437708.5 s, after its window closes at 300600 s"
    assert in_hours(text) == "stop 3: arrives at 121.59 h, after its window closes at 83.50 h"
    assert violation_stop(text) == 3 and violation_stop("reaches the end position 0 at 5 s") is None


def test_pvt_version():
    r = subprocess.run([sys.executable, "-m", "pvt_app.cli", "--version"], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0 and r.stdout.startswith("pvt ")


async def test_labels_sorting_focus_footers_and_help(make):
    app = make("simple-pit")
    async with app.run_test(size=SIZE) as pilot:
        await world_ready(pilot)
        await run_planner_in_app(pilot, "greedy")
        await run_planner_in_app(pilot, "greedy")
        assert [p.label for p in app.workspace.plans] == ["greedy", "greedy #2"]
        assert any(n.startswith("greedy #2: ") for n in notices(app))

        app.screen.action_sort("label")
        await wait_for(pilot, lambda: any("sorted by plan ▲" in n for n in notices(app)), what="the sort notice")
        table = app.screen.query_one("#compare", DataTable)
        assert any(str(c.label) == "plan ▲" for c in table.columns.values())

        # The first Tab from the table lands on a control one can see and use.
        table.focus()
        await pilot.press("tab")
        await wait_for(pilot, lambda: app.focused is not None and app.focused.id == "planner-select",
                       what="Tab to the planner choice")

        # Every screen's footer fits the terminal and offers Quit; arrows work at once.
        for key, mode in (("1", "site"), ("2", "world"), ("3", "plan"), ("4", "edit"), ("5", "rehearse")):
            await pilot.press(key)
            await wait_for(pilot, lambda m=mode: app.current_mode == m and bool(app.screen.query(Footer)))
            footer = app.screen.query_one(Footer)
            await wait_for(pilot, lambda f=footer: bool(f.children), what=f"the {mode} footer")
            keys = list(footer.children)
            assert all(k.region.right <= SIZE[0] for k in keys), f"{mode}: footer cut"
            assert any("Quit" in str(k.render()) or getattr(k, "description", "") == "Quit" for k in keys), mode
            assert app.focused is not None, f"{mode}: nothing has the focus"
        step = app.workspace.step
        await pilot.press("down")
        await wait_for(pilot, lambda: app.workspace.step == step + 1, what="the arrow on the rehearsal")

        await pilot.press("question_mark")
        await wait_for(pilot, lambda: isinstance(app.screen, HelpScreen) and bool(app.screen.query(Markdown)))
        text = app.screen.query_one(Markdown).source
        assert "`[`" in text and "left_square_bracket" not in text and "`minus`" not in text
        assert "Cancel run" not in text.split("## Edit")[1].split("##")[0]


async def test_an_infeasible_edit_is_marked_in_hours_and_the_dialog_warns(make):
    app = make("simple-pit")
    async with app.run_test(size=SIZE) as pilot:
        await world_ready(pilot)
        await run_planner_in_app(pilot, "greedy")
        ws = app.workspace
        await pilot.press("4")
        await wait_for(pilot, lambda: app.current_mode == "edit" and bool(app.screen.query("#stops")))
        table = app.screen.query_one("#stops", DataTable)
        await wait_for(pilot, lambda: table.row_count == len(ws.current.plan.stops))
        header = [str(c.label) for c in table.columns.values()]
        assert header.index("value %") < header.index("views (face: earned, why)")  # values stay on screen

        t_last = ws.current.plan.stops[-1].node // ws.inst.n_positions
        table.move_cursor(row=table.row_count - 1)
        await pilot.press("a")
        await wait_for(pilot, lambda: bool(app.screen.query("#stop-division")), what="the add dialog")
        dialog = app.screen
        dialog.query_one("#stop-division", Input).value = str(max(0, t_last - 1))
        dialog.query_one("#stop-position", Input).value = "0"
        dialog.query_one("#stop-faces", Input).value = "0"
        await wait_for(pilot, lambda: "cannot go back in time" in str(dialog.query_one("#stop-hint").render()),
                       what="the warning about the division order")
        dialog.query_one("#stop-faces", Input).focus()
        await pilot.press("enter")
        await wait_for(pilot, lambda: not ws.current.score.feasible, what="the infeasible plan")
        line = shown(app, "#edit-score")
        assert "INFEASIBLE" in line and "value —" in line and " h" in line
        assert not re.search(r"\d s\b", line), line
        bad = violation_stop(ws.current.score.violation)
        await wait_for(pilot, lambda: table.row_count == len(ws.current.plan.stops))
        assert str(table.get_row_at(bad)[0]).startswith("✗")


async def test_dialog_titles_fit_and_the_report_is_named_for_the_site(make):
    app = make("simple-pit")
    async with app.run_test(size=SIZE) as pilot:
        await world_ready(pilot)
        await run_planner_in_app(pilot, "greedy")
        await pilot.press("x")
        await wait_for(pilot, lambda: bool(app.screen.query("#prompt-input")), what="the export prompt")
        title = app.screen.query_one(".dialog-title", Label)
        text = str(title.render())
        await wait_for(pilot, lambda: title.region.width > 0)
        assert title.region.width * title.region.height >= len(text) and title.region.height >= 1
        assert title.region.width >= len(text) or title.region.height > 1  # wrapped, not cut
        await pilot.press("escape")
        await pilot.press("m")
        await wait_for(pilot, lambda: bool(app.screen.query("#prompt-input")), what="the report prompt")
        assert app.screen.query_one("#prompt-input", Input).value.startswith("report-simple-pit-")


async def test_the_lit_table_of_a_large_site_scrolls(make):
    app = make("fig-3-5-pit")
    async with app.run_test(size=SIZE) as pilot:
        await world_ready(pilot)
        box = app.screen.query_one("#lit-scroll")
        await wait_for(pilot, lambda: box.max_scroll_x > 0, what="a lit table wider than the screen")
        assert app.focused is box
        await pilot.press("right", "right", "right")
        await wait_for(pilot, lambda: box.scroll_x > 0, what="scrolling right")
