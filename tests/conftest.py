from __future__ import annotations

import signal
from pathlib import Path

import pytest

# A test run started in the background (`pytest &`, some CI runners) inherits SIGINT as
# ignored, and so would every `pvt` it starts: the Ctrl-C tests would then test nothing
# but the ignore. Restore Python's handler; children started from here get the default.
if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
    signal.signal(signal.SIGINT, signal.default_int_handler)

ROOT = Path(__file__).resolve().parents[1]
SITES = ROOT / "sites"


@pytest.fixture
def sites_dir() -> Path:
    return SITES


@pytest.fixture(scope="session")
def simple_pit_planned():
    """(world, instance, greedy plan, its score) for simple-pit, built once per test run."""
    from pvt_app.planning.run import run_planner
    from pvt_app.site import load_site
    from pvt_app.world import build_world
    from pvt_app.world.instance import world_instance

    world = build_world(load_site("simple-pit"))
    inst = world_instance(world)
    result = run_planner("greedy", inst, time_limit_s=30)
    return world, inst, result.plan, result.score
