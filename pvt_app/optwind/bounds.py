"""Upper bounds on J for any OPTWIND instance: how far a plan can be from the best one.

A bound here holds for *every* plan DESIGN §6 allows — stops in any order, a node visited
more than once, stops that image nothing — so `J ≤ bound` for whatever a planner returns,
and `gap_pct = 100·(bound − J)/bound` is a guarantee, not an estimate. Three providers, no
geometry:

- `routing_free`: every face earns its cap if some pair of its valid views makes a stereo
  pair, else its best single score (the `achievable_max` of DESIGN §5, counting a view
  that pairs with itself when the relative view angle may be 0).
- `path_relaxation`: a CP-SAT model over the *positions*
  the rover visits, a simple path from the start that pays for driving and imaging time.
  Its dual bound is valid when the solver stops early, so it is a bound at any time limit.
- `walk_bound`: an exhaustive search over when the rover is where (grid instances, with a
  free end or a named one), tight where the path relaxation is loose; its argument is in
  pvt_app/optwind/walks.py. It claims a bound only when the search finishes.

Why the path relaxation holds for every allowed plan (the argument in full):

1. Value depends only on which valid views a plan takes. Walking a plan, face p earns its
   first valid view's score (at most `first_p = min(cap, best score)`), and more only when
   a later view pairs with an earlier valid one, never more than the cap in all. So
   `J_p ≤ first_p·f_p + (cap_p − first_p)·g_p`, with `f_p` = "some valid view of p is
   taken" and `g_p` = "two taken valid views of p make a stereo pair" (ignoring the
   relative illumination limit on grids, which only allows more pairs).
2. Positions, not times. Let S be the positions a plan has reached by the start of its
   last image (the start included; with a named end, all it visits, then the end again:
   the end position may also be imaged on the way).
   Shortcut its walk to the simple path through S in first-visit order: by the triangle
   inequality (checked on load; for a table taken "as-given" the relaxation uses its
   shortest-path closure) it is no longer than the walk up to the last first visit. A
   node's views are taken only at its position, so `f_p` and `g_p` need visited positions:
   `f_p ≤ Σ y_l` over positions with a valid view of p, and a pair needs an *anchor*
   position l and a partner position compatible with it (itself included when two views
   there pair, as a revisit could take them), both visited.
3. Budgets. The path is at most the total distance budget. Images are taken one after
   another, at least `s_min` each, and every image starts by the last window close (or the
   time budget, free end); the path up to the last newly visited position is driven before
   the last image starts, so `path/v_eff + s_min·(images − 1) ≤ horizon` with
   `images ≥ Σ f_p + Σ g_p`. With a named end the path ends there and
   `path/v_eff + s_min·images ≤ time budget`.
4. Positions and views that no plan can use are left out: a view at a node whose window
   closes before the rover could get there from the start (or that could not get back to
   the end in time or distance) is never taken.
5. Times on the path: first arrivals along it grow by at least each leg's drive (the real
   first visits do), and a view counted at position l needs l first reached by the close
   of that view's window (the rover is at l when the image starts, so it got there first).

Every feasible plan maps to a feasible point of the model with at least its J, so the
model's optimum, and any proven bound on it, is ≥ J. The bound is loose where *when*
matters more than *where* (faces lit only in late divisions at a position passed early: the
model lets the rover be there for free, as if coming back cost nothing).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from functools import lru_cache
from typing import Any

import numpy as np

from pvt_app.optwind import walks
from pvt_app.optwind.instance import Instance
from pvt_app.optwind.plan import Plan, Stop
from pvt_app.optwind.thresholds import ComponentThresholds
from pvt_app.optwind.value import (
    TOL,
    ViewRating,
    _explicit_rating,
    absolute_ratings,
    check_view,
    j_max,
    pair_reason,
    score_plan,
)

DEFAULT_TIME_LIMIT_S = 5.0
WALK_SHARE = 0.6  # of best_bound's time, at most, for the walk search


@dataclass(frozen=True)
class Bound:
    """An upper bound on J; `source` says which relaxation gave it."""

    J: float
    source: str
    seconds: float = 0.0
    proven: bool = True  # False: the relaxation's solver stopped before closing its own gap
    witness: tuple[Stop, ...] = ()  # a feasible plan the provider found on the way, if any

    def value_pct(self, inst: Instance) -> float:
        jm = j_max(inst)
        return 100.0 * self.J / jm if jm > 0 else 0.0


def gap_pct(J: float, bound_J: float) -> float:
    """How far J is below the bound, in percent of the bound (0 when the bound is 0)."""
    return max(0.0, 100.0 * (bound_J - J) / bound_J) if bound_J > 1e-12 else 0.0


# ---------------------------------------------------------------------------------------
# What a face can earn, and from where


@dataclass(frozen=True)
class FaceReach:
    """One face: its first-view and pair earnings, and the positions that give them."""

    face: int
    first: float
    pair: float
    positions: tuple[int, ...]  # positions with a usable valid view
    partners: dict[int, tuple[int, ...]]  # position -> compatible positions (itself included if so)
    deadline: dict[int, float]  # position -> the latest close of a node there with a usable view


def _closure(dist: np.ndarray) -> np.ndarray:
    """Shortest-path closure (Floyd–Warshall): equal to `dist` for a metric table."""
    d = dist.copy()
    for k in range(len(d)):
        d = np.minimum(d, d[:, k, None] + d[None, k, :])
    return d


def _usable_nodes(inst: Instance, d: np.ndarray) -> np.ndarray:
    """Nodes a plan could stop at and image in: reachable on time from the start (and able
    to get back to the end), within the distance budget."""
    r, pos = inst.rover, inst.spec.positions
    v = inst.v_eff
    n_pos = np.array([n.position for n in inst.nodes])
    open_s = np.array([n.open_s for n in inst.nodes])
    close_s = np.array([n.close_s for n in inst.nodes])
    service = np.array([n.service_s for n in inst.nodes])
    there = d[pos.start, n_pos]
    start = np.maximum(there / v, open_s)
    ok = np.isfinite(there) & (there / v <= close_s + 1e-9)
    via = there
    if pos.end is not None:
        back = d[n_pos, pos.end]
        via = there + back
        ok &= np.isfinite(back)
        if r.time_budget_s is not None:
            ok &= start + service + back / v <= r.time_budget_s + 1e-9
    elif r.time_budget_s is not None:
        ok &= start <= r.time_budget_s + 1e-9
    if r.total_distance_m is not None:
        ok &= via <= r.total_distance_m + 1e-9
    return ok


def face_reach(inst: Instance, d: np.ndarray | None = None) -> list[FaceReach]:
    """Per face with a usable valid view: what it can earn and which positions give it."""
    d = _closure(inst.dist) if d is None else d
    usable = _usable_nodes(inst, d)
    views = _grid_views(inst, usable) if not inst.explicit else _explicit_views(inst, usable)
    out = []
    for face, entries in sorted(views.items()):
        cap = float(inst.cap[face])
        first = min(cap, max(e[1] for e in entries))
        positions = tuple(sorted({e[0] for e in entries}))
        partners = _partners(inst, entries) if cap - first > 1e-12 else {}
        deadline: dict[int, float] = {}
        for l, _, _, close in entries:
            deadline[l] = max(deadline.get(l, 0.0), close)
        out.append(FaceReach(face, first, cap - first, positions, partners, deadline))
    return out


Entry = tuple[int, float, ViewRating, float]  # position, score, rating, window close


def _grid_views(inst: Instance, usable: np.ndarray) -> dict[int, list[Entry]]:
    abs_ = absolute_ratings(inst)
    L = inst.n_positions
    node_ok = usable.reshape(inst.n_divisions, L)  # [T, L]
    out: dict[int, list[Entry]] = {}
    for p in range(inst.n_faces):
        lit = abs_.sun_ok[:, p]
        where = abs_.view_ok[:, p] & (node_ok & lit[:, None]).any(axis=0)
        length = inst.spec.divisions.length_s  # type: ignore[union-attr]
        for l in np.flatnonzero(where):
            rating = ViewRating(inst.view_u[l, p], None, inst.view_xy[l, p], None)
            last = int(np.flatnonzero(node_ok[:, l] & lit)[-1])
            out.setdefault(p, []).append((int(l), float(inst.step[p]), rating, (last + 1) * length))
    return out


def _explicit_views(inst: Instance, usable: np.ndarray) -> dict[int, list[Entry]]:
    out: dict[int, list[Entry]] = {}
    for n, node in enumerate(inst.spec.nodes or []):
        if not usable[n]:
            continue
        for v in node.views:
            rating = _explicit_rating(v.view, v.sun)
            out.setdefault(v.face, []).append((node.position, v.score, rating, node.close_s))
    return out


def _partners(inst: Instance, entries: list[Entry]) -> dict[int, tuple[int, ...]]:
    """Position pairs holding two views of the face that make a stereo pair; a view may
    pair with itself (taken twice) when the relative view angle may be 0."""
    found: dict[int, set[int]] = {}
    for i, (la, _, a, _) in enumerate(entries):
        for lb, _, b, _ in entries[i:]:
            if _pairs(inst, a, b):
                found.setdefault(la, set()).add(lb)
                found.setdefault(lb, set()).add(la)
    return {l: tuple(sorted(ms)) for l, ms in found.items()}


def _pairs(inst: Instance, a: ViewRating, b: ViewRating) -> bool:
    if a.sun_u is None or b.sun_u is None:
        # no sun in the rating (grid: the pair may come from any two lit divisions): the
        # view angles decide, as in pair_reason, without the illumination limit
        if a.view_u is None or b.view_u is None:
            return False
        lo, hi = inst.thresholds.relative_view_deg
        dot = float(np.clip(np.dot(a.view_u, b.view_u), -1.0, 1.0))
        rel = math.degrees(math.acos(dot))
        if not lo - TOL <= rel <= hi + TOL:
            return False
        th = inst.thresholds
        if isinstance(th, ComponentThresholds) and a.view_xy is not None and b.view_xy is not None:
            return bool(np.all(np.abs(a.view_xy - b.view_xy) <= np.array(th.relative_view_max_deg) + TOL))
        return True
    return pair_reason(inst, a, b) == ""


# ---------------------------------------------------------------------------------------
# The routing-free bound


@lru_cache(maxsize=32)
def routing_free(inst: Instance) -> Bound:
    """Each face's cap if it has a stereo pair among its usable views, else its best
    single score: the routing-free maximum (DESIGN §5's achievable maximum)."""
    clock = time.perf_counter()
    total = sum(f.first + (f.pair if f.partners else 0.0) for f in face_reach(inst))
    return Bound(float(total), "routing-free", time.perf_counter() - clock)


# ---------------------------------------------------------------------------------------
# The path relaxation


def path_relaxation(inst: Instance, time_limit_s: float = DEFAULT_TIME_LIMIT_S, workers: int = 1) -> Bound:
    """The CP-SAT model of the module docstring, solved for at most `time_limit_s`; its
    proven bound (valid also when the search stops early)."""
    from ortools.sat.python import cp_model

    clock = time.perf_counter()
    d = _closure(inst.dist)
    faces = face_reach(inst, d)
    free = routing_free(inst)
    if not faces:
        return free
    path = _PathModel(inst, d, faces)
    solver = cp_model.CpSolver()
    solver.parameters.max_time_in_seconds = max(time_limit_s, 0.1)
    solver.parameters.num_workers = workers
    status = solver.solve(path.model)
    seconds = time.perf_counter() - clock
    if status not in (cp_model.OPTIMAL, cp_model.FEASIBLE):
        return free
    value = solver.best_objective_bound / SCORE_UNITS
    return Bound(min(float(value), free.J), "path relaxation", seconds, status == cp_model.OPTIMAL)


SCORE_UNITS = 10**6  # objective in millionths, each score rounded up: the bound only grows
TICK_LIMIT = 1e7  # the horizon in ticks, the distance budget in units: at most about this


def _unit(largest: float) -> float:
    """Ticks (or units) per second (or metre): a power of ten keeping `largest` ≤ ~10^7."""
    return 10.0 ** math.floor(math.log10(TICK_LIMIT / max(largest, 1e-9)))


class _PathModel:
    """Integers rounded the relaxing way: legs, service and distances down, deadlines,
    the horizon and budgets up, scores up, so every plan still maps to a solution."""

    def __init__(self, inst: Instance, d: np.ndarray, faces: list[FaceReach]) -> None:
        from ortools.sat.python import cp_model

        self.inst, self.d, self.faces = inst, d, faces
        self.model = m = cp_model.CpModel()
        pos = inst.spec.positions
        self.start, self.end = pos.start, pos.end
        self.horizon = max(n.close_s for n in inst.nodes)
        self.ft = _unit(self.horizon)
        budget = inst.rover.total_distance_m
        legs = d[np.isfinite(d)]
        self.fd = _unit(budget if budget is not None else max(float(legs.max()) * len(d), 1.0))
        used = sorted({l for f in faces for l in f.positions} | {self.start}
                      | ({self.end} if self.end is not None else set()))
        self.y = {l: m.new_bool_var(f"y{l}") for l in used}
        m.add(self.y[self.start] == 1)
        self.tau = {l: m.new_int_var(0, 0 if l == self.start else math.ceil(self.horizon * self.ft), f"t{l}")
                    for l in used}
        self.x: dict[tuple[int, int], Any] = {}
        self._path(used)
        self.by: dict[tuple[int, float], Any] = {}
        terms, images = [], []
        for f in faces:
            seen = {l: self._by(l, f.deadline[l]) for l in f.positions}
            first = m.new_bool_var(f"f{f.face}")
            m.add_bool_or(list(seen.values())).only_enforce_if(first)
            terms.append(math.ceil(f.first * SCORE_UNITS) * first)
            images.append(first)
            if f.partners:
                pair = m.new_bool_var(f"g{f.face}")
                m.add_implication(pair, first)
                anchors = []
                for l, mates in f.partners.items():
                    a = m.new_bool_var(f"a{f.face}_{l}")
                    m.add_implication(a, seen[l])
                    m.add_bool_or([seen[k] for k in mates]).only_enforce_if(a)
                    anchors.append(a)
                m.add_bool_or(anchors).only_enforce_if(pair)
                terms.append(math.ceil(f.pair * SCORE_UNITS) * pair)
                images.append(pair)
        m.maximize(sum(terms))
        self._budgets(sum(images))
        self._hint_empty_path()

    def _hint_empty_path(self) -> None:
        """Hint the plan that stays at the start (or drives straight to the end): with one
        worker CP-SAT may otherwise find no solution at all, and then reports no bound."""
        m = self.model
        ones = {v.index for v in self.empty_path}
        for i, var in enumerate(m.proto.variables):
            if list(var.domain) == [0, 1]:
                m.add_hint(m.get_bool_var_from_proto_index(i), int(i in ones))

    def _path(self, used: list[int]) -> None:
        """A simple path from the start as one circuit: a dummy node closes it, skipped
        positions take their self-loop. With an end named, a terminal copy of it comes last
        (the end position itself may also be passed earlier, imaging there)."""
        m, d = self.model, self.d
        index = {l: i for i, l in enumerate(used)}
        term = len(used) if self.end is not None else None
        dummy = len(used) + (term is not None)
        arcs: list[tuple[int, int, Any]] = [(dummy, index[self.start], m.new_constant(1))]
        self.drive_m: list[Any] = []
        self.drive_ticks: list[Any] = []
        self.empty_path = [self.y[self.start]]
        for a in used:
            if a != self.start:
                arcs.append((index[a], index[a], ~self.y[a]))
            for b in used:
                if a == b or b == self.start or not math.isfinite(d[a, b]):
                    continue
                self._arc(arcs, a, b, index[a], index[b])
            if term is None:
                lit = m.new_bool_var(f"e{a}")
                arcs.append((index[a], dummy, lit))
            elif math.isfinite(d[a, self.end]):
                lit = self._arc(arcs, a, self.end, index[a], term, into_end=True)  # type: ignore[arg-type]
            else:
                continue
            if a == self.start:
                self.empty_path.append(lit)
        if term is not None:
            arcs.append((term, dummy, m.new_constant(1)))
        m.add_circuit(arcs)

    def _arc(self, arcs: list, a: int, b: int, ia: int, ib: int, into_end: bool = False) -> Any:  # type: ignore[type-arg]
        m = self.model
        arc = m.new_bool_var(f"x{a}_{b}{'e' if into_end else ''}")
        arcs.append((ia, ib, arc))
        leg_m = math.floor(self.d[a, b] * self.fd + 1e-9)
        leg_t = math.floor(self.d[a, b] / self.inst.v_eff * self.ft + 1e-9)
        self.drive_m.append(leg_m * arc)
        self.drive_ticks.append(leg_t * arc)
        if not into_end:
            m.add(self.tau[b] >= self.tau[a] + leg_t).only_enforce_if(arc)
        return arc

    def _by(self, l: int, deadline: float) -> Any:
        """True only if position l is visited and first reached by `deadline` (a view
        there whose window closes then can only be taken so). One per distinct deadline."""
        key = (l, deadline)
        if key not in self.by:
            m = self.model
            var = m.new_bool_var(f"b{l}_{len(self.by)}")
            m.add_implication(var, self.y[l])
            if deadline < self.horizon:
                m.add(self.tau[l] <= math.ceil(deadline * self.ft)).only_enforce_if(var)
            self.by[key] = var
        return self.by[key]

    def _budgets(self, images: Any) -> None:
        _add_budgets(self.model, self.inst, self, images)


def _add_budgets(m: Any, inst: Instance, model: Any, images: Any) -> None:
    """Distance budget; driving plus imaging time within the mission (docstring, 3)."""
    r, end = inst.rover, inst.spec.positions.end
    if r.total_distance_m is not None:
        m.add(sum(model.drive_m) <= math.ceil(r.total_distance_m * model.fd))
    s_min = math.floor(min(n.service_s for n in inst.nodes) * model.ft)
    drive = sum(model.drive_ticks)
    if end is not None:
        if r.time_budget_s is not None:
            m.add(drive + s_min * images <= math.ceil(r.time_budget_s * model.ft))
        return
    horizon = model.horizon if r.time_budget_s is None else min(model.horizon, r.time_budget_s)
    # the path up to the last newly visited position is driven before the last image starts
    m.add(drive + s_min * (images - 1) <= math.ceil(horizon * model.ft))


def visit_once_suffices(inst: Instance) -> bool:
    """True when, for every plan, one that stops at each node at most once earns as much,
    so a model of such plans (the `exact` planner's) gives a bound on all of them.

    It holds when the table is metric, no view pairs with itself (a relative view angle of
    0 is out of range), and images take no time at every node where two or more faces have
    a valid view. Then a node's images can all move to its first stop (they start when it
    starts, inside the window, and nothing after it moves), and a node with one valid face
    gains nothing from a second image of it; stops left imaging nothing are dropped, which
    makes nothing later (triangle inequality). With service time at a node of two faces, a
    revisit can beat every visit-once plan (`tests/optwind/test_bounds.py` has one).
    """
    if inst.spec.positions.triangle_inequality != "check":
        return False
    if inst.thresholds.relative_view_deg[0] <= TOL:
        return False
    for n, node in enumerate(inst.nodes):
        if node.service_s > 0 and sum(not check_view(inst, n, p).reason for p in faces_at(inst, n)) > 1:
            return False
    return True


def faces_at(inst: Instance, n: int) -> list[int]:
    """The faces a node could earn for: the ones it lists (explicit), or all (grid)."""
    if inst.explicit:
        return sorted({v.face for v in (inst.spec.nodes or [])[n].views})
    return list(range(inst.n_faces))


def walk_bound(inst: Instance, time_limit_s: float = DEFAULT_TIME_LIMIT_S, lower_J: float = 0.0) -> Bound | None:
    """The walk search's bound (pvt_app/optwind/walks.py, where the argument is), or None
    where it does not apply or did not finish in time. `lower_J`: a feasible plan's J."""
    if not walks.applies(inst):
        return None
    found = walks.walk_search(inst, _closure(inst.dist), _pairs, time_limit_s, lower_J)
    if not found.complete:
        return None
    stops = walks.walk_plan(inst, found.stays)
    feasible = bool(stops) and score_plan(inst, Plan(stops)).feasible
    return Bound(found.J, "walk search", found.seconds, witness=stops if feasible else ())


def best_bound(inst: Instance, time_limit_s: float = DEFAULT_TIME_LIMIT_S, lower_J: float = 0.0) -> Bound:
    """The tightest of the providers within the time limit: the routing-free bound, then the
    walk search (where it applies, in WALK_SHARE of the time), or where it does not apply or
    did not finish, the path relaxation in what is left. `lower_J` (a feasible plan's J,
    optional) speeds the walk search up, and once a bound meets it nothing more is run."""
    clock = time.perf_counter()
    best = routing_free(inst)
    if lower_J >= best.J - 1e-9:
        return best
    walked = walk_bound(inst, WALK_SHARE * time_limit_s, lower_J)
    if walked is not None:
        # it sees the routes and the windows; the path relaxation would add only the imaging
        # time, and its model can take seconds past its limit to build on a loaded machine
        return walked if walked.J < best.J else best
    relaxed = path_relaxation(inst, max(time_limit_s - (time.perf_counter() - clock), 0.1))
    return relaxed if relaxed.J < best.J else best
