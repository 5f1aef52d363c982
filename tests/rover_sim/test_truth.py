"""The truth terrain: deterministic per seed, rough by the stated RMS, cached."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from pvt_rover_sim.noise import fbm
from pvt_rover_sim.truth import TruthSpec, cache_dir, truth_terrain

from pvt_app.site import load_site
from pvt_app.world import build_world


@pytest.fixture(scope="module")
def pit():  # type: ignore[no-untyped-def]
    world = build_world(load_site("simple-pit"))
    spec = replace(TruthSpec.for_model(world.model, world.positions), edge_m=2.0, boulders=5)
    return world, spec


def test_noise_is_deterministic_and_seeded() -> None:
    p = np.random.default_rng(1).uniform(-50, 50, (2000, 3))
    a, b, c = fbm(p, 3, 4.0, 5), fbm(p, 3, 4.0, 5), fbm(p, 4, 4.0, 5)
    assert np.array_equal(a, b) and not np.allclose(a, c)
    assert 0.1 < a.std() < 0.5 and np.abs(a).max() < 1.0


def test_same_seed_same_terrain_other_seed_other_terrain(pit) -> None:  # type: ignore[no-untyped-def]
    world, spec = pit
    a = truth_terrain(world.model, spec, seed=1, use_cache=False)
    b = truth_terrain(world.model, spec, seed=1, use_cache=False)
    c = truth_terrain(world.model, spec, seed=2, use_cache=False)
    assert np.array_equal(a.mesh.vertices, b.mesh.vertices) and np.array_equal(a.mesh.faces, b.mesh.faces)
    assert a.mesh.vertices.shape != c.mesh.vertices.shape or not np.allclose(a.mesh.vertices, c.mesh.vertices)
    p = a.mesh.vertices[:500]
    assert np.array_equal(a.albedo(p), b.albedo(p)) and not np.allclose(a.albedo(p), c.albedo(p))


def test_walls_differ_from_the_coarse_mesh_by_the_stated_rms(pit) -> None:  # type: ignore[no-untyped-def]
    """Measured on the upper walls (away from the talus and the rim): the distance of truth
    vertices from the coarse wall planes has the RMS the spec states (0.25 m here)."""
    world, spec = pit
    truth = truth_terrain(world.model, spec, seed=0, use_cache=False)
    faces = world.faces
    v = np.asarray(truth.mesh.vertices)
    offsets = (v[:, None, :] - faces.center[None]) @ np.eye(3)
    along = np.einsum("vpk,pk->vp", offsets, faces.normal)  # signed distance to each wall plane
    across = np.abs(np.einsum("vpk,pk->vp", offsets, faces.x_axis))
    p = np.argmin(np.abs(along) + 100 * (across > faces.width / 2 - 3.0), axis=1)  # own wall, not near a corner
    d = along[np.arange(len(v)), p]
    upper = (v[:, 2] < -2.0) & (v[:, 2] > -10.0) & (np.abs(d) < 2.0) & (across[np.arange(len(v)), p] < faces.width[p] / 2 - 3)
    assert upper.sum() > 200
    rms = float(np.sqrt(np.mean(d[upper] ** 2)))
    assert spec.roughness_m == 0.25
    assert rms == pytest.approx(spec.roughness_m, rel=0.15)
    assert truth.stats["wall_rms_m"] == pytest.approx(spec.roughness_m, rel=1e-6)


def test_talus_raises_the_floor_at_the_wall_foot(pit) -> None:  # type: ignore[no-untyped-def]
    world, spec = pit
    truth = truth_terrain(world.model, spec, seed=0, use_cache=False)
    v = np.asarray(truth.mesh.vertices)
    r = np.linalg.norm(v[:, :2], axis=1)
    floor = v[:, 2] < -12.0
    near_wall = floor & (r > 40.0) & (r < 42.0)
    centre = floor & (r < 20.0)
    assert v[near_wall, 2].mean() > v[centre, 2].mean() + 1.0


def test_truth_is_cached_by_seed_and_detail(pit) -> None:  # type: ignore[no-untyped-def]
    world, spec = pit
    first = truth_terrain(world.model, spec, seed=5)
    again = truth_terrain(world.model, spec, seed=5)
    other = truth_terrain(world.model, replace(spec, edge_m=3.0), seed=5)
    assert (first.source, again.source, other.source) == ("generated", "cache", "generated")
    assert np.allclose(first.mesh.vertices, again.mesh.vertices)
    assert len(list(cache_dir().glob("*.ply"))) >= 2
