"""World → OPTWIND instance: the geometry-free problem a planner consumes."""

from __future__ import annotations

import numpy as np

from pvt_app.optwind.instance import FORMAT, Instance, instance_from_dict
from pvt_app.world.build import World
from pvt_app.world.overlap import view_overlap


def _xy_rows(table: np.ndarray) -> list[list[list[float] | None]]:
    return [
        [[round(float(c[0]), 9), round(float(c[1]), 9)] if np.isfinite(c[0]) else None for c in row]
        for row in table
    ]


def world_instance(world: World) -> Instance:
    site = world.site
    rover = site.rover
    doc = {
        "format": FORMAT,
        "name": site.name,
        "divisions": {"count": world.n_divisions, "length_s": world.division_s},
        "positions": {
            "count": len(world.positions),
            "dist": [[float(d) if np.isfinite(d) else None for d in row] for row in world.dist],
            "start": rover.start,
            "end": rover.end,
        },
        "faces": [{"step": site.scores.step, "cap": site.scores.cap} for _ in range(len(world.faces))],
        "view": _xy_rows(world.view_xy),
        "sun": _xy_rows(world.illum_xy),
        "thresholds": site.thresholds.model_dump(mode="json"),
        "rover": {
            "speed_mps": rover.speed_mps,
            "division_distance_m": rover.division_distance_m,
            "total_distance_m": rover.total_distance_m,
            "time_budget_s": rover.time_budget,
            "service_s": rover.service_time,
        },
        "failure": site.failure.model_dump(mode="json"),
    }
    option = site.view_overlap
    if option is not None and option.write:
        doc["view_overlap"] = view_overlap(world, option.min_overlap)
    return instance_from_dict(doc, f"{world.loaded.path} (built)")
