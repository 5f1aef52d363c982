"""Rover paths in sites: A* over a DEM with `rover.max_slope_deg` and `rover.keep_out`, and
keep-out zones around straight legs where there is no DEM."""

from __future__ import annotations

import math
from pathlib import Path

import networkx as nx
import numpy as np
import pytest
import yaml

from pvt_app.errors import InputError
from pvt_app.site import load_site
from pvt_app.world import build_world

SITES = Path(__file__).resolve().parents[2] / "sites"


def variant(tmp_path, name, **rover):
    data = yaml.safe_load((SITES / f"{name}.yaml").read_text())
    data["rover"] = {**data["rover"], **rover}
    data["rover"] = {k: v for k, v in data["rover"].items() if v is not None}
    if data["coarse_model"].get("path"):
        data["coarse_model"]["path"] = str(SITES / data["coarse_model"]["path"])
    path = tmp_path / f"{name}.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return build_world(load_site(path))


@pytest.fixture(scope="module")
def dem_pit():
    return build_world(load_site("dem-pit"))


def test_the_dem_pit_paths_go_around_the_boulder_field(dem_pit, tmp_path):
    straight = float(np.linalg.norm(dem_pit.positions[1, :2] - dem_pit.positions[2, :2]))
    assert dem_pit.dist[1, 2] > straight + 5
    open_ground = variant(tmp_path, "dem-pit", keep_out=None)
    assert open_ground.dist[1, 2] < dem_pit.dist[1, 2]
    assert open_ground.dist[1, 2] == pytest.approx(straight, rel=0.1)


def test_the_dem_pit_paths_keep_out_of_the_pit(dem_pit):
    """Across the pit (position 0 is north, 6 south) the path runs round the rim."""
    straight = float(np.linalg.norm(dem_pit.positions[0, :2] - dem_pit.positions[6, :2]))
    assert dem_pit.dist[0, 6] > 1.4 * straight
    assert np.isfinite(dem_pit.dist).all() and np.allclose(dem_pit.dist, dem_pit.dist.T)


def test_a_slope_limit_steeper_than_all_ground_changes_nothing_and_a_tiny_one_walls_off(tmp_path):
    steep = variant(tmp_path, "dem-pit", max_slope_deg=89.0, keep_out=None)
    gentle = variant(tmp_path, "dem-pit", max_slope_deg=0.5, keep_out=None)  # the ground rolls by ~2°
    assert np.isfinite(steep.dist).all()
    off = ~np.eye(len(gentle.dist), dtype=bool)
    assert np.isinf(gentle.dist[off]).any()


def test_a_slope_limit_without_a_dem_is_an_error(tmp_path):
    with pytest.raises(InputError, match="rover.max_slope_deg: expected a terrain"):
        variant(tmp_path, "simple-pit", max_slope_deg=20)


def test_keep_out_zones_bend_straight_legs_without_a_dem(tmp_path):
    plain = variant(tmp_path, "simple-pit")
    route = nx.dijkstra_path(plain.graph, 0, 1)  # straight legs, around the pit where needed
    a, b = (np.array(plain.graph.nodes[n]["xy"]) for n in route[:2])
    mid = (a + b) / 2  # a zone on the first leg of the route
    zone = [[float(mid[0] + dx), float(mid[1] + dy)] for dx, dy in ((-3, -3), (3, -3), (3, 3), (-3, 3))]
    bent = variant(tmp_path, "simple-pit", keep_out=[zone])
    assert bent.dist[0, 1] > plain.dist[0, 1] + 0.5
    assert math.isfinite(bent.dist[0, 1])


def test_a_position_inside_a_keep_out_zone_is_an_error(tmp_path):
    plain = variant(tmp_path, "simple-pit")
    x, y = plain.positions[3, :2]
    zone = [[x - 1, y - 1], [x + 1, y - 1], [x + 1, y + 1], [x - 1, y + 1]]
    with pytest.raises(InputError, match=r"rover.keep_out\[0\]: position 3 lies inside"):
        variant(tmp_path, "simple-pit", keep_out=[[list(map(float, p)) for p in zone]])
