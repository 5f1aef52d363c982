"""Running a reconstructor plugin by name, with one error for whatever goes wrong inside it."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

from pvt_app.errors import InputError

if TYPE_CHECKING:
    from pvt_app.plugins import PluginHost


class ReconstructionError(Exception):
    """A reconstructor failed; the session goes on."""


def run_reconstructor(name: str, run_dir: str | Path, out_dir: str | Path, host: PluginHost | None = None,
                      **options: Any) -> dict[str, Any]:
    """Look up the reconstructor `name` of `host` (default: the default host) and run it; a
    failure inside the plugin becomes a one-line `ReconstructionError` naming it."""
    from pvt_app.plugins import RECONSTRUCTORS, default_host

    plugin = (host or default_host()).one(RECONSTRUCTORS, name, None, "--reconstructor")
    try:
        return plugin.reconstruct(str(run_dir), str(out_dir), **options)
    except InputError:
        raise
    except Exception as exc:
        raise ReconstructionError(f"{name}: {exc}") from exc
