"""A site opened once: the loaded site, its world and the world's instance, together.

Every stage after the world (plan, simulate, reconstruct, evaluate, the experiment, the
viewer, the report, the TUI) takes a `Project`; the CLI makes it from a path or a site name
once per command, so no command builds the same world twice.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING

from pvt_app.optwind.instance import Instance
from pvt_app.site.contract import LoadedSite
from pvt_app.world.build import World

if TYPE_CHECKING:
    from pvt_app.plugins import PluginHost
    from pvt_app.site.schema import Site


@dataclass(frozen=True)
class Project:
    """The loaded site, its world, the world's instance and the host whose plugins built them."""

    loaded: LoadedSite
    world: World
    instance: Instance
    host: PluginHost

    @property
    def site(self) -> Site:
        return self.loaded.site

    @property
    def name(self) -> str:
        return self.loaded.site.name

    def starting_at(self, start: int | None) -> Project:
        """The same world with the instance started at position `start` (as `pvt plan
        --start`); itself when `start` is None or already the start."""
        from pvt_app.planning.run import with_start

        instance = with_start(self.instance, start)
        return self if instance is self.instance else replace(self, instance=instance)


def open_world(site: str | Path | LoadedSite, host: PluginHost | None = None) -> Project:
    """Load the site (a file, a built-in name, or an already loaded site) with `host`'s
    plugins (default: the default host), build its world and its instance, once."""
    from pvt_app.plugins import default_host
    from pvt_app.site.loader import load_site
    from pvt_app.world.build import build_world
    from pvt_app.world.instance import world_instance

    host = host or default_host()
    loaded = site if isinstance(site, LoadedSite) else load_site(site, host)
    world = build_world(loaded)
    return Project(loaded, world, world_instance(world), host)
