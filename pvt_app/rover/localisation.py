"""Localisation error of a (simulated) rover: the pose it records for a picture is the true
one moved by a seeded random offset and turned by a heading error, drawn once per stop.

A rover knows where it is only as well as its localisation (odometry, surveying, matching
against orbital maps); the site's `rover.pose_noise` says how well (σ of the position per
axis, σ of the heading about the vertical). Every picture taken at one stop shares that
stop's error, because the rover does not move between them and the mast's own angles are
known far better. Zero noise records the true pose exactly.
"""

from __future__ import annotations

import numpy as np

#: Mixed into the seed so that these draws never repeat the sensor-noise stream of a picture.
_STREAM = 0x10CA1


def stop_error(position_m: float, heading_deg: float, seed: int, stop: int) -> tuple[np.ndarray, float]:
    """The recorded-minus-true position offset [3] (m) and heading error (rad) of one stop."""
    rng = np.random.default_rng([seed & 0xFFFFFFFF, max(stop, 0), _STREAM])
    offset = rng.normal(0.0, 1.0, 3) * position_m
    return offset, float(np.radians(rng.normal(0.0, 1.0) * heading_deg))


def recorded_pose(center: np.ndarray, rotation: np.ndarray, position_m: float, heading_deg: float, seed: int,
                  stop: int) -> tuple[np.ndarray, np.ndarray]:
    """The pose a rover with this localisation error records for a picture truly taken from
    `center` [3] with camera-to-world `rotation` [3, 3] at plan stop `stop`."""
    center, rotation = np.asarray(center, float), np.asarray(rotation, float)
    if position_m == 0.0 and heading_deg == 0.0:
        return center, rotation
    offset, yaw = stop_error(position_m, heading_deg, seed, stop)
    c, s = np.cos(yaw), np.sin(yaw)
    turn = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])  # about the site's vertical (z up)
    return center + offset, turn @ rotation
