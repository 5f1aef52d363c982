"""Open or create a site; edit its parameters in a form that validates as you type; save
back to YAML keeping the comments."""

from __future__ import annotations

from pathlib import Path

from textual import on
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal, Vertical, VerticalScroll
from textual.widgets import Input, Label, OptionList, Static
from textual.widgets.option_list import Option

from pvt_app.errors import InputError
from pvt_app.files.atomic import write_text_atomic
from pvt_app.site.edit import FORM_FIELDS, SiteDraft
from pvt_app.site.loader import builtin_sites
from pvt_app.tui.dialogs import Prompt
from pvt_app.tui.screens.base import PvtScreen


def field_id(key: tuple[str, ...]) -> str:
    return "field-" + "-".join(key)


class SiteScreen(PvtScreen):
    AUTO_FOCUS = "#site-list"
    _form_draft: SiteDraft | None = None  # the draft the form shows
    BINDINGS = [
        Binding("w", "save", "Save & rebuild"),
        Binding("a", "save_as", "Save as…"),
        Binding("n", "new", "New from template"),
        Binding("escape", "leave_form", "Leave field", show=False),
    ]

    def compose_body(self) -> ComposeResult:
        with Horizontal():
            with Vertical(id="site-list-pane"):
                yield Label("Sites (Enter opens)", classes="pane-title")
                yield OptionList(id="site-list")
                yield Input(placeholder="or type a site file path, Enter opens", id="site-path")
            with Vertical(id="site-form-pane"):
                yield Static("", id="form-title")
                yield VerticalScroll(id="site-form")
                yield Static("", id="form-status")

    def on_mount(self) -> None:
        self._fill_list()
        self.refresh_view()

    def _fill_list(self) -> None:
        options = [Option(f"{name}", id=str(path)) for name, path in sorted(builtin_sites().items())]
        builtin = {str(p.resolve()) for p in builtin_sites().values()}
        recent = [Option(f"recent: {Path(p).name} ({Path(p).parent.name}/)", id=f"recent:{p}")
                  for p in self.pvt.settings.recent_sites
                  if Path(p).exists() and p not in builtin]
        box = self.query_one("#site-list", OptionList)
        box.clear_options()
        box.add_options(options + recent)

    def refresh_view(self) -> None:
        draft = self.pvt.draft
        if draft is None:
            self.query_one("#form-title", Static).update("No site open: pick one on the left.")
            return
        form = self.query_one("#site-form", VerticalScroll)
        if self._form_draft is not draft:  # a new site: a new form
            form.remove_children()
            self._form_draft = draft
            form.mount_all(self._rows(draft))
        self._show_errors(draft)

    def _rows(self, draft: SiteDraft) -> list[Vertical]:
        rows = []
        for f in FORM_FIELDS:
            rows.append(Vertical(
                Horizontal(Label(f.label, classes="field-label"),
                           Input(draft.text(f.key), id=field_id(f.key), classes="field-input", compact=True), classes="field-row"),
                Static(f.help, classes="field-help"),
                Static("", id=field_id(f.key) + "-error", classes="field-error"), classes="field"))
        return rows

    def _show_errors(self, draft: SiteDraft) -> None:
        shown = set()
        for f in FORM_FIELDS:
            message = draft.error_for(f.key)
            if message:
                shown.add(f.key)
            for err in self.query(f"#{field_id(f.key)}-error").results(Static):
                err.update(message)
        where = "built-in site" if _is_builtin(draft.path) else str(draft.path.parent)
        self.query_one("#form-title", Static).update(
            f"[b]{draft.path.name}[/b] ({where})" + ("   (changed, not saved)" if draft.dirty else ""))
        others = [f"{'.'.join(k) or 'site'}: {m}" for k, m in draft.errors.items()
                  if not any(k[: len(s)] == s for s in shown)]
        if draft.errors:
            text = f"[b red]{len(draft.errors)} problem(s)[/]; not saved until fixed" + (
                "\n" + "\n".join(others) if others else "")
        else:
            text = "[green]valid[/]: w saves and rebuilds the world, a saves as a new file"
        self.query_one("#form-status", Static).update(text)

    # -- events -------------------------------------------------------------------------
    @on(OptionList.OptionSelected, "#site-list")
    def _site_chosen(self, event: OptionList.OptionSelected) -> None:
        ident = str(event.option.id)
        self.pvt.open_site(ident.removeprefix("recent:"))

    @on(Input.Submitted, "#site-path")
    def _path_typed(self, event: Input.Submitted) -> None:
        if event.value.strip():
            self.pvt.open_site(event.value.strip())

    @on(Input.Changed, ".field-input")
    def _field_changed(self, event: Input.Changed) -> None:
        draft = self.pvt.draft
        key = next(f.key for f in FORM_FIELDS if field_id(f.key) == event.input.id)
        if draft is not None and draft.text(key) != event.value:
            draft.set_text(key, event.value)
            self._show_errors(draft)

    # -- actions ------------------------------------------------------------------------
    def action_leave_form(self) -> None:
        self.query_one("#site-list", OptionList).focus()

    def _save(self, path: str | None) -> None:
        draft = self.pvt.draft
        if draft is None:
            self.notify("No site open.", severity="warning")
            return
        try:
            saved = draft.save(path)
        except (InputError, OSError) as exc:
            self.notify(exc.message if isinstance(exc, InputError) else str(exc), title="Not saved", severity="error")
            return
        self.notify(f"saved {saved}; rebuilding the world")
        self.pvt.open_site(str(saved))

    def action_save(self) -> None:
        draft = self.pvt.draft
        if draft is not None and _is_builtin(draft.path):
            self.notify("This is a built-in site: save it as a new file (a).", severity="warning")
            return
        self._save(None)

    def action_save_as(self) -> None:
        self.app.push_screen(Prompt("Save the site as (path)", placeholder="my-site.yaml"),
                             lambda p: self._save(p) if p else None)

    def action_new(self) -> None:
        box = self.query_one("#site-list", OptionList)
        if box.highlighted is None:
            self.notify("Highlight a site to use as the template.", severity="warning")
            return
        template = Path(str(box.get_option_at_index(box.highlighted).id).removeprefix("recent:"))

        def create(path: str | None) -> None:
            if not path:
                return
            target = Path(path)
            if target.exists():
                self.notify(f"{target} exists; choose another name", severity="error")
                return
            write_text_atomic(target, template.read_text())
            self.pvt.open_site(str(target))
            self.notify(f"created {target} from {template.name}; edit it, then w saves and rebuilds")

        self.app.push_screen(Prompt(f"New site from {template.name}: file to create", placeholder="my-site.yaml"), create)


def _is_builtin(path: Path) -> bool:
    return any(path.resolve() == p.resolve() for p in builtin_sites().values())
