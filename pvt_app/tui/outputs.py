"""The app's bridges to the 3D viewer, plan export and the Markdown report (packages
`pvt_app.viewer`, `pvt_app.export.formats`, `pvt_app.report`). Each runs in a worker thread and
says what it did; a missing package is reported, never faked."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from pvt_app.errors import InputError


def slug(text: str) -> str:
    return "".join(c if c.isalnum() or c in "-_" else "-" for c in text).strip("-") or "plan"


def export_plan(ws: Any, path: str) -> list[Path]:
    """Write the selected plan; the format follows the file's suffix (json, csv, geojson,
    kml; a folder name ending in .pddl writes domain.pddl and problem.pddl there)."""
    from pvt_app.export.formats import format_for, write_plan

    entry = _selected(ws)
    return write_plan(entry.plan, ws.inst, ws.world, path, format_for(path, None))


def write_plan_report(ws: Any, out_dir: str) -> Path:
    from pvt_app.report import write_report

    entry = _selected(ws)
    return write_report(ws.world, ws.inst, entry.plan, out_dir)


def _selected(ws: Any) -> Any:
    if ws.current is None or ws.world is None:
        raise InputError(None, "plan", "select a plan first (3, Enter on a row)")
    return ws.current


class ViewerLink:
    """One meshcat scene for the app's world, opened on demand and closed with the app."""

    def __init__(self) -> None:
        self.viewer: Any = None
        self.world: Any = None

    def open(self, ws: Any) -> str:
        """Start (or reuse) the scene for the current world; draw the selected plan."""
        from pvt_app.viewer import SceneViewer

        if ws.world is None:
            raise InputError(None, "site", "open a site first (1)")
        if self.viewer is None or self.world is not ws.world or not self.viewer.running:
            self.close()
            self.viewer, self.world = SceneViewer(ws.world, ws.inst), ws.world
        if ws.current is not None:
            self.viewer.show_plan(ws.current.plan)
        return str(self.viewer.url)

    def show_stop(self, ws: Any, stop: int | None) -> None:
        if self.viewer is None or ws.current is None or stop is None or self.world is not ws.world:
            return
        self.viewer.show_stop(ws.current.plan, stop)

    def close(self) -> None:
        if self.viewer is not None:
            self.viewer.close()
            self.viewer = None
