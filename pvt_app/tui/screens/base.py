"""What every main screen shares: header, footer, the workspace and refresh on resume."""

from __future__ import annotations

from textual.app import ComposeResult
from textual.screen import Screen
from textual.widgets import Footer, Header

from pvt_app.tui.workspace import Workspace


class PvtScreen(Screen):
    def compose(self) -> ComposeResult:
        yield Header()
        yield from self.compose_body()
        yield Footer(compact=True)

    def compose_body(self) -> ComposeResult:
        yield from ()

    @property
    def ws(self) -> Workspace:
        return self.app.workspace  # type: ignore[attr-defined,no-any-return]

    def on_screen_resume(self) -> None:
        self.refresh_view()

    def refresh_view(self) -> None:
        """Redraw from the workspace (after a world is built, a plan changes, …)."""
