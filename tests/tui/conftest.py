"""Shared fixtures for the Textual app's tests: the app factory with a private settings file
and the tiny test planners injected."""

from __future__ import annotations

import time
from collections.abc import Callable

import pytest

from tests.tui.planners import PLUGIN

SIZE = (150, 46)


@pytest.fixture
def make(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_CONFIG_HOME", str(tmp_path / "config"))
    monkeypatch.setenv("PVT_DATA_DIR", str(tmp_path / "data"))  # the autosave, kept out of $HOME
    from pvt_app.tui import make_app

    def build(site="simple-pit", **kwargs):
        kwargs.setdefault("plugins", (PLUGIN,))
        kwargs.setdefault("cancel_grace_s", 0.5)
        return make_app(site, settings_file=tmp_path / "config" / "settings.json", **kwargs)

    return build


async def wait_for(pilot, condition: Callable[[], bool], timeout: float = 30.0, what: str = "") -> None:
    """Let the app run until `condition()` holds (workers finish, screens mount)."""
    deadline = time.monotonic() + timeout
    while not condition():
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out waiting for {what or condition}")
        await pilot.pause(0.05)


async def world_ready(pilot) -> None:
    await wait_for(pilot, lambda: pilot.app.workspace.world is not None and pilot.app.current_mode == "world",
                   what="the world")
    await pilot.pause()


async def run_planner_in_app(pilot, name: str) -> None:
    """On the plan screen: choose `name`, press r, wait until the job has ended."""
    from textual.widgets import Select

    from pvt_app.tui.widgets.job_control import JobControl

    app = pilot.app
    if app.current_mode != "plan":
        await pilot.press("3")
        await wait_for(pilot, lambda: app.current_mode == "plan", what="plan screen")
    await pilot.pause()
    app.screen.query_one("#planner-select", Select).value = name
    await wait_for(pilot, lambda: bool(app.screen.query("#options-form")) and
                   app.screen.query_one("#options-form").planner.name == name, what="options form")
    control = app.screen.query_one(JobControl)
    await pilot.press("r")
    await wait_for(pilot, lambda: control.running is not None or "—" in _status(app), what="job start")
    await wait_for(pilot, lambda: control.running is None, what=f"{name} to finish")
    await pilot.pause()


def _status(app) -> str:
    return str(app.screen.query_one("#job-status").render())


def shown(app, selector: str) -> str:
    """What a widget of the current screen shows now."""
    return str(app.screen.query_one(selector).render())


def status_text(app) -> str:
    return _status(app)
