"""Ask the terminal what it can draw before Textual owns it.

textual-image queries the terminal (cell size, sixel and kitty graphics support) when it is
first imported. Imported later, from inside the running app, the terminal's reply
(`ESC [ ? 62 ; 4 ; 22 c`) reaches Textual's input reader instead and becomes key presses:
`?` opened the help, `2` and `4` switched screens (issue 17, defect 1). So the app imports
it once, up front, while the query can still read its own answer.
"""

from __future__ import annotations

import sys


def probe_image_support() -> str | None:
    """Import textual-image at a terminal, before the app starts; the problem, if any."""
    if not (sys.__stdout__ and sys.__stdout__.isatty() and sys.__stdin__ and sys.__stdin__.isatty()):
        return None  # no terminal to ask: the library falls back to text by itself
    try:
        import textual_image.widget  # noqa: F401  (the import is the probe)
    except Exception as exc:  # not installed, or the terminal would not answer
        return f"{type(exc).__name__}: {exc}"
    return None
