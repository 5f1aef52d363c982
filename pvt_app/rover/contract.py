"""The rover-driver contract: a plugin opens a run of a mission, the executor drives it.

Beyond executing a plan, `pvt experiment` needs two things of a driver, each an optional
capability the plugin declares in `capabilities` and its runs implement:

- `render_view` (`ViewRenderer`): a picture of a view that is not in the plan, at the
  view's own time, off the plan's route and clock;
- `truth_mesh` (`TruthSource`): the terrain the pictures show, to score a model against.

A driver lacking one is refused in one line naming what is missing (`require_capabilities`).
"""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path
from typing import TYPE_CHECKING, Any, Protocol, runtime_checkable

from pvt_app.errors import InputError
from pvt_app.optwind.contract import Option

if TYPE_CHECKING:
    from pvt_app.rover.types import Arrival, Capture, DriverStatus, Leg, RoverMission, View

RENDER_VIEW = "render_view"
TRUTH_MESH = "truth_mesh"
#: capability → what it gives, as the refusal says it
CAPABILITIES = {
    RENDER_VIEW: "render a view that is not in the plan",
    TRUTH_MESH: "the truth mesh to score against",
}


@runtime_checkable
class RoverDriver(Protocol):
    """One run of a rover (simulated or real), opened by `RoverDriverPlugin.open`.

    The executor calls `drive` once per plan stop, then `capture` once per planned picture
    there, in plan order; either may raise `pvt_app.rover.types.RoverFault`. A drive fault
    ends the run; an image fault loses that picture and the run goes on. `close` is always
    called at the end."""

    def describe(self) -> dict[str, Any]:
        """Extra keys for the run's run.json (e.g. `truth`)."""
        ...

    def drive(self, leg: Leg) -> Arrival:
        """Drive one leg; return when and where the rover stopped."""
        ...

    def capture(self, view: View) -> Capture:
        """Point the camera at the view's target and take the picture (waiting for the
        view's `not_before_s`); return the pixels, the true pose and the time."""
        ...

    def status(self) -> DriverStatus:
        """State, clock, position, pictures taken and the last fault."""
        ...

    def close(self) -> None:
        """End the run (stop worker processes, park the rover)."""
        ...


@runtime_checkable
class ViewRenderer(Protocol):
    """Capability `render_view` of a run."""

    def render_view(self, view: View) -> Capture:
        """The picture of `view` taken at `view.not_before_s` from its camera centre,
        whatever the rover's clock and route; no fault injection."""
        ...


@runtime_checkable
class TruthSource(Protocol):
    """Capability `truth_mesh` of a run."""

    def truth_mesh(self) -> Path:
        """A mesh file (PLY, site metres) of the terrain the run's pictures show."""
        ...


@runtime_checkable
class RoverDriverPlugin(Protocol):
    name: str
    description: str

    @property
    def options(self) -> tuple[Option, ...]:
        """The driver's settings (read by the host; a plain class attribute will do)."""
        ...

    def open(self, mission: RoverMission) -> RoverDriver:
        """Start a run of `mission` (world, instance, plan, schedule, camera, seed, options)."""
        ...


def driver_capabilities(plugin: RoverDriverPlugin) -> frozenset[str]:
    """The optional capabilities a driver plugin declares (`capabilities = (...)`)."""
    return frozenset(getattr(plugin, "capabilities", ()))


def require_capabilities(plugin: RoverDriverPlugin, needed: Iterable[str], purpose: str) -> None:
    """InputError (one line) unless `plugin` declares every capability in `needed`."""
    missing = [c for c in needed if c not in driver_capabilities(plugin)]
    if missing:
        lacks = "; ".join(f"{c} ({CAPABILITIES[c]})" for c in missing)
        raise InputError(None, "--driver", f"rover driver {plugin.name!r} cannot run {purpose}: it lacks {lacks}")
