"""The site form validates as you type and saves with comments; sessions save and resume;
pictures from a simulated-rover run show in the rehearsal."""

from __future__ import annotations

import json
import shutil

from textual.widgets import Input

from pvt_app.state.session import read_session_file
from tests.tui.conftest import SIZE, run_planner_in_app, wait_for, world_ready


async def test_site_form_validates_saves_and_rebuilds(make, tmp_path, sites_dir):
    site = tmp_path / "my-pit.yaml"
    shutil.copy(sites_dir / "simple-pit.yaml", site)
    app = make(str(site))
    async with app.run_test(size=SIZE) as pilot:
        await world_ready(pilot)
        await pilot.press("1")
        await wait_for(pilot, lambda: app.current_mode == "site" and bool(app.screen.query("#field-mission-divisions")))
        field = app.screen.query_one("#field-mission-divisions", Input)
        field.focus()
        field.value = "zero"
        await pilot.pause()
        error = str(app.screen.query_one("#field-mission-divisions-error").render())
        assert "integer" in error
        assert "problem" in str(app.screen.query_one("#form-status").render())
        await pilot.press("escape", "w")  # refused while invalid
        await pilot.pause()
        assert "divisions: 5" in site.read_text()
        field.value = "6"
        await pilot.pause()
        assert str(app.screen.query_one("#field-mission-divisions-error").render()).strip() == ""
        await pilot.press("escape", "w")
        await wait_for(pilot, lambda: app.workspace.world is not None and app.workspace.world.n_divisions == 6,
                       what="the rebuilt world")
        text = site.read_text()
        assert "divisions: 6" in text and "# most of the 354 h lunar daylight" in text
        assert str(site.resolve()) in app.settings.recent_sites


async def test_session_saves_and_resumes(make, tmp_path):
    path = tmp_path / "day.pvt-session.json"
    app = make("simple-pit")
    async with app.run_test(size=SIZE) as pilot:
        await world_ready(pilot)
        await run_planner_in_app(pilot, "greedy")
        await run_planner_in_app(pilot, "tointrep")
        app.workspace.select(1)
        app.workspace.step = 4
        app.save_session(str(path))
        await pilot.pause()
    data = read_session_file(path)
    assert data["format"] == "pvt-session/1" and [p["label"] for p in data["plans"]] == ["greedy", "tointrep"]

    again = make(None, session=str(path))
    async with again.run_test(size=SIZE) as pilot:
        await wait_for(pilot, lambda: again.current_mode == "rehearse" and len(again.workspace.plans) == 2,
                       what="the restored session")
        await pilot.pause()
        ws = again.workspace
        assert ws.selected == 1 and ws.step == 4
        assert ws.current.plan.stops == app.workspace.plans[1].plan.stops
        assert "step 5 of" in str(again.screen.query_one("#rehearsal-clock").render())

    path.write_text(json.dumps({**data, "selcted": 1}))
    broken = make(None, session=str(path))
    async with broken.run_test(size=SIZE) as pilot:
        await pilot.pause()
        assert any("selcted" in str(n.message) for n in broken._notifications)
        assert broken.workspace.plans == []


async def test_rehearsal_shows_the_picture_of_a_step(make, tmp_path):
    from PIL import Image

    run = tmp_path / "run"
    (run / "images").mkdir(parents=True)
    app = make("simple-pit", run_dir=None)
    async with app.run_test(size=SIZE) as pilot:
        await world_ready(pilot)
        await run_planner_in_app(pilot, "tointrep")
        tl = app.workspace.timeline()
        k, first = next((i, e) for i, e in enumerate(tl.events) if e.kind == "image")
        Image.new("RGB", (64, 48), (200, 120, 40)).save(run / "images" / "a.png")
        (run / "capture.jsonl").write_text(json.dumps(
            {"event": "capture", "stop": first.stop, "face": first.face, "image": "images/a.png"}) + "\n")
        app.workspace.set_run_dir(run)
        await pilot.press("5")
        await wait_for(pilot, lambda: app.current_mode == "rehearse")
        app.screen._go(k)
        await pilot.pause()
        caption = str(app.screen.query_one("#picture-caption").render())
        assert f"picture of face {first.face} at stop {first.stop}" in caption
        assert app.screen.query(".picture-image") or "cannot show images" in caption
        app.screen._go(k + 1)
        await pilot.pause()
        nxt = tl.events[k + 1]
        if nxt.kind == "image":
            assert "not in" in str(app.screen.query_one("#picture-caption").render())
