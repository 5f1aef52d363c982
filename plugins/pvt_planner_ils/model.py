"""`ils:objective=model`: search for plans whose pictures chain into one model per section.

The search keys a walked sequence by J_k − w · excess components (pvt_app.optwind.overlap),
J_k being the walk's value with the caps `views_per_face` sets. Insertions are still
proposed by their gain in J; the key decides which are kept, so a view that would start a
second model of a section is kept only if it earns more than w, and `drop_useless` removes
stops whose pictures stand alone. After the search, `bridge` inserts stops whose one
picture joins components (they need not earn J); since the key alone drops pairs a bridge
could have joined, a plan searched for the thesis value is bridged too (`model_search`).
"""

from __future__ import annotations

import random
from dataclasses import dataclass, field

import numpy as np
from scipy.sparse import csgraph

from pvt_app.optwind.overlap import OverlapGraph, Picture
from pvt_planner_ils.general import Entry, SequenceSearch
from pvt_planner_ils.search import Budget, Objective, Scored
from pvt_planner_ils.views import ViewModel, Walked


@dataclass(frozen=True)
class ModelObjective(Objective):
    graph: OverlapGraph | None = field(default=None, compare=False)
    weight: float = 1.0
    n_positions: int = 1

    def excess(self, w: Walked) -> int:
        assert self.graph is not None
        L = self.n_positions
        pictures = [Picture(n // L, n % L, f) for n, faces in zip(w.nodes, w.faces) for f in faces]
        return self.graph.report(pictures).excess

    def key(self, s: Scored) -> tuple[float, float]:
        if not isinstance(s, Walked) or not s.feasible:
            return super().key(s)
        penalty = self.weight * self.excess(s)
        return (s.J - penalty, s.EJ - penalty)


#: Shares of a timed run: a search for the thesis value, then one for the model key; the
#: rest bridges the components of both plans, and the better by the model key is kept.
SHARES = (0.45, 0.4)


def model_search(vm: ViewModel, obj: ModelObjective, rng: random.Random, restart: int,
                 start: list[Entry], budget: Budget) -> tuple[list[Entry], Walked, set[int]]:
    """The model objective's search: a thesis-value plan and a model-key plan, each bridged;
    the better by the model key, and the indices of its bridge stops."""
    found = []
    for share, key in zip(SHARES, (Objective(), obj)):
        seconds = None if budget.seconds is None else budget.seconds * share
        part = Budget(budget.iterations, seconds, budget.cancelled, budget.progress)
        found.append(SequenceSearch(vm, key, rng, restart).run(start, part, None)[0])
    searcher = SequenceSearch(vm, obj, rng, restart)
    best: tuple[list[Entry], Walked, set[int]] | None = None
    for entries in reversed(found):  # the model-key plan first: it needs fewer bridges
        bridged: set[int] = set()
        entries, w = bridge(searcher, entries, searcher.walk(entries, detail=True), budget, bridged)
        if best is None or obj.better(obj.key(w), obj.key(best[1])):
            best = (entries, w, bridged)
    assert best is not None
    return best


def bridge(search: SequenceSearch, entries: list[Entry], w: Walked, budget: Budget,
           bridged: set[int]) -> tuple[list[Entry], Walked]:
    """Join components: insert stops that image one view linked to two or more of the plan's
    components (a face already complete earns nothing, but the picture chains the model),
    where the schedule allows and the model key improves; until none does. `bridged`
    collects the sequence indices of the inserted stops (their faces are fixed)."""
    obj = search.obj
    assert isinstance(obj, ModelObjective) and obj.graph is not None
    graph, L = obj.graph, obj.n_positions
    while not budget.out_of_time():
        pictures = [Picture(n // L, n % L, f) for n, faces in zip(w.nodes, w.faces) for f in faces]
        comps = graph.components(pictures)
        if len(comps) <= len(graph.report(pictures).sections):
            break
        member = {k: c for c, comp in enumerate(comps) for k in comp}
        key = obj.key(w)
        better = None
        for node, face in _joining(graph, pictures, member, search.m.n_nodes, L):
            for slot in range(len(entries) + 1):
                trial = entries[:slot] + [(node, (face,))] + entries[slot:]
                tw = search.walk(trial, detail=True)
                if tw.feasible and obj.better(obj.key(tw), key):
                    better = (slot, trial, tw)
                    break
            if better or budget.out_of_time():
                break
        if better is None:
            chained = _insert_chain(search, entries, w, _chain(graph, pictures, comps, L, budget), bridged)
            if chained is None:
                break
            entries, w = chained
            continue
        slot, entries, w = better
        _shift(bridged, slot)
    return entries, w


def _shift(bridged: set[int], slot: int) -> None:
    shifted = {i + 1 if i >= slot else i for i in bridged}
    bridged.clear()
    bridged.update(shifted | {slot})


def _chain(graph: OverlapGraph, pictures: list[Picture], comps: list[list[int]], L: int,
           budget: Budget) -> list[Picture]:
    """The pictures between the largest component and the nearest other one along a
    shortest chain of links over every lit picture, or [] when there is none."""
    V = len(graph.index)
    views = list(graph.index)

    def ids(comp: list[int]) -> list[int]:
        out = []
        for k in comp:
            v = graph.index.get((pictures[k].position, pictures[k].face))
            if v is not None:
                out.append(pictures[k].division * V + v)
        return out

    largest = max(comps, key=len)
    sources = ids(largest)
    targets = [i for comp in comps if comp is not largest for i in ids(comp)]
    if not sources or not targets or budget.out_of_time():
        return []
    dist, pred, _ = csgraph.dijkstra(graph.picture_matrix, directed=False, indices=sources,
                                     unweighted=True, return_predecessors=True, min_only=True)
    reach = [t for t in targets if np.isfinite(dist[t])]
    if not reach:
        return []
    step = int(pred[min(reach, key=lambda t: dist[t])])
    path = []
    start = set(sources)
    while step >= 0 and step not in start:
        t, v = divmod(step, V)
        path.append(Picture(t, views[v][0], views[v][1]))
        step = int(pred[step])
    return path[::-1]


def _insert_chain(search: SequenceSearch, entries: list[Entry], w: Walked, chain: list[Picture],
                  bridged: set[int]) -> tuple[list[Entry], Walked] | None:
    """Insert each picture of `chain` as a stop of its own at the first slot the schedule
    allows; the result if the model key is then better, else None."""
    if not chain:
        return None
    obj = search.obj
    L = search.m.inst.n_positions
    trial, marks, tw = list(entries), set(bridged), w
    for pic in chain:
        node = pic.division * L + pic.position
        for slot in range(len(trial) + 1):
            attempt = trial[:slot] + [(node, (pic.face,))] + trial[slot:]
            aw = search.walk(attempt, detail=True)
            if aw.feasible:
                trial, tw = attempt, aw
                _shift(marks, slot)
                break
        else:
            return None
    if not obj.better(obj.key(tw), obj.key(w)):
        return None
    bridged.clear()
    bridged.update(marks)
    return trial, tw


def _joining(graph: OverlapGraph, pictures: list[Picture], member: dict[int, int],
             n_nodes: int, L: int) -> list[tuple[int, int]]:
    """(node, face) pictures linked to at least two components, most components first."""
    by_view: dict[int, list[int]] = {}
    for k, pic in enumerate(pictures):
        v = graph.index.get((pic.position, pic.face))
        if v is not None:
            by_view.setdefault(v, []).append(k)
    found: list[tuple[int, int, int]] = []
    for (l, p), v in graph.index.items():
        near = [k for n in graph.neighbours[v] | {v} for k in by_view.get(n, ())]
        if len({member[k] for k in near}) < 2:
            continue
        for t in range(n_nodes // L):
            pic = Picture(t, l, p)
            joined = {member[k] for k in near if graph.linked(pic, pictures[k])}
            if len(joined) >= 2:
                found.append((-len(joined), t * L + l, p))
    return [(node, face) for _, node, face in sorted(found)]
