"""The world as text (for `pvt world`) and as JSON (for `pvt world --json`)."""

from __future__ import annotations

from typing import Any

import numpy as np

from pvt_app.optwind.instance import Instance
from pvt_app.optwind.value import achievable_max, j_max
from pvt_app.world.build import World


def sun_az_el(sun: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Azimuth (clockwise from north) and elevation, degrees, of ENU unit vectors [N, 3]."""
    az = np.mod(np.degrees(np.arctan2(sun[:, 0], sun[:, 1])), 360.0)
    el = np.degrees(np.arcsin(np.clip(sun[:, 2], -1.0, 1.0)))
    return az, el


def _none_inf(a: np.ndarray) -> list[Any]:
    return [[float(x) if np.isfinite(x) else None for x in row] for row in np.asarray(a)]


def world_json(world: World, inst: Instance) -> dict[str, Any]:
    faces = world.faces
    az, el = sun_az_el(world.sun)
    return {
        "site": world.site.name,
        "body": world.site.body,
        "faces": [
            {
                "id": i,
                "center": faces.center[i].tolist(),
                "normal": faces.normal[i].tolist(),
                "corners": faces.corners[i].tolist(),
                "width_m": float(faces.width[i]),
                "height_m": float(faces.height[i]),
                "column": int(faces.column[i]),
                "row": int(faces.row[i]),
                "planarity": None if np.isnan(faces.planarity[i]) else float(faces.planarity[i]),
            }
            for i in range(len(faces))
        ],
        "divisions": [
            {
                "index": t,
                "t_start_s": world.division_bounds(t)[0],
                "t_end_s": world.division_bounds(t)[1],
                "sun": world.sun[t].tolist(),
                "sun_azimuth_deg": float(az[t]),
                "sun_elevation_deg": float(el[t]),
            }
            for t in range(world.n_divisions)
        ],
        "lit": world.lit.tolist(),
        "illumination_deg": _none_inf(world.illum),
        "positions": world.positions.tolist(),
        "cameras": world.cameras.tolist(),
        "visible": world.visible.tolist(),
        "view_deg": _none_inf(world.view),
        "range_m": _none_inf(world.range),
        "dist": _none_inf(world.dist),
        "J_max": j_max(inst),
        "achievable_max": achievable_max(inst),
        "max_illumination_change_deg": world.max_illumination_change_deg,
        "stats": world.stats,
    }


def world_text(world: World, inst: Instance) -> str:
    site, faces = world.site, world.faces
    lat = site.location.lat_deg
    lon = site.location.lon_deg
    grid = (faces.column >= 0).all()
    shape = f"{site.faces.angular} angular × {site.faces.vertical} vertical" if grid else "fitted"
    hours = world.division_s / 3600.0
    lines = [
        f"site        {site.name} ({site.body}, {abs(lat):.2f}° {'N' if lat >= 0 else 'S'}, {abs(lon):.2f}° {'E' if lon >= 0 else 'W'})",
        f"faces       {len(faces)} ({world.model.kind}: {shape})",
        *planarity_lines(faces),
        f"positions   {len(world.positions)}",
        *terrain_path_lines(world),
        f"divisions   {world.n_divisions} × {hours:.2f} h",
        f"J_max       {j_max(inst):g}   (achievable ignoring routing: {achievable_max(inst):g})",
        f"largest illumination-angle change within a division: {world.max_illumination_change_deg:.1f}°"
        + ("  (more divisions would lower it)" if world.max_illumination_change_deg > 5 else ""),
        "",
    ]
    lines += lit_table(world)
    never = np.flatnonzero(~world.lit.any(axis=0))
    if len(never):
        facing = _normal_azimuths(world, never)
        lines.append(f"never lit: {len(never)} face(s) {_ranges(never)}; their normals point {facing}")
    else:
        lines.append("every face is lit in some division")
    unseen = np.flatnonzero(~world.visible.any(axis=0))
    if len(unseen):
        lines.append(f"never visible: {len(unseen)} face(s) {_ranges(unseen)}")
    return "\n".join(lines)


def lit_table(world: World) -> list[str]:
    faces = world.faces
    az, el = sun_az_el(world.sun)
    grid = (faces.column >= 0).all()
    head = "lit table: # lit, . unlit"
    head += "; columns are faces counterclockwise from north, rows of faces top first, separated by spaces" if grid else ""
    out = [head, "div   mid (h)  sun az   sun el   faces"]
    for t in range(world.n_divisions):
        mid = (t + 0.5) * world.division_s / 3600.0
        if grid:
            rows = [
                "".join("#" if world.lit[t, p] else "." for p in np.flatnonzero(faces.row == r))
                for r in range(int(faces.row.max()) + 1)
            ]
            cells = " ".join(rows)
        else:
            cells = "".join("#" if x else "." for x in world.lit[t])
            cells = cells if len(cells) <= 120 else f"{int(world.lit[t].sum())} of {len(cells)} lit"
        out.append(f"{t:<5} {mid:8.1f}  {az[t]:6.1f}°  {el[t]:6.1f}°   {cells}")
    return out


def _normal_azimuths(world: World, idx: np.ndarray) -> str:
    n = world.faces.normal[idx]
    horizontal = np.linalg.norm(n[:, :2], axis=1) > 1e-6
    if not horizontal.any():
        return "up"
    az = np.mod(np.degrees(np.arctan2(n[horizontal, 0], n[horizontal, 1])), 360.0)
    names = ["north", "north-east", "east", "south-east", "south", "south-west", "west", "north-west"]
    seen = sorted({names[int(((a + 22.5) % 360) // 45)] for a in az}, key=names.index)
    return ", ".join(seen)


def _ranges(idx: np.ndarray) -> str:
    parts, start, prev = [], int(idx[0]), int(idx[0])
    for i in map(int, idx[1:]):
        if i != prev + 1:
            parts.append(f"{start}" if start == prev else f"{start}–{prev}")
            start = i
        prev = i
    parts.append(f"{start}" if start == prev else f"{start}–{prev}")
    text = ", ".join(parts)
    return text if len(text) < 80 else text[:77] + "..."


#: Faces less planar than this are listed by `pvt world`.
LOW_PLANARITY = 0.1


def planarity_lines(faces) -> list[str]:  # type: ignore[no-untyped-def]
    """For fitted faces: the planarity (smallest / middle eigenvalue of the points a face was
    fitted to, 0 = flat) in summary, and the faces above LOW_PLANARITY; per face in --json."""
    p = faces.planarity
    if not np.isfinite(p).any():
        return []
    worst = int(np.nanargmax(p))
    line = (f"planarity   median {np.nanmedian(p):.3f}, largest {p[worst]:.3f} (face {worst}); "
            "smallest / middle eigenvalue, 0 = flat")
    rough = np.flatnonzero(p > LOW_PLANARITY)
    extra = [f"            {len(rough)} face(s) above {LOW_PLANARITY:g}: {_ranges(rough)}"] if len(rough) else []
    return [line, *extra]


def terrain_path_lines(world: World) -> list[str]:
    """How paths were found, for a world whose coarse model has a DEM terrain."""
    terrain = getattr(world.model, "terrain", None)
    if terrain is None:
        return []
    rover = world.site.rover
    rows, cols = terrain.heights.shape
    limit = f"slope limit {rover.max_slope_deg:g}°" if rover.max_slope_deg is not None else "no slope limit"
    zones = len(rover.keep_out or [])
    off = ~np.eye(len(world.dist), dtype=bool)
    unreachable = int(np.isinf(world.dist[off]).sum() // 2)
    how = "hand-measured edges" if rover.path_edges else f"A* over the DEM ({rows} × {cols} samples at {terrain.spacing_m:g} m)"
    return [f"paths       {how}, {limit}, {zones} keep-out zone(s); {unreachable} position pair(s) unreachable"]
