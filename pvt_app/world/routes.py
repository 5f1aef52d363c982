"""The rover's route on the ground: legs along the path graph, in site ENU metres.

Legs follow the shortest path in `World.graph`, so a leg that would cross the feature bends
around its keep-out polygon, as the distances in `World.dist` assume.
"""

from __future__ import annotations

import networkx as nx
import numpy as np

from pvt_app.world.build import World


def leg_points(world: World, a: int, b: int) -> np.ndarray:
    """Points [K, 3] of the rover's leg from position a to b along the path graph's
    shortest path (it bends around the keep-out polygon); straight if no path is known."""
    pa, pb = world.positions[a], world.positions[b]
    if a == b:
        return np.array([pa, pb])
    try:
        nodes = nx.shortest_path(world.graph, a, b, weight="weight")
    except (nx.NetworkXNoPath, nx.NodeNotFound):
        return np.array([pa, pb])
    n_pos = len(world.positions)
    if all(n < n_pos for n in nodes):  # via other positions only (e.g. hand-measured edges)
        return np.array([world.positions[n] for n in nodes])
    xy = np.array([world.positions[n, :2] if n < n_pos else world.graph.nodes[n]["xy"] for n in nodes], float)
    run = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(xy, axis=0), axis=1))])
    f = run / run[-1] if run[-1] > 0 else np.zeros_like(run)
    z = pa[2] + f * (pb[2] - pa[2])  # corners carry no height: interpolate along the leg
    return np.column_stack([xy, z])


def path_segments(world: World, stops: list[int]) -> np.ndarray:
    """Segments [S, 2, 3] of the legs between consecutive positions in `stops`."""
    segs: list[np.ndarray] = []
    for a, b in zip(stops, stops[1:]):
        pts = leg_points(world, int(a), int(b))
        segs.extend(np.stack([pts[:-1], pts[1:]], axis=1))
    return np.array(segs, float).reshape(-1, 2, 3)


def route_points(world: World, stops: list[int]) -> np.ndarray:
    """The whole route through position indices `stops` as one polyline [K, 3]."""
    if not stops:
        return np.zeros((0, 3))
    pts = [world.positions[int(stops[0])][None, :]]
    for a, b in zip(stops, stops[1:]):
        pts.append(leg_points(world, int(a), int(b))[1:])
    return np.vstack(pts)
