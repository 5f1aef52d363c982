"""Feature matching against relative view and illumination angles (thesis §4.4.3).

Eq. 4.3: P_match = 100 · exp(−(k_view·β_view + k_illum·β_illum)), angles in degrees, P in
percent of the features of the image with fewer features. Eq. 4.4 solves it for β_illum:
the trade-off line on which every pair of relative-angle ceilings gives the target P.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class MatchDecay:
    """The two decay rates of eq. 4.3, per degree."""

    k_view: float
    k_illum: float

    def __post_init__(self) -> None:
        if not (self.k_view > 0 and self.k_illum > 0):
            raise ValueError(f"expected k_view > 0 and k_illum > 0 per degree, got {self.k_view}, {self.k_illum}")


#: Table 4.1: fitted k per rock type.
TABLE_4_1: dict[str, MatchDecay] = {
    "basalt": MatchDecay(0.10, 0.093),   # smooth
    "lava": MatchDecay(0.11, 0.13),      # fine texture
    "lace": MatchDecay(0.073, 0.12),     # coarse texture
    "all": MatchDecay(0.086, 0.12),      # all points
}


def match_percentage(decay: MatchDecay, beta_view_deg: float | np.ndarray,
                     beta_illum_deg: float | np.ndarray) -> np.ndarray:
    """Eq. 4.3: expected percent of features matched at the given relative angles (deg)."""
    return 100.0 * np.exp(-(decay.k_view * np.asarray(beta_view_deg) + decay.k_illum * np.asarray(beta_illum_deg)))


def _check_pct(match_pct: float) -> None:
    if not 0.0 < match_pct < 100.0:
        raise ValueError(f"target match percentage: expected in (0, 100), got {match_pct}")


def tradeoff_illum_deg(decay: MatchDecay, beta_view_deg: float | np.ndarray, match_pct: float) -> np.ndarray:
    """Eq. 4.4: the relative illumination ceiling (deg) that, with relative view ceiling
    `beta_view_deg`, gives `match_pct`: β_illum = (−k_view·β_view − ln(P/100)) / k_illum.
    Negative where the view ceiling alone already drops below the target."""
    _check_pct(match_pct)
    return (-decay.k_view * np.asarray(beta_view_deg) - math.log(match_pct / 100.0)) / decay.k_illum


@dataclass(frozen=True)
class Ceilings:
    """A point on the trade-off line: relative view and illumination ceilings (deg)."""

    relative_view_max_deg: float
    relative_illumination_max_deg: float
    view_intercept_deg: float
    illum_intercept_deg: float


def relative_ceilings(decay: MatchDecay, match_pct: float, relative_view_max_deg: float | None = None) -> Ceilings:
    """Ceilings on the eq. 4.4 line for `match_pct`.

    By default the point where both ceilings are equal, −ln(P/100) / (k_view + k_illum): with
    Table 4.1's "all points" and 5 % that is 14.5° each, the thesis's "15° and 15° to the
    nearest degree". With `relative_view_max_deg` the illumination ceiling follows from it."""
    _check_pct(match_pct)
    budget = -math.log(match_pct / 100.0)
    if relative_view_max_deg is None:
        view = budget / (decay.k_view + decay.k_illum)
    else:
        view = relative_view_max_deg
        if not 0.0 <= view <= budget / decay.k_view:
            raise ValueError(f"relative view ceiling: expected in [0, {budget / decay.k_view:.1f}] deg for "
                             f"{match_pct:g} % matched, got {view:g}")
    illum = float(tradeoff_illum_deg(decay, view, match_pct))
    return Ceilings(float(view), illum, budget / decay.k_view, budget / decay.k_illum)


def fit_match_decay(beta_view_deg: np.ndarray, beta_illum_deg: np.ndarray, match_pct: np.ndarray) -> MatchDecay:
    """Least-squares fit of eq. 4.3 to measured percentages (all arrays [N], deg and %).

    The fit is in percent (not log percent) so that pairs with no matches (0 %) count, as in
    the thesis's surface fit over all image pairs."""
    from scipy.optimize import curve_fit

    x = np.vstack([np.asarray(beta_view_deg, float), np.asarray(beta_illum_deg, float)])
    y = np.asarray(match_pct, float)
    if y.size < 2:
        raise ValueError(f"fitting eq. 4.3: expected at least 2 image pairs, got {y.size}")

    def model(ab: np.ndarray, kv: float, ki: float) -> np.ndarray:
        return 100.0 * np.exp(-(kv * ab[0] + ki * ab[1]))

    (kv, ki), _ = curve_fit(model, x, y, p0=(0.05, 0.05), bounds=([1e-6, 1e-6], [10.0, 10.0]))
    return MatchDecay(float(kv), float(ki))
