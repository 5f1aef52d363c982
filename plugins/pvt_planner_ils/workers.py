"""Parallel restarts of the route search (`ils:workers=N`), inside the planner's own time
limit (DESIGN §12 allows a planner's own restarts).

The search's result depends much on where its route settles early (on the Cordeau `pr`
set two seeds differ by up to 5 % of the score), so N independent searches with seeds
seed, seed + 1, … and the best of their routes are worth more than one. Worker 0 runs in
this process; the others are plain subprocesses (`python -m pvt_planner_ils.workers`),
each given the instance as JSON in a file and a wall-clock deadline, answering with its
stops as JSON on stdout. Numpy's small arrays here hold the GIL, so threads would not help.
"""

from __future__ import annotations

import json
import random
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

from pvt_app.optwind.instance import Instance, instance_from_dict
from pvt_app.optwind.plan import Stop
from pvt_planner_ils.optw import additive_values
from pvt_planner_ils.optw_search import RouteSearch
from pvt_planner_ils.search import Budget, Objective

STOP_MARGIN_S = 0.25  # a worker stops this long before the deadline, to answer in time


def _job(inst: Instance, seed: int, objective: Objective, locked: tuple[Stop, ...],
         restart: int, iterations: int, deadline: float | None) -> dict[str, Any]:
    return {
        "instance": inst.to_json(), "seed": seed, "expected": objective.expected,
        "locked": [[s.node, list(s.faces)] for s in locked], "restart": restart,
        "iterations": iterations, "deadline": deadline,
    }


def start_workers(inst: Instance, seeds: list[int], objective: Objective, locked: tuple[Stop, ...],
                  restart: int, iterations: int, deadline: float | None,
                  folder: Path) -> list[subprocess.Popen]:
    """One subprocess per seed; each reads its job from a file in `folder` (a pipe would
    block this process until the worker has imported numpy)."""
    procs = []
    for seed in seeds:
        job = folder / f"job-{seed}.json"
        job.write_text(json.dumps(_job(inst, seed, objective, locked, restart, iterations, deadline)))
        procs.append(subprocess.Popen([sys.executable, "-m", "pvt_planner_ils.workers", str(job)],
                                      stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                                      stderr=subprocess.DEVNULL, text=True))
    return procs


def collect(procs: list[subprocess.Popen], grace_s: float | None) -> list[tuple[Stop, ...]]:
    """The stops of every worker that answered within `grace_s` (None: wait for each; an
    iteration-bounded run ends by itself). A worker that did not answer, or failed, is left
    out: worker 0's own result always stands."""
    found = []
    until = None if grace_s is None else time.monotonic() + grace_s
    for proc in procs:
        try:
            wait = None if until is None else max(0.0, until - time.monotonic())
            out, _ = proc.communicate(timeout=wait)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.communicate()
            continue
        if proc.returncode == 0 and out:
            found.append(tuple(Stop(int(n), tuple(f), locked=bool(lk)) for n, f, lk in json.loads(out)))
    return found


def stop_workers(procs: list[subprocess.Popen]) -> None:
    for proc in procs:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()


def _run(job: dict[str, Any]) -> list[list[Any]]:
    inst = instance_from_dict(job["instance"], "<ils worker>")
    values = additive_values(inst)
    assert values is not None, "workers run the route model only"
    locked = tuple(Stop(int(n), tuple(f), locked=True) for n, f in job["locked"])
    deadline = job["deadline"]
    seconds = None if deadline is None else max(0.0, deadline - time.time() - STOP_MARGIN_S)
    budget = Budget.of(int(job["iterations"]), seconds, None, None)
    search = RouteSearch(inst, values, Objective(expected=bool(job["expected"])), random.Random(job["seed"]),
                         locked, int(job["restart"]))
    return [[s.node, list(s.faces), s.locked] for s in search.run(budget)]


def main() -> None:
    json.dump(_run(json.loads(Path(sys.argv[1]).read_text())), sys.stdout)


if __name__ == "__main__":
    main()
