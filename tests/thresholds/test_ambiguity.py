"""Table 4.2: minimum relative view angle from localisation precision (thesis §4.4.4)."""

from __future__ import annotations

import numpy as np
import pytest

from pvt_app.thresholds.ambiguity import (
    TABLE_4_2,
    just_above,
    min_relative_view_deg,
    min_relative_view_simple_deg,
    min_relative_view_threshold_deg,
    simulate,
)
from pvt_app.thresholds.cameras import CameraSpec


@pytest.mark.parametrize("precision_px", sorted(TABLE_4_2))
def test_table_4_2_by_the_thesis_method(precision_px):
    raw = min_relative_view_deg(precision_px)
    assert raw == pytest.approx(TABLE_4_2[precision_px], abs=1.0)
    # "just larger than the maximum angle in the too-small region", on a half-degree step
    assert just_above(raw) == TABLE_4_2[precision_px]


def test_simple_model_is_asin_delta_over_3():
    got = [round(min_relative_view_simple_deg(d), 1) for d in (0.1, 0.2, 0.3, 1.0)]
    assert got == [1.9, 3.8, 5.7, 19.5]


def test_correct_match_is_an_order_of_magnitude_better_than_off_by_one():
    """Fig. 4.23: the correct pixel's error is far below the one-pixel-off errors."""
    m = simulate(1.0, half_range_deg=30.0, step_deg=1.0)
    ring = (abs(m.theta_x_deg[:, None]) >= 10) | (abs(m.theta_y_deg[None, :]) >= 10)
    share = m.correct_ratio[ring] / m.ratio.max(axis=0)[ring]
    assert np.median(share) < 0.1 and share.max() < 0.2
    assert m.correct_ratio[ring].max() < 0.5  # within half a surface resolution


def test_result_does_not_depend_on_camera_resolution_or_focal_length():
    """§4.4.4: 50 resolutions down to 85 × 56 and 10–500 mm all gave 5° at 0.2 px."""
    for cam in (CameraSpec.from_sensor("f10", (4272, 2848), (22.2, 14.7), 10.0),
                CameraSpec.from_sensor("f500", (4272, 2848), (22.2, 14.7), 500.0),
                CameraSpec("tiny", (86, 56), (12.67, 8.41))):
        assert min_relative_view_threshold_deg(0.2, cam) == 5.0


def test_bad_precision():
    with pytest.raises(ValueError, match="expected > 0 px"):
        min_relative_view_deg(0.0)


def test_single_angle_extent_is_a_little_beyond_the_component_extent():
    """Along the worst (diagonal) direction the region reaches further in single angle."""
    from pvt_app.thresholds.ambiguity import min_relative_vector_deg

    single = min_relative_vector_deg(0.2)
    assert min_relative_view_deg(0.2) < single < min_relative_view_deg(0.2) * 1.3
