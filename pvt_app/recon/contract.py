"""The reconstructor contract: a run's images and poses in, a model directory out."""

from __future__ import annotations

from typing import Any, Protocol, runtime_checkable


@runtime_checkable
class ReconstructorPlugin(Protocol):
    name: str

    def reconstruct(self, run_dir: str, out_dir: str, **options: Any) -> dict[str, Any]:
        """Build a model from a run's images and poses; return what was written. `options`
        are the command's settings (route=…, images=…); ignore the ones you do not use.

        The result has at least `status` ("ok" or not) and `route`; `pvt experiment` reads
        `registered_images` and scores `out_dir/points.ply` against the truth."""
        ...
