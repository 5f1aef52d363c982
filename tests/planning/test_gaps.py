"""Every plan shown with its gap to the best bound known: `pvt compare`, `pvt plan --json`."""

from __future__ import annotations

import json

import pytest

from pvt_app.cli import main
from pvt_app.optwind.bounds import Bound
from pvt_app.planning.compare import compare, rows_text
from pvt_app.planning.gaps import bound_fields, tighten
from pvt_app.testing import grid_instance
from tests.optwind.test_bounds import brute_force_optimum, random_grid


def test_compare_rows_carry_the_bound_and_each_plans_gap():
    inst = random_grid(6)  # routing-free 1.0 J, optimum 0.5 J (tests/optwind/test_bounds.py)
    rows = compare(inst, ["greedy", "ils:iterations=30", "exact"], [None], time_limit_s=10)
    optimum = brute_force_optimum(inst, 3)
    for row in rows:
        assert row["bound_J"] == pytest.approx(optimum)
        assert row["bound_pct"] >= row["value_pct"] - 1e-9
        assert row["gap_pct"] == pytest.approx(100.0 * (row["bound_J"] - row["J"]) / row["bound_J"])
    assert min(r["gap_pct"] for r in rows) == pytest.approx(0.0)
    head = rows_text(rows).splitlines()[0]
    assert "bound %" in head and "gap %" in head


def test_plan_json_has_score_bound_and_gap(capsys):
    assert main(["plan", "simple-pit", "--planner", "greedy", "--json"]) == 0
    score = json.loads(capsys.readouterr().out)["score"]
    # greedy's 90 % against the routing-free 100 % (simple-pit's optimum, exact proves it)
    assert score["bound"] == pytest.approx(100.0) and score["bound_source"] == "routing-free"
    assert score["gap_pct"] == pytest.approx(100.0 * (score["bound_J"] - score["J"]) / score["bound_J"])
    assert score["gap_pct"] == pytest.approx(10.0)


def test_a_planners_proven_bound_tightens_the_one_known():
    inst = grid_instance([[(0.0, 0.0)], [(30.0, 0.0)]], [[(0.0, 10.0)]], [[0.0, 5.0], [5.0, 0.0]])
    loose = tighten(inst, 0.0, "greedy", None)
    tight = tighten(inst, 0.0, "exact", {"bound_J": loose.J - 0.5})
    assert pytest.approx(loose.J - 0.5) == tight.J and tight.source == "exact"
    assert bound_fields(inst, tight.J, Bound(tight.J, "x"))["gap_pct"] == 0.0
