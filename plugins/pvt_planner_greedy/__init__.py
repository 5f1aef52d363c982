"""The greedy planner of thesis §7.1: at each step go to the reachable node with the largest
immediate gain and take every view there that adds value."""

from __future__ import annotations

import numpy as np

from pvt_app.hookspecs import Register, hookimpl
from pvt_app.optwind.contract import Option, PlannerPlugin, PlanRequest
from pvt_app.optwind.instance import Instance
from pvt_app.optwind.plan import Plan, Stop
from pvt_app.optwind.schedule import can_finish, reach
from pvt_app.optwind.value import PlanWalk, absolute_ratings


def candidate_faces(inst: Instance, node_index: int) -> np.ndarray:
    """Faces that pass the absolute thresholds at a node."""
    if inst.explicit:
        assert inst.spec.nodes is not None
        return np.array([v.face for v in inst.spec.nodes[node_index].views], int)
    t, l = divmod(node_index, inst.n_positions)
    ratings = absolute_ratings(inst)
    return np.flatnonzero(ratings.view_ok[l] & ratings.sun_ok[t])


class GreedyPlanner:
    name = "greedy"
    description = "Thesis §7.1: repeatedly take the reachable node with the largest immediate gain."
    options = (
        Option("tie_break", str, "earliest", "among equal gains prefer the earliest start or the shortest leg",
               choices=("earliest", "shortest")),
    )

    def plan(self, instance: Instance, request: PlanRequest) -> Plan:
        walk = PlanWalk(instance)
        stops: list[Stop] = []
        shortest = request.options.get("tie_break", "earliest") == "shortest"
        while not (request.cancelled and request.cancelled()):
            best = None
            for index, node in enumerate(instance.nodes):
                arrival = reach(instance, walk.position, walk.clock, walk.driven, node)
                if arrival is None or arrival.slots <= 0:
                    continue
                gains = []
                for face in candidate_faces(instance, index):
                    gain, _, _ = walk.peek(index, int(face))
                    if gain > 0:
                        gains.append((gain, int(face)))
                if not gains:
                    continue
                gains.sort(key=lambda g: -g[0])
                chosen = gains[: arrival.slots]
                finish = arrival.start_s + len(chosen) * node.service_s
                if not can_finish(instance, node.position, finish, walk.driven + arrival.leg_m):
                    continue
                total = sum(g for g, _ in chosen)
                second = arrival.leg_m if shortest else arrival.start_s
                key = (total, -second, -arrival.start_s)
                if best is None or key > best[0]:
                    best = (key, index, arrival, [f for _, f in chosen])
            if best is None:
                break
            _, index, arrival, faces = best
            node = instance.nodes[index]
            walk.drive_to(node.position, "greedy")
            walk.clock = arrival.start_s
            for face in faces:
                walk.view(index, face, walk.clock)
                walk.clock += node.service_s
            stops.append(Stop(index, tuple(faces)))
            if request.progress:
                request.progress(float(walk.earned.sum()), f"{len(stops)} stops")
        return Plan(tuple(stops), planner=self.name)


@hookimpl
def pvt_register_planners(register: Register[PlannerPlugin]) -> None:
    register(GreedyPlanner())
