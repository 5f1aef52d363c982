"""Each screen pinned as an SVG snapshot (pytest-textual-snapshot). Deterministic: a fixed
terminal size, plans added with a fixed planning time, notifications cleared.

Update after an intended change with `pytest tests/tui/test_snapshots.py --snapshot-update`.
"""

from __future__ import annotations

import pytest

from pvt_app.planning.run import run_planner
from tests.tui.conftest import SIZE, wait_for, world_ready


async def _with_plans(pilot, mode: str, select: int | None = 1) -> None:
    app = pilot.app
    await world_ready(pilot)
    ws = app.workspace
    for name in ("greedy", "tointrep"):
        result = run_planner(name, ws.inst)
        ws.add_plan(name, result.plan, seconds=0.5)  # fixed time: no clocks in the pinned view
    ws.select(select)
    await pilot.press({"site": "1", "world": "2", "plan": "3", "edit": "4", "rehearse": "5"}[mode])
    await wait_for(pilot, lambda: app.current_mode == mode)
    app.screen.refresh_view()
    await pilot.pause()


def _setup(mode: str, then: tuple[str, ...] = ()):
    async def run_before(pilot) -> None:
        await _with_plans(pilot, mode)
        if then:
            await pilot.press(*then)
        pilot.app.clear_notifications()
        await pilot.pause()

    return run_before


@pytest.mark.parametrize("mode, keys", [
    pytest.param("site", (), id="site"),
    pytest.param("world", (), id="world_lit"),
    pytest.param("world", ("u",), id="world_sun"),
    pytest.param("world", ("f", "down"), id="world_faces"),
    pytest.param("plan", (), id="plan"),
    pytest.param("edit", ("down",), id="edit"),
    pytest.param("rehearse", ("right", "right", "right"), id="rehearse"),
    pytest.param("world", ("question_mark",), id="help"),
])
def test_screen(snap_compare, make, mode, keys):
    assert snap_compare(make("simple-pit"), terminal_size=SIZE, run_before=_setup(mode, keys))


def _rehearse_greedy(steps: int):
    async def run_before(pilot) -> None:
        app = pilot.app
        await world_ready(pilot)
        ws = app.workspace
        ws.add_plan("greedy", run_planner("greedy", ws.inst).plan, seconds=0.5)
        ws.select(0)
        await pilot.press("5")
        await wait_for(pilot, lambda: app.current_mode == "rehearse")
        app.screen.refresh_view()
        app.screen._go(steps)
        await wait_for(pilot, lambda: app.workspace.step == steps)
        app.clear_notifications()
        await pilot.pause()

    return run_before


@pytest.mark.parametrize("site", ["simple-pit", "pit-24"])
def test_time_strip_and_map(snap_compare, make, site):
    """The rehearsal of greedy's plan at its fourth step: the time strip above, the map in
    the step pane (rays to the face imaged, the rover, the route, the stop labels)."""
    assert snap_compare(make(site), terminal_size=SIZE, run_before=_rehearse_greedy(3))
