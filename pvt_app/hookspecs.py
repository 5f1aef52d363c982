"""Every hook a pvt plugin can implement. Plugins mark implementations with `hookimpl`.

Each hook receives a typed `register` and calls it once per thing it provides; names must
be unique across all plugins.
"""

from __future__ import annotations

import pluggy

from pvt_app.commands.register import CommandRegister
from pvt_app.interfaces import (
    CoarseModelPlugin,
    PlannerPlugin,
    ReconstructorPlugin,
    Register,
    RoverDriverPlugin,
    SunModelPlugin,
)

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
