"""Plain OPTW (explicit nodes whose scores add up): a classic route model and its ILS.

Scores add up when every face is listed at exactly one node: a node's value is then fixed,
Σ min(score, cap) over its faces, and imaging all of them takes one service time each.

The route is start → visits → end. Its schedule is max-plus linear, so it is computed with
prefix sums and running maxima, for one route or a batch of candidate routes at once:
with P_i the sum of service and travel before point i, the start of service is
`start_i = P_i + max_{j ≤ i}(open_j − P_j)`; MaxShift (how much later a visit could start
with every later visit and the return still in the rules) is a running minimum from the
end. Inserting any unrouted node into any gap is then O(1) each, all at once in numpy
(Vansteenwegen et al. 2009: ratio score² / shift).

Schedule rules (DESIGN §6, benchmarks/optw/FORMAT.md): travel time = distance / v_eff;
service starts at max(arrival, open) and every image must start by close (the last of k
images by close − (k−1)·service); back at the end position by the time budget; with no end
position, every image must start by the budget.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pvt_app.errors import PlanError
from pvt_app.optwind.instance import Instance
from pvt_app.optwind.plan import Stop

EPS = 0.5e-9  # tighter than the validator's 1e-9, so float order never flips a verdict


@dataclass(frozen=True)
class Additive:
    """Per node: the faces imaged there (as listed) and what each earns."""

    faces: tuple[tuple[int, ...], ...]
    gains: tuple[tuple[float, ...], ...]


def additive_values(inst: Instance) -> Additive | None:
    """Per-node values if scores add up (each face listed at exactly one node), else None."""
    if not inst.explicit or inst.spec.nodes is None:
        return None
    seen: set[int] = set()
    faces, gains = [], []
    for node in inst.spec.nodes:
        mine, earn = [], []
        for v in node.views:
            if v.face in seen:
                return None
            seen.add(v.face)
            mine.append(v.face)
            earn.append(min(float(v.score), float(inst.cap[v.face])))
        faces.append(tuple(mine))
        gains.append(tuple(earn))
    return Additive(tuple(faces), tuple(gains))


class RouteModel:
    """The instance as arrays over points: nodes 0..n-1, the start n, the end n + 1, and one
    point per locked stop after those (a locked stop has its own faces, so its own duration,
    latest start and value)."""

    def __init__(self, inst: Instance, add: Additive, locked: tuple[Stop, ...] = ()) -> None:
        nodes = inst.nodes
        n = len(nodes)
        self.n, self.S, self.E = n, n, n + 1
        self.budget = inst.rover.time_budget_s
        self.has_end = inst.spec.positions.end is not None
        self.d_limit = inst.rover.total_distance_m
        self.lt = inst.spec.failure.lambda_t_per_h
        self.ld = inst.spec.failure.lambda_d_per_m
        self.faces: list[tuple[int, ...]] = list(add.faces) + [(), ()]
        gains: list[tuple[float, ...]] = list(add.gains) + [(), ()]
        pos = [nd.position for nd in nodes] + [inst.spec.positions.start, inst.spec.positions.end or 0]
        opens = [nd.open_s for nd in nodes] + [0.0, 0.0]
        closes = [nd.close_s for nd in nodes] + [0.0, math.inf]
        service = [nd.service_s for nd in nodes] + [0.0, 0.0]
        earned: set[int] = set()
        for s in locked:
            listed = dict(zip(add.faces[s.node], add.gains[s.node]))
            g = []
            for f in s.faces:
                g.append(listed.get(f, 0.0) if f not in earned else 0.0)
                earned.add(f)
            self.faces.append(tuple(s.faces))
            gains.append(tuple(g))
            pos.append(nodes[s.node].position)
            opens.append(nodes[s.node].open_s)
            closes.append(nodes[s.node].close_s)
            service.append(nodes[s.node].service_s)
        self.locked = locked
        self.gains = gains
        k = np.array([len(f) for f in self.faces])
        self.pos = np.array(pos, int)
        self.open = np.array(opens, float)
        self.service = np.array(service, float)
        self.dur = self.service * k
        self.value = np.array([sum(g) for g in gains], float)
        close = np.array(closes, float)
        if self.budget is not None and not self.has_end:
            close = np.minimum(close, self.budget)
        self.latest = close - np.maximum(k - 1, 0) * self.service
        self.latest[self.S] = 0.0
        self.latest[self.E] = self.budget if (self.has_end and self.budget is not None) else math.inf
        dist = inst.dist[np.ix_(self.pos, self.pos)].copy()
        if not self.has_end:
            dist[:, self.E] = 0.0
        self.D = dist
        self.TT = np.where(np.isfinite(dist), dist / inst.v_eff, np.inf)
        self.TT_flat = self.TT.ravel()
        self.TT_T_flat = np.ascontiguousarray(self.TT.T).ravel()
        self.D_flat = self.D.ravel()
        self.D_T_flat = np.ascontiguousarray(self.D.T).ravel()
        self.n_points = len(self.pos)
        self.D_list = self.D.tolist()
        self.free = np.array([i for i in range(n) if self.value[i] > 0
                              and i not in {s.node for s in locked}], int)

    def locked_points(self) -> list[int]:
        return list(range(self.n + 2, self.n + 2 + len(self.locked)))

    def stop(self, point: int) -> Stop:
        if point >= self.n + 2:
            s = self.locked[point - self.n - 2]
            return Stop(s.node, tuple(s.faces), locked=True)
        return Stop(point, self.faces[point])

    # -- schedules of many routes at once -------------------------------------------------
    def schedules(self, routes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """routes[B, m] point ids (start … end): (feasible[B], end arrival[B])."""
        legs = self.TT[routes[:, :-1], routes[:, 1:]]
        inc = self.dur[routes[:, :-1]] + legs
        P = np.zeros(routes.shape)
        np.cumsum(inc, axis=1, out=P[:, 1:])
        start = P + np.maximum.accumulate(self.open[routes] - P, axis=1)
        ok = np.all(start <= self.latest[routes] + EPS, axis=1)
        if self.d_limit is not None:
            ok &= self.D[routes[:, :-1], routes[:, 1:]].sum(axis=1) <= self.d_limit + 1e-9
        return ok, start[:, -1]


class Route:
    """A route (start … end) with its schedule. `pts` is the point list; the numpy arrays
    `dep`, `arr` and `slack` (wait + MaxShift) feed the vectorised insertion test."""

    __slots__ = ("m", "pts", "arr", "dep", "slack", "start", "feasible", "score", "length", "EJ")

    def __init__(self, model: RouteModel, pts: list[int] | np.ndarray) -> None:
        self.m = model
        self.pts = [int(p) for p in pts]
        self.update()

    def copy(self) -> Route:
        other = Route.__new__(Route)
        for name in self.__slots__:
            setattr(other, name, getattr(self, name))
        other.pts = list(self.pts)
        return other

    def update(self) -> None:
        """Schedule by the max-plus prefix form (see the module docstring)."""
        m = self.m
        pts = np.array(self.pts)
        legs = m.TT[pts[:-1], pts[1:]]
        dur = m.dur[pts]
        P = np.zeros(len(pts))
        np.cumsum(dur[:-1] + legs, out=P[1:])
        start = P + np.maximum.accumulate(m.open[pts] - P)
        arr = np.empty(len(pts))
        arr[0] = 0.0
        arr[1:] = start[:-1] + dur[:-1] + legs
        wait = start - arr
        latest = m.latest[pts]
        W = np.cumsum(wait)
        # MaxShift_i = min_{j >= i} (latest_j - start_j + W_j) - W_i; slack adds the own wait
        ms = np.minimum.accumulate((latest - start + W)[::-1])[::-1] - W
        self.start, self.arr, self.dep = start, arr, start + dur
        self.slack = wait + ms
        self.feasible = bool(np.all(start <= latest + EPS))
        self.length = float(m.D[pts[:-1], pts[1:]].sum()) if m.d_limit is not None else 0.0
        if m.d_limit is not None and self.length > m.d_limit + 1e-9:
            self.feasible = False
        self.score = float(m.value[pts].sum())
        self.EJ = self._expected() if (m.lt or m.ld) else self.score

    def _expected(self) -> float:
        m, pts = self.m, self.pts
        d = m.D_list
        total, driven = 0.0, 0.0
        for i, p in enumerate(pts):
            if i:
                driven += d[pts[i - 1]][p]
            wd = math.exp(-m.ld * driven)
            for j, g in enumerate(m.gains[p]):
                if g > 0:
                    total += g * wd * math.exp(-m.lt * (self.start[i] + j * m.service[p]) / 3600.0)
        return total

    @property
    def J(self) -> float:
        return self.score

    @property
    def visits(self) -> list[int]:
        return self.pts[1:-1]

    # -- insertion ---------------------------------------------------------------------------
    def insertion_table(self, cand: np.ndarray, gaps: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """(shift[c, g], feasible[c, g]) of inserting cand[c] into gap g (between pts[g] and
        pts[g + 1]); `gaps` limits the test to some gaps."""
        m = self.m
        n_pts = m.n_points
        pts = np.asarray(self.pts)
        if gaps is None:
            prev, nxt = pts[:-1], pts[1:]
            dep, arr, slack = self.dep[:-1], self.arr[1:], self.slack[1:]
        else:
            prev, nxt = pts[gaps], pts[gaps + 1]
            dep, arr, slack = self.dep[gaps], self.arr[gaps + 1], self.slack[gaps + 1]
        row = cand[:, None] * n_pts
        s = np.maximum(dep[None, :] + m.TT_T_flat[row + prev[None, :]], m.open[cand][:, None])
        shift = s + (m.dur[cand][:, None] - arr[None, :]) + m.TT_flat[row + nxt[None, :]]
        ok = (s <= m.latest[cand][:, None] + EPS) & (shift <= slack[None, :] + EPS)
        if m.d_limit is not None:
            extra = m.D_T_flat[row + prev[None, :]] + m.D_flat[row + nxt[None, :]] - m.D[prev, nxt][None, :]
            ok &= extra <= m.d_limit - self.length + 1e-9
        return shift, ok

    def replacement_table(self, cand: np.ndarray, at: np.ndarray) -> np.ndarray:
        """feasible[c, a]: can cand[c] take the place of the visit at route position at[a]?

        O(1) per pair from the schedule: cand[c] starts after the visit before at[a] and
        drives on to the visit after it; that visit may arrive at most its slack later
        (its arrival in this route plus wait and MaxShift), so every later one keeps its
        window and the end stays in reach."""
        m = self.m
        n_pts = m.n_points
        pts = np.asarray(self.pts)
        prev, nxt = pts[at - 1], pts[at + 1]
        row = cand[:, None] * n_pts
        s = np.maximum(self.dep[at - 1][None, :] + m.TT_T_flat[row + prev[None, :]], m.open[cand][:, None])
        shift = s + m.dur[cand][:, None] + m.TT_flat[row + nxt[None, :]] - self.arr[at + 1][None, :]
        ok = (s <= m.latest[cand][:, None] + EPS) & (shift <= self.slack[at + 1][None, :] + EPS)
        if m.d_limit is not None:
            here = pts[at]
            extra = (m.D_T_flat[row + prev[None, :]] + m.D_flat[row + nxt[None, :]]
                     - (m.D[prev, here] + m.D[here, nxt])[None, :])
            ok &= extra <= m.d_limit - self.length + 1e-9
        return ok

    def insert(self, node: int, gap: int) -> None:
        self.pts.insert(gap + 1, int(node))
        self.update()

    def remove(self, positions) -> None:
        """Remove the visits at route positions (indices into pts)."""
        gone = {int(i) for i in positions}
        self.pts = [p for i, p in enumerate(self.pts) if i not in gone]
        self.update()


def check_locked(route: Route) -> None:
    if not route.feasible:
        raise PlanError("ils: the locked stops alone break a schedule rule; score them to see which")


# ---------------------------------------------------------------------------------------
# Shortening a route without changing its visits: relocate one visit, or reverse a segment


def _moves(k: int, window: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """All relocations and reversals of visits 1..k within `window` places, as (is_reversal,
    i, j): a relocation takes the visit at place i to place j, a reversal turns places
    i < j around."""
    i, j = np.meshgrid(np.arange(1, k + 1), np.arange(1, k + 1), indexing="ij")
    near = (i != j) & (np.abs(i - j) <= window)
    ri, rj = i[near], j[near]
    up = ri < rj
    kind = np.concatenate([np.zeros(len(ri), bool), np.ones(int(up.sum()), bool)])
    return kind, np.concatenate([ri, ri[up]]), np.concatenate([rj, rj[up]])


def _moved(pts: np.ndarray, kind: np.ndarray, i: np.ndarray, j: np.ndarray) -> np.ndarray:
    """The routes [B, len(pts)] after each move."""
    r = np.arange(len(pts))[None, :]
    I, J = i[:, None], j[:, None]
    later = np.where((r >= I) & (r < J), r + 1, np.where(r == J, I, r))
    earlier = np.where((r > J) & (r <= I), r - 1, np.where(r == J, I, r))
    turned = np.where((r >= I) & (r <= J), I + J - r, r)
    src = np.where(kind[:, None], turned, np.where(J > I, later, earlier))
    return pts[src]


_MOVES: dict[tuple[int, int], tuple[np.ndarray, np.ndarray, np.ndarray]] = {}


def _travel_change(TT: np.ndarray, pts: np.ndarray, kind: np.ndarray, i: np.ndarray, j: np.ndarray) -> np.ndarray:
    """Each move's change of the route's travel time, O(1) per move: the legs it removes
    and adds (a reversal also turns its inner legs around: prefix sums of both ways)."""
    p = pts
    fwd = np.concatenate([[0.0], np.cumsum(TT[p[:-1], p[1:]])])  # fwd[t]: travel start → p[t]
    back = np.concatenate([[0.0], np.cumsum(TT[p[1:], p[:-1]])])  # the same legs driven backwards
    with np.errstate(invalid="ignore"):
        # relocation of the visit at i to place j
        out_i = TT[p[i - 1], p[i + 1]] - TT[p[i - 1], p[i]] - TT[p[i], p[i + 1]]
        later = TT[p[j], p[i]] + TT[p[i], p[j + 1]] - TT[p[j], p[j + 1]]
        earlier = TT[p[j - 1], p[i]] + TT[p[i], p[j]] - TT[p[j - 1], p[j]]
        relocation = out_i + np.where(j > i, later, earlier)
        # reversal of places i..j
        reversal = (TT[p[i - 1], p[j]] + TT[p[i], p[j + 1]] - TT[p[i - 1], p[i]] - TT[p[j], p[j + 1]]
                    + (back[j] - back[i]) - (fwd[j] - fwd[i]))
        return np.where(kind, reversal, relocation)


def shorten(route: Route, locked: np.ndarray, window: int = 12, rounds: int = 50) -> bool:
    """Apply the best travel-time-reducing feasible move until none is left. Locked visits
    keep their relative order (moves never pass one locked visit over another).

    Only the moves that cut travel are built as routes and rescheduled."""
    m = route.m
    changed = False
    for _ in range(rounds):
        k = len(route.pts) - 2
        if k < 2:
            return changed
        key = (k, window)
        if key not in _MOVES:
            if len(_MOVES) > 64:
                _MOVES.clear()
            _MOVES[key] = _moves(k, window)
        kind, i, j = _MOVES[key]
        pts = np.asarray(route.pts)
        delta = _travel_change(m.TT, pts, kind, i, j)
        better = np.flatnonzero(delta < -1e-7)
        if not len(better):
            return changed
        routes = _moved(pts, kind[better], i[better], j[better])
        delta = delta[better]
        if locked.any():
            keep = _locked_order_kept(routes, locked, pts)
            routes, delta = routes[keep], delta[keep]
            if len(routes) == 0:
                return changed
        ok, _ = m.schedules(routes)
        if not ok.any():
            return changed
        route.pts = routes[ok][int(np.argmin(delta[ok]))].tolist()
        route.update()
        changed = True
    return changed


def _locked_order_kept(routes: np.ndarray, locked: np.ndarray, pts: np.ndarray) -> np.ndarray:
    want = pts[locked[pts]]
    got = routes[locked[routes]].reshape(len(routes), -1)
    return np.all(got == want[None, :], axis=1)
