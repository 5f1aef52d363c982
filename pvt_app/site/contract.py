"""The site-model contracts: coarse models and sun models, and the loaded site they serve.

A plugin's own pydantic config model validates its mapping in the site file (`coarse_model`,
`sun`); the host passes that validated instance back, so `build`/`directions` take the
plugin's subclass.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Protocol, TypeVar, runtime_checkable

import numpy as np
from pydantic import BaseModel

if TYPE_CHECKING:
    from pvt_app.geometry.faces import CoarseModel
    from pvt_app.site.schema import Site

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
class LoadedSite:
    """A validated site with its coarse-model and sun plugins and their checked configs."""

    site: Site
    path: Path
    coarse_plugin: CoarseModelPlugin[BaseModel]
    coarse_config: BaseModel
    sun_plugin: SunModelPlugin[BaseModel]
    sun_config: BaseModel

    @property
    def base_dir(self) -> Path:
        """Relative file names in the site (meshes, outlines) are relative to this."""
        return self.path.parent
