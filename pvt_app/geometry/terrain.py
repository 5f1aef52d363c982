"""A terrain height grid in the site frame, for rover positions and paths on a DEM."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True, eq=False)
class Terrain:
    """Heights [R, C] in site metres (z up, NaN = no data) on a square grid of `spacing_m`.
    Row 0 is the north edge and column 0 the west edge: sample (r, c) lies at
    x = x0 + c · spacing_m, y = y0 − r · spacing_m."""

    heights: np.ndarray
    spacing_m: float
    x0: float
    y0: float

    def __post_init__(self) -> None:
        if self.heights.ndim != 2 or min(self.heights.shape) < 2:
            raise ValueError(f"Terrain.heights: expected a grid of at least 2 × 2, got shape {self.heights.shape}")
        if not self.spacing_m > 0:
            raise ValueError("Terrain.spacing_m: expected a positive spacing")

    @property
    def shape(self) -> tuple[int, int]:
        return self.heights.shape  # type: ignore[return-value]

    def sample_xy(self) -> tuple[np.ndarray, np.ndarray]:
        """x [R, C] and y [R, C] of every sample, metres."""
        rows, cols = self.shape
        x = self.x0 + np.arange(cols) * self.spacing_m
        y = self.y0 - np.arange(rows) * self.spacing_m
        return np.broadcast_to(x[None, :], self.shape), np.broadcast_to(y[:, None], self.shape)

    def height_at(self, xy: np.ndarray) -> np.ndarray:
        """Bilinear height [N] at points [N, 2]; NaN outside the grid or next to no data."""
        rows, cols = self.shape
        fc = (xy[:, 0] - self.x0) / self.spacing_m
        fr = (self.y0 - xy[:, 1]) / self.spacing_m
        inside = (fc >= 0) & (fc <= cols - 1) & (fr >= 0) & (fr <= rows - 1)
        c0 = np.clip(np.floor(fc).astype(int), 0, cols - 2)
        r0 = np.clip(np.floor(fr).astype(int), 0, rows - 2)
        tc, tr = fc - c0, fr - r0
        h = self.heights
        top = h[r0, c0] * (1 - tc) + h[r0, c0 + 1] * tc
        bottom = h[r0 + 1, c0] * (1 - tc) + h[r0 + 1, c0 + 1] * tc
        return np.where(inside, top * (1 - tr) + bottom * tr, np.nan)
