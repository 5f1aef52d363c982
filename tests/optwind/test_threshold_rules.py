"""The thresholds of the value function (DESIGN §5) against the thesis's own numbers, and the
rules that use them: the vector illumination interval, and the per-axis relative-view limit
of the component form in both the scorer and `achievable_max`."""

from __future__ import annotations

import pytest

from pvt_app.optwind.plan import plan_from_dict
from pvt_app.optwind.thresholds import PRESETS, ComponentThresholds, VectorThresholds
from pvt_app.optwind.value import absolute_ratings, achievable_max, score_plan
from pvt_app.testing import grid_instance


def test_table_7_1_is_the_thesis_table():
    """Table 7.1 'Parameter Limits': View Angle 0–43, View Angle Relative 5–15, Illumination
    Angle 36–78, Illumination Angle Relative 0–15 (degrees)."""
    t = PRESETS["table-7.1"]
    assert isinstance(t, VectorThresholds) and t == VectorThresholds()
    assert (t.view_max_deg, t.relative_view_deg, t.illumination_deg, t.relative_illumination_max_deg) == (
        43.0, (5.0, 15.0), (36.0, 78.0), 15.0)


def test_table_5_1_is_the_thesis_table():
    """Table 5.1: view about x and y ≤ 31 (reduced from 43), illumination ≥ 36 and ≤ 63 about
    each axis (reduced from 78), relative view 5–15, relative illumination ≤ 15."""
    t = PRESETS["table-5.1"]
    assert isinstance(t, ComponentThresholds)
    assert (t.view_max_deg, t.illumination_min_deg, t.illumination_max_deg) == ((31.0, 31.0), 36.0, (63.0, 63.0))
    assert (t.relative_view_deg, t.relative_view_max_deg, t.relative_illumination_max_deg) == (
        (5.0, 15.0), (15.0, 15.0), (15.0, 15.0))


def test_section_3_3_is_the_thesis_example():
    """§3.3: illumination 0° minimum and 90° maximum, an absolute view angle of 45°, relative
    view from 20° to 45°; no relative illumination limit is named."""
    t = PRESETS["section-3.3"]
    assert isinstance(t, VectorThresholds)
    assert (t.illumination_deg, t.view_max_deg, t.relative_view_deg, t.relative_illumination_max_deg) == (
        (0.0, 90.0), 45.0, (20.0, 45.0), None)


def one_face(view_deg: float, sun_deg: float, thresholds="table-7.1"):
    return grid_instance([[(0.0, view_deg)]], [[(0.0, sun_deg)]], [[0.0]], thresholds=thresholds)


VALID = "first view"


@pytest.mark.parametrize("view_deg, sun_deg, reason", [
    (0.0, 50.0, VALID), (43.0, 50.0, VALID), (43.2, 50.0, "too oblique"),
    (0.0, 36.0, VALID), (0.0, 35.8, "illumination out of range"),
    (0.0, 78.0, VALID), (0.0, 78.2, "illumination out of range"),
])
def test_table_7_1_bounds_in_the_scorer(view_deg, sun_deg, reason):
    """Closed intervals: 43° still valid, 43.2° too oblique; the sun within [36°, 78°]."""
    inst = one_face(view_deg, sun_deg)
    plan = plan_from_dict({"stops": [{"division": 0, "position": 0, "faces": [0]}]}, inst)
    view = score_plan(inst, plan).stops[0].views[0]
    assert view.reason == reason and (view.earned > 0) == (reason == VALID)


def test_the_vector_illumination_interval_binds_both_ends():
    below, inside, above = (absolute_ratings(one_face(0.0, s)) for s in (20.0, 60.0, 85.0))
    assert not below.sun_ok[0, 0] and inside.sun_ok[0, 0] and not above.sun_ok[0, 0]
    assert below.sun_reason[0, 0] == above.sun_reason[0, 0] == "illumination out of range"


#: Component form, with absolute limits wide enough that only the relative ones decide.
WIDE = {"angle_mode": "components", "view_max_deg": [70, 70], "illumination_min_deg": 0,
        "illumination_max_deg": [89, 89], "relative_view_deg": [5, 15], "relative_view_max_deg": [15, 15],
        "relative_illumination_max_deg": None}


def two_views(second_x_deg: float):
    """One face seen from two positions: (θx, θy) = (0°, 60°) and (second_x_deg, 60°). At 60°
    about y a 20° turn about x moves the view direction by only 10.3°."""
    return grid_instance([[(0.0, 60.0)], [(second_x_deg, 60.0)]], [[(10.0, 10.0)]], [[0, 1], [1, 0]], thresholds=WIDE)


def test_a_pair_inside_the_vector_limit_but_past_the_per_axis_one_earns_once():
    inst = two_views(20.0)  # vector angle 10.3° ∈ [5°, 15°], θx differs by 20° > 15°
    plan = plan_from_dict({"stops": [{"division": 0, "position": 0, "faces": [0]},
                                     {"division": 0, "position": 1, "faces": [0]}]}, inst)
    score = score_plan(inst, plan)
    assert score.J == 0.5 and score.stops[1].views[0].reason == "pair angle out of range"
    assert achievable_max(inst) == 0.5  # the same limit bounds the achievable value


def test_a_pair_within_both_limits_earns_the_cap():
    inst = two_views(12.0)  # θx differs by 12°, the vector angle ≈ 6.2°
    plan = plan_from_dict({"stops": [{"division": 0, "position": 0, "faces": [0]},
                                     {"division": 0, "position": 1, "faces": [0]}]}, inst)
    assert score_plan(inst, plan).J == 1.0 and achievable_max(inst) == 1.0
