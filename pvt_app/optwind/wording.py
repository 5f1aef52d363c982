"""The scorer words a broken rule in seconds ('stop 3: arrives at 437708.5 s, …'); tables,
strips and reports show hours. Plain text helpers shared by the app and the report."""

from __future__ import annotations

import re

_SECONDS = re.compile(r"(\d+(?:\.\d+)?(?:e[+-]?\d+)?) s\b")
_STOP = re.compile(r"^stop (\d+):")


def in_hours(text: str) -> str:
    """'arrives at 437708.5 s, after … 300600 s' → 'arrives at 121.59 h, after … 83.50 h'."""
    return _SECONDS.sub(lambda m: f"{float(m.group(1)) / 3600:.2f} h", text)


def violation_stop(violation: str | None) -> int | None:
    """The stop a broken rule names ('stop 3: …'), or None (e.g. the return leg)."""
    match = _STOP.match(violation or "")
    return int(match.group(1)) if match else None
