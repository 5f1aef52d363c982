"""Reconstruction with COLMAP through pycolmap (CPU): SIFT, matching, incremental mapping
or triangulation from the rover's known poses, aligned to the site frame.

Dense PatchMatch stereo needs a CUDA build of COLMAP, which the CPU wheels of pycolmap do
not have; this back end stops at the sparse (or known-pose triangulated) model and says so
in its `recon.json`.
"""

from __future__ import annotations

from typing import Any

from pvt_app.hookspecs import Register, hookimpl
from pvt_app.recon.contract import ReconstructorPlugin

ROUTES = ("sfm", "sfm-priors", "known-poses")


class ColmapReconstructor:
    """`reconstruct(run_dir, out_dir, route=…, images=…)`; see `pvt_recon_colmap.pipeline`."""

    name = "colmap"
    description = "pycolmap SIFT + incremental SfM (or known-pose triangulation), aligned to the rover poses"

    def reconstruct(self, run_dir: str, out_dir: str, **options: Any) -> dict[str, Any]:
        from pvt_recon_colmap.pipeline import reconstruct_run

        return reconstruct_run(run_dir, out_dir, **options)


@hookimpl
def pvt_register_reconstructors(register: Register[ReconstructorPlugin]) -> None:
    register(ColmapReconstructor())
