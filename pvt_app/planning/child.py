"""One planner run in a plain child process (`python -m pvt_app.planning.child`), for the
supervisor's process isolation: a planner there can be killed when it ignores its limit.

Reads one JSON request on stdin; SIGTERM asks the planner to stop (its `cancelled()` turns
True). Writes one result line, prefixed with MARK, on stdout: the raw stops (checked by the
parent, not here) or what went wrong. Anything else the planner prints is passed through.
"""

from __future__ import annotations

import importlib
import json
import signal
import sys
from typing import Any


def _answer(doc: dict[str, Any]) -> None:
    from pvt_app.planning.supervisor import MARK

    print(MARK + json.dumps(doc), flush=True)


def _plan(request: dict[str, Any], stop: list[bool]) -> Any:
    from pvt_app.optwind.contract import PlanRequest
    from pvt_app.optwind.instance import instance_from_dict
    from pvt_app.optwind.plan import Stop
    from pvt_app.planning.run import parse_spec, with_defaults
    from pvt_app.plugins import PluginHost

    host = PluginHost(extra=tuple(importlib.import_module(m) for m in request["plugins"]))
    spec, planner = parse_spec(request["planner"], host)
    inst = instance_from_dict(request["instance"], "<supervisor>")
    locked = tuple(Stop(int(n), tuple(f), bool(lk)) for n, f, lk in request["locked"])
    plan_request = PlanRequest(with_defaults(planner, spec.options), inst.spec.positions.start, request["seed"],
                               request["time_limit_s"], None, lambda: stop[0], locked, host.planners())
    return planner.plan(inst, plan_request)


def main() -> int:
    stop = [False]
    signal.signal(signal.SIGTERM, lambda *_: stop.__setitem__(0, True))
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent owns Ctrl-C and tells us by SIGTERM
    signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGTERM})  # blocked by the parent until now
    from pvt_app.errors import InputError, PlanError
    from pvt_app.optwind.plan import Plan

    try:
        plan = _plan(json.loads(sys.stdin.read()), stop)
    except (InputError, PlanError) as exc:
        _answer({"error": type(exc).__name__, "message": getattr(exc, "message", None) or str(exc)})
        return 0
    except SystemExit as exc:
        _answer({"error": "SystemExit", "message": f"called sys.exit({exc.code!r}) instead of returning a plan"})
        return 0
    except BaseException as exc:  # noqa: BLE001 — reported to the supervisor, which judges it
        _answer({"error": "raised", "message": f"raised {type(exc).__name__}: {str(exc)[:200]}"})
        return 0
    if not isinstance(plan, Plan):
        _answer({"error": "garbage", "message": f"returned {type(plan).__name__}, not a Plan"})
        return 0
    try:
        stops = [[s.node, list(s.faces), s.locked] for s in plan.stops]
        _answer({"stops": json.loads(json.dumps(stops, default=repr)), "meta": json.loads(json.dumps(plan.meta, default=repr))})
    except Exception as exc:  # noqa: BLE001
        _answer({"error": "garbage", "message": f"returned a plan that cannot be read ({type(exc).__name__})"})
    return 0


if __name__ == "__main__":
    sys.exit(main())
