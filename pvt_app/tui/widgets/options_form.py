"""A planner's declared options as a form that checks each value as it is typed."""

from __future__ import annotations

import contextlib
from typing import Any

from textual import on
from textual.app import ComposeResult
from textual.containers import Horizontal, Vertical
from textual.widgets import Input, Label, Select, Static, Switch

from pvt_app.errors import InputError
from pvt_app.optwind.contract import Option, PlannerPlugin
from pvt_app.planning.run import convert_option


def option_bounds(o: Option) -> str:
    if o.choices:
        return "one of " + ", ".join(o.choices)
    lo = "" if o.minimum is None else f"{o.minimum:g}"
    hi = "" if o.maximum is None else f"{o.maximum:g}"
    return f"{o.type.__name__}" + (f" in [{lo}, {hi}]" if lo or hi else "")


class OptionsForm(Vertical):
    """One row per declared Option; `values()` gives the checked values or raises InputError."""

    def __init__(self, planner: PlannerPlugin, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.planner = planner

    def compose(self) -> ComposeResult:
        if not self.planner.options:
            yield Static("This planner has no options.", classes="muted")
        for o in self.planner.options:
            with Horizontal(classes="option-row"):
                yield Label(o.name, classes="option-name")
                yield self._control(o)
            yield Static(f"{option_bounds(o)}, default {o.default!r}: {o.help}", classes="option-help")
            yield Static("", id=f"opt-error-{o.name}", classes="field-error")

    def _control(self, o: Option) -> Select[str] | Switch | Input:
        wid = f"opt-{o.name}"
        if o.type is bool:
            return Switch(bool(o.default), id=wid)
        if o.choices:
            return Select([(c, c) for c in o.choices], value=o.default, allow_blank=False, id=wid, compact=True)
        return Input(str(o.default), id=wid, classes="option-input", compact=True)

    def _raw(self, o: Option) -> Any:
        widget = self.query_one(f"#opt-{o.name}")
        return widget.value  # type: ignore[attr-defined]

    def values(self) -> dict[str, Any]:
        out, first = {}, None
        for o in self.planner.options:
            try:
                out[o.name] = convert_option(o, self._raw(o), self.planner.name)
                self.query_one(f"#opt-error-{o.name}", Static).update("")
            except InputError as exc:
                self.query_one(f"#opt-error-{o.name}", Static).update(exc.expected)
                first = first or exc
        if first:
            raise first
        return out

    @on(Input.Changed)
    def _typed(self, event: Input.Changed) -> None:
        event.stop()
        with contextlib.suppress(InputError):
            self.values()
