"""Revisits for the `exact` model: each node repeated once per visit a plan could need.

The CP-SAT model stops at each node at most once. DESIGN §6 lets a plan come back to a node,
and where images take time at a node of several faces a revisit can earn more than any
visit-once plan (`tests/optwind/test_bounds.py` has one). So, on instances small enough, the
model is built over *copies*: an explicit-node instance in which node n appears k_n times,
each copy with n's position, window, service time and valid views (ratings included, so
pairs are judged as before).

Why k_n copies are enough. J depends only on which valid views a plan takes (DESIGN §5 with
at most two views needed per face) and, where a view pairs with itself, on whether it is
taken twice. Drop every image that repeats a (node, face) already imaged (keeping a second
one where it pairs with itself): the rover is only earlier, so the plan stays feasible and
J is unchanged. Drop the stops left with no image: by the triangle inequality nothing later
is delayed. Now every stop at n images a (node, face) no other stop images, so n has at most
as many stops as it has valid faces (twice that where a view pairs with itself). Give the
i-th stop at n the i-th copy: the model has this plan, so its optimum and its bound cover
every plan.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from pvt_app.optwind.bounds import faces_at
from pvt_app.optwind.instance import Instance, instance_from_dict
from pvt_app.optwind.plan import Stop
from pvt_app.optwind.value import TOL, check_view


@dataclass(frozen=True)
class Copies:
    """The instance with copies, and for each of its nodes the original node."""

    instance: Instance
    original: tuple[int, ...]

    def back(self, stops: tuple[Stop, ...]) -> tuple[Stop, ...]:
        """The plan on the original nodes; back-to-back stops at one node become one (no
        leg between them, so each image starts when it did)."""
        out: list[Stop] = []
        for s in stops:
            node = self.original[s.node]
            if out and out[-1].node == node and not (out[-1].locked or s.locked):
                out[-1] = Stop(node, out[-1].faces + s.faces)
            else:
                out.append(Stop(node, s.faces, s.locked))
        return tuple(out)

    def there(self, stops: tuple[Stop, ...]) -> tuple[Stop, ...] | None:
        """A plan of the original instance on the copies (the i-th stop at n on n's i-th
        copy); None if it stops at a node more often than there are copies."""
        free: dict[int, list[int]] = {}
        for i, n in enumerate(self.original):
            free.setdefault(n, []).append(i)
        out = []
        for s in stops:
            left = free.get(s.node)
            if not left:
                return None
            out.append(Stop(left.pop(0), s.faces, s.locked))
        return tuple(out)


def order_copies(model: Any, copies: Copies) -> None:
    """Symmetry: a node's copies are used in order, each after the one before has left
    (the i-th stop at n is on the i-th copy, so nothing is lost)."""
    previous: dict[int, int] = {}
    for c, n in enumerate(copies.original):
        if c not in model.visited:
            continue
        if n in previous:
            p = previous[n]
            model.model.add_implication(model.visited[c], model.visited[p])
            model.model.add(model.start[c] >= model.depart[p]).only_enforce_if(model.visited[c])
        previous[n] = c


def visits_needed(inst: Instance, n: int) -> int:
    """How many stops at node n a plan may need (module docstring)."""
    faces = [p for p in faces_at(inst, n) if not check_view(inst, n, p).reason]
    if not faces:
        return 0
    if inst.nodes[n].service_s <= 0:
        return 1  # every image at the first stop, a view twice included, at no cost in time
    twice = 2 if inst.thresholds.relative_view_deg[0] <= TOL else 1
    return twice * len(faces)


def with_copies(inst: Instance, max_nodes: int) -> Copies | None:
    """The instance with copies, or None where it would exceed `max_nodes` nodes, or the
    distances are taken as given (then dropped stops could matter)."""
    if inst.spec.positions.triangle_inequality != "check":
        return None
    counts = [visits_needed(inst, n) for n in range(len(inst.nodes))]
    if sum(counts) > max_nodes:
        return None
    doc = inst.to_json()
    nodes, original = [], []
    for n, k in enumerate(counts):
        spec = _node_doc(inst, n)
        nodes += [spec] * k
        original += [n] * k
    doc.update(nodes=nodes, divisions=None, view=None, sun=None)
    return Copies(instance_from_dict(doc, f"{inst.source} (nodes copied for revisits)"), tuple(original))


def _node_doc(inst: Instance, n: int) -> dict:  # type: ignore[type-arg]
    node = inst.nodes[n]
    if inst.explicit:
        views = [v.model_dump(mode="json") for v in (inst.spec.nodes or [])[n].views]
    else:
        t, l = divmod(n, inst.n_positions)
        views = [
            {"face": p, "score": float(inst.step[p]), "view": [float(x) for x in inst.view_xy[l, p]],
             "sun": [float(x) for x in inst.sun_xy[t, p]]}
            for p in range(inst.n_faces) if not check_view(inst, n, p).reason
        ]
    return {"position": node.position, "open_s": node.open_s, "close_s": node.close_s,
            "service_s": node.service_s, "views": views}
