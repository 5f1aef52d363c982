"""`ils:objective=model`: search for plans whose pictures chain into one model per section.

The search keys a walked sequence by J_k − w · excess components (pvt_app.optwind.overlap),
J_k being the walk's value with the caps `views_per_face` sets. Insertions are still
proposed by their gain in J; the key decides which are kept, so a view that would start a
second model of a section is kept only if it earns more than w, and `drop_useless` removes
stops whose pictures stand alone.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from pvt_app.optwind.overlap import OverlapGraph, Picture
from pvt_planner_ils.search import Objective, Scored
from pvt_planner_ils.views import Walked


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
