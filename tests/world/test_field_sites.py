"""The field sites of thesis §7 and DESIGN §10: each builds and plans, and the sun they see is
the one the field work saw."""

from __future__ import annotations

import numpy as np
import pytest

from pvt_app.planning.run import run_planner
from pvt_app.site import load_site
from pvt_app.world import build_world
from pvt_app.world.instance import world_instance

FIELD_SITES = ["kings-bowl", "meteor-crater", "lacus-mortis", "marius-hills", "mare-tranquillitatis",
               "gale-pit", "mars-rock"]


@pytest.fixture(scope="module")
def worlds():
    return {}


def world_of(worlds, name):
    if name not in worlds:
        worlds[name] = build_world(load_site(name))
    return worlds[name]


@pytest.mark.parametrize("name", FIELD_SITES)
def test_field_site_builds_and_plans(worlds, name):
    world = world_of(worlds, name)
    assert world.loaded.site.sun.model == "spice" and world.loaded.site.mission.start
    assert world.lit.any() and world.visible.any()
    assert len(world.faces) <= 60 and len(world.positions) <= 24
    result = run_planner("greedy", world_instance(world), time_limit_s=20)
    assert result.score.feasible and result.score.J > 0


def test_kings_bowl_walls_are_lit_at_different_times_of_day(worlds):
    """§7.1: the west wall (its faces look east) is lit in the morning, the east wall (faces
    looking west) in the afternoon."""
    world = world_of(worlds, "kings-bowl")
    east = world.faces.normal[:, 0] > 0.5
    west = world.faces.normal[:, 0] < -0.5
    assert east.sum() >= 4 and west.sum() >= 4
    up = world.sun[:, 2]
    az = np.degrees(np.arctan2(world.sun[:, 0], world.sun[:, 1])) % 360
    morning, afternoon = az < 180, az > 180
    assert morning.any() and afternoon.any() and (up > 0).all()
    lit = world.lit
    assert lit[morning][:, east].mean() > 0.5 > lit[afternoon][:, east].mean()
    assert lit[afternoon][:, west].mean() > 0.5 > lit[morning][:, west].mean()


def test_mars_rock_raises_and_lowers_the_arm(worlds):
    world = world_of(worlds, "mars-rock")
    heights = world.cameras[:, 2] - world.positions[:, 2]
    np.testing.assert_allclose(heights, [0.3, 0.45] * 6)
    np.testing.assert_allclose(world.dist[0, 1], 0.0, atol=1e-9)  # same ground point
    low, high = world.visible[0::2], world.visible[1::2]
    assert (low != high).any()  # the two arm heights see different faces
    assert world.n_divisions == 60 and 240 < world.division_s < 250


def test_mars_rock_faces_can_get_stereo_pairs(worlds):
    """§7.2 is about pairs: the arm heights must see faces within Table 7.1's 5–15° relative
    view window, so more than half the achievable value comes from pairs (a face with only
    single views earns half its cap)."""
    from pvt_app.optwind.value import achievable_max, j_max
    from pvt_app.world.instance import world_instance

    inst = world_instance(world_of(worlds, "mars-rock"))
    assert achievable_max(inst) > 0.75 * j_max(inst)
