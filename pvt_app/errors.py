"""Errors a user can act on: each names the file, the key path and what was expected."""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path
from typing import Any


def key_path(loc: Iterable[Any]) -> str:
    """Render a location such as ('rover', 'path_edges', 2, 0) as 'rover.path_edges[2][0]'."""
    out = ""
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            out += ("." if out else "") + str(part)
    return out or "(top level)"


class InputError(Exception):
    """Bad input from a file or the command line; the CLI prints it on one line, exit 2."""

    def __init__(self, source: str | Path | None, key: str | None, expected: str) -> None:
        self.source = str(source) if source is not None else None
        self.key = key
        self.expected = expected
        super().__init__(self.message)

    @property
    def message(self) -> str:
        parts = [p for p in (self.source, self.key) if p]
        return ": ".join(parts + [self.expected])


class PlanError(Exception):
    """A planner or plugin failed; the session goes on."""


class OutputError(Exception):
    """Writing a result failed (disk full, read-only, permission): exit 3."""

    def __init__(self, path: str | Path, reason: str) -> None:
        self.path = str(path)
        self.reason = reason
        super().__init__(self.message)

    @property
    def message(self) -> str:
        return f"{self.path}: cannot write ({self.reason})"


class PluginFault(PlanError):
    """A plugin (planner, rover driver, reconstructor, coarse model…) misbehaved: raised,
    exited, returned garbage or ignored its time limit. Exit 4; the message names it. A
    PlanError too, so whatever records a failed planner run (compare, benchmarks) goes on."""

    def __init__(self, kind: str, name: str, what: str) -> None:
        self.kind, self.name, self.what = kind, name, what
        super().__init__(self.message)

    @property
    def message(self) -> str:
        return f"{self.kind} {self.name!r}: {self.what}"


def excerpt(value: object, limit: int = 60) -> str:
    """A short repr for messages: input may be huge (an expanded YAML, a 5000-digit number)."""
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 1] + "…"


def shorten(text: str, limit: int = 160) -> str:
    """Message text cut to `limit` characters (an exception's text may quote its input)."""
    text = " ".join(text.split())
    return text if len(text) <= limit else text[: limit - 1] + "…"
