"""Helpers for tests, including plugin authors' tests: small OPTWIND instances by hand."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from pvt_app.optwind.instance import FORMAT, Instance, instance_from_dict

XY = Sequence[float] | None
Dist = Sequence[Sequence[float | None]] | np.ndarray
Views = float | Sequence[Mapping[str, Any]]
OptwNode = tuple[int, float, float, float | None, Views]


def grid_instance(
    view: Sequence[Sequence[XY]],
    sun: Sequence[Sequence[XY]],
    dist: Dist,
    *,
    division_s: float = 3600.0,
    thresholds: dict[str, Any] | str = "section-3.3",
    speed_mps: float = 1.0,
    service_s: float = 0.0,
    step: float = 0.5,
    cap: float = 1.0,
    start: int = 0,
    end: int | None = None,
    **rover: Any,
) -> Instance:
    """A grid instance from tables: view[L][P] and sun[T][P] as (θx, θy) degrees or None."""
    failure = _failure(rover)
    doc = {
        "format": FORMAT,
        "name": "hand-made",
        "divisions": {"count": len(sun), "length_s": division_s},
        "positions": {
            "count": len(view),
            "dist": _dist_rows(dist),
            "start": start,
            "end": end,
        },
        "faces": [{"step": step, "cap": cap} for _ in range(len(view[0]))],
        "view": [[None if c is None else list(c) for c in row] for row in view],
        "sun": [[None if c is None else list(c) for c in row] for row in sun],
        "thresholds": _thresholds(thresholds),
        "rover": {"speed_mps": speed_mps, "service_s": service_s, **rover},
        "failure": failure,
    }
    return instance_from_dict(doc)


def optw_instance(
    dist: Dist,
    nodes: Sequence[OptwNode],
    *,
    faces: Sequence[Mapping[str, Any]] | None = None,
    thresholds: dict[str, Any] | str | None = None,
    speed_mps: float = 1.0,
    start: int = 0,
    end: int | None = None,
    name: str = "hand-made",
    **rover: Any,
) -> Instance:
    """An explicit-node instance from `(position, open_s, close_s, service_s, views)` tuples.

    Plain OPTW (no `faces`): `views` is the node's score, and each node gets a face of its
    own with step = cap = score. With `faces` (mappings as in the file: step, cap, name),
    `views` is a list of view mappings as in the file (face, score, optional view and sun
    as (θx, θy) degrees). Windows and service are seconds (`service_s` None: the rover's),
    `dist[L][L]` metres (None or inf = unreachable). `thresholds` None keeps the file
    default; extra keywords go to the rover, except the failure rates (see grid_instance).
    """
    node_views = _node_views(nodes, plain=faces is None)
    if faces is None:
        faces = [{"step": v[0]["score"], "cap": v[0]["score"]} for v in node_views]
    node_docs = [
        {"position": position, "open_s": open_s, "close_s": close_s, "views": views}
        | ({} if service_s is None else {"service_s": service_s})
        for (position, open_s, close_s, service_s, _), views in zip(nodes, node_views, strict=True)
    ]
    failure = _failure(rover)
    doc = {
        "format": FORMAT,
        "name": name,
        "positions": {"count": len(dist), "dist": _dist_rows(dist), "start": start, "end": end},
        "faces": [dict(f) for f in faces],
        "nodes": node_docs,
        "rover": {"speed_mps": speed_mps, **rover},
        "failure": failure,
    }
    if thresholds is not None:
        doc["thresholds"] = _thresholds(thresholds)
    return instance_from_dict(doc)


def _node_views(nodes: Sequence[OptwNode], *, plain: bool) -> list[list[dict[str, Any]]]:
    """Each node's views as in the file; plain OPTW: node i earns its score on face i."""
    out: list[list[dict[str, Any]]] = []
    for i, (*_, views) in enumerate(nodes):
        if isinstance(views, int | float) != plain:
            expected = "a score (no faces given)" if plain else "a list of views (faces given)"
            raise TypeError(f"optw_instance: node {i}: expected {expected}, got {views!r}")
        if isinstance(views, int | float):  # plain, as checked
            out.append([{"face": i, "score": float(views)}])
        else:
            out.append([dict(v) for v in views])
    return out


def _dist_rows(dist: Dist) -> list[list[float | None]]:
    return [[None if d is None or not np.isfinite(d) else float(d) for d in row] for row in dist]


def _thresholds(thresholds: dict[str, Any] | str) -> dict[str, Any]:
    """A preset name or a full mapping, as the file's `thresholds`."""
    from pvt_app.optwind.thresholds import PRESETS

    return PRESETS[thresholds].model_dump(mode="json") if isinstance(thresholds, str) else thresholds


def _failure(rover: dict[str, Any]) -> dict[str, Any]:
    """Pop the failure rates out of the rover keywords."""
    return {k: rover.pop(k) for k in ("lambda_t_per_h", "lambda_d_per_m") if k in rover}


def chord_distances(angles_deg: Sequence[float], radius: float) -> np.ndarray:
    """Straight-line distances between points on a circle at the given azimuths."""
    a = np.radians(np.asarray(angles_deg, float))
    pts = np.column_stack([np.cos(a), np.sin(a)]) * radius
    return np.linalg.norm(pts[:, None] - pts[None], axis=-1)
