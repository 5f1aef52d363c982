"""The plan-exporter contract: a plan format `pvt export --format NAME` (and the app) write.

pvt's own formats (json, csv, geojson, kml) are registered through the same hook as a
plugin's (`pvt_register_exporters`); the PDDL problem comes with the pddl planner plugin.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Protocol, runtime_checkable

if TYPE_CHECKING:
    from pvt_app.optwind.instance import Instance
    from pvt_app.optwind.plan import Plan
    from pvt_app.world.build import World


@runtime_checkable
class PlanExporter(Protocol):
    #: the `--format` value
    name: str
    description: str
    #: file suffixes (".csv") that choose this format when `--format` is not given
    suffixes: tuple[str, ...]
    #: whether `write` needs the site's world (positions, location); a plan file alone does not
    needs_world: bool

    def write(self, plan: Plan, instance: Instance, world: World | None, path: Path) -> list[Path]:
        """Write `plan` (made for `instance`) at `path` (a file, or a folder for formats of
        several files); return the files written, each written atomically."""
        ...
