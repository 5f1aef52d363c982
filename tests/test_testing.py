"""pvt_app.testing: the hand-made instances plugin authors' tests build on."""

from __future__ import annotations

import math

import pytest

from pvt_app.optwind.instance import Node
from pvt_app.testing import optw_instance


def test_plain_optw_gives_each_node_a_face_worth_its_score():
    inst = optw_instance([[0, 4], [4, None]], [(1, 5, 20, 3, 6.0)], end=0, time_budget_s=50)
    doc = inst.to_json()
    assert [(f["step"], f["cap"]) for f in doc["faces"]] == [(6.0, 6.0)]
    assert doc["nodes"][0]["views"] == [{"face": 0, "score": 6.0, "view": None, "sun": None}]
    assert inst.nodes == [Node(position=1, open_s=5.0, close_s=20.0, service_s=3.0)]
    assert math.isinf(inst.dist[1, 1]) and inst.rover.time_budget_s == 50.0
    assert (inst.spec.positions.start, inst.spec.positions.end) == (0, 0)


def test_views_and_faces_go_together():
    with pytest.raises(TypeError, match="node 0: expected a list of views"):
        optw_instance([[0]], [(0, 0, 1, None, 1.0)], faces=[{}])
    with pytest.raises(TypeError, match="node 0: expected a score"):
        optw_instance([[0]], [(0, 0, 1, None, [{"face": 0, "score": 1}])])
