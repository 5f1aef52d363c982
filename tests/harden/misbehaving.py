"""Planner plugins that misbehave in each way the supervisor must contain."""

from __future__ import annotations

import sys
import time

from pvt_app.hookspecs import Register, hookimpl
from pvt_app.optwind.contract import PlanRequest
from pvt_app.optwind.instance import Instance
from pvt_app.optwind.plan import Plan, Stop


class _Base:
    description = "misbehaving test planner"
    options = ()


class IgnoresCancel(_Base):
    name = "ignores-cancel"

    def plan(self, instance: Instance, request: PlanRequest) -> Plan:
        print("planning", flush=True)  # a test waits for this before pressing Ctrl-C
        time.sleep(60)
        return Plan(())


class Exits(_Base):
    name = "exits"

    def plan(self, instance: Instance, request: PlanRequest) -> Plan:
        sys.exit(0)


class NodeMinusOne(_Base):
    name = "node-minus-one"

    def plan(self, instance: Instance, request: PlanRequest) -> Plan:
        return Plan((Stop(-1, (0,)),))


class NodeMillion(_Base):
    name = "node-million"

    def plan(self, instance: Instance, request: PlanRequest) -> Plan:
        return Plan((Stop(10**6, (0,)),))


class Garbage(_Base):
    name = "garbage"

    def plan(self, instance: Instance, request: PlanRequest) -> Plan:
        return {"stops": "lots"}  # type: ignore[return-value]


class ZeroesDist(_Base):
    """Visits the start and two far positions after making every distance zero."""

    name = "zeroes-dist"

    def plan(self, instance: Instance, request: PlanRequest) -> Plan:
        instance.dist[:] = 0.0
        start = instance.spec.positions.start
        stops = [Stop(instance.node_index(0, p), ()) for p in (start, (start + 3) % instance.n_positions)]
        return Plan(tuple(stops))


class Raises(_Base):
    name = "raises"

    def plan(self, instance: Instance, request: PlanRequest) -> Plan:
        raise ZeroDivisionError("oops")


ALL = (IgnoresCancel(), Exits(), NodeMinusOne(), NodeMillion(), Garbage(), ZeroesDist(), Raises())


@hookimpl
def pvt_register_planners(register: Register) -> None:  # type: ignore[type-arg]
    for planner in ALL:
        register(planner)


PLUGIN = sys.modules[__name__]
