"""Files the user keeps are written atomically: a temporary file beside the target, then
an atomic rename, so a crash never leaves half a file. JSON files are read back here too,
with one error message for a missing or malformed file."""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path
from typing import Any

from pvt_app.boundary import read_text
from pvt_app.errors import OutputError


def _read_umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


_UMASK = _read_umask()  # read once at import: os.umask can only be read by setting it


def _mode_for(path: Path) -> int:
    """Keep an existing file's permissions; a new file gets what `open` would give under the
    umask (mkstemp alone gives rw-------, hiding reports and exports from the team)."""
    try:
        return path.stat().st_mode & 0o777
    except FileNotFoundError:
        return 0o666 & ~_UMASK


def write_bytes_atomic(path: str | Path, data: bytes) -> Path:
    """Write `data` to a temporary file beside `path`, then rename it over `path`. A full
    disk, a read-only folder or a permission problem is an OutputError naming `path`."""
    path = Path(path)
    try:
        return _write_atomic(path, data)
    except OSError as exc:
        raise OutputError(path, exc.strerror or str(exc)) from None


def _write_atomic(path: Path, data: bytes) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        os.fchmod(fd, _mode_for(path))
        with os.fdopen(fd, "wb") as handle:
            handle.write(data)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def write_text_atomic(path: str | Path, text: str) -> Path:
    return write_bytes_atomic(path, text.encode())


def write_json_atomic(path: str | Path, data: Any) -> Path:
    """Strict JSON only: NaN or Infinity (which other tools reject) is never written."""
    try:
        text = json.dumps(data, indent=1, allow_nan=False)
    except ValueError:
        raise OutputError(path, "a value is NaN or infinite; refusing to write non-standard JSON") from None
    return write_text_atomic(path, text + "\n")


def read_json(path: str | Path) -> Any:
    """The parsed JSON of `path`; a missing file or bad JSON is an InputError naming it."""
    from pvt_app.files.jsonload import loads_strict

    return loads_strict(read_text(path), path)
