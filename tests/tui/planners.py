"""Tiny planner plugins for tests: one that raises, one that waits to be cancelled, one that
ignores the cancel. Registered through a PluginHost(extra=...), as a third party would be."""

from __future__ import annotations

import sys
import time

from pvt_app.hookspecs import Register, hookimpl
from pvt_app.optwind.contract import Option, PlanRequest
from pvt_app.optwind.instance import Instance
from pvt_app.optwind.plan import Plan, Stop


class Exploding:
    name = "exploding"
    description = "raises at once (test planner)"
    options = (Option("message", str, "boom", "what to raise"),)

    def plan(self, instance: Instance, request: PlanRequest) -> Plan:
        raise RuntimeError(request.options["message"])


class Patient:
    """Returns a one-stop plan once cancelled (or after 30 s)."""

    name = "patient"
    description = "works until cancelled, then returns its best plan (test planner)"
    options = ()

    def plan(self, instance: Instance, request: PlanRequest) -> Plan:
        deadline = time.perf_counter() + 30
        while time.perf_counter() < deadline and not (request.cancelled and request.cancelled()):
            if request.progress:
                request.progress(0.0, "thinking")
            time.sleep(0.01)
        return Plan((Stop(instance.node_index(0, instance.spec.positions.start), ()),))


class Stubborn:
    """Ignores the cancel: only a hard stop ends it."""

    name = "stubborn"
    description = "never returns (test planner)"
    options = ()

    def plan(self, instance: Instance, request: PlanRequest) -> Plan:
        time.sleep(60)
        return Plan(())


@hookimpl
def pvt_register_planners(register: Register) -> None:  # type: ignore[type-arg]
    for planner in (Exploding(), Patient(), Stubborn()):
        register(planner)


PLUGIN = sys.modules[__name__]
