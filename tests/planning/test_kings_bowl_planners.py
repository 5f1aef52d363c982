"""King's Bowl (§7.1, SPICE sun) plans with every built-in planner, with short limits.

pddl runs LPG (temporal encoding) with 30 s: the default Fast Downward (discrete encoding)
did not solve even the greedy-seeded goals within 60 s on this instance (40 faces,
18 positions, 6 divisions) on a loaded 2-core machine; LPG did within 15 s."""

from __future__ import annotations

import pytest

from pvt_app.planning.run import run_planner
from pvt_app.site import load_site
from pvt_app.world import build_world
from pvt_app.world.instance import world_instance

BUILT_IN = {"greedy": "greedy", "tointrep": "tointrep", "exact": "exact:workers=1",
            "pddl": "pddl:engine=lpg", "ils": "ils:iterations=200"}


@pytest.fixture(scope="module")
def kings_bowl():
    return world_instance(build_world(load_site("kings-bowl")))


@pytest.mark.parametrize("name", sorted(BUILT_IN))
def test_kings_bowl_plans_with_every_built_in_planner(name, kings_bowl):
    result = run_planner(BUILT_IN[name], kings_bowl, time_limit_s=30 if name == "pddl" else 10, seed=1)
    assert result.score.feasible, result.score.violation
    assert 0.0 < result.score.J <= result.score.J_max + 1e-9
