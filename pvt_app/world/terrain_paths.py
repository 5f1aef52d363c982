"""Rover paths over a terrain grid (thesis §6.2: "an algorithm like A* … can be used to
compute paths that avoid obstacles"; DESIGN §4).

The graph joins every terrain sample to its 8 neighbours; an edge is the 3D distance
between the samples and is left out where its slope exceeds the rover's limit. Samples
inside a keep-out polygon (the feature's footprint grown by the minimum approach, and the
site's `rover.keep_out` zones) or without data are left out. Each rover position joins the
samples within 1.5 spacings of it under the same rules. Path lengths are
`networkx.astar_path_length` with the straight-line (3D Euclidean) distance as heuristic,
which never overestimates; positions in different connected pieces are unreachable (inf)
without a search.
"""

from __future__ import annotations

import math

import networkx as nx
import numpy as np

from pvt_app.errors import InputError
from pvt_app.geometry.terrain import Terrain
from pvt_app.world.positions import polygon_contains

NEIGHBOURS = ((0, 1), (1, 0), (1, 1), (1, -1))  # each undirected 8-neighbour edge once


def terrain_graph(positions: np.ndarray, terrain: Terrain, max_slope_deg: float | None,
                  keep_out: list[np.ndarray]) -> nx.Graph:
    """Nodes 0..L-1 are the positions [L, 3]; node L + r·C + c is terrain sample (r, c).
    Every node has `xy` (metres) and `xyz`; edge `weight` is metres along the ground."""
    rows, cols = terrain.shape
    x, y = terrain.sample_xy()
    xyz = np.stack([x, y, terrain.heights], axis=-1).reshape(-1, 3)
    open_ = np.isfinite(xyz[:, 2]) & ~_inside_any(keep_out, xyz[:, :2])
    tan_max = math.inf if max_slope_deg is None else math.tan(math.radians(max_slope_deg))
    n = len(positions)
    g = nx.Graph()
    g.add_nodes_from((i, {"xy": tuple(p[:2]), "xyz": tuple(p)}) for i, p in enumerate(positions))
    g.add_nodes_from((n + k, {"xy": tuple(xyz[k, :2]), "xyz": tuple(xyz[k])}) for k in np.flatnonzero(open_))
    index = np.arange(rows * cols).reshape(rows, cols)
    for dr, dc in NEIGHBOURS:
        a = index[: rows - dr, max(0, -dc): cols - max(0, dc)].ravel()
        b = index[dr:, max(0, dc): cols + min(0, dc)].ravel()
        _add_edges(g, a, b, xyz, open_, tan_max, n)
    for i, p in enumerate(positions):
        near = _samples_near(terrain, p[:2])
        # the position is the extra last point; -1 indexes it
        _add_edges(g, np.full(len(near), -1), near, np.vstack([xyz, p]), np.append(open_, True), tan_max, n, i)
    return g


def _add_edges(g: nx.Graph, a: np.ndarray, b: np.ndarray, xyz: np.ndarray, open_: np.ndarray,
               tan_max: float, offset: int, position: int | None = None) -> None:
    """Edges between open points a[k] and b[k] (rows of xyz; node = row + offset) whose
    slope is within the limit; with `position`, every a[k] is that position's node."""
    ok = open_[a] & open_[b]
    a, b = a[ok], b[ok]
    d = xyz[b] - xyz[a]
    run = np.hypot(d[:, 0], d[:, 1])
    ok = np.ones(len(d), bool) if math.isinf(tan_max) else np.abs(d[:, 2]) <= tan_max * run + 1e-9
    length = np.linalg.norm(d[ok], axis=1)
    heads = a[ok] + offset if position is None else np.full(int(ok.sum()), position)
    g.add_weighted_edges_from(zip(heads.tolist(), (b[ok] + offset).tolist(), length.tolist()))


def _samples_near(terrain: Terrain, xy: np.ndarray) -> np.ndarray:
    rows, cols = terrain.shape
    s = terrain.spacing_m
    c, r = (xy[0] - terrain.x0) / s, (terrain.y0 - xy[1]) / s
    grid_r, grid_c = np.meshgrid(np.arange(math.floor(r) - 1, math.floor(r) + 3),
                                 np.arange(math.floor(c) - 1, math.floor(c) + 3))
    rr, cc = grid_r.ravel(), grid_c.ravel()
    ok = (rr >= 0) & (rr < rows) & (cc >= 0) & (cc < cols) & (np.hypot(rr - r, cc - c) <= 1.5)
    return rr[ok] * cols + cc[ok]


def _inside_any(polygons: list[np.ndarray], points: np.ndarray) -> np.ndarray:
    inside = np.zeros(len(points), bool)
    for poly in polygons:
        inside |= polygon_contains(poly, points)
    return inside


def astar_distances(g: nx.Graph, n_positions: int) -> np.ndarray:
    """[L, L] A* path lengths between the positions (nodes 0..L-1); inf = unreachable."""
    xyz = nx.get_node_attributes(g, "xyz")
    piece = {node: k for k, nodes in enumerate(nx.connected_components(g)) for node in nodes}

    def straight_line(u: int, v: int) -> float:
        return math.dist(xyz[u], xyz[v])

    dist = np.full((n_positions, n_positions), np.inf)
    np.fill_diagonal(dist, 0.0)
    for i in range(n_positions):
        for j in range(i + 1, n_positions):
            if piece[i] == piece[j]:
                dist[i, j] = dist[j, i] = nx.astar_path_length(g, i, j, heuristic=straight_line, weight="weight")
    return dist


def on_terrain(positions: np.ndarray, terrain: Terrain, source: str) -> np.ndarray:
    """Positions [L, 3] set down on the terrain (z = its height there)."""
    z = terrain.height_at(positions[:, :2])
    off = np.flatnonzero(~np.isfinite(z))
    if len(off):
        i = int(off[0])
        raise InputError(source, f"positions (position {i})",
                         f"at ({positions[i, 0]:.1f}, {positions[i, 1]:.1f}) m is off the DEM or on a hole in it; "
                         "expected every position on the terrain")
    return np.column_stack([positions[:, :2], z])
