"""No lost work: what counts as unsaved, the autosave file, and the yes/no question asked
before quitting, opening a session or another site would throw plans away.

The autosave lives in `$PVT_DATA_DIR` or `$XDG_DATA_HOME/pvt/` (default
`~/.local/share/pvt/`), as `autosave.pvt-session.json`; `PVT_NO_AUTOSAVE=1` turns it off.
"""

from __future__ import annotations

import os
from pathlib import Path

from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Vertical
from textual.screen import ModalScreen
from textual.widgets import Label, Static

AUTOSAVE_NAME = "autosave.pvt-session.json"


def data_dir() -> Path:
    if explicit := os.environ.get("PVT_DATA_DIR"):
        return Path(explicit)
    base = os.environ.get("XDG_DATA_HOME") or str(Path.home() / ".local" / "share")
    return Path(base) / "pvt"


def autosave_path() -> Path | None:
    """Where the session is autosaved, or None when autosave is turned off."""
    return None if os.environ.get("PVT_NO_AUTOSAVE") else data_dir() / AUTOSAVE_NAME


class Confirm(ModalScreen[bool]):
    """A question with y (go on) and n / escape (stay)."""

    BINDINGS = [Binding("y", "answer(True)", "Yes"), Binding("n,escape", "answer(False)", "No")]

    def __init__(self, question: str, detail: str = "") -> None:
        super().__init__()
        self.question, self.detail = question, detail

    def compose(self) -> ComposeResult:
        with Vertical(classes="dialog"):
            yield Label(self.question, classes="dialog-title", id="confirm-question")
            if self.detail:
                yield Static(self.detail, id="confirm-detail")
            yield Static("y: yes   n / Escape: no", classes="dialog-hint")

    def action_answer(self, yes: bool) -> None:
        self.dismiss(yes)
