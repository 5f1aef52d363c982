"""The app's crash boundary: a bad session or a corrupt picture is an error shown in the app,
which stays usable; an error nothing caught ends the app with a non-zero code, never 0."""

from __future__ import annotations

import json

from tests.tui.conftest import SIZE, run_planner_in_app, wait_for, world_ready


async def test_a_non_utf8_session_is_an_error_and_the_app_goes_on(make, tmp_path):
    path = tmp_path / "bad.pvt-session.json"
    path.write_bytes(b'{"format": "pvt-session/1", "site": "simple-pit\xff"}')
    app = make(None, session=str(path))
    async with app.run_test(size=SIZE) as pilot:
        await wait_for(pilot, lambda: any("UTF-8" in str(n.message) for n in app._notifications),
                       what="the session error")
        await pilot.press("2")
        await wait_for(pilot, lambda: app.current_mode == "world", what="the world screen")
        assert app.crash is None
    assert app.return_code in (0, None) and app.crash is None


async def test_a_corrupt_picture_is_a_caption_not_a_crash(make, tmp_path):
    run = tmp_path / "run"
    (run / "images").mkdir(parents=True)
    app = make("simple-pit", run_dir=None)
    async with app.run_test(size=SIZE) as pilot:
        await world_ready(pilot)
        await run_planner_in_app(pilot, "tointrep")
        tl = app.workspace.timeline()
        k, first = next((i, e) for i, e in enumerate(tl.events) if e.kind == "image")
        (run / "images" / "a.png").write_bytes(b"\x89PNG\r\n\x1a\n" + b"\x00" * 40)  # a header, then nothing
        (run / "capture.jsonl").write_text(json.dumps(
            {"event": "capture", "stop": first.stop, "face": first.face, "image": "images/a.png"}) + "\n")
        app.workspace.set_run_dir(run)
        await pilot.press("5")
        await wait_for(pilot, lambda: app.current_mode == "rehearse")
        app.screen._go(k)
        await pilot.pause()
        assert "unreadable image a.png" in str(app.screen.query_one("#picture-caption").render())
        await pilot.press("1")
        await wait_for(pilot, lambda: app.current_mode == "site", what="the site screen")
    assert app.crash is None


async def test_an_uncaught_error_ends_the_app_with_a_non_zero_code(make, monkeypatch):
    from pvt_app.tui.app import PvtApp

    def broken(self):  # type: ignore[no-untyped-def]
        raise RuntimeError("a bug in a handler")

    monkeypatch.setattr(PvtApp, "action_help", broken)
    app = make(None)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.pause()
        await pilot.press("question_mark")
        await wait_for(pilot, lambda: app.crash is not None, what="the crash")
    assert app.return_code == 1
    assert app.crash is not None and app.crash[1].startswith("internal error: RuntimeError: a bug in a handler")
