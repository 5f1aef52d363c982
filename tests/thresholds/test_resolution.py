"""Eq. 4.1 and 4.2 against hand computations (thesis §4.4.1, Fig. 4.5)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pvt_app.thresholds.cameras import CANON_T3_100MM, CameraSpec, camera_by_name
from pvt_app.thresholds.resolution import max_distance_m, max_distance_straight_m, max_view_angle_deg

# Fig. 4.5's camera as the thesis states it: 4272 × 2848 px, 13° × 8.6°.
FIG_4_5 = CameraSpec("fig-4.5", (4272, 2848), (13.0, 8.6))


def test_eq_4_1_by_hand():
    # x: (0.1/3)·4272/(2·tan 6.5°) = 142.4/0.227 868 = 624.9 m; y: (0.1/3)·2848/(2·tan 4.3°)
    # = 94.93/0.150 389 = 631.3 m; the smaller wins.
    assert max_distance_straight_m(FIG_4_5, 0.1) == pytest.approx(624.93, abs=0.05)
    # The T3 from its sensor (22.2 × 14.7 mm, 100 mm): x gives 0.1/3 · 100 mm / (22.2/4272 mm)
    # = 641.4 m, y gives 0.1/3 · 100 / (14.7/2848 mm) = 645.8 m; the smaller wins.
    assert max_distance_straight_m(CANON_T3_100MM, 0.1) == pytest.approx(641.44, abs=0.05)
    assert max_distance_straight_m(FIG_4_5, 0.1, p_ratio=1) == pytest.approx(3 * 624.93, abs=0.2)


def test_eq_4_2_by_hand_at_30_degrees():
    alpha, half = math.radians(30), math.radians(6.5)
    a = math.atan((1 - 2 / 4272) * math.tan(half))
    x = (0.1 / 3) * math.cos(alpha + half) * math.cos(alpha + a) / (math.cos(alpha) * math.sin(half - a))
    half = math.radians(4.3)
    a = math.atan((1 - 2 / 2848) * math.tan(half))
    y = (0.1 / 3) * math.cos(alpha + half) * math.cos(alpha + a) / (math.cos(alpha) * math.sin(half - a))
    assert float(max_distance_m(FIG_4_5, 0.1, 30.0)) == pytest.approx(min(x, y), rel=1e-12)


def test_eq_4_2_reduces_to_eq_4_1_straight_on_and_falls_with_angle():
    d = max_distance_m(FIG_4_5, 0.1, np.array([0.0, 15.0, 30.0, 60.0, 85.0]))
    # At 0° eq. 4.2 measures the edge pixel, a hair larger than the centre one of eq. 4.1.
    assert d[0] == pytest.approx(max_distance_straight_m(FIG_4_5, 0.1), rel=2e-3)
    assert np.all(np.diff(d) < 0) and d[-1] == 0.0


def test_canyon_example_of_section_4_4_1():
    """A 500 m canyon at 10 cm: "view angles of 30 degrees or less", read off Fig. 4.5.

    With the T3's published sensor (12.7° × 8.4°) eq. 4.2 gives 28.2°; with the rounded
    13° × 8.6° of the caption it gives 26.1° (a wider view reaches less far)."""
    assert max_view_angle_deg(CANON_T3_100MM, 0.1, 500.0) == pytest.approx(28.2, abs=0.05)
    assert max_view_angle_deg(FIG_4_5, 0.1, 500.0) == pytest.approx(26.1, abs=0.05)
    angle = max_view_angle_deg(FIG_4_5, 0.1, 500.0)
    assert float(max_distance_m(FIG_4_5, 0.1, angle)) == pytest.approx(500.0)
    assert max_view_angle_deg(FIG_4_5, 0.1, 700.0) == 0.0


def test_t3_field_of_view_matches_the_thesis_rounding():
    fx, fy = CANON_T3_100MM.fov_deg
    assert fx == pytest.approx(13.0, abs=0.5) and fy == pytest.approx(8.6, abs=0.3)


def test_bad_input_names_what_was_expected():
    with pytest.raises(ValueError, match="expected > 0 m"):
        max_distance_straight_m(FIG_4_5, 0.0)
    with pytest.raises(ValueError, match="p_ratio"):
        max_distance_m(FIG_4_5, 0.1, 10.0, p_ratio=-1)
    with pytest.raises(Exception, match="canon-t3-100mm"):
        camera_by_name("nikon-d90")
