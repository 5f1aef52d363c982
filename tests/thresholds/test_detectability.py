"""Illumination limits from a detectability surface (thesis §4.4.2, Fig. 4.16)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from pvt_app.errors import InputError
from pvt_app.thresholds.detectability import fit_detectability, illumination_interval, load_detectability


def bump(view_deg, illum_deg):
    """Peak at illumination 60°, falling with view angle: 1 − ((i − 60)/30)², × (1 − v/200)."""
    return (1 - ((illum_deg - 60.0) / 30.0) ** 2) * (1 - view_deg / 200.0)


def test_interval_on_a_surface_with_a_known_answer():
    # Cropped to 43°, the lowest curve is at v = 43: 0.785·(1 − x²) ≥ 0.6 ⇔ |x| ≤ √(1 − 0.6/0.785).
    half = 30.0 * np.sqrt(1 - 0.6 / 0.785)
    got = illumination_interval(bump, 43.0, 60.0)
    assert got.min_deg == pytest.approx(60 - half, abs=0.05) and got.max_deg == pytest.approx(60 + half, abs=0.05)
    assert got.peak_illum_deg == pytest.approx(60.0, abs=0.1)
    # The looser reading (some view angle reaches the target) is the v = 0 curve: |x| ≤ √0.4.
    loose = illumination_interval(bump, 43.0, 60.0, envelope="max")
    assert loose.min_deg == pytest.approx(60 - 30 * np.sqrt(0.4), abs=0.05)
    assert illumination_interval(lambda v, i: -np.ones_like(v * i), 43.0, 60.0) is None


def test_cropping_to_a_smaller_view_angle_widens_the_interval():
    assert illumination_interval(bump, 10.0, 60.0).min_deg < illumination_interval(bump, 43.0, 60.0).min_deg


def test_cubic_fit_recovers_a_cubic_surface_and_round_trips(tmp_path):
    rng = np.random.default_rng(0)
    v, i = rng.uniform(0, 60, 200), rng.uniform(0, 90, 200)
    fit = fit_detectability(v, i, bump(v, i))
    assert fit.rms < 1e-9 and np.allclose(fit(v, i), bump(v, i))
    path = tmp_path / "fit.json"
    path.write_text(json.dumps({"detectability": fit.to_json()}))
    assert np.allclose(load_detectability(path)(v, i), bump(v, i))
    csv = tmp_path / "samples.csv"
    csv.write_text("view_deg,illumination_deg,features_per_px\n" + "".join(
        f"{a},{b},{c}\n" for a, b, c in zip(v, i, bump(v, i))))
    assert np.allclose(load_detectability(csv)(v, i), bump(v, i))


def test_bad_detectability_files(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text('{"coefficients": [1, 2]}')
    with pytest.raises(InputError, match="pvt-detectability/1"):
        load_detectability(bad)
    csv = tmp_path / "bad.csv"
    csv.write_text("view,illum\n1,2\n")
    with pytest.raises(InputError, match="features_per_px"):
        load_detectability(csv)
