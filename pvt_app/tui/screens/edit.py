"""Edit a plan by hand (mixed initiative): add, change, move, delete and lock stops; the
value, expected value and feasibility update at once; a planner completes the plan around
the locked stops."""

from __future__ import annotations

from rich.text import Text
from textual import on
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Vertical
from textual.widgets import DataTable, Static

from pvt_app.optwind.plan import Stop
from pvt_app.optwind.value import PlanScore
from pvt_app.planning.job import PlanJob
from pvt_app.planning.run import PlannerSpec
from pvt_app.tui.dialogs import PlannerChoice, StopDialog
from pvt_app.tui.messages import PlansChanged
from pvt_app.tui.screens.base import PvtScreen
from pvt_app.tui.texts import in_hours, violation_stop
from pvt_app.tui.widgets.job_control import JobControl
from pvt_app.tui.widgets.timestrip import TimeStrip

#: Planners known to keep PlanRequest.locked stops; others are offered too, and checked.
LOCK_AWARE = ("tointrep", "ils")


def keeps_locked(stops: tuple[Stop, ...], locked: tuple[Stop, ...]) -> bool:
    """True if `locked` appear in `stops`, in order, with the same node and faces."""
    it = iter((s.node, s.faces) for s in stops)
    return all(any(x == (s.node, s.faces) for x in it) for s in locked)


def score_line(sc: PlanScore) -> str:
    """The plan's value, or, for a plan that breaks a rule, the rule (in hours) first: its
    value cannot be earned as planned."""
    head = f"views {sc.n_views}   path {sc.path_length_m:.0f} m"
    if sc.feasible:
        return (f"value {sc.value_pct:.1f}%   expected value {sc.expected_value_pct:.1f}%   {head}   "
                "[green]feasible[/]")
    return (f"[b red]INFEASIBLE[/]: {in_hours(sc.violation or '')}   value — (not earned as planned; "
            f"{sc.value_pct:.1f}% if it could be flown)   {head}")


class EditScreen(PvtScreen):
    AUTO_FOCUS = "#stops"
    BINDINGS = [
        Binding("a", "add", "Add"),
        Binding("e", "change", "Change"),
        Binding("d", "delete", "Delete"),
        Binding("left_square_bracket", "move(-1)", "Up", key_display="["),
        Binding("right_square_bracket", "move(1)", "Down", key_display="]"),
        Binding("l", "lock", "Lock"),
        Binding("c", "complete", "Complete"),
        Binding("ctrl+z", "undo", "Undo"),
        Binding("ctrl+y", "redo", "Redo"),
        Binding("escape", "cancel", "Stop the completing planner", show=False),
    ]

    def compose_body(self) -> ComposeResult:
        with Vertical():
            yield Static("", id="edit-title")
            yield TimeStrip(id="time-strip")
            yield DataTable(id="stops", cursor_type="row", zebra_stripes=True)
            yield Static("", id="edit-score")
            yield JobControl(id="edit-job")

    def on_mount(self) -> None:
        self.undo: list[tuple[int, tuple[Stop, ...]]] = []  # (selected plan, its stops before an edit)
        self.redo: list[tuple[int, tuple[Stop, ...]]] = []
        self.query_one("#stops", DataTable).add_columns(
            "stop", "lock", "div", "pos", "arrive (h)", "start (h)", "leg (m)", "value %", "exp. %",
            "views (face: earned, why)")
        self.refresh_view()

    @property
    def _stops(self) -> tuple[Stop, ...]:
        entry = self.ws.current
        return entry.plan.stops if entry else ()

    def _cursor(self) -> int:
        return self.query_one("#stops", DataTable).cursor_row

    def refresh_view(self, cursor: int | None = None) -> None:
        entry, inst = self.ws.current, self.ws.inst
        table = self.query_one("#stops", DataTable)
        keep = table.cursor_row if cursor is None else cursor
        table.clear()
        title = self.query_one("#edit-title", Static)
        if entry is None or inst is None:
            title.update("No plan selected: run a planner (3) and select a plan, then edit it here.")
            self.query_one("#edit-score", Static).update("")
            return
        title.update(f"editing [b]{entry.label}[/b]   (a add, e change, d delete, [ ] move, l lock, c complete)")
        broken = violation_stop(entry.score.violation)
        for k, (stop, s) in enumerate(zip(entry.plan.stops, entry.score.stops)):
            t, l = divmod(stop.node, inst.n_positions)
            views = "; ".join(f"{v.face}: {v.earned:g} {v.reason}" for v in s.views) or "-"
            cells = [f"✗ {k}" if k == broken else str(k), "🔒" if stop.locked else "", str(t), str(l),
                     f"{s.arrival_s / 3600:.2f}", f"{s.start_s / 3600:.2f}", f"{s.leg_m:.0f}",
                     f"{s.cumulative_value_pct:.1f}", f"{s.cumulative_expected_pct:.1f}", views]
            style = "bold red" if k == broken else ""
            table.add_row(*(Text(c, style=style) for c in cells), key=str(k))
        if entry.plan.stops:
            table.move_cursor(row=max(0, min(keep, len(entry.plan.stops) - 1)))
        self.query_one("#edit-score", Static).update(score_line(entry.score))
        self._show_strip()

    def _show_strip(self) -> None:
        """The strip at the first event of the stop under the cursor."""
        entry, tl = self.ws.current, self.ws.timeline()
        strip = self.query_one(TimeStrip)
        if entry is None or tl is None:
            strip.show(None, None, None, None, None, 0)
            return
        k = self._cursor()
        step = next((i for i, e in enumerate(tl.events) if e.stop == k), 0)
        strip.show(self.ws.world, self.ws.inst, entry.plan, entry.score, tl, step)

    @on(DataTable.RowHighlighted, "#stops")
    def _row_highlighted(self) -> None:
        self._show_strip()

    def _apply(self, stops: tuple[Stop, ...], cursor: int, *, record: bool = True) -> None:
        if record:
            self.undo.append((self._edited_index(), self._stops))
            self.redo.clear()
        self.ws.edit_current(stops)
        self.post_message(PlansChanged(self.ws.selected))
        self.refresh_view(cursor)

    def _edited_index(self) -> int:
        """The plan an edit lands on: the selected one when it is already a hand-edited copy,
        else the copy about to be made (the next index)."""
        entry = self.ws.current
        assert entry is not None and self.ws.selected is not None
        return self.ws.selected if entry.edited else len(self.ws.plans)

    def action_undo(self) -> None:
        self._undo_redo(self.undo, self.redo, "undo")

    def action_redo(self) -> None:
        self._undo_redo(self.redo, self.undo, "redo")

    def _undo_redo(self, source: list[tuple[int, tuple[Stop, ...]]],
                   target: list[tuple[int, tuple[Stop, ...]]], what: str) -> None:
        if not source or source[-1][0] >= len(self.ws.plans):
            self.notify(f"Nothing to {what}.")
            return
        index, stops = source.pop()
        self.ws.select(index)
        target.append((index, self._stops))
        self._apply(stops, min(self._cursor(), max(0, len(stops) - 1)), record=False)

    def _need_plan(self) -> bool:
        if self.ws.current is None or self.ws.inst is None:
            self.notify("Select a plan first (3, Enter on a row).", severity="warning")
            return False
        return True

    # -- actions ------------------------------------------------------------------------
    def action_add(self) -> None:
        if not self._need_plan():
            return
        at = min(self._cursor() + 1, len(self._stops))

        def added(stop: Stop | None) -> None:
            if stop is not None:
                self._apply(self._stops[:at] + (stop,) + self._stops[at:], at)

        self.app.push_screen(StopDialog(self.ws.inst, None, f"Add a stop after stop {at - 1}",  # type: ignore[arg-type]
                                        self._divisions_around(at - 1, at)), added)

    def action_change(self) -> None:
        if not self._need_plan() or not self._stops:
            return
        k = self._cursor()

        def changed(stop: Stop | None) -> None:
            if stop is not None:
                self._apply(self._stops[:k] + (stop,) + self._stops[k + 1:], k)

        self.app.push_screen(StopDialog(self.ws.inst, self._stops[k], f"Change stop {k}",  # type: ignore[arg-type]
                                        self._divisions_around(k - 1, k + 1)), changed)

    def _divisions_around(self, before: int, after: int) -> tuple[int | None, int | None]:
        """The divisions of the stops a new or changed stop goes between (None: no such stop)."""
        n, stops = self.ws.inst.n_positions, self._stops  # type: ignore[union-attr]
        return (stops[before].node // n if 0 <= before < len(stops) else None,
                stops[after].node // n if 0 <= after < len(stops) else None)

    def action_delete(self) -> None:
        if self._need_plan() and self._stops:
            k = self._cursor()
            self._apply(self._stops[:k] + self._stops[k + 1:], k)

    def action_move(self, by: int) -> None:
        if not self._need_plan() or not self._stops:
            return
        k = self._cursor()
        j = k + by
        if 0 <= j < len(self._stops):
            stops = list(self._stops)
            stops[k], stops[j] = stops[j], stops[k]
            self._apply(tuple(stops), j)

    def action_lock(self) -> None:
        if self._need_plan() and self._stops:
            k = self._cursor()
            s = self._stops[k]
            self._apply(self._stops[:k] + (Stop(s.node, s.faces, not s.locked),) + self._stops[k + 1:], k)

    def action_complete(self) -> None:
        if not self._need_plan():
            return
        locked = tuple(s for s in self._stops if s.locked)
        if not locked:
            self.notify("Lock the stops to keep first (l), then complete the plan around them.", severity="warning")
            return
        names = sorted(self.pvt.host.planners())
        default = next((n for n in LOCK_AWARE if n in names), names[0])
        self.app.push_screen(PlannerChoice(names, default), lambda choice: self._complete(choice, locked))

    def _complete(self, choice: tuple[str, float] | None, locked: tuple[Stop, ...]) -> None:
        if choice is None or self.ws.inst is None:
            return
        name, limit = choice
        label = f"{name} around {len(locked)} locked"
        job = PlanJob(PlannerSpec(name, name, {}), self.ws.inst, self.pvt.host, 0, limit, locked)
        self.query_one(JobControl).start(job, label, purpose="complete")

    def action_cancel(self) -> None:
        self.query_one(JobControl).cancel()

    @on(JobControl.PlanFinished)
    def _completed(self, event: JobControl.PlanFinished) -> None:
        outcome = event.outcome
        if outcome.plan is None:
            self.notify(f"{event.label}: {outcome.message}", title=f"Planner {outcome.status}",
                        severity="error" if outcome.status == "failed" else "warning")
            return
        if not keeps_locked(outcome.plan.stops, event.job.locked):
            self.notify(f"{event.label}: the planner did not keep the locked stops; its plan was not used "
                        f"(planners that honour locks: {', '.join(LOCK_AWARE)})", severity="error")
            return
        self.ws.select(self.ws.add_plan(event.label, outcome.plan, outcome.seconds,
                                        "" if outcome.status == "done" else outcome.message))
        self.post_message(PlansChanged(self.ws.selected))
        self.refresh_view(0)
        self.notify(f"{event.label}: {outcome.message}", title="Plan completed")
