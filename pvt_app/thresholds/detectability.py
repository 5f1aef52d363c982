"""Absolute illumination limits from feature detectability (thesis §4.4.2, Fig. 4.13, 4.16).

Features detected per unit image area (per pixel of the face's mask) are fitted as a smooth
surface over (view angle, illumination angle). The thesis does not name its surface; we use
a full cubic polynomial in both angles (MATLAB's `poly33`, ten terms), which can carry the
rise from straight-on light, the peak near 60° and the fall toward grazing light that
Fig. 4.13 shows. To read limits the surface is cropped to view angles 0…view_max, projected
onto the illumination axis, scaled so its maximum is 100 %, and cut with a line at the
target percentage (Fig. 4.16). The projection of the cropped surface is a band; by default
we keep the illumination angles where the *whole* band is above the target (the fit stays
above the target at every allowed view angle); `envelope="max"` keeps those where some
allowed view angle reaches it, the looser reading.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import numpy as np

from pvt_app.errors import InputError

Surface = Callable[[np.ndarray, np.ndarray], np.ndarray]
_SCALE = 90.0  # angles are divided by this before the polynomial, for conditioning
_TERMS = [(a, b) for a in range(4) for b in range(4) if a + b <= 3]


@dataclass(frozen=True)
class DetectabilityFit:
    """A cubic surface features-per-pixel(view_deg, illum_deg); `coefficients` [10] match `_TERMS`."""

    coefficients: tuple[float, ...]
    rms: float
    n_samples: int

    def __call__(self, view_deg: np.ndarray, illum_deg: np.ndarray) -> np.ndarray:
        v, i = np.asarray(view_deg, float) / _SCALE, np.asarray(illum_deg, float) / _SCALE
        terms = (c * v**a * i**b for c, (a, b) in zip(self.coefficients, _TERMS))
        return sum(terms, start=np.zeros(np.broadcast(v, i).shape))

    def to_json(self) -> dict[str, object]:
        return {"format": "pvt-detectability/1", "surface": "poly33 in (view/90, illum/90)",
                "coefficients": list(self.coefficients), "rms": self.rms, "n_samples": self.n_samples}


def fit_detectability(view_deg: np.ndarray, illum_deg: np.ndarray, features_per_px: np.ndarray) -> DetectabilityFit:
    """Least-squares cubic surface through samples [N] (deg, deg, features per pixel)."""
    v, i = np.asarray(view_deg, float) / _SCALE, np.asarray(illum_deg, float) / _SCALE
    y = np.asarray(features_per_px, float)
    if y.size < len(_TERMS):
        raise ValueError(f"fitting detectability: expected at least {len(_TERMS)} images, got {y.size}")
    design = np.stack([v**a * i**b for a, b in _TERMS], axis=1)
    coef, *_ = np.linalg.lstsq(design, y, rcond=None)
    rms = float(np.sqrt(np.mean((design @ coef - y) ** 2)))
    return DetectabilityFit(tuple(float(c) for c in coef), rms, int(y.size))


@dataclass(frozen=True)
class IlluminationInterval:
    """Illumination limits (deg) where the scaled surface stays ≥ `target_pct`."""

    min_deg: float
    max_deg: float
    target_pct: float
    view_max_deg: float
    peak_illum_deg: float


def illumination_interval(surface: Surface, view_max_deg: float, target_pct: float,
                          envelope: Literal["min", "max"] = "min", step_deg: float = 0.05) -> IlluminationInterval | None:
    """Read Fig. 4.16: the illumination interval around the peak where the surface, cropped to
    view angles [0, view_max_deg] and scaled to 100 % at its maximum, stays ≥ `target_pct`.

    None when no illumination angle reaches the target (or the surface has no positive peak)."""
    if not 0.0 < target_pct <= 100.0:
        raise ValueError(f"target detection percentage: expected in (0, 100], got {target_pct}")
    if not 0.0 <= view_max_deg <= 90.0:
        raise ValueError(f"view_max: expected in [0, 90] deg, got {view_max_deg}")
    illum = np.arange(0.0, 90.0 + step_deg / 2, step_deg)
    views = np.linspace(0.0, view_max_deg, max(2, int(view_max_deg / 0.5) + 1))
    grid = surface(views[:, None], illum[None, :])
    peak = float(np.max(grid))
    if not peak > 0:
        return None
    band = (np.min if envelope == "min" else np.max)(grid, axis=0) * 100.0 / peak
    return _interval_around_peak(illum, band, target_pct, view_max_deg)


def _interval_around_peak(illum: np.ndarray, pct: np.ndarray, target: float,
                          view_max: float) -> IlluminationInterval | None:
    top = int(np.argmax(pct))
    if pct[top] < target:
        return None
    lo = top
    while lo > 0 and pct[lo - 1] >= target:
        lo -= 1
    hi = top
    while hi < len(pct) - 1 and pct[hi + 1] >= target:
        hi += 1
    return IlluminationInterval(_crossing(illum, pct, lo, lo - 1, target), _crossing(illum, pct, hi, hi + 1, target),
                                target, view_max, float(illum[top]))


def _crossing(x: np.ndarray, y: np.ndarray, inside: int, outside: int, target: float) -> float:
    """Linear interpolation of where y crosses `target` between an inside and an outside sample."""
    if outside < 0 or outside >= len(x):
        return float(x[inside])
    t = (y[inside] - target) / (y[inside] - y[outside])
    return float(x[inside] + t * (x[outside] - x[inside]))


#: The surface fitted by `pvt thresholds lab -o lab_default.json` (default grid, seed 0):
#: a synthetic rock, shipped so the calculator has a surface when the user gives none.
DEFAULT_SURFACE = Path(__file__).with_name("lab_default.json")


def default_detectability() -> DetectabilityFit:
    """The in-silico lab's surface (see `DEFAULT_SURFACE`)."""
    return load_detectability(DEFAULT_SURFACE)


def load_detectability(path: str | Path) -> DetectabilityFit:
    """A surface from `pvt thresholds lab -o FILE.json`, or samples from a CSV with columns
    `view_deg, illumination_deg, features_per_px` (one image per row) to fit here."""
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise InputError(path, None, f"cannot read the file ({exc.strerror})") from None
    if path.suffix.lower() == ".csv":
        return _fit_csv(path, text)
    try:
        doc = json.loads(text)
        surface = doc.get("detectability", doc)
        coef = tuple(float(c) for c in surface["coefficients"])
        if len(coef) != len(_TERMS):
            raise ValueError
        return DetectabilityFit(coef, float(surface.get("rms", float("nan"))), int(surface.get("n_samples", 0)))
    except (ValueError, KeyError, TypeError):
        raise InputError(path, "detectability.coefficients",
                         f"expected a pvt-detectability/1 JSON with {len(_TERMS)} coefficients "
                         "(from `pvt thresholds lab -o`) or a .csv of samples") from None


def _fit_csv(path: Path, text: str) -> DetectabilityFit:
    import csv
    import io

    rows = list(csv.DictReader(io.StringIO(text)))
    need = ("view_deg", "illumination_deg", "features_per_px")
    try:
        cols = [np.array([float(r[k]) for r in rows]) for k in need]
        return fit_detectability(*cols)
    except (KeyError, TypeError, ValueError) as exc:
        raise InputError(path, None, f"expected CSV columns {', '.join(need)} with numbers and at least "
                         f"{len(_TERMS)} rows ({exc})") from None
