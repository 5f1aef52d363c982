"""Rover paths over a DEM terrain: A* with a slope limit and keep-out zones (DESIGN §4)."""

from __future__ import annotations

import math

import networkx as nx
import numpy as np
import pytest

from pvt_app.geometry.terrain import Terrain
from pvt_app.world.terrain_paths import astar_distances, terrain_graph

SPACING = 1.0


def flat(size: int = 41) -> Terrain:
    half = (size - 1) / 2 * SPACING
    return Terrain(np.zeros((size, size)), SPACING, -half, half)


def with_ridge(terrain: Terrain, height: float, gap: bool) -> Terrain:
    """A north-south ridge along x = 0, 2 samples wide, with a gap in the south when asked."""
    x, y = terrain.sample_xy()
    z = np.where(np.abs(x) <= 0.5, height, 0.0)
    if gap:
        z = np.where(y < -15, 0.0, z)
    return Terrain(z, terrain.spacing_m, terrain.x0, terrain.y0)


WEST_EAST = np.array([[-10.0, 0.0, 0.0], [10.0, 0.0, 0.0]])


def dist(terrain: Terrain, slope=None, keep_out=(), positions=WEST_EAST) -> np.ndarray:
    positions = np.column_stack([positions[:, :2], terrain.height_at(positions[:, :2])])
    return astar_distances(terrain_graph(positions, terrain, slope, list(keep_out)), len(positions))


def test_on_open_flat_ground_the_path_is_the_straight_line():
    d = dist(flat())
    assert d[0, 1] == pytest.approx(20.0) and d[1, 0] == d[0, 1] and d[0, 0] == 0.0


def test_a_diagonal_on_flat_ground_is_within_the_8_neighbour_detour():
    d = dist(flat(), positions=np.array([[-10.0, -5.0, 0], [10.0, 5.0, 0]]))
    straight = math.hypot(20, 10)
    assert straight <= d[0, 1] <= straight * 1.083  # 8-connected grids overshoot by at most 8.2 %


def test_a_keep_out_zone_makes_the_path_go_around_it():
    zone = np.array([[-3.0, -12.0], [3.0, -12.0], [3.0, 12.0], [-3.0, 12.0]])
    d = dist(flat(), keep_out=[zone])
    assert d[0, 1] > 20.0 + 5  # around the 24 m long zone
    around = 2 * math.hypot(10, 12)  # the shortest detour touches its corners
    assert 0.97 * around <= d[0, 1] <= 1.15 * around  # grid steps: 45° turns, corners cut by < 1 sample


def test_a_keep_out_zone_across_the_whole_terrain_is_unreachable():
    wall = np.array([[-3.0, -30.0], [3.0, -30.0], [3.0, 30.0], [-3.0, 30.0]])
    assert dist(flat(), keep_out=[wall])[0, 1] == math.inf


def test_a_too_steep_ridge_is_driven_around_through_its_gap():
    ridge = with_ridge(flat(), height=3.0, gap=True)  # 3 m over 0.5 m: 80° slopes
    limited = dist(ridge, slope=20.0)[0, 1]
    assert limited > 30.0  # down to the gap at y < -15 and back
    over = dist(ridge)[0, 1]  # without a slope limit the rover climbs over it
    assert 20.0 < over < limited


def test_a_too_steep_ridge_without_a_gap_is_unreachable():
    ridge = with_ridge(flat(), height=3.0, gap=False)
    assert dist(ridge, slope=20.0)[0, 1] == math.inf
    assert np.isfinite(dist(ridge, slope=85.0)[0, 1])


def test_a_slope_steeper_than_the_limit_is_climbed_by_switchbacks():
    terrain = flat()
    x, _ = terrain.sample_xy()
    hill = Terrain(0.2 * x, SPACING, terrain.x0, terrain.y0)  # 11.3° up to the east
    straight = 20.0 * math.hypot(1, 0.2)
    assert dist(hill, slope=15.0)[0, 1] == pytest.approx(straight)  # 3D length straight up
    zigzag = dist(hill, slope=10.0)[0, 1]  # diagonal steps climb at 8.0°
    assert straight * 1.3 < zigzag < math.inf
    assert dist(hill, slope=5.0)[0, 1] == math.inf  # only level steps are left


def test_the_graph_keeps_positions_as_nodes_0_to_l_minus_1():
    terrain = flat(11)
    g = terrain_graph(np.array([[0.0, 0.0, 0.0], [3.0, 0.0, 0.0]]), terrain, None, [])
    assert g.nodes[0]["xy"] == (0.0, 0.0) and g.nodes[1]["xy"] == (3.0, 0.0)
    assert nx.has_path(g, 0, 1)


def test_terrain_heights_are_bilinear_and_nan_off_the_grid():
    terrain = flat(5)
    x, y = terrain.sample_xy()
    tilted = Terrain(x + 2 * y, SPACING, terrain.x0, terrain.y0)
    pts = np.array([[0.3, 0.4], [1.5, -1.25], [10.0, 0.0]])
    h = tilted.height_at(pts)
    assert h[0] == pytest.approx(1.1) and h[1] == pytest.approx(-1.0) and math.isnan(h[2])
    with pytest.raises(ValueError, match="at least 2"):
        Terrain(np.zeros((1, 5)), 1.0, 0.0, 0.0)
