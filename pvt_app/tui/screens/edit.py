"""Edit a plan by hand (mixed initiative): add, change, move, delete and lock stops; the
value, expected value and feasibility update at once; a planner completes the plan around
the locked stops."""

from __future__ import annotations

from textual import on
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Vertical
from textual.widgets import DataTable, Static

from pvt_app.optwind.plan import Stop
from pvt_app.planning.job import PlanJob
from pvt_app.planning.run import PlannerSpec
from pvt_app.tui.dialogs import PlannerChoice, StopDialog
from pvt_app.tui.messages import PlansChanged
from pvt_app.tui.screens.base import PvtScreen
from pvt_app.tui.widgets.job_control import JobControl

#: Planners known to keep PlanRequest.locked stops; others are offered too, and checked.
LOCK_AWARE = ("tointrep", "ils")


def keeps_locked(stops: tuple[Stop, ...], locked: tuple[Stop, ...]) -> bool:
    """True if `locked` appear in `stops`, in order, with the same node and faces."""
    it = iter((s.node, s.faces) for s in stops)
    return all(any(x == (s.node, s.faces) for x in it) for s in locked)


class EditScreen(PvtScreen):
    AUTO_FOCUS = "#stops"
    BINDINGS = [
        Binding("a", "add", "Add stop"),
        Binding("e", "change", "Change stop"),
        Binding("d", "delete", "Delete stop"),
        Binding("left_square_bracket", "move(-1)", "Move up"),
        Binding("right_square_bracket", "move(1)", "Move down"),
        Binding("l", "lock", "Lock/unlock"),
        Binding("c", "complete", "Complete around locks"),
        Binding("escape", "cancel", "Cancel run", show=False),
    ]

    def compose_body(self) -> ComposeResult:
        with Vertical():
            yield Static("", id="edit-title")
            yield DataTable(id="stops", cursor_type="row", zebra_stripes=True)
            yield Static("", id="edit-score")
            yield JobControl(id="edit-job")

    def on_mount(self) -> None:
        self.query_one("#stops", DataTable).add_columns(
            "stop", "lock", "div", "pos", "arrive (h)", "start (h)", "leg (m)", "views (face: earned, why)",
            "value %", "exp. %")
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
        for k, (stop, s) in enumerate(zip(entry.plan.stops, entry.score.stops)):
            t, l = divmod(stop.node, inst.n_positions)
            views = "; ".join(f"{v.face}: {v.earned:g} {v.reason}" for v in s.views) or "-"
            table.add_row(str(k), "🔒" if stop.locked else "", str(t), str(l), f"{s.arrival_s / 3600:.2f}",
                          f"{s.start_s / 3600:.2f}", f"{s.leg_m:.0f}", views, f"{s.cumulative_value_pct:.1f}",
                          f"{s.cumulative_expected_pct:.1f}")
        if entry.plan.stops:
            table.move_cursor(row=max(0, min(keep, len(entry.plan.stops) - 1)))
        sc = entry.score
        state = "[green]feasible[/]" if sc.feasible else f"[b red]INFEASIBLE[/]: {sc.violation}"
        self.query_one("#edit-score", Static).update(
            f"value {sc.value_pct:.1f}%   expected value {sc.expected_value_pct:.1f}%   views {sc.n_views}   "
            f"path {sc.path_length_m:.0f} m   {state}")

    def _apply(self, stops: tuple[Stop, ...], cursor: int) -> None:
        self.ws.edit_current(stops)
        self.post_message(PlansChanged(self.ws.selected))
        self.refresh_view(cursor)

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

        self.app.push_screen(StopDialog(self.ws.inst, None, f"Add a stop after stop {at - 1}"), added)  # type: ignore[arg-type]

    def action_change(self) -> None:
        if not self._need_plan() or not self._stops:
            return
        k = self._cursor()

        def changed(stop: Stop | None) -> None:
            if stop is not None:
                self._apply(self._stops[:k] + (stop,) + self._stops[k + 1:], k)

        self.app.push_screen(StopDialog(self.ws.inst, self._stops[k], f"Change stop {k}"), changed)  # type: ignore[arg-type]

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
