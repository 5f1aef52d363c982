"""Inspect the world: lit grid, sun plot, faces with their details, positions with what each sees."""

from __future__ import annotations

import numpy as np
from textual import on
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal, ScrollableContainer
from textual.widgets import DataTable, Static, TabbedContent, TabPane

from pvt_app.optwind.value import absolute_ratings
from pvt_app.tui.screens.base import PvtScreen
from pvt_app.tui.widgets.litgrid import LitGrid
from pvt_app.tui.widgets.sunplot import SunPlot


def _azimuth(v: np.ndarray) -> float:
    return float(np.mod(np.degrees(np.arctan2(v[0], v[1])), 360.0))


def _ranges(values: list[int]) -> str:
    return " ".join(map(str, values)) if values else "none"


class WorldScreen(PvtScreen):
    AUTO_FOCUS = "#lit-scroll"  # arrows scroll the lit table; l u f o pick the tab
    TAB_FOCUS = {"lit": "#lit-scroll", "sun": "#sun-plot", "faces": "#faces-table", "positions": "#positions-table"}
    BINDINGS = [
        Binding("l", "tab('lit')", "Lit table"),
        Binding("u", "tab('sun')", "Sun"),
        Binding("f", "tab('faces')", "Faces"),
        Binding("o", "tab('positions')", "Positions"),
    ]

    def compose_body(self) -> ComposeResult:
        yield Static("", id="world-summary")
        with TabbedContent(initial="lit", id="world-tabs"):
            with TabPane("Lit table", id="lit"), ScrollableContainer(id="lit-scroll", can_focus=True):
                yield LitGrid(id="lit-grid")
            with TabPane("Sun", id="sun"):
                yield SunPlot(id="sun-plot")
            with TabPane("Faces", id="faces"), Horizontal():
                yield DataTable(id="faces-table", cursor_type="row")
                yield Static("", id="face-detail", classes="detail")
            with TabPane("Positions", id="positions"), Horizontal():
                yield DataTable(id="positions-table", cursor_type="row")
                yield Static("", id="position-detail", classes="detail")

    def action_tab(self, tab: str) -> None:
        self.query_one(TabbedContent).active = tab
        target = self.query_one(self.TAB_FOCUS[tab])
        if target.focusable:
            target.focus()

    def on_mount(self) -> None:
        self.query_one("#faces-table", DataTable).add_columns("face", "size (m)", "normal az", "lit divs", "seen from")
        self.query_one("#positions-table", DataTable).add_columns("pos", "east (m)", "north (m)", "sees", "valid")
        self.refresh_view()

    def refresh_view(self) -> None:
        world, inst = self.ws.world, self.ws.inst
        summary = self.query_one("#world-summary", Static)
        self.query_one(LitGrid).show(world, inst)
        self.query_one(SunPlot).show(world)
        if world is None or inst is None:
            summary.update("No site loaded: press 1 to open one.")
            return
        from pvt_app.optwind.value import achievable_max, j_max

        site = world.site
        summary.update(
            f"[b]{site.name}[/b] ({site.body}, lat {site.location.lat_deg:g}°)   {len(world.faces)} faces   "
            f"{len(world.positions)} positions   {world.n_divisions} divisions × {world.division_s / 3600:.1f} h   "
            f"J_max {j_max(inst):g} (achievable {achievable_max(inst):g})")
        self._fill_faces()
        self._fill_positions()

    def _fill_faces(self) -> None:
        world = self.ws.world
        assert world is not None
        table = self.query_one("#faces-table", DataTable)
        table.clear()
        f = world.faces
        for p in range(len(f)):
            table.add_row(str(p), f"{f.width[p]:.1f}×{f.height[p]:.1f}", f"{_azimuth(f.normal[p]):.0f}°",
                          str(int(world.lit[:, p].sum())), str(int(world.visible[:, p].sum())), key=str(p))
        self._show_face(0)

    def _fill_positions(self) -> None:
        world, inst = self.ws.world, self.ws.inst
        assert world is not None and inst is not None
        ok = absolute_ratings(inst).view_ok
        table = self.query_one("#positions-table", DataTable)
        table.clear()
        for l, xyz in enumerate(world.positions):
            table.add_row(str(l), f"{xyz[0]:.1f}", f"{xyz[1]:.1f}", str(int(world.visible[l].sum())),
                          str(int(ok[l].sum())), key=str(l))
        self._show_position(0)

    @on(DataTable.RowHighlighted, "#faces-table")
    def _face_highlighted(self, event: DataTable.RowHighlighted) -> None:
        self._show_face(int(str(event.row_key.value)))

    @on(DataTable.RowHighlighted, "#positions-table")
    def _position_highlighted(self, event: DataTable.RowHighlighted) -> None:
        self._show_position(int(str(event.row_key.value)))

    def _show_face(self, p: int) -> None:
        world, inst = self.ws.world, self.ws.inst
        if world is None or inst is None or p >= len(world.faces):
            return
        f, ok = world.faces, absolute_ratings(inst)
        n = f.normal[p]
        tilt = float(np.degrees(np.arccos(np.clip(n[2], -1, 1))))
        lit = [t for t in range(world.n_divisions) if world.lit[t, p]]
        lit_ok = [t for t in lit if ok.sun_ok[t, p]]
        seen = [l for l in range(len(world.positions)) if world.visible[l, p]]
        seen_ok = [l for l in seen if ok.view_ok[l, p]]
        lines = [f"[b]face {p}[/b]", f"size        {f.width[p]:.2f} m × {f.height[p]:.2f} m",
                 f"centre      ({f.center[p][0]:.1f}, {f.center[p][1]:.1f}, {f.center[p][2]:.1f}) m",
                 f"normal      ({n[0]:.2f}, {n[1]:.2f}, {n[2]:.2f}): azimuth {_azimuth(n):.0f}°, tilt {tilt:.0f}°",
                 f"lit in divisions   {_ranges(lit)}", f"  within the illumination limits: {_ranges(lit_ok)}"]
        lines += [f"    div {t}: illumination {world.illum[t, p]:.1f}°" for t in lit]
        lines += [f"visible from positions {_ranges(seen)}", f"  within the view limit: {_ranges(seen_ok)}"]
        if seen:
            best = min(seen, key=lambda l: world.view[l, p])
            lines.append(f"best view   {world.view[best, p]:.1f}° from position {best} ({world.range[best, p]:.0f} m)")
        else:
            lines.append("best view   none: no position sees this face")
        self.query_one("#face-detail", Static).update("\n".join(lines))

    def _show_position(self, l: int) -> None:
        world, inst = self.ws.world, self.ws.inst
        if world is None or inst is None or l >= len(world.positions):
            return
        ok = absolute_ratings(inst).view_ok
        x, y, z = world.positions[l]
        start = inst.spec.positions.start
        lines = [f"[b]position {l}[/b]", f"ground      ({x:.1f}, {y:.1f}, {z:.1f}) m",
                 f"path from the start ({start}): {world.dist[start, l]:.0f} m", "faces seen (view angle, range):"]
        for p in np.flatnonzero(world.visible[l]):
            mark = "" if ok[l, p] else "  too oblique"
            lines.append(f"  face {p:<4} {world.view[l, p]:5.1f}°  {world.range[l, p]:6.0f} m{mark}")
        if not world.visible[l].any():
            lines.append("  none")
        self.query_one("#position-detail", Static).update("\n".join(lines))


