"""Run one planner on one instance and score what it returns with the one value function."""

from __future__ import annotations

import os
import time
from collections.abc import Callable
from dataclasses import dataclass, replace
from types import ModuleType
from typing import Any

from pvt_app.errors import InputError
from pvt_app.optwind.contract import Option, PlannerPlugin, PlanRequest
from pvt_app.optwind.instance import Instance, instance_from_dict
from pvt_app.optwind.plan import Plan, Stop
from pvt_app.optwind.value import PlanScore, score_plan
from pvt_app.planning.supervisor import check_score, supervise, supervise_process
from pvt_app.plugins import PLANNERS, PluginHost, default_host


@dataclass(frozen=True)
class PlannerSpec:
    """A planner named on the command line: `tointrep:failure-rate`, `ils:iterations=5000`."""

    label: str
    name: str
    options: dict[str, Any]


def parse_spec(text: str, host: PluginHost | None = None) -> tuple[PlannerSpec, PlannerPlugin]:
    host = host or default_host()
    name, *parts = text.strip().split(":")
    planner = host.one(PLANNERS, name, None, f"planner {text!r}")
    declared = {o.name: o for o in planner.options}
    options: dict[str, Any] = {}
    for part in parts:
        key, eq, raw = part.partition("=")
        key = key.strip().replace("-", "_")
        if key not in declared:
            known = ", ".join(sorted(declared)) or "none"
            raise InputError(None, f"planner {text!r}", f"unknown option {key!r} for {name}; options: {known}")
        option = declared[key]
        if not eq:
            if option.type is not bool:
                raise InputError(None, f"planner {text!r}", f"option {key} needs a value ({key}=…)")
            raw = "true"
        options[key] = convert_option(option, raw, text)
    return PlannerSpec(text.strip(), name, options), planner


def convert_option(option: Option, raw: Any, where: str) -> Any:
    """Check one option value against its declaration; InputError says what was expected."""
    try:
        if option.type is bool:
            value: Any = raw if isinstance(raw, bool) else {"true": True, "1": True, "yes": True,
                                                            "false": False, "0": False, "no": False}[str(raw).lower()]
        else:
            value = option.type(raw)
    except (KeyError, ValueError, TypeError):
        raise InputError(None, f"planner {where!r}", f"option {option.name}: expected {option.type.__name__}, got {raw!r}") from None
    if option.minimum is not None and value < option.minimum:
        raise InputError(None, f"planner {where!r}", f"option {option.name}: expected ≥ {option.minimum}, got {value}")
    if option.maximum is not None and value > option.maximum:
        raise InputError(None, f"planner {where!r}", f"option {option.name}: expected ≤ {option.maximum}, got {value}")
    if option.choices is not None and value not in option.choices:
        raise InputError(None, f"planner {where!r}", f"option {option.name}: expected one of {', '.join(option.choices)}, got {value!r}")
    return value


def with_defaults(planner: PlannerPlugin, options: dict[str, Any]) -> dict[str, Any]:
    return {**{o.name: o.default for o in planner.options}, **options}


def with_start(inst: Instance, start: int | None) -> Instance:
    """The same instance starting at another position (the plan hash changes with it)."""
    if start is None or start == inst.spec.positions.start:
        return inst
    if not 0 <= start < inst.n_positions:
        raise InputError(None, "--start", f"expected a position index < {inst.n_positions}, got {start}")
    doc = inst.to_json()
    doc["positions"]["start"] = start
    return instance_from_dict(doc, f"{inst.source} (start {start})")


@dataclass(frozen=True)
class PlanResult:
    label: str
    start: int
    plan: Plan
    score: PlanScore
    seconds: float
    instance: Instance


def run_planner(
    spec: str | PlannerSpec,
    inst: Instance,
    *,
    start: int | None = None,
    seed: int = 0,
    time_limit_s: float | None = None,
    locked: tuple[Stop, ...] = (),
    progress: Callable[[float, str], None] | None = None,
    cancelled: Callable[[], bool] | None = None,
    host: PluginHost | None = None,
    isolation: str | None = None,
) -> PlanResult:
    """Plan under the supervisor (planning/supervisor.py), then score with `score_plan`. A
    planner that raises, overruns or returns garbage is a PluginFault naming it. `isolation`
    'process' (default: $PVT_PLANNER_ISOLATION, else 'thread') runs it in a child process
    that is killed if it ignores its limit; in a thread it is abandoned instead."""
    isolation = isolation or os.environ.get("PVT_PLANNER_ISOLATION", "thread")
    host = host or default_host()
    if isinstance(spec, str):
        spec, planner = parse_spec(spec, host)
    else:
        planner = host.one(PLANNERS, spec.name)
    inst = with_start(inst, start)
    options = with_defaults(planner, spec.options)
    planners = host.planners()  # the calling host's, for planners that start from another

    def call(copy: Instance, should_stop: Callable[[], bool]) -> Any:
        request = PlanRequest(options, copy.spec.positions.start, seed, time_limit_s, progress, should_stop, locked,
                              planners)
        return planner.plan(copy, request)

    clock = time.perf_counter()
    if isolation == "process":
        extra = tuple(m.__name__ for m in host.extra if isinstance(m, ModuleType))
        plan = supervise_process(spec.label, spec.label, inst, seed=seed, time_limit_s=time_limit_s,
                                 cancelled=cancelled, locked=locked, plugins=extra)
    else:
        plan = supervise(spec.label, call, inst, time_limit_s=time_limit_s, cancelled=cancelled)
    seconds = time.perf_counter() - clock
    plan = replace(plan, planner=spec.label, instance_hash=inst.hash)
    score = score_plan(inst, plan)  # the caller's instance: the planner's copy may be changed
    check_score(spec.label, score)
    return PlanResult(spec.label, inst.spec.positions.start, plan, score, seconds, inst)
