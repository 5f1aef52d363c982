"""What plugins provide: coarse models, sun models, planners, rover drivers, reconstructors.

Each kind is a small protocol. Plugins declare their options as data so that the CLI and the
app can render and validate them without knowing the plugin.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Generic, Protocol, TypeVar, runtime_checkable

import numpy as np
from pydantic import BaseModel

if TYPE_CHECKING:
    from pvt_app.geometry.faces import CoarseModel
    from pvt_app.optwind.instance import Instance
    from pvt_app.optwind.plan import Plan, Stop
    from pvt_app.rover.types import Arrival, Capture, DriverStatus, Leg, RoverMission, View
    from pvt_app.site.loader import LoadedSite
    from pvt_app.site.schema import Site


@dataclass(frozen=True)
class Option:
    """A planner option: name, type (bool/int/float/str), default, bounds, help."""

    name: str
    type: type
    default: Any
    help: str
    minimum: float | None = None
    maximum: float | None = None
    choices: tuple[str, ...] | None = None


#: A plugin's own pydantic config model: the host validates the site's mapping with `config`
#: and passes that instance back, so `build`/`directions` take the plugin's subclass.
ConfigT = TypeVar("ConfigT", bound=BaseModel)


@runtime_checkable
class CoarseModelPlugin(Protocol[ConfigT]):
    name: str
    #: pydantic model (extra="forbid") for the site file's `coarse_model` mapping.
    config: type[ConfigT]

    def build(self, config: ConfigT, loaded: LoadedSite) -> CoarseModel:
        """Faces, mesh and footprint in site ENU metres. `loaded.site` is the validated
        site; `loaded.base_dir` resolves relative file names."""
        ...


@runtime_checkable
class SunModelPlugin(Protocol[ConfigT]):
    name: str
    config: type[ConfigT]

    def directions(self, config: ConfigT, site: Site, times_s: np.ndarray) -> np.ndarray:
        """Unit vectors toward the sun in site ENU, [N, 3], at mission times `times_s` [N]."""
        ...


@dataclass(frozen=True)
class PlanRequest:
    """Everything a planner gets besides the instance."""

    options: dict[str, Any]
    start: int | None = None
    seed: int = 0
    time_limit_s: float | None = None
    progress: Callable[[float, str], None] | None = None
    cancelled: Callable[[], bool] | None = None
    locked: tuple[Stop, ...] = ()


@runtime_checkable
class PlannerPlugin(Protocol):
    name: str
    description: str

    @property
    def options(self) -> tuple[Option, ...]:
        """The planner's settings (read by the host; a plain class attribute will do)."""
        ...

    def plan(self, instance: Instance, request: PlanRequest) -> Plan:
        """Return a plan for `instance`; it is scored by the one value function, not here."""
        ...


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


@runtime_checkable
class ReconstructorPlugin(Protocol):
    name: str

    def reconstruct(self, run_dir: str, out_dir: str, **options: Any) -> dict[str, Any]:
        """Build a model from a run's images and poses; return what was written. `options`
        are the command's settings (route=…, images=…); ignore the ones you do not use."""
        ...


T = TypeVar("T")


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
