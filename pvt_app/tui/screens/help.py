"""The help screen: what each screen is for and every key."""

from __future__ import annotations

from collections.abc import Callable

from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import VerticalScroll
from textual.screen import ModalScreen
from textual.widgets import Markdown

INTRO = """\
# pvt — keys

Keyboard first; the mouse works too. `ctrl+p` opens the command palette, which lists every
action below. Press `escape` or `?` to close this help.

1 **Site**: open a built-in or recent site, edit its parameters (checked as you type), save.
2 **World**: the lit table, the sun over the mission, faces and positions.
3 **Plan**: run planners (options from each planner), cancel, compare, select a plan.
4 **Edit**: change the selected plan by hand; lock stops and let a planner complete it.
5 **Rehearse**: step through the rover's day, with the value earned at each step.
"""


KeyDisplay = Callable[[Binding], str]


def key_table(title: str, bindings: list[Binding], display: KeyDisplay) -> str:
    rows = [f"\n## {title}\n", "| key | action |", "|---|---|"]
    for b in bindings:
        if b.description:
            keys = " / ".join(display(Binding(k, b.action)) for k in b.key.split(","))
            rows.append(f"| `{b.key_display or keys}` | {b.description} |")
    return "\n".join(rows)


def help_markdown(sections: dict[str, list[Binding]], display: KeyDisplay = lambda b: b.key) -> str:
    """Keys as the footer shows them (`[`, `-`, `ctrl+s`), not by their names."""
    return INTRO + "\n".join(key_table(t, b, display) for t, b in sections.items())


class HelpScreen(ModalScreen[None]):
    BINDINGS = [Binding("escape,question_mark,f1", "dismiss(None)", "Close help")]

    def __init__(self, sections: dict[str, list[Binding]]) -> None:
        super().__init__()
        self.sections = sections

    def compose(self) -> ComposeResult:
        with VerticalScroll(id="help"):
            yield Markdown(help_markdown(self.sections, self.app.get_key_display))
