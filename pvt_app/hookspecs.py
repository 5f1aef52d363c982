"""Every hook a pvt plugin can implement. Plugins mark implementations with `hookimpl`.

Each registration hook receives a typed `register` and calls it once per thing it provides;
names must be unique across all plugins. The contracts they register against live beside
what they talk about: planners in `pvt_app.optwind.contract`, coarse and sun models in
`pvt_app.site.contract`, rover drivers in `pvt_app.rover.contract`, reconstructors in
`pvt_app.recon.contract`, plan exporters in `pvt_app.export.contract`.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
from typing import Generic, TypeVar

import pluggy

from pvt_app.export.contract import PlanExporter
from pvt_app.optwind.contract import PlannerPlugin
from pvt_app.recon.contract import ReconstructorPlugin
from pvt_app.rover.contract import RoverDriverPlugin
from pvt_app.site.contract import CoarseModelPlugin, SunModelPlugin

T = TypeVar("T")

#: A command's handler: the parsed arguments in, the exit status out.
Handler = Callable[[argparse.Namespace], int]


class CommandRegister:
    """Adds `pvt NAME` commands and `pvt GROUP NAME` sub-commands to the parser."""

    def __init__(self, subparsers: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
        self._sub = subparsers
        self._parsers: dict[str, argparse.ArgumentParser] = {}
        self._groups: dict[str, argparse._SubParsersAction] = {}  # type: ignore[type-arg]
        self.owners: dict[str, str] = {}
        self.current_owner = "pvt"

    def add(self, name: str, run: Handler | None, help: str, *, group: str | None = None,
            description: str | None = None) -> argparse.ArgumentParser:
        """`pvt NAME` (or `pvt GROUP NAME`); `run=None` makes a group whose bare use prints its
        help and exits 2. Returns the command's parser for its arguments."""
        key = f"{group} {name}" if group else name
        if key in self.owners:
            raise ValueError(f"command {key!r} from {self.current_owner} is already added by {self.owners[key]}")
        sub = self._sub if group is None else self._group(group)
        parser = sub.add_parser(name, help=help, description=description or help)
        # who owns it: a plugin's command runs contained, a crash in it is that plugin's fault
        parser.set_defaults(func=run or (lambda _args: _print_help(parser)), command_owner=(key, self.current_owner))
        self._parsers[key] = parser
        self.owners[key] = self.current_owner
        return parser

    def _group(self, name: str) -> argparse._SubParsersAction:  # type: ignore[type-arg]
        """The sub-commands of command `name`; a command that has none yet gains them."""
        if name not in self._groups:
            if name not in self._parsers:
                raise ValueError(f"{self.current_owner} adds to command group {name!r}, which does not exist")
            dest = f"{name.replace('-', '_')}_command"
            self._groups[name] = self._parsers[name].add_subparsers(dest=dest, metavar=name.upper())
        return self._groups[name]


def _print_help(parser: argparse.ArgumentParser) -> int:
    """`pvt GROUP` without its sub-command: the group's help, exit 2."""
    parser.print_help()
    return 2



class Register(Generic[T]):
    """Collects plugins of one kind, keyed by name; refuses duplicates."""

    def __init__(self, kind: str) -> None:
        self.kind = kind
        self.items: dict[str, T] = {}
        self.owners: dict[str, str] = {}
        self.current_owner = "?"

    def __call__(self, item: T) -> None:
        name = getattr(item, "name", None)
        if not isinstance(name, str) or not name:
            raise ValueError(f"{self.kind} from {self.current_owner} has no name")
        if name in self.items:
            raise ValueError(
                f"{self.kind} {name!r} from {self.current_owner} is already registered by "
                f"{self.owners[name]}"
            )
        self.items[name] = item
        self.owners[name] = self.current_owner


hookspec = pluggy.HookspecMarker("pvt_app")
hookimpl = pluggy.HookimplMarker("pvt_app")


@hookspec
def pvt_register_coarse_models(register: Register[CoarseModelPlugin]) -> None:
    """Register coarse-model builders (cylinder, outline, mesh, DEM …).

    :param register: call with each `CoarseModelPlugin`; its `name` is what a site file's
        `coarse_model.type` selects.
    """


@hookspec
def pvt_register_sun_models(register: Register[SunModelPlugin]) -> None:
    """Register sun models (analytic, SPICE …).

    :param register: call with each `SunModelPlugin`; its `name` is a site's `sun.model`.
    """


@hookspec
def pvt_register_planners(register: Register[PlannerPlugin]) -> None:
    """Register planners.

    :param register: call with each `PlannerPlugin`; its `name` is `--planner NAME`.
    """


@hookspec
def pvt_register_rover_drivers(register: Register[RoverDriverPlugin]) -> None:
    """Register rover drivers (simulated, real).

    :param register: call with each `RoverDriverPlugin`.
    """


@hookspec
def pvt_register_reconstructors(register: Register[ReconstructorPlugin]) -> None:
    """Register reconstruction back ends.

    :param register: call with each `ReconstructorPlugin`.
    """


@hookspec
def pvt_register_commands(commands: CommandRegister) -> None:
    """Add the plugin's own `pvt` commands (as `pvt export-pddl`, `pvt site new`).

    :param commands: call `commands.add(name, handler, help)` for `pvt NAME`, or with
        `group="bench"` (or `site`, `thresholds`, `experiment`) for `pvt GROUP NAME`; it
        returns the command's `argparse` parser for its arguments. The handler gets the parsed
        arguments and returns the exit status. A name already taken is refused.
    """


@hookspec
def pvt_register_exporters(register: Register[PlanExporter]) -> None:
    """Register plan formats (json, csv, geojson, kml from the core; pddl …).

    :param register: call with each `PlanExporter`; its `name` is `pvt export --format NAME`,
        its `suffixes` pick it from the output's file name.
    """
