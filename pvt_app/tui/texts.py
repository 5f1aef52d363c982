"""How the app words things: times in hours as the tables are, the stop a broken rule names,
a planner's progress and how its run ended, unique plan labels."""

from __future__ import annotations

import re
from collections.abc import Iterable

_SECONDS = re.compile(r"(\d+(?:\.\d+)?(?:e[+-]?\d+)?) s\b")
_STOP = re.compile(r"^stop (\d+):")
_LEADING_J = re.compile(r"^\s*J\s*=?\s*([-+0-9.eE]+)\s*,?\s*")


def in_hours(text: str) -> str:
    """'arrives at 437708.5 s, after … 300600 s' → '… 121.59 h, after … 83.50 h' (the
    scorer words rules in seconds; the tables show hours)."""
    return _SECONDS.sub(lambda m: f"{float(m.group(1)) / 3600:.2f} h", text)


def violation_stop(violation: str | None) -> int | None:
    """The stop a broken rule names ('stop 3: …'), or None (e.g. the return leg)."""
    match = _STOP.match(violation or "")
    return int(match.group(1)) if match else None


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
