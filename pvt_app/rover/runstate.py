"""What a run directory may point at, and whether a 'running' run is still running.

A run directory is read as a closed world: every path inside it (image names in
capture.jsonl, the truth mesh in run.json) must stay inside it, so a crafted log cannot make
pvt read (or show, or reconstruct from) files elsewhere. A run is written by one process
whose pid and host run.json records; after a kill (SIGKILL, power loss) the file still says
'running', and it reads as 'interrupted' once that process is gone.
"""

from __future__ import annotations

import os
import socket
from pathlib import Path
from typing import Any

from pvt_app.errors import InputError, excerpt, shorten


def inside(root: Path, rel: Any, source: Path | str, key: str) -> Path:
    """`root / rel`, refused (InputError naming source and key) if it leaves `root`."""
    if not isinstance(rel, str) or not rel or "\0" in rel:
        raise InputError(source, key, f"expected a file name inside the run directory, got {excerpt(rel, 40)}")
    base = root.resolve()
    target = (base / rel).resolve()
    if target != base and base not in target.parents:
        raise InputError(source, key, f"expected a path inside the run directory, got {excerpt(rel, 60)}")
    return root / rel


def owner() -> dict[str, Any]:
    """The fields run.json records about the process writing it."""
    return {"pid": os.getpid(), "host": socket.gethostname()}


def pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True  # someone else's process: alive
    except (OverflowError, ValueError):
        return False
    return True


def effective_status(meta: dict[str, Any]) -> str:
    """run.json's status, with a 'running' run whose writer is gone read as 'interrupted'."""
    status = str(meta.get("status", "complete"))
    if status != "running":
        return status
    pid, host = meta.get("pid"), meta.get("host")
    if not isinstance(pid, int) or (host is not None and host != socket.gethostname()):
        return status  # another machine's run, or an old run without a pid: cannot tell
    return status if pid_alive(pid) else "interrupted"


def image_problem(path: Path, max_pixels: int = 50_000_000) -> str | None:
    """Why an image file in a run cannot be shown (corrupt, truncated, too big), or None."""
    from PIL import Image

    try:
        with Image.open(path) as image:
            if image.width * image.height > max_pixels:
                return f"image too large: {image.width}×{image.height}"
            image.load()
    except Exception as exc:  # noqa: BLE001 — PIL raises many kinds for a bad file
        return f"unreadable image {path.name}: {shorten(str(exc), 80)}"
    return None


def resumable(meta: dict[str, Any], fields: dict[str, Any], source: Path) -> None:
    """Refuse to resume a run made from another plan, seed or driver, or one still going."""
    status = effective_status(meta)
    if status == "running":
        raise InputError(source, "status", f"the run is still running (pid {meta.get('pid')}); stop it first")
    if status == "complete":
        raise InputError(source, "status", "the run is complete; nothing to resume")
    for key in ("instance_hash", "seed", "driver"):
        if meta.get(key) != fields.get(key):
            raise InputError(source, key, f"the run was made with {excerpt(meta.get(key), 40)}, "
                             f"not {excerpt(fields.get(key), 40)}; resume with the same plan, seed and driver")
