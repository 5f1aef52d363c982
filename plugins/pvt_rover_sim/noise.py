"""Seeded procedural 3D noise in plain numpy: value noise on an integer lattice, summed over
octaves (fractional Brownian motion).

The same point and seed always give the same value, on any machine: lattice values come
from a seeded table (PCG64, stable across numpy versions) indexed by integer hashing.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

TABLE_BITS = 16
_MASK = np.uint32((1 << TABLE_BITS) - 1)
_P = (np.uint32(0x8DA6B343), np.uint32(0xD8163841), np.uint32(0xCB1AB31F))


@lru_cache(maxsize=64)
def _table(seed: int) -> np.ndarray:
    """2^16 lattice values in [-1, 1) for one seed (PCG64 streams are stable across numpy
    versions and machines). float32 [65536]"""
    rng = np.random.default_rng([seed & 0xFFFFFFFF, 0x5EED])
    return (rng.random(1 << TABLE_BITS) * 2.0 - 1.0).astype(np.float32)


def _axis_hashes(cell: np.ndarray, prime: np.uint32) -> tuple[np.ndarray, np.ndarray]:
    h0 = cell.astype(np.uint32) * prime
    return h0, h0 + prime


def value_noise(points: np.ndarray, seed: int) -> np.ndarray:
    """Smooth value noise at points [N, 3] (lattice spacing 1): lattice values (a seeded
    table indexed by a multiplicative hash of the cell) interpolated trilinearly with a
    quintic fade, so the field and its gradient are continuous. float32 [N]"""
    base = np.floor(points)
    frac = (points - base).astype(np.float32)
    cell = base.astype(np.int64)
    w = frac * frac * frac * (frac * (frac * np.float32(6.0) - np.float32(15.0)) + np.float32(10.0))
    table = _table(seed)
    with np.errstate(over="ignore"):
        hx = _axis_hashes(cell[:, 0], _P[0])
        hy = _axis_hashes(cell[:, 1], _P[1])
        hz = _axis_hashes(cell[:, 2], _P[2])
        corner = {}
        for dy in (0, 1):
            for dz in (0, 1):
                hyz = hy[dy] + hz[dz]
                for dx in (0, 1):
                    h = (hx[dx] ^ hyz) * np.uint32(0x2C1B3C6D)
                    corner[dx, dy, dz] = table[(h ^ (h >> np.uint32(15))) & _MASK]
    wx, wy, wz = w[:, 0], w[:, 1], w[:, 2]
    x = {(dy, dz): corner[0, dy, dz] + wx * (corner[1, dy, dz] - corner[0, dy, dz]) for dy in (0, 1) for dz in (0, 1)}
    y0 = x[0, 0] + wy * (x[1, 0] - x[0, 0])
    y1 = x[0, 1] + wy * (x[1, 1] - x[0, 1])
    return y0 + wz * (y1 - y0)


@lru_cache(maxsize=64)
def _octave_frame(octave: int) -> tuple[np.ndarray, np.ndarray]:
    """A fixed rotation [3, 3] and offset [3] for one octave (the same on every machine)."""
    a, b, c = 0.7 + 1.9 * octave, 1.3 + 0.8 * octave, 0.4 + 2.3 * octave
    rz = np.array([[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1]])
    rx = np.array([[1, 0, 0], [0, np.cos(b), -np.sin(b)], [0, np.sin(b), np.cos(b)]])
    ry = np.array([[np.cos(c), 0, np.sin(c)], [0, 1, 0], [-np.sin(c), 0, np.cos(c)]])
    return rz @ rx @ ry, np.array([17.31, -5.77, 9.13]) * (octave + 1)


def fbm(points: np.ndarray, seed: int, wavelength: float, octaves: int,
        persistence: float = 0.5, lacunarity: float = 2.0, footprint: np.ndarray | None = None) -> np.ndarray:
    """Fractional Brownian motion at points [N, 3] (metres): `octaves` layers of value noise,
    the first with lattice spacing `wavelength` metres, each next one `lacunarity` times finer
    and `persistence` times weaker. Normalised so the amplitudes sum to 1; values lie in
    (-1, 1) with an RMS of roughly 0.3. [N]

    `footprint` [N] (metres a pixel covers at each point) band-limits the sum: an octave
    fades out between 3 and 1.5 pixels per wavelength and is not computed below, so a picture
    shows no aliased sparkle (which would differ between views) and costs less."""
    points = np.asarray(points, float)
    total = np.zeros(len(points), np.float32)
    amplitude, norm = 1.0, 0.0
    scale = 1.0 / wavelength
    for octave in range(octaves):
        # Each octave's lattice is turned and shifted so that lattice axes and points of
        # different octaves do not line up (value noise alone looks blocky along its axes).
        turn, shift = _octave_frame(octave)
        norm += amplitude
        if footprint is None:
            total += amplitude * value_noise((points * scale) @ turn + shift, seed + 1013 * octave)
        else:
            weight = np.clip(1.0 / (scale * footprint) / 1.5 - 1.0, 0.0, 1.0)  # 1 at ≥ 3 px, 0 at ≤ 1.5 px
            keep = np.flatnonzero(weight > 0)
            if len(keep) == 0:
                break
            noise = value_noise((points[keep] * scale) @ turn + shift, seed + 1013 * octave)
            total[keep] += (amplitude * weight[keep] * noise).astype(np.float32)
        amplitude *= persistence
        scale *= lacunarity
    return total / norm
