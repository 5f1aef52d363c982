"""The steps of Algorithm 1 over a trajectory: an ordered list of entries (node, faces),
where faces is None for a stop the planner chose (images picked by `realize`) and a tuple
for a stop a person locked."""

from __future__ import annotations

import time

import numpy as np

from pvt_app.optwind.contract import PlanRequest
from pvt_app.optwind.instance import Instance
from pvt_app.optwind.plan import Plan
from pvt_app.optwind.sequence import Realized, node_faces, realize

Entry = tuple[int, tuple[int, ...] | None]
Path = list[Entry]


def division_groups(inst: Instance) -> tuple[list[list[int]], np.ndarray]:
    """Nodes grouped by coarse time division, in time order, and each node's group.
    Explicit-node instances group nodes that share a window."""
    if not inst.explicit:
        per = inst.n_positions
        groups = [list(range(t * per, (t + 1) * per)) for t in range(inst.n_divisions)]
    else:
        windows = sorted({(n.open_s, n.close_s) for n in inst.nodes})
        index = {w: i for i, w in enumerate(windows)}
        groups = [[] for _ in windows]
        for i, n in enumerate(inst.nodes):
            groups[index[(n.open_s, n.close_s)]].append(i)
    group_of = np.empty(len(inst.nodes), int)
    for g, members in enumerate(groups):
        group_of[members] = g
    return groups, group_of


def node_weights(inst: Instance, groups: list[list[int]]) -> np.ndarray:
    """Val(n) = Σ_p a(n, p) · cap_p / (number of divisions in which p can be validly seen):
    faces seen only rarely make a node worth more."""
    faces = node_faces(inst)
    seen = np.zeros((len(groups), inst.n_faces), bool)
    for g, members in enumerate(groups):
        for n in members:
            seen[g, faces[n]] = True
    availability = np.maximum(seen.sum(axis=0), 1)
    weight = inst.cap / availability
    return np.array([weight[f].sum() for f in faces])


class ToIntrep:
    def __init__(self, inst: Instance, request: PlanRequest) -> None:
        self.inst = inst
        self.request = request
        self.expected = bool(request.options.get("failure_rate", False))
        self.max_iterations = int(request.options.get("max_iterations", 50))
        self.candidates = int(request.options.get("candidates", 40))
        self.deadline = time.perf_counter() + (request.time_limit_s or 1e9)
        self.groups, self.group_of = division_groups(inst)
        self.val = node_weights(inst, self.groups)
        self.faces = node_faces(inst)
        self.locked: Path = [(s.node, tuple(s.faces)) for s in request.locked]

    # -- evaluation -------------------------------------------------------------------
    def realize(self, path: Path) -> Realized | None:
        fixed = {i: faces for i, (_, faces) in enumerate(path) if faces is not None}
        return realize(self.inst, [n for n, _ in path], fixed)

    def key(self, r: Realized | None) -> tuple[float, float, int]:
        """Higher is better: the objective, then a shorter drive, then fewer stops."""
        if r is None:
            return (-np.inf, -np.inf, 0)
        return (round(r.expected_J if self.expected else r.J, 9), round(-r.driven_m, 6), -len(r.plan.stops))

    def stopped(self) -> bool:
        cancelled = self.request.cancelled is not None and self.request.cancelled()
        return cancelled or time.perf_counter() > self.deadline

    # -- Algorithm 1 ------------------------------------------------------------------
    def run(self) -> Plan:
        path = self.initial_path()
        if path is None:
            return Plan(())
        for _ in range(self.max_iterations):
            before = list(path)
            for g in range(len(self.groups)):
                path = self.add_nodes_set_difference(path, g)
            path = self.reduce_travel_distance(path)
            path = self.add_nodes_meet_constraints(path)
            if self.request.progress:
                r = self.realize(path)
                self.request.progress(r.J if r else 0.0, f"{len(path)} stops")
            if path == before or self.stopped():
                break
        best = self.realize(path)
        return best.plan if best else Plan(())

    def initial_path(self) -> Path | None:
        """One position per division from the top `count` by weight, widening `count`
        until a feasible trajectory exists (lines 8–15); divisions where nothing can be
        seen are skipped; as a last resort any division may be skipped."""
        ranked = [sorted(members, key=lambda n: -self.val[n]) for members in self.groups]
        widest = max((len(r) for r in ranked), default=0)
        for count in range(1, widest + 1):
            path = self.best_layered_path(ranked, count, skip_any=False)
            if path is not None:
                return path
            if self.stopped():
                # Out of time: the cheapest last resort (the top node or nothing per division).
                return self.best_layered_path(ranked, 1, skip_any=True)
        return self.best_layered_path(ranked, widest, skip_any=True)

    def layers(self, ranked: list[list[int]], count: int, skip_any: bool) -> list[list[Path]]:
        out = []
        for g, nodes in enumerate(ranked):
            locked = [e for e in self.locked if self.group_of[e[0]] == g]
            if locked:
                out.append([locked])
                continue
            useful = [n for n in nodes if self.val[n] > 0]
            options: list[Path] = [[(n, None)] for n in useful[:count]]
            if not useful or skip_any:
                options.append([])
            out.append(options)
        return out

    def best_layered_path(self, ranked: list[list[int]], count: int, skip_any: bool) -> Path | None:
        """FindPath: dynamic programming over divisions; each label is a partial path,
        kept per last position, the one with the most weight (then the shortest drive)."""
        labels: dict[int, tuple[float, float, Path]] = {-1: (0.0, 0.0, [])}
        for options in self.layers(ranked, count, skip_any):
            nxt: dict[int, tuple[float, float, Path]] = {}
            for weight, _, path in labels.values():
                if self.stopped() and nxt:
                    break
                for option in options:
                    if self.stopped() and nxt:
                        break
                    candidate = path + option
                    r = self.realize(candidate)
                    if r is None:
                        continue
                    w = weight + sum(self.val[n] for n, _ in option)
                    last = candidate[-1][0] if candidate else -1
                    if last not in nxt or (w, -r.driven_m) > (nxt[last][0], -nxt[last][1]):
                        nxt[last] = (w, r.driven_m, candidate)
            if not nxt:
                return None
            labels = nxt
        return max(labels.values(), key=lambda x: (x[0], -x[1]))[2]

    # -- insertion --------------------------------------------------------------------
    def slots_for(self, path: Path, node: int) -> range:
        """Insertion indices that keep the divisions in time order."""
        g = self.group_of[node]
        lo = sum(1 for n, _ in path if self.group_of[n] < g)
        hi = sum(1 for n, _ in path if self.group_of[n] <= g)
        return range(lo, hi + 1)

    def best_insertion(self, path: Path, node: int) -> tuple[tuple[float, float, int], Path] | None:
        best = None
        for i in self.slots_for(path, node):
            candidate = path[:i] + [(node, None)] + path[i:]
            k = self.key(self.realize(candidate))
            if best is None or k > best[0]:
                best = (k, candidate)
        return best

    def try_insert(self, path: Path, ordered: list[int]) -> Path:
        current = self.key(self.realize(path))
        for node in ordered[: self.candidates]:
            if self.stopped():
                break
            found = self.best_insertion(path, node)
            if found and found[0][0] > current[0] + 1e-12:
                current, path = found
        return path

    def covered(self, path: Path) -> set[int]:
        return {int(f) for n, _ in path for f in self.faces[n]}

    def add_nodes_set_difference(self, path: Path, g: int) -> Path:
        """Nodes of division g whose visible faces differ most from the path's."""
        on_path = {n for n, _ in path}
        seen = self.covered(path)
        scored = [(len(set(map(int, self.faces[n])) - seen), n) for n in self.groups[g] if n not in on_path]
        ordered = [n for d, n in sorted(scored, key=lambda x: -x[0]) if d > 0]
        return self.try_insert(path, ordered)

    def add_nodes_meet_constraints(self, path: Path) -> Path:
        """Nodes that see the most goal faces: faces that could earn more than they do."""
        r = self.realize(path)
        earned = np.zeros(self.inst.n_faces) if r is None else _face_scores(self.inst, r)
        goal = set(np.flatnonzero((earned < self.inst.cap - 1e-12) & self._reachable_faces()).tolist())
        on_path = {n for n, _ in path}
        scored = [(len(goal.intersection(map(int, self.faces[n]))), n) for n in range(len(self.faces)) if n not in on_path]
        ordered = [n for c, n in sorted(scored, key=lambda x: -x[0]) if c > 0]
        return self.try_insert(path, ordered)

    def _reachable_faces(self) -> np.ndarray:
        mask = np.zeros(self.inst.n_faces, bool)
        for f in self.faces:
            mask[f] = True
        return mask

    # -- ReduceTravelDistance ---------------------------------------------------------
    def reduce_travel_distance(self, path: Path) -> Path:
        """Local search that keeps the objective and shortens the drive (or, at the same
        distance, drops a stop that images nothing new): drop a stop, move a stop to another
        position in its division, or swap two stops of a division."""
        improved = True
        while improved and not self.stopped():
            improved = False
            current = self.key(self.realize(path))
            for candidate in self.neighbours(path):
                if self.stopped():
                    break
                k = self.key(self.realize(candidate))
                if k[0] >= current[0] - 1e-12 and k[1:] > current[1:]:
                    path, improved = candidate, True
                    break
        return path

    def neighbours(self, path: Path):  # type: ignore[no-untyped-def]
        for i, (_, faces) in enumerate(path):
            if faces is None:
                yield path[:i] + path[i + 1:]
        for i, (node, faces) in enumerate(path):
            if faces is not None:
                continue
            for other in self.groups[self.group_of[node]]:
                if other != node:
                    yield path[:i] + [(other, None)] + path[i + 1:]
        for i in range(len(path) - 1):
            a, b = path[i], path[i + 1]
            if self.group_of[a[0]] == self.group_of[b[0]] and a[1] is None and b[1] is None:
                yield path[:i] + [b, a] + path[i + 2:]


def _face_scores(inst: Instance, r: Realized) -> np.ndarray:
    from pvt_app.optwind.value import score_plan

    return score_plan(inst, r.plan).face_scores
