"""An instance's `dist` must obey the triangle inequality, or say it is taken as given.

The issue's case: with dist[0][1] = 100 m but a 20 m way through position 2, `exact`
reported OPTIMAL for a plan that drove the long leg, while a plan stopping at position 2
(imaging nothing) on the way was better. Such a table is now refused on load.
"""

from __future__ import annotations

import numpy as np
import pytest

from pvt_app.errors import InputError
from pvt_app.optwind.instance import instance_from_dict
from pvt_app.optwind.plan import Plan, Stop
from pvt_app.optwind.value import score_plan
from pvt_app.testing import optw_instance

# position 0 = start/end, 1 = the scoring node far away by the direct leg, 2 = a waypoint
NON_METRIC = [[0.0, 100.0, 10.0], [10.0, 0.0, 10.0], [10.0, 10.0, 0.0]]


def _doc(dist):
    inst = optw_instance([[0.0, 1.0, 1.0], [1.0, 0.0, 1.0], [1.0, 1.0, 0.0]],
                         [(1, 0.0, 60.0, 0.0, 5.0)], end=0, time_budget_s=60.0)
    doc = inst.to_json()
    doc["positions"]["dist"] = dist
    return doc


def test_a_shorter_way_round_is_refused_naming_the_pair_and_the_way():
    with pytest.raises(InputError) as err:
        instance_from_dict(_doc(NON_METRIC), "hand.json")
    text = str(err.value)
    assert "hand.json" in text
    assert "dist[0][1] = 100 is longer than the way through position 2" in text
    assert "dist[0][2] + dist[2][1] = 20" in text
    assert "\n" not in text


def test_as_given_keeps_the_table_and_a_waypoint_then_beats_the_direct_leg():
    # why "check" is the default: with the table as given, stopping at position 2 and
    # imaging nothing is the only way to reach node 0 in its window
    nodes = optw_instance([[0.0, 1.0, 1.0], [1.0, 0.0, 1.0], [1.0, 1.0, 0.0]],
                          [(1, 0.0, 60.0, 0.0, 5.0), (2, 0.0, 60.0, 0.0, 1.0)],
                          end=0, time_budget_s=100.0).to_json()
    doc = _doc(NON_METRIC)
    doc["nodes"], doc["faces"] = nodes["nodes"], nodes["faces"]
    doc["rover"]["time_budget_s"] = 100.0
    doc["positions"]["triangle_inequality"] = "as-given"
    inst = instance_from_dict(doc)
    direct = score_plan(inst, Plan((Stop(0, (0,)),)))
    via = score_plan(inst, Plan((Stop(1, ()), Stop(0, (0,)))))
    assert not direct.feasible and "after its window closes" in (direct.violation or "")
    assert via.feasible and via.J == 5.0


def test_float_noise_in_shortest_paths_is_accepted():
    a, b = 17.428860027067383, 27.9335967075039
    dist = [[0.0, a + b + 1e-12, a], [a + b, 0.0, b], [a, b, 0.0]]
    assert instance_from_dict(_doc(dist)).dist[0, 1] == pytest.approx(a + b)


def test_unreachable_pairs_do_not_count_as_a_shorter_way():
    dist = [[0.0, None, 10.0], [None, 0.0, 10.0], [10.0, 10.0, 0.0]]
    inst = instance_from_dict(_doc(dist))  # null is no distance: nothing to compare, not refused
    assert np.isinf(inst.dist[0, 1]) and inst.dist[0, 2] == 10.0


def test_the_default_leaves_the_content_hash_as_before():
    doc = _doc([[0.0, 1.0, 1.0], [1.0, 0.0, 1.0], [1.0, 1.0, 0.0]])
    given = dict(doc, positions=dict(doc["positions"], triangle_inequality="as-given"))
    assert instance_from_dict(doc).hash != instance_from_dict(given).hash
    assert instance_from_dict(doc).hash == instance_from_dict(
        dict(doc, positions=dict(doc["positions"], triangle_inequality="check"))).hash
