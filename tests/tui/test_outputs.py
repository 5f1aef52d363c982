"""Keys for the viewer's packages: export the selected plan, write its report, open the 3D view."""

from __future__ import annotations

import json

from textual.widgets import Input

from tests.tui.conftest import SIZE, run_planner_in_app, wait_for, world_ready


async def _answer(pilot, key: str, value: str) -> None:
    await pilot.press(key)
    await wait_for(pilot, lambda: bool(pilot.app.screen.query("#prompt-input")), what="the prompt")
    pilot.app.screen.query_one("#prompt-input", Input).value = value
    await pilot.press("enter")


async def test_export_and_report_the_selected_plan(make, tmp_path):
    app = make("simple-pit")
    async with app.run_test(size=SIZE) as pilot:
        await world_ready(pilot)
        await pilot.press("x")  # nothing selected yet: says so
        await wait_for(pilot, lambda: any("Select a plan first" in str(n.message) for n in app._notifications),
                       what="the notice")
        await run_planner_in_app(pilot, "tointrep")
        out = tmp_path / "plan.geojson"
        await _answer(pilot, "x", str(out))
        await wait_for(pilot, out.exists, what="the export")
        doc = json.loads(out.read_text())
        assert doc["type"] == "FeatureCollection"
        await _answer(pilot, "m", str(tmp_path / "report"))
        await wait_for(pilot, lambda: (tmp_path / "report" / "report.md").exists(), timeout=60, what="the report")
        assert "tointrep" in (tmp_path / "report" / "report.md").read_text()


async def test_the_3d_view_opens_on_loopback(make):
    app = make("simple-pit")
    async with app.run_test(size=SIZE) as pilot:
        await world_ready(pilot)
        await pilot.press("v")
        await wait_for(pilot, lambda: any("3D view at http://127.0.0.1:" in str(n.message) for n in app._notifications)
                       or any(n.title == "3D viewer" for n in app._notifications), timeout=60, what="the viewer")
        assert app.viewer.viewer is not None and app.viewer.viewer.running
        await wait_for(pilot, lambda: f"3D view {app.viewer.viewer.url}" in app.sub_title, what="the URL in the header")
        viewer = app.viewer.viewer
    assert not viewer.running  # closed with the app
