"""How the app words things: times in hours as the tables are, the stop a broken rule names,
a planner's progress and how its run ended, unique plan labels."""

from __future__ import annotations

import re
from collections.abc import Iterable

from pvt_app.optwind.wording import in_hours, violation_stop

__all__ = ["in_hours", "outcome_line", "progress_line", "reached_limit", "unique_label", "violation_stop"]

_LEADING_J = re.compile(r"^\s*J\s*=?\s*([-+0-9.eE]+)\s*,?\s*")


def progress_line(label: str, value: float, text: str) -> str:
    """'running exact: J = 17, bound 18' — the planner's own text without a second J."""
    match = _LEADING_J.match(text)
    if match:
        try:
            if float(match.group(1)) == value:
                text = text[match.end():]
        except ValueError:
            pass
    return f"running {label}: J = {value:g}" + (f", {text}" if text else "")


def outcome_line(status: str, message: str, seconds: float, time_limit_s: float | None) -> str:
    """How a run ended; a run that used up its time limit says so, not 'finished'."""
    if status == "done" and reached_limit(seconds, time_limit_s):
        return f"stopped at its time limit ({time_limit_s:g} s): the best plan found by then"
    return f"{status} — {message}"


def reached_limit(seconds: float, time_limit_s: float | None) -> bool:
    # Planners return at their limit (a little before or after); 98 % counts as reaching it.
    return time_limit_s is not None and seconds >= 0.98 * time_limit_s


def unique_label(label: str, taken: Iterable[str]) -> str:
    """`label`, or `label #2`, `#3`, … when a plan already has it."""
    taken = set(taken)
    if label not in taken:
        return label
    n = 2
    while f"{label} #{n}" in taken:
        n += 1
    return f"{label} #{n}"
