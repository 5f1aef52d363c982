"""Small modal dialogs: ask for a path or a number, edit a stop, pick a planner."""

from __future__ import annotations

from textual import on
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Vertical
from textual.screen import ModalScreen
from textual.widgets import Input, Label, Select, Static

from pvt_app.optwind.instance import Instance
from pvt_app.optwind.plan import Stop


class Prompt(ModalScreen[str | None]):
    """One line of input; Enter answers, Escape gives up."""

    BINDINGS = [Binding("escape", "dismiss(None)", "Cancel")]

    def __init__(self, title: str, value: str = "", placeholder: str = "") -> None:
        super().__init__()
        self.title_text, self.value, self.placeholder = title, value, placeholder

    def compose(self) -> ComposeResult:
        with Vertical(classes="dialog"):
            yield Label(self.title_text, classes="dialog-title")
            yield Input(self.value, placeholder=self.placeholder, id="prompt-input")
            yield Static("Enter: OK   Escape: cancel", classes="dialog-hint")

    @on(Input.Submitted)
    def _answered(self, event: Input.Submitted) -> None:
        self.dismiss(event.value)


def parse_faces(text: str, n_faces: int) -> tuple[int, ...]:
    """'3, 1 4' → (3, 1, 4); ValueError saying what is wrong."""
    parts = [p for p in text.replace(",", " ").split() if p]
    faces = []
    for p in parts:
        if not p.isdigit() or int(p) >= n_faces:
            raise ValueError(f"faces: expected face indices 0…{n_faces - 1}, got {p!r}")
        faces.append(int(p))
    return tuple(faces)


class StopDialog(ModalScreen[Stop | None]):
    """Add or change a stop: division, position and the faces imaged there, in order."""

    BINDINGS = [Binding("escape", "dismiss(None)", "Cancel")]

    def __init__(self, inst: Instance, stop: Stop | None, title: str,
                 between: tuple[int | None, int | None] = (None, None)) -> None:
        super().__init__()
        self.inst, self.stop, self.title_text = inst, stop, title
        self.between = between  # the divisions of the stops before and after this one

    def compose(self) -> ComposeResult:
        t, l = divmod(self.stop.node, self.inst.n_positions) if self.stop else (0, self.inst.spec.positions.start)
        faces = " ".join(map(str, self.stop.faces)) if self.stop else ""
        with Vertical(classes="dialog"):
            yield Label(self.title_text, classes="dialog-title")
            yield Label(f"division (0…{self.inst.n_divisions - 1})")
            yield Input(str(t), id="stop-division")
            yield Label(f"position (0…{self.inst.n_positions - 1})")
            yield Input(str(l), id="stop-position")
            yield Label("faces imaged, in order (e.g. 2 5 1)")
            yield Input(faces, id="stop-faces")
            yield Static("", id="stop-hint")
            yield Static("Enter: OK   Escape: cancel", classes="dialog-hint")

    def on_mount(self) -> None:
        self._check()

    def _read(self) -> Stop:
        t = int(self.query_one("#stop-division", Input).value)
        l = int(self.query_one("#stop-position", Input).value)
        if not 0 <= t < self.inst.n_divisions:
            raise ValueError(f"division: expected 0…{self.inst.n_divisions - 1}, got {t}")
        if not 0 <= l < self.inst.n_positions:
            raise ValueError(f"position: expected 0…{self.inst.n_positions - 1}, got {l}")
        faces = parse_faces(self.query_one("#stop-faces", Input).value, self.inst.n_faces)
        return Stop(self.inst.node_index(t, l), faces, self.stop.locked if self.stop else False)

    @on(Input.Changed)
    def _check(self) -> None:
        from pvt_app.optwind.value import absolute_ratings

        hint = self.query_one("#stop-hint", Static)
        try:
            stop = self._read()
        except ValueError as exc:
            hint.update(f"[b red]{exc}[/]" if "expected" in str(exc) else "[red]expected whole numbers[/]")
            return
        t, l = divmod(stop.node, self.inst.n_positions)
        ok = absolute_ratings(self.inst)
        valid = [p for p in range(self.inst.n_faces) if ok.view_ok[l, p] and ok.sun_ok[t, p]]
        text = f"valid views here (lit and seen within the thresholds): {' '.join(map(str, valid)) or 'none'}"
        if order := self._order_problem(t):
            text += f"\n[b red]{order}[/]"
        hint.update(text)

    def _order_problem(self, t: int) -> str:
        """Stops run forward in time: a division before the previous stop's, or after the
        next stop's, makes the plan infeasible."""
        before, after = self.between
        if before is not None and t < before:
            return f"division {t} is before the previous stop's division {before}: the rover cannot go back in time"
        if after is not None and t > after:
            return f"division {t} is after the next stop's division {after}: that stop's window will have closed"
        return ""

    @on(Input.Submitted)
    def _answered(self) -> None:
        try:
            self.dismiss(self._read())
        except ValueError:
            self._check()


class PlannerChoice(ModalScreen[tuple[str, float] | None]):
    """Pick the planner that completes a plan around its locked stops, and a time limit."""

    AUTO_FOCUS = "#choice-limit"  # Enter in the input runs; Tab reaches the planner list
    BINDINGS = [Binding("escape", "dismiss(None)", "Cancel")]

    def __init__(self, names: list[str], default: str) -> None:
        super().__init__()
        self.names, self.default = names, default

    def compose(self) -> ComposeResult:
        with Vertical(classes="dialog"):
            yield Label("Complete the plan around its locked stops", classes="dialog-title")
            yield Select([(n, n) for n in self.names], value=self.default, allow_blank=False, id="choice-planner")
            yield Label("time limit (s)")
            yield Input("10", id="choice-limit")
            yield Static("Enter: run   Escape: cancel", classes="dialog-hint")

    @on(Input.Submitted)
    def _answered(self) -> None:
        try:
            limit = float(self.query_one("#choice-limit", Input).value)
        except ValueError:
            self.notify("time limit: expected seconds", severity="error")
            return
        self.dismiss((str(self.query_one("#choice-planner", Select).value), limit))
