"""A synthetic DEM of a pit with a ramp, for the `dem-pit` example site and the tests.

Not survey data: a bowl-edged cylindrical pit with steep walls, a ramp cut into one side
(as at Lacus Mortis, thesis §6.1), gently rolling ground around it, and a low mound.
"""

from __future__ import annotations

import numpy as np


def pit_with_ramp(size: int = 81, spacing_m: float = 1.0, radius_m: float = 14.0, depth_m: float = 12.0,
                  ramp_azimuth_deg: float = 90.0, ramp_width_m: float = 6.0, ramp_length_m: float = 26.0,
                  base_m: float = -2100.0) -> np.ndarray:
    """Elevations [size, size] metres (row 0 north, column 0 west), pit centred on the grid;
    the ramp is a trench `ramp_length_m` long that starts outside the rim along
    `ramp_azimuth_deg` (clockwise from north) and reaches the floor inside the pit."""
    half = (size - 1) / 2 * spacing_m
    ticks = np.linspace(-half, half, size)
    x, y = np.meshgrid(ticks, ticks[::-1])
    r = np.hypot(x, y)
    wall = 2.0 * spacing_m
    floor = -depth_m * np.clip((radius_m - r) / wall, 0.0, 1.0)  # steep walls, 2 samples wide
    az = np.radians(ramp_azimuth_deg)
    along = x * np.sin(az) + y * np.cos(az)  # distance from the centre toward the ramp
    across = np.abs(-x * np.cos(az) + y * np.sin(az))
    top = radius_m + 0.4 * ramp_length_m  # where the trench leaves the ground
    on_ramp = (across <= ramp_width_m / 2) & (along > top - ramp_length_m) & (along <= top)
    ramp = -depth_m * np.clip((top - along) / ramp_length_m, 0.0, 1.0)
    z = np.where(on_ramp, np.minimum(floor, np.maximum(ramp, -depth_m)), floor)
    z = np.where(on_ramp & (r < radius_m), np.maximum(floor, ramp), z)
    ground = 0.3 * np.sin(x / 9.0) * np.cos(y / 11.0)
    mound = 1.2 * np.exp(-((x + 22.0) ** 2 + (y + 20.0) ** 2) / 30.0)
    return (base_m + z + ground + mound).astype(np.float32)
