"""How a command hands back its result: JSON or text on stdout, and the JSON in a file
when the user asked for one (`-o`). Shared by every command (`pvt_app/commands/`, and the
plugins' commands), so every command prints and writes alike."""

from __future__ import annotations

import json
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

from pvt_app.files.atomic import write_json_atomic


def emit_result(
    data: Any,
    text: str | Callable[[], str],
    *,
    as_json: bool,
    output: str | Path | None = None,
    announce: bool = True,
) -> None:
    """Print `data` as JSON (indent 1) if `as_json`, else `text` (a callable is called only
    then); then, with `output`, write `data` there atomically as the same JSON and, if
    `announce`, say `wrote OUTPUT` on stderr."""
    if as_json:
        json.dump(data, sys.stdout, indent=1)
        sys.stdout.write("\n")
    else:
        print(text() if callable(text) else text)
    if output:
        write_json_atomic(output, data)
        if announce:
            print(f"wrote {output}", file=sys.stderr)
