"""Plan: pick a planner, set its options, run it in a worker, compare plans, select one."""

from __future__ import annotations

from collections.abc import Mapping

from textual import on
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal, Vertical, VerticalScroll
from textual.notifications import SeverityLevel
from textual.widgets import DataTable, Input, Label, Select, Static

from pvt_app.errors import InputError
from pvt_app.optwind.contract import PlannerPlugin
from pvt_app.planning.job import PlanJob
from pvt_app.planning.run import PlannerSpec
from pvt_app.tui.messages import PlansChanged
from pvt_app.tui.screens.base import PvtScreen
from pvt_app.tui.widgets.compare_table import CompareTable
from pvt_app.tui.widgets.job_control import JobControl
from pvt_app.tui.widgets.options_form import OptionsForm

NO_CHOICE = (Select.BLANK, getattr(Select, "NULL", Select.BLANK))


def spec_label(name: str, options: dict[str, object], defaults: dict[str, object]) -> str:
    """`tointrep:failure_rate=True`: the options that differ from the defaults."""
    changed = [f"{k}={v}" for k, v in options.items() if defaults.get(k) != v]
    return ":".join([name, *changed])


class PlanScreen(PvtScreen):
    AUTO_FOCUS = "#compare"
    BINDINGS = [
        Binding("escape", "leave_inputs", "Leave field", show=False),
        Binding("r", "run", "Run planner"),
        Binding("c", "cancel", "Cancel run"),
        Binding("o", "sort", "Sort"),
        Binding("enter", "select", "Select plan", show=False),
        Binding("delete", "remove", "Remove plan"),
    ]

    def compose_body(self) -> ComposeResult:
        with Horizontal():
            with VerticalScroll(id="planner-pane"):
                yield Label("Planner", classes="pane-title")
                names = sorted(self.planners)
                default = "tointrep" if "tointrep" in names else (names[0] if names else Select.BLANK)
                yield Select([(n, n) for n in names], value=default, allow_blank=not names,
                             id="planner-select", prompt="choose a planner")
                yield Static("", id="planner-description", classes="muted")
                yield Vertical(id="options-holder")
                with Horizontal(classes="option-row"):
                    yield Label("seed", classes="option-name")
                    yield Input("0", id="plan-seed", classes="option-input", compact=True)
                with Horizontal(classes="option-row"):
                    yield Label("time limit (s)", classes="option-name")
                    yield Input("30", id="plan-limit", classes="option-input", compact=True)
                yield JobControl(id="plan-job")
            with Vertical(id="compare-pane"):
                yield Label("Plans side by side (Enter selects, o sorts, click a header to sort)", classes="pane-title")
                yield CompareTable(id="compare")
                yield Static("", id="selected-summary")

    @property
    def planners(self) -> Mapping[str, PlannerPlugin]:
        return self.pvt.host.planners()

    async def on_mount(self) -> None:
        await self._show_planner(self.query_one("#planner-select", Select).value)
        self.refresh_view()

    @on(Select.Changed, "#planner-select")
    async def _planner_chosen(self, event: Select.Changed) -> None:
        await self._show_planner(event.value)

    async def _show_planner(self, value: object) -> None:
        holder = self.query_one("#options-holder", Vertical)
        shown = holder.query(OptionsForm)
        blank = any(value is b for b in NO_CHOICE)
        if shown and not blank and shown.first().planner.name == str(value):
            return
        await holder.remove_children()
        if blank:
            self.query_one("#planner-description", Static).update("")
            return
        planner = self.planners[str(value)]
        self.query_one("#planner-description", Static).update(planner.description)
        await holder.mount(OptionsForm(planner, id="options-form"))

    def refresh_view(self) -> None:
        self.query_one(CompareTable).show(self.ws.plans, self.ws.selected)
        entry = self.ws.current
        text = "No plan selected." if entry is None else (
            f"selected: [b]{entry.label}[/b]   value {entry.score.value_pct:.1f}%   "
            f"expected {entry.score.expected_value_pct:.1f}%   "
            + ("feasible" if entry.score.feasible else f"[red]infeasible: {entry.score.violation}[/]"))
        self.query_one("#selected-summary", Static).update(text)

    # -- actions ------------------------------------------------------------------------
    def _job(self) -> tuple[PlanJob, str]:
        if self.ws.inst is None:
            raise InputError(None, "site", "no world yet: open a site first (1)")
        value = self.query_one("#planner-select", Select).value
        if any(value is b for b in NO_CHOICE):
            raise InputError(None, "planner", "choose a planner first")
        name = str(value)
        planner = self.planners[name]
        options = self.query_one(OptionsForm).values()
        try:
            seed = int(self.query_one("#plan-seed", Input).value)
        except ValueError:
            raise InputError(None, "seed", "expected a whole number") from None
        limit_text = self.query_one("#plan-limit", Input).value.strip()
        try:
            limit = float(limit_text) if limit_text else None
        except ValueError:
            raise InputError(None, "time limit", "expected seconds, or empty for none") from None
        defaults = {o.name: o.default for o in planner.options}
        label = spec_label(name, options, defaults)
        spec = PlannerSpec(label, name, options)
        return PlanJob(spec, self.ws.inst, self.pvt.host, seed, limit), label

    def action_run(self) -> None:
        try:
            job, label = self._job()
        except InputError as exc:
            self.notify(exc.message, title="Not run", severity="error")
            return
        self.query_one(JobControl).start(job, label)

    def action_cancel(self) -> None:
        if not self.query_one(JobControl).cancel():
            self.notify("No planner is running.")

    def action_leave_inputs(self) -> None:
        self.query_one(CompareTable).focus()

    def action_sort(self, column: str | None = None) -> None:
        table = self.query_one(CompareTable)
        column = table.cycle_sort(column)
        table.show(self.ws.plans, self.ws.selected)
        self.notify(f"sorted by {column}{' (descending)' if table.sort_reverse else ''}")

    def action_select(self) -> None:
        index = self.query_one(CompareTable).plan_index_at_cursor()
        if index is not None:
            self.ws.select(index)
            self.post_message(PlansChanged(index))
            self.refresh_view()

    def action_remove(self) -> None:
        index = self.query_one(CompareTable).plan_index_at_cursor()
        if index is not None:
            self.ws.remove_plan(index)
            self.post_message(PlansChanged(self.ws.selected))
            self.refresh_view()

    # -- events -------------------------------------------------------------------------
    @on(DataTable.RowSelected, "#compare")
    def _row_chosen(self) -> None:
        self.action_select()

    @on(DataTable.HeaderSelected, "#compare")
    def _header_clicked(self, event: DataTable.HeaderSelected) -> None:
        column = str(event.column_key.value)
        if column in ("label", "value", "expected", "views", "path", "time"):
            self.action_sort(column)

    @on(JobControl.PlanFinished)
    def _plan_finished(self, event: JobControl.PlanFinished) -> None:
        outcome = event.outcome
        if outcome.plan is None:
            severity: SeverityLevel = "error" if outcome.status == "failed" else "warning"
            self.notify(f"{event.label}: {outcome.message}", title=f"Planner {outcome.status}", severity=severity)
            return
        note = "" if outcome.status == "done" else outcome.message
        index = self.ws.add_plan(event.label, outcome.plan, outcome.seconds, note)
        if self.ws.selected is None:
            self.ws.select(index)
        self.post_message(PlansChanged(self.ws.selected))
        self.refresh_view()
        self.notify(f"{event.label}: {outcome.message}", title=f"Planner {outcome.status}")
