"""The planner supervisor: a planner plugin is code pvt does not control, so it is run where
it cannot hurt the result or outlive its limit.

- It plans on its own copy of the instance; the plan is checked and scored against the
  caller's, so a planner that zeroes `instance.dist` is judged on the real distances.
- The time limit is enforced: past it (or after the user cancels) `cancelled()` answers
  True; a planner that has not returned `grace_s` later is stopped hard. In a thread that
  means it is abandoned (a daemon thread, gone when the command exits) and the run is a
  plugin fault; `isolation="process"` runs it in a plain subprocess that is killed instead.
- Whatever the planner does — raise, call sys.exit, return garbage or nodes out of range —
  becomes a PluginFault naming it (exit 4). PlanError (found nothing) and InputError (a bad
  option) pass through: they are the planner's answers, not faults.
"""

from __future__ import annotations

import copy
import math
import threading
import time
from collections.abc import Callable
from typing import Any

from pvt_app.errors import InputError, PlanError, PluginFault
from pvt_app.optwind.instance import Instance
from pvt_app.optwind.plan import Plan, Stop

GRACE_S = 3.0  # how long a planner may take to stop after being asked
#: the child's result line starts with this (planning/child.py; kept here, as the child
#: imports the planner runner, which imports this module)
MARK = "pvt-planner-result: "
POLL_S = 0.05


class _Outcome:
    def __init__(self) -> None:
        self.value: Any = None
        self.error: BaseException | None = None
        self.done = threading.Event()


Call = Callable[[Instance, Callable[[], bool]], Any]


def _call(outcome: _Outcome, plan: Call, inst: Instance, should_stop: Callable[[], bool]) -> None:
    try:
        outcome.value = plan(inst, should_stop)
    except BaseException as exc:  # noqa: BLE001 — SystemExit too: the supervisor judges it
        outcome.error = exc
    finally:
        outcome.done.set()


def supervise(label: str, plan: Call, inst: Instance, *, time_limit_s: float | None,
              cancelled: Callable[[], bool] | None, grace_s: float = GRACE_S) -> Plan:
    """Run `plan(copy of inst, should_stop)` in a thread under the rules above and return
    the checked plan; `should_stop` (the planner's `cancelled`) covers limit and user."""
    started = time.monotonic()
    asked: list[float] = []  # when the planner was first told to stop

    def should_stop() -> bool:
        over = time_limit_s is not None and time.monotonic() - started >= time_limit_s
        if over or (cancelled is not None and cancelled()):
            if not asked:
                asked.append(time.monotonic())
            return True
        return False

    outcome = _Outcome()
    worker = threading.Thread(target=_call, args=(outcome, plan, copy.deepcopy(inst), should_stop),
                              name=f"planner {label}", daemon=True)
    worker.start()
    while not outcome.done.wait(POLL_S):
        should_stop()
        if asked and time.monotonic() - asked[0] > grace_s:
            raise PluginFault("planner", label, f"did not stop within {grace_s:g} s of being asked "
                              f"(time limit {time_limit_s} s); stopped hard, no plan")
    return check_plan(label, outcome, inst)


def check_plan(label: str, outcome: _Outcome, inst: Instance) -> Plan:
    """The planner's answer as a Plan valid for `inst`, or a PluginFault saying why not."""
    if outcome.error is not None:
        exc = outcome.error
        if isinstance(exc, InputError | PlanError):
            raise exc
        if isinstance(exc, KeyboardInterrupt):
            raise exc
        if isinstance(exc, SystemExit):
            raise PluginFault("planner", label, f"called sys.exit({exc.code!r}) instead of returning a plan")
        raise PluginFault("planner", label, f"raised {type(exc).__name__}: {str(exc)[:200]}") from exc
    return validate_plan(label, outcome.value, inst)


def validate_plan(label: str, plan: Any, inst: Instance) -> Plan:
    if not isinstance(plan, Plan):
        raise PluginFault("planner", label, f"returned {type(plan).__name__}, not a Plan")
    if not isinstance(plan.stops, tuple | list):
        raise PluginFault("planner", label, f"returned a plan whose stops are a {type(plan.stops).__name__}")
    n_nodes, n_faces = len(inst.nodes), inst.n_faces
    for i, stop in enumerate(plan.stops):
        if not isinstance(stop, Stop):
            raise PluginFault("planner", label, f"stop {i} is a {type(stop).__name__}, not a Stop")
        if not _index(stop.node, n_nodes):
            raise PluginFault("planner", label, f"stop {i}: node {str(stop.node)[:30]} is not a node index 0..{n_nodes - 1}")
        if not isinstance(stop.faces, tuple | list):
            raise PluginFault("planner", label, f"stop {i}: faces is a {type(stop.faces).__name__}")
        for face in stop.faces:
            if not _index(face, n_faces):
                raise PluginFault("planner", label, f"stop {i}: face {str(face)[:30]} is not a face index 0..{n_faces - 1}")
    return Plan(tuple(Stop(int(s.node), tuple(int(f) for f in s.faces), bool(s.locked)) for s in plan.stops),
                plan.planner, plan.instance_hash, dict(plan.meta) if isinstance(plan.meta, dict) else {})


def _index(value: Any, n: int) -> bool:
    import numpy as np

    return isinstance(value, int | np.integer) and not isinstance(value, bool) and 0 <= int(value) < n


def check_score(label: str, score: Any) -> None:
    """A score with NaN or infinite numbers means the plan or instance is broken."""
    for name in ("J", "expected_J"):  # path_length_m may be inf: an unreachable end
        number = getattr(score, name, None)
        if isinstance(number, float) and not math.isfinite(number):
            raise PluginFault("planner", label, f"its plan scores {name} = {number}")


def supervise_process(label: str, spec_text: str, inst: Instance, *, seed: int, time_limit_s: float | None,
                      cancelled: Callable[[], bool] | None, locked: tuple[Stop, ...] = (),
                      plugins: tuple[str, ...] = (), grace_s: float = GRACE_S) -> Plan:
    """The planner in a plain child process (planning/child.py): asked to stop by SIGTERM,
    killed `grace_s` later. Not a multiprocessing child: a Dask worker may start it too."""
    import json
    import signal
    import subprocess
    import sys


    request = {"planner": spec_text, "instance": inst.to_json(), "seed": seed, "time_limit_s": time_limit_s,
               "locked": [[s.node, list(s.faces), s.locked] for s in locked], "plugins": list(plugins)}
    # The child starts with SIGTERM blocked (a mask survives exec) and unblocks it once its
    # handler is in place: a stop asked for while it is still importing is not a kill.
    signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGTERM})
    try:
        proc = subprocess.Popen([sys.executable, "-m", "pvt_app.planning.child"], stdin=subprocess.PIPE,
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)
    finally:
        signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGTERM})
    started, asked = time.monotonic(), None
    pending: str | None = json.dumps(request)
    try:
        while True:
            try:
                out, err = proc.communicate(pending, timeout=POLL_S)
                break
            except subprocess.TimeoutExpired:
                pending = None
            over = time_limit_s is not None and time.monotonic() - started >= time_limit_s
            if asked is None and (over or (cancelled is not None and cancelled())):
                asked = time.monotonic()
                proc.send_signal(signal.SIGTERM)
            if asked is not None and time.monotonic() - asked > grace_s:
                proc.kill()
                proc.communicate()
                raise PluginFault("planner", label, f"did not stop within {grace_s:g} s of being asked "
                                  f"(time limit {time_limit_s} s); its process was killed, no plan")
    except BaseException:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
        raise
    return _child_result(label, out, err, proc.returncode, inst)


def _child_result(label: str, out: str, err: str, code: int, inst: Instance) -> Plan:
    import json

    lines = [line[len(MARK):] for line in out.splitlines() if line.startswith(MARK)]
    if not lines:
        why = err.strip().splitlines()[-1][:200] if err.strip() else "no output"
        raise PluginFault("planner", label, f"its process ended (exit {code}) without a plan: {why}")
    doc = json.loads(lines[-1])
    if "error" in doc:
        if doc["error"] == "InputError":
            raise InputError(None, f"planner {label!r}", doc["message"])
        if doc["error"] == "PlanError":
            raise PlanError(doc["message"])
        raise PluginFault("planner", label, doc["message"])
    try:
        stops = tuple(Stop(n, tuple(f), bool(lk)) for n, f, lk in doc["stops"])
    except (TypeError, ValueError):
        raise PluginFault("planner", label, "returned stops that are not (node, faces, locked)") from None
    return validate_plan(label, Plan(stops, None, None, doc.get("meta") or {}), inst)
