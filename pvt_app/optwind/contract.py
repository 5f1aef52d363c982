"""The planner contract: what a planner plugin is given and what it returns.

It names only `optwind` (an instance is numbers, a plan is stops), so a planner needs nothing
from the world, the geometry or the site. Options are declared as data so the CLI and the
app render and validate them without knowing the planner.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Protocol, runtime_checkable

if TYPE_CHECKING:
    from pvt_app.optwind.instance import Instance
    from pvt_app.optwind.plan import Plan, Stop


@dataclass(frozen=True)
class Option:
    """A plugin option: name, type (bool/int/float/str), default, bounds, help."""

    name: str
    type: type
    default: Any
    help: str
    minimum: float | None = None
    maximum: float | None = None
    choices: tuple[str, ...] | None = None


@dataclass(frozen=True)
class PlanRequest:
    """Everything a planner gets besides the instance.

    `planners` are the other planners of the host that called this one (name → planner), for
    a planner that starts from another's plan; never reach for a global host."""

    options: dict[str, Any]
    start: int | None = None
    seed: int = 0
    time_limit_s: float | None = None
    progress: Callable[[float, str], None] | None = None
    cancelled: Callable[[], bool] | None = None
    locked: tuple[Stop, ...] = ()
    planners: Mapping[str, PlannerPlugin] = field(default_factory=dict, repr=False, compare=False)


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
