"""What every main screen shares: header, footer, the workspace and refresh on resume."""

from __future__ import annotations

from typing import TYPE_CHECKING, Protocol, cast

from textual.app import ComposeResult
from textual.screen import Screen
from textual.widgets import Footer, Header

from pvt_app.tui.workspace import Workspace

if TYPE_CHECKING:
    from pvt_app.plugins import PluginHost
    from pvt_app.site.edit import SiteDraft
    from pvt_app.state.settings import Settings


class PvtAppServices(Protocol):
    """What the screens use of the app (`PvtApp` has it); a protocol, so that the screens
    need not import the app that imports them."""

    host: PluginHost
    workspace: Workspace
    draft: SiteDraft | None
    settings: Settings

    def open_site(self, name_or_path: str) -> None: ...


class PvtScreen(Screen):
    def compose(self) -> ComposeResult:
        yield Header()
        yield from self.compose_body()
        yield Footer()

    def compose_body(self) -> ComposeResult:
        yield from ()

    @property
    def pvt(self) -> PvtAppServices:
        """The app, typed: `Screen.app` is any Textual app, and these screens run in pvt's."""
        return cast("PvtAppServices", self.app)

    @property
    def ws(self) -> Workspace:
        return self.pvt.workspace

    def on_screen_resume(self) -> None:
        self.refresh_view()

    def refresh_view(self) -> None:
        """Redraw from the workspace (after a world is built, a plan changes, …)."""
