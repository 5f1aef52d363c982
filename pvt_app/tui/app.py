"""The pvt terminal app: a thin shell that owns the workspace, builds worlds in a worker,
switches between the screens and saves sessions. Screens do the work of their region."""

from __future__ import annotations

from collections.abc import Callable, Iterable
from functools import partial
from pathlib import Path
from typing import Any

from textual import on, work
from textual.app import App, SystemCommand
from textual.binding import Binding
from textual.screen import Screen

from pvt_app.errors import InputError
from pvt_app.plugins import PluginHost, default_host
from pvt_app.site.edit import SiteDraft
from pvt_app.state.session import Session, read_session_file, save_session, session_from_dict
from pvt_app.state.settings import Settings, load_settings, save_settings
from pvt_app.tui.dialogs import Prompt
from pvt_app.tui.keep import Confirm, autosave_path
from pvt_app.tui.messages import PlansChanged, StepSelected, WorldBuilt, WorldFailed
from pvt_app.tui.outputs import ViewerLink, export_plan, slug, write_plan_report
from pvt_app.tui.screens.base import PvtScreen
from pvt_app.tui.screens.edit import EditScreen
from pvt_app.tui.screens.help import HelpScreen
from pvt_app.tui.screens.plan import PlanScreen
from pvt_app.tui.screens.rehearse import RehearsalScreen
from pvt_app.tui.screens.site import SiteScreen
from pvt_app.tui.screens.world import WorldScreen
from pvt_app.tui.workspace import Workspace

SCREENS = {"site": SiteScreen, "world": WorldScreen, "plan": PlanScreen, "edit": EditScreen,
           "rehearse": RehearsalScreen}


class PvtApp(App[None]):
    CSS_PATH = "pvt.tcss"
    TITLE = "pvt"
    MODES = SCREENS  # type: ignore[assignment]
    BINDINGS = [
        Binding("1", "switch_mode('site')", "Site"),
        Binding("2", "switch_mode('world')", "World"),
        Binding("3", "switch_mode('plan')", "Plan"),
        Binding("4", "switch_mode('edit')", "Edit"),
        Binding("5", "switch_mode('rehearse')", "Rehearse"),
        Binding("question_mark,f1", "help", "Help", key_display="?"),
        # Shown in the help and the palette (ctrl+p), not the footer, so every footer fits.
        Binding("ctrl+s", "save_session", "Save session", show=False),
        Binding("ctrl+o", "open_session", "Open session", show=False),
        Binding("v", "viewer", "3D view", show=False),
        Binding("x", "export", "Export plan", show=False),
        Binding("m", "report", "Report", show=False),
        Binding("i", "import_plans", "Import plan files", show=False),
        Binding("q", "quit", "Quit"),
    ]

    def __init__(self, *, site: str | Path | None = None, host: PluginHost | None = None,
                 run_dir: str | Path | None = None, session: str | Path | None = None,
                 planner_mode: str = "process", settings_file: Path | None = None,
                 cancel_grace_s: float = 3.0, plans: tuple[str | Path, ...] = ()) -> None:
        super().__init__()
        self.cancel_grace_s = cancel_grace_s
        self.viewer = ViewerLink()
        self.host = host or default_host()
        self.planner_mode = planner_mode
        self.workspace = Workspace()
        self.draft: SiteDraft | None = None
        self.settings_file = settings_file
        self.settings = self._read_settings()
        self._initial_site, self._run_dir, self._session_path = site, run_dir, session
        self._pending_session: tuple[dict, str] | None = None  # type: ignore[type-arg]
        self._plans_to_import = tuple(plans)
        self._autosave_offer: tuple[Path, dict] | None = None  # type: ignore[type-arg]

    def run(self, *args: Any, **kwargs: Any) -> Any:
        from pvt_app.tui.terminal import probe_image_support

        if not kwargs.get("headless"):
            self._image_problem = probe_image_support()  # before Textual reads the keyboard
        return super().run(*args, **kwargs)

    crash: tuple[int, str] | None = None

    def _handle_exception(self, error: Exception) -> None:
        """The crash boundary: an error nothing else caught ends the app with one line and
        an exit code from the boundary's table (never 0); PVT_DEBUG=1 keeps the traceback."""
        import os

        from pvt_app.boundary import classify

        self.crash = classify(error)
        if os.environ.get("PVT_DEBUG"):
            super()._handle_exception(error)
        else:
            self._exception_event.set()  # wake whatever waits for the app to settle (run_test)
            self._close_messages_no_wait()
        self._return_code = self.crash[0]

    def _read_settings(self) -> Settings:
        try:
            return load_settings(self.settings_file)
        except InputError as exc:
            self._settings_problem = exc.message
            return Settings()

    def on_mount(self) -> None:
        self.switch_mode("site")
        # Read now, offered once the first screen is settled (after the first world when a
        # site is given); until answered, nothing is autosaved over it.
        self._autosave_offer = self._read_autosave()
        if not self._initial_site or self._session_path:
            self.call_after_refresh(self._offer_autosave)
        if problem := getattr(self, "_settings_problem", None):
            self.notify(f"settings not read: {problem}", severity="warning")
        if self._run_dir:
            try:
                self.workspace.set_run_dir(self._run_dir)
            except InputError as exc:
                self.notify(exc.message, title="Run directory", severity="error")
        if self._session_path:
            self.open_session(str(self._session_path))
        elif self._initial_site:
            self.open_site(str(self._initial_site))

    # -- sites and worlds ---------------------------------------------------------------
    def open_site(self, name_or_path: str, *, confirmed: bool = False) -> None:
        """Open a site for editing and build its world in a worker (asking first when that
        would set unsaved plans of another site aside)."""
        from pvt_app.site.loader import resolve_site

        try:
            path = resolve_site(name_or_path)
            other = self.workspace.site_path is not None and path.resolve() != self.workspace.site_path.resolve()
            if other and not confirmed and self.workspace.unsaved:
                self._confirm(f"Open {path.name} and set aside {self.workspace.unsaved} unsaved plan(s)?",
                              lambda: self.open_site(name_or_path, confirmed=True))
                return
            self.draft = SiteDraft(path)
        except InputError as exc:
            self.notify(exc.message, title="Site not opened", severity="error")
            return
        self.sub_title = f"{path.name}: building the world…"
        self._refresh_screen()
        self.build_world(path)

    @work(thread=True, exclusive=True, group="world")
    def build_world(self, path: Path) -> None:
        from pvt_app.world.project import open_world

        try:
            project = open_world(path, self.host)
            self.post_message(WorldBuilt(project.loaded, project.world, project.instance))
        except InputError as exc:
            self.post_message(WorldFailed(str(path), exc.message))
        except Exception as exc:  # a failing plugin must leave the app usable
            self.post_message(WorldFailed(str(path), f"{type(exc).__name__}: {exc}"))

    @on(WorldBuilt)
    def _world_built(self, event: WorldBuilt) -> None:
        dropped = self.workspace.set_world(event.loaded, event.world, event.instance)
        if dropped:
            self.notify(f"the site changed: {dropped} plan(s) made for the old world were set aside", severity="warning")
        self.sub_title = f"{event.loaded.site.name} ({event.loaded.path.name})"
        self._remember(site=event.loaded.path)
        if self._pending_session is not None:
            self._restore_session(*self._pending_session)
        self._refresh_screen()
        if self.current_mode == "site" and self._pending_session is None:
            self.switch_mode("world")
        self._pending_session = None
        if self._plans_to_import:
            self.import_plans(self._plans_to_import)
            self._plans_to_import = ()
        self.call_after_refresh(self._offer_autosave)

    @on(WorldFailed)
    def _world_failed(self, event: WorldFailed) -> None:
        self.sub_title = "no world"
        self._pending_session = None
        self.notify(event.message, title="World not built", severity="error", timeout=10)

    def _refresh_screen(self) -> None:
        screen = self.screen
        if isinstance(screen, PvtScreen) and screen.is_mounted:
            screen.refresh_view()

    def _remember(self, site: Path | None = None, session: Path | None = None) -> None:
        settings = self.settings
        if site is not None:
            settings = settings.with_recent_site(site)
        if session is not None:
            settings = settings.with_recent_session(session)
        if settings != self.settings:
            self.settings = settings
            try:
                save_settings(settings, self.settings_file)
            except OSError as exc:
                self.notify(f"settings not saved: {exc}", severity="warning")

    # -- sessions -----------------------------------------------------------------------
    def action_save_session(self) -> None:
        if self.workspace.inst is None:
            self.notify("Nothing to save: open a site first.", severity="warning")
            return
        default = f"{self.workspace.world.site.name}.pvt-session.json"  # type: ignore[union-attr]
        self.push_screen(Prompt("Save the session as", default), self.save_session)

    def save_session(self, path: str | None) -> None:
        if not path or self.workspace.inst is None:
            return
        try:
            saved = save_session(path, self.workspace.to_session(), self.workspace.inst)
        except OSError as exc:
            self.notify(str(exc), title="Session not saved", severity="error")
            return
        self.workspace.mark_saved()
        self._remember(session=saved)
        self.notify(f"saved the session to {saved}")

    def action_open_session(self) -> None:
        recent = self.settings.recent_sessions[0] if self.settings.recent_sessions else ""
        self.push_screen(Prompt("Open a session file", recent), lambda p: self.open_session(p) if p else None)

    def open_session(self, path: str, *, confirmed: bool = False) -> None:
        if self.workspace.unsaved and not confirmed:
            self._confirm(f"Open {Path(path).name} and replace {self.workspace.unsaved} unsaved plan(s)?",
                          lambda: self.open_session(path, confirmed=True))
            return
        try:
            data = read_session_file(path)
        except InputError as exc:
            self.notify(exc.message, title="Session not opened", severity="error", timeout=10)
            return
        self._pending_session = (data, path)
        site = Session(data["site"]).site
        if self.workspace.site_path is not None and Path(site).resolve() == self.workspace.site_path.resolve():
            self._restore_session(data, path)
            self._pending_session = None
            self._refresh_screen()
        else:
            self.open_site(site)

    def _restore_session(self, data: dict, path: str) -> None:  # type: ignore[type-arg]
        assert self.workspace.inst is not None
        try:
            session = session_from_dict(data, self.workspace.inst, path)
            if session.run_dir:
                self.workspace.set_run_dir(session.run_dir)
        except InputError as exc:
            self.notify(exc.message, title="Session not restored", severity="error", timeout=10)
            return
        self.workspace.restore(session)
        self._remember(session=Path(path))
        self.notify(f"restored {len(session.plans)} plan(s) from {path}")
        self.switch_mode("rehearse" if session.selected is not None else "plan")

    # -- plan files -----------------------------------------------------------------------
    def action_import_plans(self) -> None:
        if self.workspace.inst is None:
            self.notify("Open a site first (1).", severity="warning")
            return
        self.push_screen(Prompt("Import plan files (pvt-plan/1; several: separate with spaces)"),
                         lambda text: self.import_plans(tuple(text.split())) if text else None)

    def import_plans(self, paths: tuple[str | Path, ...]) -> None:
        """Add plan files made by `pvt plan` to the comparison, each checked against this
        site's instance (a plan for another site is refused, naming the file)."""
        from pvt_app.optwind.plan import load_plan
        from pvt_app.site.provenance import site_for_plan

        assert self.workspace.inst is not None
        added = []
        for path in paths:
            try:
                site_for_plan(path, str(self.workspace.site_path), "")  # refuses a plan made for another site
                plan = load_plan(path, self.workspace.inst)
            except InputError as exc:
                self.notify(exc.message, title="Plan not imported", severity="error", timeout=10)
                continue
            index = self.workspace.add_plan(Path(path).stem, plan, note=f"from {Path(path).name}")
            added.append(self.workspace.plans[index].label)
        if added:
            if self.workspace.selected is None:
                self.workspace.select(len(self.workspace.plans) - len(added))
            self.post_message(PlansChanged(self.workspace.selected))
            self._refresh_screen()
            self.notify("imported " + ", ".join(added))

    # -- no lost work ---------------------------------------------------------------------
    def _confirm(self, question: str, then: Callable[[], None]) -> None:
        detail = "ctrl+s saves the session first." + (
            f"\nThe plans are autosaved to {autosave_path()}." if autosave_path() else "")
        self.push_screen(Confirm(question, detail), lambda yes: then() if yes else None)

    async def action_quit(self) -> None:
        if self.workspace.unsaved:
            self._confirm(f"Quit with {self.workspace.unsaved} unsaved plan(s)?", self.exit)
        else:
            self.exit()

    @on(PlansChanged)
    def _autosave(self) -> None:
        path = autosave_path()
        if path is None or self.workspace.inst is None or not self.workspace.plans or self._autosave_offer:
            return
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            save_session(path, self.workspace.to_session(), self.workspace.inst)
        except OSError as exc:
            self.notify(f"autosave failed: {exc}", severity="warning")

    def _read_autosave(self) -> tuple[Path, dict] | None:  # type: ignore[type-arg]
        path = autosave_path()
        if path is None or self._session_path or not path.is_file():
            return None
        try:
            data = read_session_file(path)
        except InputError:
            return None  # a broken autosave is not worth a question
        return (path, data) if data.get("plans") else None

    def _offer_autosave(self) -> None:
        if not self._autosave_offer:
            return
        path, data = self._autosave_offer

        def answered(yes: bool | None) -> None:
            self._autosave_offer = None
            if yes:
                self.open_session(str(path), confirmed=True)  # replaces what is open, as asked
            else:
                self._autosave()

        question = f"Restore the autosaved session ({len(data['plans'])} plan(s) of {Path(data['site']).name})?"
        self.push_screen(Confirm(question, str(path)), answered)

    # -- help, palette, features of other packages ----------------------------------------
    def help_sections(self) -> dict[str, list[Binding]]:
        sections = {"Everywhere": [b for b in self.BINDINGS if isinstance(b, Binding)]}
        for name, screen in SCREENS.items():
            sections[name.capitalize()] = [b for b in screen.BINDINGS if isinstance(b, Binding)]
        return sections

    def action_help(self) -> None:
        if not isinstance(self.screen, HelpScreen):
            self.push_screen(HelpScreen(self.help_sections()))

    def get_system_commands(self, screen: Screen) -> Iterable[SystemCommand]:
        yield from super().get_system_commands(screen)
        seen = set()
        for key, active in screen.active_bindings.items():
            b = active.binding
            if b.description and b.action not in seen and b.action != "command_palette":
                seen.add(b.action)
                yield SystemCommand(b.description, f"key: {b.key_display or key}",
                                    partial(self.run_action, b.action, active.node))

    # -- 3D viewer, export, report (pvt_app.viewer / export / report) -----------------
    def action_viewer(self) -> None:
        self._open_viewer()

    @work(thread=True, exclusive=True, group="viewer")
    def _open_viewer(self) -> None:
        try:
            url = self.viewer.open(self.workspace)
        except ImportError as exc:
            self.call_from_thread(self.notify, f"The 3D viewer is not installed ({exc}).", severity="warning")
        except InputError as exc:
            self.call_from_thread(self.notify, exc.message, severity="warning")
        except Exception as exc:  # the viewer server failing must not take the app down
            self.call_from_thread(self.notify, f"{type(exc).__name__}: {exc}", title="3D viewer", severity="error")
        else:
            self.call_from_thread(self.notify, f"3D view at {url} (open it in a browser)", title="3D viewer",
                                  timeout=15)
            self.call_from_thread(self._show_viewer_url, url)

    def _show_viewer_url(self, url: str) -> None:
        """The viewer's address stays in the header while it runs (the notice goes away)."""
        base = self.sub_title.split("   3D view ")[0]
        self.sub_title = f"{base}   3D view {url}"

    @on(StepSelected)
    def _step_selected(self, event: StepSelected) -> None:
        if self.viewer.viewer is not None:
            tl = self.workspace.timeline()
            if tl is not None and 0 <= event.step < len(tl):
                self._viewer_step(tl.events[event.step].stop)

    @work(thread=True, exclusive=True, group="viewer-step")
    def _viewer_step(self, stop: int | None) -> None:
        try:
            self.viewer.show_stop(self.workspace, stop)
        except Exception as exc:
            self.call_from_thread(self.notify, f"{type(exc).__name__}: {exc}", title="3D viewer", severity="error")

    def action_export(self) -> None:
        entry, world = self.workspace.current, self.workspace.world
        if entry is None or world is None:
            self.notify("Select a plan first (3, Enter on a row).", severity="warning")
            return
        default = f"{world.site.name}-{slug(entry.label)}.geojson"
        self.push_screen(Prompt("Export the selected plan to (.json, .csv, .geojson, .kml; DIR.pddl)", default),
                         self._export_answered)

    def _export_answered(self, path: str | None) -> None:
        if path:
            self._export(path)

    @work(thread=True, exclusive=True, group="output")
    def _export(self, path: str) -> None:
        try:
            written = export_plan(self.workspace, path)
        except ImportError as exc:
            self.call_from_thread(self.notify, f"Plan export is not installed ({exc}).", severity="warning")
        except (InputError, OSError) as exc:
            message = exc.message if isinstance(exc, InputError) else str(exc)
            self.call_from_thread(self.notify, message, title="Not exported", severity="error")
        else:
            self.call_from_thread(self.notify, "wrote " + ", ".join(map(str, written)), title="Exported")

    def action_report(self) -> None:
        entry, world = self.workspace.current, self.workspace.world
        if entry is None or world is None:
            self.notify("Select a plan first (3, Enter on a row).", severity="warning")
            return
        self.push_screen(Prompt("Write the Markdown report into the folder",
                                f"report-{slug(world.site.name)}-{slug(entry.label)}"),
                         self._report_answered)

    def _report_answered(self, out_dir: str | None) -> None:
        if out_dir:
            self._report(out_dir)

    @work(thread=True, exclusive=True, group="output")
    def _report(self, out_dir: str) -> None:
        try:
            path = write_plan_report(self.workspace, out_dir)
        except ImportError as exc:
            self.call_from_thread(self.notify, f"The report is not installed ({exc}).", severity="warning")
        except (InputError, OSError) as exc:
            message = exc.message if isinstance(exc, InputError) else str(exc)
            self.call_from_thread(self.notify, message, title="No report", severity="error")
        else:
            self.call_from_thread(self.notify, f"wrote {path}", title="Report")

    def on_unmount(self) -> None:
        self.viewer.close()
