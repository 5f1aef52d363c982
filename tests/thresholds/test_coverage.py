"""Eq. 4.3 and 4.4 with Table 4.1 (thesis §4.4.3)."""

from __future__ import annotations

import numpy as np
import pytest

from pvt_app.thresholds.coverage import (
    TABLE_4_1,
    fit_match_decay,
    match_percentage,
    relative_ceilings,
    tradeoff_illum_deg,
)


@pytest.mark.parametrize("rock", sorted(TABLE_4_1))
@pytest.mark.parametrize("target", [5.0, 20.0, 50.0])
def test_points_on_the_tradeoff_line_give_the_target(rock, target):
    decay = TABLE_4_1[rock]
    views = np.linspace(0.0, -np.log(target / 100) / decay.k_view, 7)
    illums = tradeoff_illum_deg(decay, views, target)
    assert np.allclose(match_percentage(decay, views, illums), target)
    assert illums[-1] == pytest.approx(0.0, abs=1e-9)


def test_thesis_point_fifteen_and_fifteen_at_five_percent():
    c = relative_ceilings(TABLE_4_1["all"], 5.0)
    assert round(c.relative_view_max_deg) == 15 and round(c.relative_illumination_max_deg) == 15
    assert float(match_percentage(TABLE_4_1["all"], 15, 15)) == pytest.approx(5.0, abs=0.5)


def test_fixed_view_ceiling_and_its_bounds():
    c = relative_ceilings(TABLE_4_1["all"], 50.0, relative_view_max_deg=4.0)
    assert float(match_percentage(TABLE_4_1["all"], 4.0, c.relative_illumination_max_deg)) == pytest.approx(50.0)
    with pytest.raises(ValueError, match="relative view ceiling"):
        relative_ceilings(TABLE_4_1["all"], 50.0, relative_view_max_deg=30.0)
    with pytest.raises(ValueError, match=r"\(0, 100\)"):
        relative_ceilings(TABLE_4_1["all"], 0.0)


def test_fit_recovers_known_k_from_noisy_pairs():
    rng = np.random.default_rng(3)
    bv, bi = rng.uniform(0, 40, 300), rng.uniform(0, 60, 300)
    pct = np.clip(match_percentage(TABLE_4_1["lava"], bv, bi) + rng.normal(0, 1.0, 300), 0, 100)
    fit = fit_match_decay(bv, bi, pct)
    assert fit.k_view == pytest.approx(0.11, rel=0.1) and fit.k_illum == pytest.approx(0.13, rel=0.1)
