"""The pictures carry enough texture for SIFT: two views of a face 17° apart match."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from pvt_rover_sim.matching import sift_matches  # noqa: E402
from pvt_rover_sim.render import Renderer  # noqa: E402
from pvt_rover_sim.truth import TruthSpec, truth_terrain  # noqa: E402

from pvt_app.rover.camera import PinholeCamera, look_at  # noqa: E402
from pvt_app.site import load_site  # noqa: E402
from pvt_app.world import build_world  # noqa: E402


def test_two_views_of_a_face_match_with_sift() -> None:
    world = build_world(load_site("pit-24"))
    face, positions, division = 10, (11, 12), 4  # views 17.4° apart, face lit
    a, b = (world.cameras[l] - world.faces.center[face] for l in positions)
    assert np.degrees(np.arccos(a @ b / np.linalg.norm(a) / np.linalg.norm(b))) == pytest.approx(17.4, abs=0.1)
    spec = TruthSpec.for_model(world.model, world.positions)
    truth = truth_terrain(world.model, replace(spec, edge_m=spec.edge_m * 2), seed=0)
    camera = PinholeCamera.from_fov(tuple(world.site.camera.fov_deg), (400, 300))
    with Renderer(truth) as renderer:
        shots = [renderer.render(camera, world.cameras[l], look_at(world.cameras[l], world.faces.center[face]),
                                 world.sun[division], noise_seed=l).image for l in positions]
    result = sift_matches(*shots)
    assert result["features_a"] > 300 and result["features_b"] > 300
    # COLMAP accepts a pair with 15 verified matches (TwoViewGeometryOptions.min_num_inliers);
    # ask for twice that. At 1024x768 this pair gives about 550 (docs/benchmarks.md).
    assert result["verified"] >= 30, result
