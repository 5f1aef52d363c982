"""The CP-SAT model of an OPTWIND behind the `exact` planner (DESIGN §5–§6).

Routing: a circuit (`add_circuit`) over a depot, which stands for the start and the end
position, and every node where some view is valid; a node left out takes its self-loop. Each
node is visited at most once. `start[n]` is when the first image at n starts and
`depart[n] = start[n] + service·images[n]`; an arc n→m implies
`start[m] ≥ depart[n] + travel(n, m)`, and `start[n] ≥ open`, `depart[n] ≤ close + service`
(the last image starts by the close). Arcs that cannot be on time or within the distance
budget are not created. The distance budget is one linear constraint over the arcs; a
redundant one (driving plus imaging fit in the mission) gives the LP bound a sense of time.
With an end position, the arcs back to the depot carry the last leg and the time budget.

Value: a boolean per valid view (node, face). A face needs at most two views, so its value
does not depend on the order: `first·[some chosen view] + pair·[the chosen views hold a
stereo pair]`. Views of a face with equal relative ratings form a group (grid: one group
per position, or per position and division when a relative-illumination limit applies); a
pair needs an *anchor* group with a chosen view and a compatible chosen view in another
group (or a second view in the same group, when a group pairs with itself).

Integers: times are ticks of 10^k s and distances units of 10^k m, k chosen so the horizon
or the distance budget is at most ~10^7; travel, service, distances and opening times round
up, closing times and budgets down, so every solution of the model is feasible for
`score_plan`. Scores are scaled by the smallest integer that makes them whole.

Not modelled: revisiting a node (CP-SAT's bound is over plans that stop at each node once;
where a revisit could earn more, `bounds.visit_once_suffices`, the planner reports
`bound_J` from `pvt_app.optwind.bounds` instead and keeps this one as
`bound_visit_once_J`), stops
that image nothing (waypoints; they never help when distances obey the triangle
inequality), and the expected value (failure rates): the model maximises J. Views of one
face must all earn one score and a face with a stereo pair at most two views (cap ≤
2·step); anything else is refused with a PlanError rather than modelled wrongly.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from fractions import Fraction

import numpy as np
from ortools.sat.python import cp_model

from pvt_app.errors import PlanError
from pvt_app.optwind.instance import Instance
from pvt_app.optwind.plan import Stop
from pvt_app.optwind.value import ViewRating, absolute_ratings, check_view, pair_reason

TICK_LIMIT = 1e7  # horizon in ticks, distance budget in units: at most about this
EPS_S = 1e-11  # seconds (or metres): float noise allowed before rounding up


# ---------------------------------------------------------------------------------------
# Views, faces and what they earn


@dataclass(frozen=True)
class View:
    """A valid view: imaging `face` at `node`."""

    node: int
    face: int
    score: float
    rating: ViewRating


@dataclass
class FaceModel:
    """One face: what it earns and which groups of its views make stereo pairs."""

    first: float  # earned by its first valid view
    pair: float  # earned on top by a stereo pair
    groups: list[list[int]] = field(default_factory=list)  # indices into the views list
    partners: dict[int, list[int]] = field(default_factory=dict)  # group -> other groups
    self_pairs: set[int] = field(default_factory=set)  # groups whose views pair with each other


def valid_views(inst: Instance) -> list[View]:
    """Every view that passes the absolute thresholds, by node then face."""
    if inst.explicit:
        assert inst.spec.nodes is not None
        out = []
        for n, node in enumerate(inst.spec.nodes):
            for face in sorted({v.face for v in node.views}):
                check = check_view(inst, n, face)
                out.append(View(n, face, check.score, check.rating))
        return out
    ratings = absolute_ratings(inst)
    ok = ratings.view_ok[None, :, :] & ratings.sun_ok[:, None, :]  # [T, L, P]
    return [
        View(inst.node_index(int(t), int(l)), int(p), float(inst.step[p]), _grid_rating(inst, t, l, p))
        for t, l, p in np.argwhere(ok)
    ]


def _grid_rating(inst: Instance, t: int, l: int, p: int) -> ViewRating:
    return ViewRating(inst.view_u[l, p], inst.sun_u[t, p], inst.view_xy[l, p], inst.sun_xy[t, p])


def face_models(inst: Instance, views: list[View]) -> dict[int, FaceModel]:
    """Faces with a valid view; PlanError where the order-free value would be wrong."""
    by_face: dict[int, list[int]] = {}
    for i, v in enumerate(views):
        by_face.setdefault(v.face, []).append(i)
    return {face: _face_model(inst, face, members, views) for face, members in by_face.items()}


def _face_model(inst: Instance, face: int, members: list[int], views: list[View]) -> FaceModel:
    scores = {views[i].score for i in members}
    if max(scores) - min(scores) > 1e-12:
        raise PlanError(
            f"exact needs every view of a face to earn the same score; face {face} has "
            f"{', '.join(f'{s:g}' for s in sorted(scores))}"
        )
    step, cap = scores.pop(), float(inst.cap[face])
    model = FaceModel(first=min(step, cap), pair=min(step, max(cap - step, 0.0)))
    if model.pair > 0:
        _group_views(inst, model, members, views)
        if (model.partners or model.self_pairs) and cap > 2 * step + 1e-12:
            raise PlanError(
                f"exact supports faces that need at most two views (cap ≤ 2·step); face {face} "
                f"has step {step:g} and cap {cap:g}"
            )
    return model


def _group_views(inst: Instance, model: FaceModel, members: list[int], views: list[View]) -> None:
    keys: dict[tuple[object, ...], int] = {}
    for i in members:
        key = _pair_key(inst, views[i].rating)
        if key is None:
            continue  # no ratings: this view never pairs
        if key not in keys:
            keys[key] = len(model.groups)
            model.groups.append([])
        model.groups[keys[key]].append(i)
    reps = [views[g[0]].rating for g in model.groups]
    for g, a in enumerate(reps):
        if pair_reason(inst, a, a) == "":
            model.self_pairs.add(g)
        for h in range(g + 1, len(reps)):
            if pair_reason(inst, a, reps[h]) == "":
                model.partners.setdefault(g, []).append(h)
                model.partners.setdefault(h, []).append(g)


def _pair_key(inst: Instance, r: ViewRating) -> tuple[object, ...] | None:
    """Views with equal keys are interchangeable for `pair_reason`."""
    if r.view_u is None or r.view_xy is None:
        return None
    sun_matters = inst.thresholds.relative_illumination_max_deg is not None and r.sun_xy is not None
    sun = tuple(np.asarray(r.sun_xy).tolist()) if sun_matters else None
    return (tuple(np.asarray(r.view_xy).tolist()), sun)


def score_units(values: list[float]) -> int:
    """The smallest integer that makes every value whole (10^6 if none up to 10^9 does)."""
    denominator = 1
    for x in values:
        frac = Fraction(x).limit_denominator(10**6)
        if abs(float(frac) - x) > 1e-12:
            return 10**6
        denominator = math.lcm(denominator, frac.denominator)
        if denominator > 10**9:
            return 10**6
    return denominator


# ---------------------------------------------------------------------------------------
# Integer time and distance


@dataclass(frozen=True)
class Scale:
    """Ticks per second and distance units per metre."""

    ticks_per_s: float
    units_per_m: float

    def ticks_up(self, seconds: float) -> int:
        return math.ceil((seconds - EPS_S) * self.ticks_per_s)

    def ticks_down(self, seconds: float) -> int:
        return math.floor((seconds + EPS_S) * self.ticks_per_s)

    def units_up(self, metres: float) -> int:
        return math.ceil((metres - EPS_S) * self.units_per_m)

    def units_down(self, metres: float) -> int:
        return math.floor((metres + EPS_S) * self.units_per_m)


def power_of_ten_below(limit: float, largest: float) -> float:
    """10^k, k in [-3, 6], the largest with largest·10^k ≤ limit."""
    if largest <= 0 or not math.isfinite(largest):
        return 1.0
    k = math.floor(math.log10(limit / largest))
    return 10.0 ** min(6, max(-3, k))


def choose_scale(inst: Instance) -> Scale:
    horizon = max([n.close_s for n in inst.nodes] + [inst.rover.time_budget_s or 0.0, 1.0])
    budget = inst.rover.total_distance_m
    return Scale(power_of_ten_below(TICK_LIMIT, horizon), power_of_ten_below(TICK_LIMIT, budget or 1.0))


def shortest(matrix: np.ndarray) -> np.ndarray:
    """All-pairs shortest paths (Floyd–Warshall) of a non-negative matrix with inf."""
    out = matrix.astype(float).copy()
    np.fill_diagonal(out, np.minimum(np.diag(out), 0.0))
    for k in range(len(out)):
        out = np.minimum(out, out[:, k : k + 1] + out[k : k + 1, :])
    return out


# ---------------------------------------------------------------------------------------
# The model


@dataclass
class Route:
    """The circuit's data: which nodes take part and their integer windows."""

    nodes: list[int]  # instance node indices; circuit index = 1 + position in this list
    earliest: dict[int, int]  # ticks
    latest: dict[int, int]  # ticks: latest start of the first image
    close: dict[int, int]  # ticks: latest start of any image


@dataclass
class _Walk:
    """A plan in the model's terms: circuit indices, start ticks, chosen view indices."""

    route: list[int] = field(default_factory=list)
    starts: dict[int, int] = field(default_factory=dict)
    images: set[int] = field(default_factory=set)
    twice: set[int] = field(default_factory=set)


class OutOfTime(Exception):
    """The model was left unfinished: `stop()` said so between two of its parts. Private to
    this plugin: the planner catches it and returns the best plan it already has."""


CHECK_EVERY = 256  # arcs or views between two looks at the clock in the long loops


class ExactModel:
    """Builds the CP-SAT model; `stops(solver)` reads a plan back out of a solution.

    `stop` (optional) is asked between node groups and constraint families while building;
    once it says True the build raises OutOfTime. Everything lives on this object, so a
    build stopped half way leaves nothing behind: the next one starts from scratch.
    """

    def __init__(self, inst: Instance, locked: tuple[Stop, ...] = (),
                 stop: Callable[[], bool] | None = None) -> None:
        self._give_up = stop
        self._on_time()
        self.inst = inst
        self.scale = choose_scale(inst)
        self.model = cp_model.CpModel()
        self.views = valid_views(inst)
        self.faces = face_models(inst, self.views)
        self.locked = _locked_faces(inst, locked)
        self.units = score_units([x for f in self.faces.values() for x in (f.first, f.pair)])
        self._on_time()
        self.route = self._route()
        self._on_time()
        self._variables()
        self._on_time()
        self._value()
        self._on_time()
        self._schedule()

    def _on_time(self, count: int = 0) -> None:
        """Raise OutOfTime if `stop` says so (asked every CHECK_EVERY-th `count` only)."""
        if self._give_up is not None and count % CHECK_EVERY == 0 and self._give_up():
            raise OutOfTime

    # -- which nodes, which windows ---------------------------------------------------
    def _route(self) -> Route:
        """Nodes with a valid view (or locked) that can be reached, imaged and left in time."""
        self.travel_ticks = self._rounded_up(self.inst.dist / self.inst.v_eff, self.scale.ticks_up)
        self.metre_units = self._rounded_up(self.inst.dist, self.scale.units_up)
        self.shortest_ticks = shortest(self.travel_ticks)
        self.shortest_m = shortest(self.inst.dist)
        route = Route([], {}, {}, {})
        for k, n in enumerate(sorted({v.node for v in self.views} | set(self.locked))):
            self._on_time(k)
            window = self._window(n)
            if window is not None:
                route.nodes.append(n)
                route.earliest[n], route.latest[n], route.close[n] = window
        missing = set(self.locked) - set(route.nodes)
        if missing:
            raise PlanError(f"exact: locked node(s) {sorted(missing)} cannot be reached in time or distance")
        return route

    def _window(self, n: int) -> tuple[int, int, int] | None:
        """(earliest first image, latest first image, latest any image) in ticks, or None."""
        inst, sc = self.inst, self.scale
        node, start, end = inst.nodes[n], inst.spec.positions.start, inst.spec.positions.end
        budget, limit = inst.rover.time_budget_s, inst.rover.total_distance_m
        close_s = node.close_s if budget is None or end is not None else min(node.close_s, budget)
        close = sc.ticks_down(close_s)
        earliest = max(sc.ticks_up(node.open_s), self.shortest_ticks[start, node.position])
        latest = float(close)
        via_m = self.shortest_m[start, node.position]
        if end is not None:
            via_m += self.shortest_m[node.position, end]
            if budget is not None:
                back = self.least_service(n) + self.shortest_ticks[node.position, end]
                latest = min(latest, sc.ticks_down(budget) - back)
        if earliest > latest or not math.isfinite(via_m) or (limit is not None and via_m > limit + 1e-9):
            return None
        return int(earliest), int(latest), close

    def least_service(self, n: int) -> int:
        """Ticks a visit to n takes at least: one image, or a locked stop's images."""
        count = len(self.locked[n]) if n in self.locked else 1
        return count * self.scale.ticks_up(self.inst.nodes[n].service_s)

    @staticmethod
    def _rounded_up(values: np.ndarray, up: Callable[[float], int]) -> np.ndarray:
        out = np.full(values.shape, np.inf)
        finite = np.isfinite(values)
        out[finite] = [up(float(x)) for x in values[finite]]
        return out

    def travel(self, a: int, b: int) -> int:
        """Ticks to drive from position a to b, rounded up."""
        return int(self.travel_ticks[a, b])

    def metres(self, a: int, b: int) -> int:
        """Distance units from position a to b, rounded up."""
        return int(self.metre_units[a, b])

    # -- variables -------------------------------------------------------------------------
    def _variables(self) -> None:
        m, route = self.model, self.route
        kept = set(route.nodes)
        self.view_vars: dict[int, cp_model.IntVar] = {}
        self.twice_vars: dict[int, cp_model.IntVar] = {}
        self.visited = {n: m.new_bool_var(f"visit_{n}") for n in route.nodes}
        self.start = {n: m.new_int_var(route.earliest[n], route.latest[n], f"start_{n}") for n in route.nodes}
        self_pair_views = {i for f in self.faces.values() for g in f.self_pairs for i in f.groups[g]}
        for i, v in enumerate(self.views):
            self._on_time(i)
            if v.node not in kept:
                continue
            self.view_vars[i] = m.new_bool_var(f"image_{v.node}_{v.face}")
            m.add_implication(self.view_vars[i], self.visited[v.node])
            if i in self_pair_views:
                self.twice_vars[i] = m.new_bool_var(f"again_{v.node}_{v.face}")
                m.add_implication(self.twice_vars[i], self.view_vars[i])
        self.at_node: dict[int, list[int]] = {n: [] for n in route.nodes}
        for i in self.view_vars:
            self.at_node[self.views[i].node].append(i)
        for k, n in enumerate(route.nodes):
            self._on_time(k)
            if n in self.locked:
                self._lock(n)
            else:  # a stop images something
                m.add_bool_or([self.view_vars[i] for i in self.at_node[n]]).only_enforce_if(self.visited[n])

    def _lock(self, n: int) -> None:
        faces = self.locked[n]
        self.model.add(self.visited[n] == 1)
        for i in self.at_node[n]:
            count = faces.count(self.views[i].face)
            self.model.add(self.view_vars[i] == int(count >= 1))
            if i in self.twice_vars:
                self.model.add(self.twice_vars[i] == int(count >= 2))

    def images(self, n: int) -> cp_model.LinearExpr:
        """How many images node n takes (0 when not visited)."""
        if n in self.locked:
            return cp_model.LinearExpr.term(self.visited[n], len(self.locked[n]))
        terms = [self.view_vars[i] for i in self.at_node[n]]
        terms += [self.twice_vars[i] for i in self.at_node[n] if i in self.twice_vars]
        return cp_model.LinearExpr.sum(terms)

    # -- value ------------------------------------------------------------------------------
    def _value(self) -> None:
        """Every indicator equals what it stands for, so any solution's objective is its J."""
        objective = []
        for face, fm in sorted(self.faces.items()):
            self._on_time()
            seen = self._any([self.view_vars[i] for i in self._face_views(face)], f"seen_{face}")
            if seen is None:
                continue
            objective.append(self._units(fm.first) * seen)
            paired = self._pair(face, fm) if fm.pair > 0 else None
            if paired is not None:
                objective.append(self._units(fm.pair) * paired)
        self.objective = sum(objective)
        self.model.maximize(self.objective)

    def _face_views(self, face: int) -> list[int]:
        return [i for i in self.view_vars if self.views[i].face == face]

    def _units(self, value: float) -> int:
        return round(value * self.units)

    def _any(self, literals: list[cp_model.IntVar], name: str) -> cp_model.IntVar | None:
        """A literal equal to OR(literals); None for an empty list."""
        if len(literals) <= 1:
            return literals[0] if literals else None
        y = self.model.new_bool_var(name)
        self.model.add_bool_or(literals).only_enforce_if(y)
        for x in literals:
            self.model.add_implication(x, y)
        return y

    def _pair(self, face: int, fm: FaceModel) -> cp_model.IntVar | None:
        """A literal equal to [the chosen views of `face` hold a stereo pair]."""
        groups = [
            self._any([self.view_vars[i] for i in members if i in self.view_vars], f"group_{face}_{g}")
            for g, members in enumerate(fm.groups)
        ]
        anchors = []
        for g, y in enumerate(groups):
            partners = [p for h in fm.partners.get(g, []) if (p := groups[h]) is not None]
            if y is not None and g in fm.self_pairs:
                partners.append(self._two_in_group(face, g, fm.groups[g]))
            if y is not None and partners:
                anchors.append(self._anchor(y, partners, f"anchor_{face}_{g}"))
        return self._any(anchors, f"pair_{face}")

    def _anchor(self, y: cp_model.IntVar, partners: list[cp_model.IntVar], name: str) -> cp_model.IntVar:
        """A literal equal to y AND OR(partners): group y holds one view of a pair."""
        anchor = self.model.new_bool_var(name)
        self.model.add_implication(anchor, y)
        self.model.add_bool_or(partners).only_enforce_if(anchor)
        for p in partners:
            self.model.add_bool_or([y.negated(), p.negated(), anchor])
        return anchor

    def _two_in_group(self, face: int, g: int, members: list[int]) -> cp_model.IntVar:
        """A literal equal to [the group holds two images: two views, or one taken twice]."""
        terms = [self.view_vars[i] for i in members if i in self.view_vars]
        terms += [self.twice_vars[i] for i in members if i in self.twice_vars]
        two = self.model.new_bool_var(f"two_{face}_{g}")
        self.model.add(sum(terms) >= 2).only_enforce_if(two)
        self.model.add(sum(terms) <= 1).only_enforce_if(two.negated())
        return two

    # -- schedule ---------------------------------------------------------------------------
    def _schedule(self) -> None:
        m, inst, route = self.model, self.inst, self.route
        self.depart: dict[int, cp_model.IntVar] = {}
        for n in route.nodes:
            service = self.scale.ticks_up(inst.nodes[n].service_s)
            if service == 0:
                self.depart[n] = self.start[n]
                continue
            depart = m.new_int_var(route.earliest[n], route.close[n] + service, f"depart_{n}")
            m.add(depart == self.start[n] + self.images(n) * service)
            self.depart[n] = depart
        self.arcs: list[tuple[int, int, cp_model.LiteralT]] = []  # with the self-loops
        self.arc_vars: dict[tuple[int, int], cp_model.IntVar] = {}
        self.arc_metres: list[tuple[cp_model.IntVar, int]] = []
        self.arc_ticks: list[tuple[cp_model.IntVar, int]] = []
        self._on_time()
        self._depot_arcs()
        self._on_time()
        self._node_arcs()
        self._on_time()
        if self.arcs:
            m.add_circuit(self.arcs)
        else:  # not even the empty plan reaches the end position
            m.add_bool_or([])
        self._on_time()
        self._locked_order()
        limit = inst.rover.total_distance_m
        if limit is not None:
            metres = cp_model.LinearExpr.weighted_sum([lit for lit, _ in self.arc_metres],
                                                      [u for _, u in self.arc_metres])
            m.add(metres <= self.scale.units_down(limit))
        self._on_time()
        self._route_duration()

    def _route_duration(self) -> None:
        """Redundant, for the bound: driving plus imaging fit in the mission, waits aside.

        The arc implications alone give the LP relaxation no sense of time.
        """
        inst, sc = self.inst, self.scale
        imaging = [self.images(n) * sc.ticks_up(inst.nodes[n].service_s) for n in self.route.nodes]
        if inst.spec.positions.end is not None and inst.rover.time_budget_s is not None:
            horizon = sc.ticks_down(inst.rover.time_budget_s)  # the return leg is in arc_ticks
        else:  # up to the start of the last image
            horizon = max(self.route.close.values(), default=0)
            horizon += max((sc.ticks_up(inst.nodes[n].service_s) for n in self.route.nodes), default=0)
        driving = cp_model.LinearExpr.weighted_sum([lit for lit, _ in self.arc_ticks], [t for _, t in self.arc_ticks])
        self.model.add(driving + cp_model.LinearExpr.sum(imaging) <= horizon)

    def _locked_order(self) -> None:
        """Locked stops keep their order (ties in time aside, when legs and service are 0)."""
        order = list(self.locked)
        for a, b in zip(order, order[1:]):
            pa, pb = self.inst.nodes[a].position, self.inst.nodes[b].position
            if not math.isfinite(self.shortest_ticks[pa, pb]):
                raise PlanError(f"exact: locked node {b} cannot be reached from locked node {a}")
            self.model.add(self.start[b] >= self.depart[a] + int(self.shortest_ticks[pa, pb]))

    def _arc(self, i: int, j: int, metres: int, ticks: int, name: str) -> cp_model.IntVar:
        lit = self.model.new_bool_var(name)
        self.arcs.append((i, j, lit))
        self.arc_vars[i, j] = lit
        if metres:
            self.arc_metres.append((lit, metres))
        if ticks:
            self.arc_ticks.append((lit, ticks))
        return lit

    def _depot_arcs(self) -> None:
        inst, m = self.inst, self.model
        start, end = inst.spec.positions.start, inst.spec.positions.end
        budget = inst.rover.time_budget_s
        if self._empty_plan_ok():
            home_m, home_t = (self.metres(start, end), self.travel(start, end)) if end is not None else (0, 0)
            home = self._arc(0, 0, home_m, home_t if budget is not None else 0, "stay_home")
            for visited in self.visited.values():  # or zero-time loops could float free
                m.add_implication(visited, home.negated())
        for k, n in enumerate(self.route.nodes, start=1):
            self._on_time(k)
            position = inst.nodes[n].position
            self.arcs.append((k, k, self.visited[n].negated()))
            if math.isfinite(inst.dist[start, position]):
                travel = self.travel(start, position)
                lit = self._arc(0, k, self.metres(start, position), travel, f"leave_{n}")
                m.add(self.start[n] >= travel).only_enforce_if(lit)
            if end is None:
                self._arc(k, 0, 0, 0, f"finish_{n}")
            elif math.isfinite(inst.dist[position, end]):
                back = self.travel(position, end) if budget is not None else 0
                lit = self._arc(k, 0, self.metres(position, end), back, f"finish_{n}")
                if budget is not None:
                    arrive = self.depart[n] + self.travel(position, end)
                    m.add(arrive <= self.scale.ticks_down(budget)).only_enforce_if(lit)

    def _empty_plan_ok(self) -> bool:
        inst = self.inst
        start, end = inst.spec.positions.start, inst.spec.positions.end
        if end is None:
            return True
        leg = float(inst.dist[start, end])
        limit, budget = inst.rover.total_distance_m, inst.rover.time_budget_s
        return (
            math.isfinite(leg)
            and (limit is None or leg <= limit + 1e-9)
            and (budget is None or leg / inst.v_eff <= budget + 1e-9)
        )

    def _node_arcs(self) -> None:
        """Arcs between nodes that can follow each other in time and within the distance.

        Quadratic in nodes (127k arcs on gale-pit): the legs are looked up for all arcs at
        once and the loop runs over plain ints, which halves its time against numpy rows."""
        rows, cols = np.nonzero(self._possible_arcs())
        pos = np.array([self.inst.nodes[n].position for n in self.route.nodes], int)
        ticks = self.travel_ticks[pos[rows], pos[cols]].astype(np.int64).tolist()
        units = self.metre_units[pos[rows], pos[cols]].astype(np.int64).tolist()
        nodes = self.route.nodes
        for count, (a, b, travel, metres) in enumerate(zip(rows.tolist(), cols.tolist(), ticks, units)):
            self._on_time(count)
            n, k = nodes[a], nodes[b]
            lit = self._arc(a + 1, b + 1, metres, travel, f"go_{n}_{k}")
            self.model.add(self.start[k] >= self.depart[n] + travel).only_enforce_if(lit)

    def _possible_arcs(self) -> np.ndarray:
        """[N, N] over route nodes: n can be left in time to start at k, within the distance."""
        inst, route = self.inst, self.route
        pos = np.array([inst.nodes[n].position for n in route.nodes], int)
        earliest = np.array([route.earliest[n] + self.least_service(n) for n in route.nodes], float)
        latest = np.array([route.latest[n] for n in route.nodes], float)
        with np.errstate(invalid="ignore"):
            ok = earliest[:, None] + self.travel_ticks[np.ix_(pos, pos)] <= latest[None, :]
            limit, end = inst.rover.total_distance_m, inst.spec.positions.end
            if limit is not None:
                tail = self.shortest_m[pos, end] if end is not None else np.zeros(len(pos))
                via = self.shortest_m[inst.spec.positions.start, pos][:, None] + inst.dist[np.ix_(pos, pos)]
                ok &= via + tail[None, :] <= limit + 1e-9
        np.fill_diagonal(ok, False)
        return ok

    # -- a warm start -----------------------------------------------------------------------
    def hint(self, stops: tuple[Stop, ...]) -> bool:
        """Seed the search with a plan; False (and no hint) if the model cannot express it."""
        walked = self._walk(stops)
        if walked is None:
            return False
        m = self.model
        used = set(zip([0] + walked.route, walked.route + [0]))
        # one hint per arc (tens of thousands): appended in bulk, as add_hint would one by one
        arcs = self.arc_vars  # their literals are plain variables (index ≥ 0)
        hint = m.proto.solution_hint
        hint.vars.extend(lit.index for lit in arcs.values())
        hint.values.extend(int(arc in used) for arc in arcs)
        for n, var in self.visited.items():
            m.add_hint(var, n in walked.starts)
        for n, s in walked.starts.items():
            m.add_hint(self.start[n], s)
        for i, var in self.view_vars.items():
            m.add_hint(var, i in walked.images)
        for i, var in self.twice_vars.items():
            m.add_hint(var, i in walked.twice)
        return True

    def _walk(self, stops: tuple[Stop, ...]) -> _Walk | None:
        """The plan in the model's integers, or None where it breaks a model constraint."""
        inst, route, sc = self.inst, self.route, self.scale
        index = {n: k for k, n in enumerate(route.nodes, start=1)}
        view_of = {(self.views[i].node, self.views[i].face): i for i in self.view_vars}
        walk = _Walk()
        position, clock, metres = inst.spec.positions.start, 0, 0
        for stop in stops:
            n, node = stop.node, inst.nodes[stop.node]
            if n not in index or n in walk.starts or not math.isfinite(inst.dist[position, node.position]):
                return None
            if n in self.locked and tuple(stop.faces) != self.locked[n]:
                return None
            taken = [view_of[(n, f)] for f in dict.fromkeys(stop.faces) if (n, f) in view_of]
            twice = [i for i in taken if i in self.twice_vars and stop.faces.count(self.views[i].face) > 1]
            count = len(stop.faces) if n in self.locked else len(taken) + len(twice)
            if count == 0 and n not in self.locked:
                return None
            start = max(clock + self.travel(position, node.position), route.earliest[n])
            clock = start + sc.ticks_up(node.service_s) * count
            if start > route.latest[n] or clock > route.close[n] + sc.ticks_up(node.service_s):
                return None
            metres += self.metres(position, node.position)
            position = node.position
            walk.route.append(index[n])
            walk.starts[n] = start
            walk.images.update(taken)
            walk.twice.update(twice)
        return walk if self._walk_ends(position, clock, metres) else None

    def _walk_ends(self, position: int, clock: int, metres: int) -> bool:
        inst = self.inst
        end, budget, limit = inst.spec.positions.end, inst.rover.time_budget_s, inst.rover.total_distance_m
        if end is not None:
            if not math.isfinite(inst.dist[position, end]):
                return False
            metres += self.metres(position, end)
            if budget is not None and clock + self.travel(position, end) > self.scale.ticks_down(budget):
                return False
        return limit is None or metres <= self.scale.units_down(limit)

    # -- reading a solution ------------------------------------------------------------------
    def stops(self, solver: cp_model.CpSolver) -> tuple[Stop, ...]:
        successor = {i: j for i, j, lit in self.arcs if i != j and solver.boolean_value(lit)}
        out = []
        k = successor.get(0, 0)
        while k != 0:
            out.append(self._stop(solver, self.route.nodes[k - 1]))
            k = successor[k]
        return tuple(out)

    def _stop(self, solver: cp_model.CpSolver, n: int) -> Stop:
        if n in self.locked:
            return Stop(n, self.locked[n], locked=True)
        faces = [self.views[i].face for i in self.at_node[n] if solver.boolean_value(self.view_vars[i])]
        again = [self.views[i].face for i in self.at_node[n]
                 if i in self.twice_vars and solver.boolean_value(self.twice_vars[i])]
        return Stop(n, tuple(faces + again))


def _locked_faces(inst: Instance, locked: tuple[Stop, ...]) -> dict[int, tuple[int, ...]]:
    out: dict[int, tuple[int, ...]] = {}
    for stop in locked:
        if stop.node in out:
            raise PlanError(f"exact visits each node at most once; node {stop.node} is locked twice")
        out[stop.node] = tuple(stop.faces)
    return out
