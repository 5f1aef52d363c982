"""The Textual front end (`pvt tui`). Only this package imports Textual.

`make_app(...)` builds the app; tests inject a site, plugins and a settings file.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from pvt_app.plugins import PluginHost


def make_app(site: str | Path | None = None, *, plugins: tuple[Any, ...] = (), host: PluginHost | None = None,
             run_dir: str | Path | None = None, session: str | Path | None = None,
             planner_mode: str | None = None, settings_file: Path | None = None,
             cancel_grace_s: float = 3.0, plans: tuple[str | Path, ...] = ()):  # type: ignore[no-untyped-def]
    """The app, ready to `run()` or `run_test()`.

    `plugins` are extra plugin modules/objects (e.g. a test planner) registered after the
    installed ones; `planner_mode` is 'process' (default on Linux: hard cancel) or 'thread';
    a cancelled subprocess planner is stopped hard after `cancel_grace_s` seconds; `plans`
    are plan files (pvt-plan/1) imported once the site's world is built.
    """
    from pvt_app.planning.job import default_mode
    from pvt_app.tui.app import PvtApp

    if host is None:
        host = PluginHost(extra=tuple(plugins)) if plugins else None
    return PvtApp(site=site, host=host, run_dir=run_dir, session=session,
                  planner_mode=planner_mode or default_mode(), settings_file=settings_file,
                  cancel_grace_s=cancel_grace_s, plans=plans)
