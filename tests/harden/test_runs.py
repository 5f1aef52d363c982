"""Interrupted runs: Ctrl-C leaves `interrupted`, a killed run reads as interrupted, both
resume from the last captured picture to the same pictures a whole run takes; --overwrite
moves the old run aside."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from pvt_app.cli import main
from pvt_app.rover.runlog import read_run
from pvt_app.rover.runstate import image_problem

FAST = ["--pixels", "96x72", "--workers", "1", "--option", "detail=0.25", "-q"]


@pytest.fixture(autouse=True)
def _truth_cache(tmp_path_factory: pytest.TempPathFactory, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path_factory.getbasetemp() / "cache"))


@pytest.fixture(scope="module")
def plan_path(tmp_path_factory: pytest.TempPathFactory) -> Path:
    from pvt_app.files.atomic import write_json_atomic
    from pvt_app.optwind.plan import plan_to_dict
    from pvt_app.planning.run import run_planner
    from pvt_app.site import load_site
    from pvt_app.world import build_world
    from pvt_app.world.instance import world_instance

    inst = world_instance(build_world(load_site("simple-pit")))
    plan = run_planner("greedy", inst).plan
    return write_json_atomic(tmp_path_factory.mktemp("plan") / "greedy.json", plan_to_dict(plan, inst))


# The run in a child process whose simulated camera takes 0.3 s more per picture, so that
# there is time to stop it between two pictures (the test wraps the driver; pvt has no hook).
SLOW_RUN = """
import signal, sys, time
signal.signal(signal.SIGINT, signal.default_int_handler)  # as at a terminal, even if our parent ignores it
from pvt_rover_sim.driver import SimDriver
from pvt_app.cli import main
capture = SimDriver.capture
def slow(self, view):
    time.sleep(0.3)
    return capture(self, view)
SimDriver.capture = slow
sys.exit(main(sys.argv[1:]))
"""


def _simulate_cmd(plan: Path, out: Path, *extra: str) -> list[str]:
    return [sys.executable, "-c", SLOW_RUN, "simulate", str(plan), "--site", "simple-pit",
            "-o", str(out), *FAST, *extra]


def _stop_after_images(cmd: list[str], out: Path, sig: int) -> subprocess.CompletedProcess[str]:
    """Start a run, wait for two pictures in its log, send `sig`."""
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    log = out / "capture.jsonl"
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and proc.poll() is None:
        if log.is_file() and log.read_text().count('"capture"') >= 2:
            break
        time.sleep(0.02)
    assert proc.poll() is None, proc.communicate()
    proc.send_signal(sig)
    stdout, stderr = proc.communicate(timeout=60)
    return subprocess.CompletedProcess(cmd, proc.returncode, stdout, stderr)


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGKILL])
def test_a_stopped_run_resumes_to_the_whole_run(plan_path: Path, tmp_path: Path, sig: int) -> None:
    whole = tmp_path / "whole"
    assert main(["simulate", str(plan_path), "--site", "simple-pit", "-o", str(whole), *FAST]) == 0
    out = tmp_path / "run"
    done = _stop_after_images(_simulate_cmd(plan_path, out), out, sig)
    if sig == signal.SIGINT:
        assert done.returncode == 130
        assert done.stderr.strip().splitlines()[-1] == "pvt: interrupted"
        assert "Traceback" not in done.stderr
        assert json.loads((out / "run.json").read_text())["status"] == "interrupted"
    else:
        assert done.returncode == -signal.SIGKILL
        assert json.loads((out / "run.json").read_text())["status"] == "running"
        assert read_run(out).meta["status"] == "interrupted"  # its process is gone
    before = {p.name: p.read_bytes() for p in (out / "images").iterdir()}
    assert 2 <= len(before) < len(list((whole / "images").iterdir()))
    assert main(["simulate", str(plan_path), "--site", "simple-pit", "-o", str(out), *FAST, "--resume"]) == 0
    run, ref = read_run(out), read_run(whole)
    assert run.meta["status"] == "complete" and run.meta["images"] == ref.meta["images"]
    assert [(c["stop"], c["face"], c["image"]) for c in run.captures] == \
        [(c["stop"], c["face"], c["image"]) for c in ref.captures]
    for name, data in before.items():  # what was captured before the stop is kept as it was
        assert (out / "images" / name).read_bytes() == data
    for c in run.captures:
        assert image_problem(out / c["image"]) is None
    assert [line.split()[-1] for line in (out / "poses" / "images.txt").read_text().splitlines()[4::2]] == \
        [c["image"].removeprefix("images/") for c in run.captures]
    assert main(["simulate", str(plan_path), "--site", "simple-pit", "-o", str(out), *FAST, "--resume"]) == 2


def test_overwrite_moves_the_old_run_aside(plan_path: Path, tmp_path: Path) -> None:
    out = tmp_path / "run"
    args = ["simulate", str(plan_path), "--site", "simple-pit", "-o", str(out), *FAST]
    assert main(args) == 0
    first = sorted(p.name for p in (out / "images").iterdir())
    assert main(args) == 2  # a run is there: no silent replacement
    assert main([*args, "--overwrite"]) == 0
    assert sorted(p.name for p in (out / "previous" / "1" / "images").iterdir()) == first
    assert read_run(out).meta["status"] == "complete"
    assert main([*args, "--overwrite"]) == 0
    assert (out / "previous" / "2" / "run.json").is_file()
