"""The planner supervisor: each misbehaving planner ends as a plugin fault naming it
(exit 4), a planner cannot change what it is judged by, the time limit holds."""

from __future__ import annotations

import time

import pytest

from pvt_app import boundary
from pvt_app.errors import PluginFault
from pvt_app.planning.run import run_planner
from pvt_app.plugins import PluginHost
from tests.harden import misbehaving


@pytest.fixture(scope="module")
def host():
    return PluginHost(extra=(misbehaving.PLUGIN,))


@pytest.fixture(scope="module")
def inst():
    from pvt_app.site import load_site
    from pvt_app.world import build_world
    from pvt_app.world.instance import world_instance

    return world_instance(build_world(load_site("simple-pit")))


@pytest.mark.parametrize(("name", "says"), [
    ("exits", "called sys.exit(0)"),
    ("node-minus-one", "node -1 is not a node index 0..29"),
    ("node-million", "node 1000000 is not a node index 0..29"),
    ("garbage", "returned dict, not a Plan"),
    ("raises", "raised ZeroDivisionError: oops"),
])
@pytest.mark.parametrize("isolation", ["thread", "process"])
def test_a_misbehaving_planner_is_a_plugin_fault_naming_it(host, inst, name, says, isolation):
    with pytest.raises(PluginFault) as caught:
        run_planner(name, inst, host=host, time_limit_s=5, isolation=isolation)
    code, line = boundary.classify(caught.value)
    assert code == boundary.PLUGIN_FAULT == 4
    assert line.startswith(f"plugin fault: planner {name!r}: ") and says in line


@pytest.mark.parametrize("isolation", ["thread", "process"])
def test_a_planner_that_ignores_the_limit_is_stopped(host, inst, isolation):
    clock = time.monotonic()
    with pytest.raises(PluginFault, match="'ignores-cancel': did not stop within"):
        run_planner("ignores-cancel", inst, host=host, time_limit_s=0.5, isolation=isolation)
    assert time.monotonic() - clock < 30  # it sleeps 60 s: it was not waited for


def test_in_a_process_the_planner_is_killed(host, inst):
    import subprocess

    before = set(_children())
    with pytest.raises(PluginFault, match="its process was killed"):
        run_planner("ignores-cancel", inst, host=host, cancelled=lambda: True, isolation="process")
    assert set(_children()) <= before  # no planner process left behind
    assert subprocess.run(["true"]).returncode == 0


def _children() -> list[int]:
    import os
    from pathlib import Path

    me = str(os.getpid())
    out = []
    for status in Path("/proc").glob("[0-9]*/status"):
        try:
            fields = dict(line.split(":\t", 1) for line in status.read_text().splitlines() if ":\t" in line)
        except OSError:
            continue
        if fields.get("PPid", "").strip() == me and fields.get("State", "").strip()[:1] != "Z":
            out.append(int(status.parent.name))
    return out


@pytest.mark.parametrize("isolation", ["thread", "process"])
def test_a_good_planner_gives_the_same_plan_either_way(inst, isolation):
    result = run_planner("greedy", inst, time_limit_s=30, isolation=isolation)
    assert result.plan.stops == run_planner("greedy", inst, time_limit_s=30).plan.stops
    assert result.score.feasible


def test_a_planner_that_ignores_a_cancel_is_stopped(host, inst):
    with pytest.raises(PluginFault, match="did not stop"):
        run_planner("ignores-cancel", inst, host=host, cancelled=lambda: True)


@pytest.mark.parametrize("isolation", ["thread", "process"])
def test_zeroing_the_distances_does_not_change_the_score(host, inst, isolation):
    before = inst.dist.copy()
    result = run_planner("zeroes-dist", inst, host=host, time_limit_s=5, isolation=isolation)
    assert (inst.dist == before).all()
    start = inst.spec.positions.start
    assert result.score.path_length_m == pytest.approx(before[start, (start + 3) % inst.n_positions])
    assert result.score.path_length_m > 100


def test_the_cli_exits_4_with_one_line(host, inst, tmp_path, monkeypatch, capsys):
    from pvt_app import cli, plugins
    from pvt_app.files.atomic import write_json_atomic

    monkeypatch.setattr(plugins, "_default", host)
    path = write_json_atomic(tmp_path / "i.optwind.json", inst.to_json())
    assert cli.main(["plan", str(path), "--planner", "exits", "-o", str(tmp_path / "p.json")]) == 4
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["pvt: plugin fault: planner 'exits': called sys.exit(0) instead of returning a plan"]
    assert not (tmp_path / "p.json").exists()
