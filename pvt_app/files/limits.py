"""Size limits, checked from the site file before anything is allocated (docs/guide.md,
"Size limits"). Each message names the limit and the site key that raises it
(`limits: {faces: 50000}`): a bigger world is allowed, but only on purpose."""

from __future__ import annotations

import math
from typing import Annotated, Any

from pydantic import BaseModel, ConfigDict, Field

Count = Annotated[int, Field(ge=1)]


class Limits(BaseModel):
    """The largest world a site may ask for. Defaults keep a world within a few GB."""

    model_config = ConfigDict(extra="forbid", frozen=True)
    faces: Count = 20_000
    positions: Count = 5_000
    divisions: Count = 1_000
    nodes: Count = 200_000  # divisions × positions: the planners' graph
    views: Count = 50_000_000  # nodes × faces: the threshold tables
    dem_cells: Count = 25_000_000  # samples a DEM reader reads from its file (pvt_coarse_geo.rasters)
    image_pixels: Count = 50_000_000  # camera width × height


def over(limits: Limits, key: str, asked: float, what: str) -> str | None:
    """The error text when `asked` exceeds limit `key`, else None."""
    limit = getattr(limits, key)
    if asked <= limit:
        return None
    return (f"{what} would be {asked:.3g}, over the limit of {limit} "
            f"(raise it with `limits: {{{key}: N}}` in the site if you mean it)")


def position_count(positions: Any, faces: Any) -> float:
    """How many rover positions a positions section makes (an upper bound for a grid)."""
    mode = positions.mode
    if mode == "list":
        return len(positions.points)
    if mode == "ring":
        return positions.count
    if mode == "grid":
        return (positions.extent_m / positions.spacing_m * 2 + 1) ** 2
    return faces.angular * (positions.per_column or faces.vertical)


def site_problem(site: Any) -> tuple[str, str] | None:
    """(key, message) for the first limit a site breaks, or None."""
    lim = site.limits
    n_faces = site.faces.angular * site.faces.vertical
    n_pos = position_count(site.positions, site.faces)
    n_div = site.mission.divisions
    checks = [
        ("faces", "faces", n_faces, "faces (angular × vertical)"),
        ("positions", "positions", n_pos, "positions"),
        ("mission.divisions", "divisions", n_div, "divisions"),
        ("mission.divisions", "nodes", n_div * n_pos, "nodes (divisions × positions)"),
        ("faces", "views", n_div * n_pos * n_faces, "views (divisions × positions × faces)"),
        ("camera.pixels", "image_pixels", math.prod(site.camera.pixels), "camera pixels (width × height)"),
    ]
    for key, limit, asked, what in checks:
        problem = over(lim, limit, asked, what)
        if problem:
            return key, problem
    return None
