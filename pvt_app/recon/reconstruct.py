"""Running a reconstructor plugin by name: a crash inside it is a PluginFault naming it."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from pvt_app.plugins import PluginHost


class ReconstructionError(Exception):
    """A reconstructor failed; the session goes on."""


def run_reconstructor(name: str, run_dir: str | Path, out_dir: str | Path, host: PluginHost | None = None,
                      **options: Any) -> dict[str, Any]:
    """Look up the reconstructor `name` of `host` (default: the default host) and run it; a
    crash inside the plugin is a one-line PluginFault naming it (exit 4), while its own
    `ReconstructionError` (it ran, no model) stays exit 1."""
    from pvt_app.boundary import plugin_code
    from pvt_app.plugins import RECONSTRUCTORS, default_host

    plugin = (host or default_host()).one(RECONSTRUCTORS, name, None, "--reconstructor")
    with plugin_code("reconstructor", name, passing=(ReconstructionError,)):
        return plugin.reconstruct(str(run_dir), str(out_dir), **options)
