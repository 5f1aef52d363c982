"""Rehearse the rover day: step through the timeline of drive and image events, jump to a
time, play at a chosen speed; the clock, sun, rover, views and running value at each step."""

from __future__ import annotations

from textual import on
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal, VerticalScroll
from textual.timer import Timer
from textual.widgets import DataTable, Static

from pvt_app.report.timeline import RehearsalEvent, Timeline
from pvt_app.tui.dialogs import Prompt
from pvt_app.tui.messages import StepSelected
from pvt_app.tui.screens.base import PvtScreen
from pvt_app.tui.widgets.picture import Picture

SPEEDS = (0.5, 1.0, 2.0, 5.0, 10.0)  # events per second


def clock_text(t_s: float) -> str:
    """Mission time as 'D d HH:MM:SS' (d only past a day), plus hours."""
    days, rest = divmod(int(round(t_s)), 86400)
    h, rest = divmod(rest, 3600)
    m, s = divmod(rest, 60)
    head = f"{days} d " if days else ""
    return f"{head}{h:02d}:{m:02d}:{s:02d}  ({t_s / 3600:.2f} h)"


def value_text(e: RehearsalEvent) -> str:
    """The running value as shown; tests compare it with the scorer's."""
    return f"value {e.cumulative_value_pct:.2f}%   expected {e.cumulative_expected_pct:.2f}%   driven {e.driven_m:.1f} m"


class RehearsalScreen(PvtScreen):
    AUTO_FOCUS = "#timeline"
    BINDINGS = [
        Binding("right,n", "step(1)", "Next", key_display="→/n"),
        Binding("left,b", "step(-1)", "Back", key_display="←/b"),
        Binding("home", "first", "First"),
        Binding("end", "last", "Last"),
        Binding("g", "goto", "Go to time"),
        Binding("space", "play", "Play/pause"),
        Binding("plus,equals_sign", "speed(1)", "Faster", key_display="+"),
        Binding("minus", "speed(-1)", "Slower"),
    ]

    def compose_body(self) -> ComposeResult:
        yield Static("", id="rehearsal-title")
        with Horizontal():
            yield DataTable(id="timeline", cursor_type="row", zebra_stripes=True)
            with VerticalScroll(id="step-pane"):
                yield Static("", id="rehearsal-clock")
                yield Static("", id="rehearsal-sun")
                yield Static("", id="rehearsal-rover")
                yield Static("", id="rehearsal-event")
                yield Static("", id="rehearsal-views")
                yield Static("", id="rehearsal-value")
                yield Picture(id="rehearsal-picture")

    def on_mount(self) -> None:
        self.speed_index = 1
        self.player: Timer | None = None
        self.query_one("#timeline", DataTable).add_columns("#", "time (h)", "event", "value %")
        self.refresh_view()

    @property
    def timeline(self) -> Timeline | None:
        return self.ws.timeline()

    def refresh_view(self) -> None:
        table = self.query_one("#timeline", DataTable)
        table.clear()
        tl, entry = self.timeline, self.ws.current
        if tl is None or entry is None:
            self.query_one("#rehearsal-title", Static).update("No plan selected: select one on the plan screen (3).")
            return
        self.query_one("#rehearsal-title", Static).update(
            f"rehearsing [b]{entry.label}[/b]: {len(tl)} events   speed {SPEEDS[self.speed_index]:g} events/s")
        for i, e in enumerate(tl.events):
            table.add_row(str(i), f"{e.t_start_s / 3600:.2f}", e.summary, f"{e.cumulative_value_pct:.1f}")
        self.ws.step = min(self.ws.step, len(tl) - 1)
        table.move_cursor(row=self.ws.step)
        self.show_step(self.ws.step)

    @on(DataTable.RowHighlighted, "#timeline")
    def _highlighted(self, event: DataTable.RowHighlighted) -> None:
        self.ws.step = event.cursor_row
        self.post_message(StepSelected(event.cursor_row))
        self.show_step(event.cursor_row)

    def show_step(self, k: int) -> None:
        tl, world, inst = self.timeline, self.ws.world, self.ws.inst
        if tl is None or world is None or inst is None or not 0 <= k < len(tl):
            return
        e = tl.events[k]
        utc = tl.utc(e.t_start_s)
        self._put("#rehearsal-clock", f"[b]step {k + 1} of {len(tl)}[/b]   mission time {clock_text(e.t_start_s)}"
                  + (f"\nUTC {utc:%Y-%m-%d %H:%M:%S}" if utc else "\nUTC: the site gives no start date"))
        self._put("#rehearsal-sun", f"sun azimuth {tl.sun_az_deg[k]:.1f}°   elevation {tl.sun_el_deg[k]:.1f}°")
        x, y, _ = world.positions[e.position]
        where = (f"driving {e.from_position} → {e.position} ({e.leg_m:.0f} m)" if e.kind == "drive"
                 else f"at position {e.position}")
        self._put("#rehearsal-rover", f"rover {where}   ({x:.1f} E, {y:.1f} N)")
        self._put("#rehearsal-event", f"[b]{e.summary}[/b]" + (
            f"\nearned {e.earned:g} (expected {e.expected:.3f})" if e.kind == "image" else ""))
        self._put("#rehearsal-views", self._stop_views(tl, e))
        self._put("#rehearsal-value", value_text(e))
        self._show_picture(e)

    def _stop_views(self, tl: Timeline, e: RehearsalEvent) -> str:
        if e.stop is None:
            return ""
        lines = [f"stop {e.stop}: faces imaged"]
        for other in tl.events:
            if other.stop == e.stop and other.kind == "image":
                mark = "▶" if other is e else " "
                why = other.outcome if other.outcome != "nothing" else f"nothing — {other.reason}"
                lines.append(f" {mark} face {other.face}: {why} (+{other.earned:g})")
        return "\n".join(lines) if len(lines) > 1 else f"stop {e.stop}: no images"

    def _show_picture(self, e: RehearsalEvent) -> None:
        picture = self.query_one(Picture)
        if e.kind != "image":
            picture.show(None, "")
        elif self.ws.run_dir is None:
            picture.show(None, "picture: none (give a simulated-rover run: pvt tui SITE --run DIR)")
        else:
            path = self.ws.captures.get((e.stop, e.face))  # type: ignore[arg-type]
            caption = f"picture of face {e.face} at stop {e.stop}"
            picture.show(path, caption if path else f"{caption}: not in {self.ws.run_dir}/capture.jsonl")

    def _put(self, selector: str, text: str) -> None:
        self.query_one(selector, Static).update(text)

    # -- actions ------------------------------------------------------------------------
    def _go(self, k: int) -> None:
        tl = self.timeline
        if tl is not None and len(tl):
            # Set the step first: a screen resumed after a dialog redraws at ws.step.
            self.ws.step = max(0, min(k, len(tl) - 1))
            self.query_one("#timeline", DataTable).move_cursor(row=self.ws.step)

    def action_step(self, by: int) -> None:
        self._go(self.ws.step + by)

    def action_first(self) -> None:
        self._go(0)

    def action_last(self) -> None:
        tl = self.timeline
        self._go(len(tl) - 1 if tl else 0)

    def action_goto(self) -> None:
        def answered(text: str | None) -> None:
            tl = self.timeline
            if text is None or tl is None:
                return
            try:
                hours = float(text)
            except ValueError:
                self.notify("expected a mission time in hours, e.g. 42.5", severity="error")
                return
            self._go(tl.index_at(hours * 3600.0))

        self.app.push_screen(Prompt("Go to mission time (hours)", placeholder="e.g. 42.5"), answered)

    def action_play(self) -> None:
        if self.player is not None:
            self.player.stop()
            self.player = None
            self.notify("paused")
            return
        self.player = self.set_interval(1.0 / SPEEDS[self.speed_index], self._tick)

    def _tick(self) -> None:
        tl = self.timeline
        if tl is None or self.ws.step >= len(tl) - 1:
            if self.player is not None:
                self.player.stop()
                self.player = None
            return
        self.action_step(1)

    def action_speed(self, by: int) -> None:
        self.speed_index = max(0, min(len(SPEEDS) - 1, self.speed_index + by))
        if self.player is not None:
            self.player.stop()
            self.player = self.set_interval(1.0 / SPEEDS[self.speed_index], self._tick)
        self.refresh_view()
