"""Messages between the app's parts, named in the past tense for what happened."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from textual.message import Message

if TYPE_CHECKING:  # the world stack (trimesh, embree) loads in the worker, not at start-up
    from pvt_app.optwind.instance import Instance
    from pvt_app.site.contract import LoadedSite
    from pvt_app.world.build import World


@dataclass
class WorldBuilt(Message):
    loaded: LoadedSite
    world: World
    instance: Instance


@dataclass
class WorldFailed(Message):
    source: str
    message: str


@dataclass
class PlansChanged(Message):
    """The list of plans or the selected plan changed; `selected` is the new selection."""

    selected: int | None


@dataclass
class StepSelected(Message):
    step: int
