"""Path distances between rover positions (thesis §3.2 Fig. 3.6, §6.2).

Straight legs that keep the minimum approach distance from the feature edge: a visibility
graph over the positions and the corners of the keep-out polygon (the footprint grown by
the minimum approach distance), solved all-pairs with networkx. Hand-measured edges, when
a site gives them, replace the straight legs. The site's `rover.keep_out` polygons are
kept out of like the footprint. Over a DEM terrain, paths are A* searches instead
(`pvt_app.world.terrain_paths`).
"""

from __future__ import annotations

import networkx as nx
import numpy as np

from pvt_app.errors import InputError
from pvt_app.geometry.faces import CoarseModel
from pvt_app.geometry.terrain import Terrain
from pvt_app.site.schema import Site
from pvt_app.world.positions import polygon_contains
from pvt_app.world.terrain_paths import astar_distances, terrain_graph

_SLACK = 1e-6


def grow_polygon(poly: np.ndarray, distance: float) -> np.ndarray:
    """Offset a CCW polygon outward by `distance` (mitred corners, so edges stay at
    least `distance` away)."""
    if distance <= 0:
        return poly.copy()
    prev, nxt = np.roll(poly, 1, axis=0), np.roll(poly, -1, axis=0)
    def outward(e: np.ndarray) -> np.ndarray:
        n = np.column_stack([e[:, 1], -e[:, 0]])
        return n / np.linalg.norm(n, axis=1, keepdims=True)
    n1, n2 = outward(poly - prev), outward(nxt - poly)
    bisector = n1 + n2
    bisector /= np.maximum(np.linalg.norm(bisector, axis=1, keepdims=True), 1e-12)
    cos_half = np.clip(np.sum(bisector * n1, axis=1), 0.2, 1.0)
    return poly + bisector * (distance / cos_half)[:, None]


def segments_clear(a: np.ndarray, b: np.ndarray, poly: np.ndarray) -> np.ndarray:
    """[N]: segment a[i]→b[i] neither crosses an edge of `poly` nor runs through it."""
    p, q = poly, np.roll(poly, -1, axis=0)

    def orient(o: np.ndarray, s: np.ndarray, t: np.ndarray) -> np.ndarray:
        return (s[..., 0] - o[..., 0]) * (t[..., 1] - o[..., 1]) - (s[..., 1] - o[..., 1]) * (t[..., 0] - o[..., 0])

    A, B = a[:, None], b[:, None]
    P, Q = p[None], q[None]
    d1, d2 = orient(A, B, P), orient(A, B, Q)
    d3, d4 = orient(P, Q, A), orient(P, Q, B)
    crossing = ((d1 * d2) < -_SLACK) & ((d3 * d4) < -_SLACK)
    mid_inside = polygon_contains(poly, 0.5 * (a + b))
    return ~crossing.any(axis=1) & ~mid_inside


def path_graph(points: np.ndarray, keep_out: np.ndarray | list[np.ndarray] | None) -> nx.Graph:
    """Nodes 0..L-1 are positions; further nodes are keep-out corners (of one polygon, or of
    each of a list). Edge weight: metres."""
    g = nx.Graph()
    xy = points[:, :2]
    polygons = [] if keep_out is None else [keep_out] if isinstance(keep_out, np.ndarray) else list(keep_out)
    nodes = np.vstack([xy, *(poly * 1.0 + _corner_push(poly) for poly in polygons)])
    for node, p in enumerate(nodes):
        g.add_node(node, xy=tuple(p))
    i, j = np.triu_indices(len(nodes), k=1)
    ok = np.ones(len(i), bool)
    for poly in polygons:
        for lo in range(0, len(i), 20000):
            sl = slice(lo, lo + 20000)
            ok[sl] &= segments_clear(nodes[i[sl]], nodes[j[sl]], poly)
    lengths = np.linalg.norm(nodes[i] - nodes[j], axis=1)
    g.add_weighted_edges_from(zip(i[ok].tolist(), j[ok].tolist(), lengths[ok].tolist()))
    return g


def _corner_push(poly: np.ndarray) -> np.ndarray:
    """Move keep-out corners a hair outward so legs along the boundary are not blocked."""
    c = poly.mean(axis=0)
    d = poly - c
    return 1e-4 * d / np.maximum(np.linalg.norm(d, axis=1, keepdims=True), 1e-12)


def edges_graph(n: int, edges: list[tuple[int, int, float]]) -> nx.Graph:
    g = nx.Graph()
    g.add_nodes_from(range(n))
    for a, b, metres in edges:
        g.add_edge(a, b, weight=float(metres))
    return g


def all_pairs_distances(g: nx.Graph, n_positions: int) -> np.ndarray:
    """[L, L] shortest path lengths between positions; inf = unreachable."""
    full = nx.floyd_warshall_numpy(g, nodelist=list(range(g.number_of_nodes())), weight="weight")
    return np.asarray(full)[:n_positions, :n_positions]


def rover_paths(site: Site, model: CoarseModel, positions: np.ndarray, source: str) -> tuple[nx.Graph, np.ndarray]:
    """The path graph and dist [L, L]: hand-measured edges, else A* over the model's
    terrain (a DEM), else straight legs around the keep-out polygons."""
    rover = site.rover
    zones = [np.asarray(z, float) for z in rover.keep_out or []]
    _check_keep_out(zones, positions, source)
    if rover.path_edges:
        graph = edges_graph(len(positions), rover.path_edges)
        return graph, all_pairs_distances(graph, len(positions))
    footprint = [] if model.footprint is None else [grow_polygon(model.footprint, rover.min_approach_m)]
    if isinstance(model.terrain, Terrain):
        graph = terrain_graph(positions, model.terrain, rover.max_slope_deg, footprint + zones)
        return graph, astar_distances(graph, len(positions))
    if rover.max_slope_deg is not None:
        raise InputError(source, "rover.max_slope_deg",
                         "expected a terrain to apply the slope limit to: a DEM coarse model (coarse_model.type: dem)")
    graph = path_graph(positions, footprint + zones)
    return graph, all_pairs_distances(graph, len(positions))


def _check_keep_out(zones: list[np.ndarray], positions: np.ndarray, source: str) -> None:
    for k, zone in enumerate(zones):
        area = 0.5 * abs(float(np.dot(zone[:, 0], np.roll(zone[:, 1], -1)) - np.dot(np.roll(zone[:, 0], -1), zone[:, 1])))
        if area < 1e-9:
            raise InputError(source, f"rover.keep_out[{k}]", "expected a polygon enclosing a non-zero area")
        inside = np.flatnonzero(polygon_contains(zone, positions[:, :2]))
        if len(inside):
            raise InputError(source, f"rover.keep_out[{k}]",
                             f"position {int(inside[0])} lies inside this keep-out zone; move the zone or the position")

