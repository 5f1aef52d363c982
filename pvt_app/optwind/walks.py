"""The walk bound: an exhaustive search over where the rover is, and when (grid instances).

The path relaxation (bounds.py) knows *where* the rover goes but lets it take a view at a
position it passed early in any later division, as if coming back cost nothing. This bound
follows the rover in time instead. It searches every walk of a relaxed problem R:

- the rover makes *stays*: at position l from its arrival `a` to a departure `dep ≥ a` it
  chooses (it may wait anywhere, not only for a window), then drives the shortest-path
  distance to the next position at `v_eff`; the total driven is within the budget;
- with a named end e the walk goes on from its last stay to e: the total driven *and*
  `d(l, e)` from the last stay l is within the distance budget, and, with a time budget B,
  leaving the last stay at `dep` it reaches e by B (`dep + d(l, e)/v_eff ≤ B`);
- images take no time, and a stay takes every valid view of every division whose window
  [t·Δ, (t+1)·Δ] meets [a, dep]; with a time budget B images start by B (free end) or by
  `B − d(l, e)/v_eff` at position l (named end): that is `last(l)`, and `dep ≤ last(l)`;
- face p earns `first_p` for one valid view and `pair_p` more for two that make a stereo
  pair by their *view* directions (the relative illumination limit is ignored: more pairs).

Why R's best value is a bound on every plan DESIGN §6 allows (revisits, any order, idle
stops). Take a feasible plan; group its consecutive stops at one position into a stay, from
the first image's start to the last one's. In R let the rover leave each stay when the
plan's last image there starts. By induction R's arrival at each stay is no later than the
plan's (no service time, the same or shorter legs: the closure of a metric table is the
table), so R's stay still holds every image start of the plan's, and each lies in its
node's window: R takes every view the plan takes. The plan's J is at most `first_p` per
face it sees validly plus `pair_p` per face with two taken valid views that pair
(bounds.py, point 1), which is R's value of the same views. The distance is the plan's.
With a named end (DESIGN §6: reached within the distance budget, and by the time budget
if there is one) the plan drives from its last stay at l to e after its last image there,
which starts no later than R leaves l: R reaches e no later than the plan (the same or a
shorter leg), so by B, and R's distance with `d(l, e)` is at most the plan's with its last
leg. Each image of the plan at l starts at some s with `s + service + d(l, e)/v_eff ≤ B`,
so by `last(l)`: R's stays stay within `last`. (These are the rules of the path relaxation
in bounds.py, `_usable_nodes` and point 3, without the imaging time.)

Why the search may skip what it skips (each cut keeps a walk at least as good):
1. Departures only at the arrival or at a division's opening `k·Δ`: between two openings
   the set of windows a stay meets does not grow, so leaving at the last opening before
   (or at the arrival) takes the same views and arrives everywhere no later.
2. A departure that takes no view the earlier departure choice did not: later, nothing more.
3. A stay (not the start) that adds no view: going straight from the stay before to the
   next is no longer (triangle inequality) and no later, and that walk is searched too.
4. A state (position, arrival, distance) already reached with a superset of the views, or
   with the same views no later and having driven no more: whatever follows this one
   follows that one.
5. A state whose optimistic value — its views, plus everything at every position within
   the remaining distance from its earliest possible arrival on — cannot beat the best
   walk found, or the lower bound the caller proved with a plan.

The cuts hold with a named end as they are: a state that could not reach e (its arrival
after `last(l)`, or the distance to e beyond the budget) leads to no walk of R, since on
the closure (metric) going on first only makes the way to e longer and later; so the search
drops it, and drives only to positions it can still leave for e. The departures of cut 1
include an opening at `last(l)` itself, where a view there is still taken.

If the search finishes, the best value found (or the caller's lower bound, if none beats
it) bounds every plan. If it runs out of time it proves nothing and says so.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from pvt_app.optwind.instance import Instance
from pvt_app.optwind.plan import Stop
from pvt_app.optwind.value import ViewRating, absolute_ratings

Pairs = Callable[[Instance, ViewRating, ViewRating], bool]
EPS = 1e-9  # in divisions: window ends are closed, so a touch counts (the relaxing way)
MAX_DEPTH = 400  # stays on one walk; deeper (a huge instance) and the search gives up, claiming nothing


@dataclass(frozen=True)
class WalkResult:
    """The search's best value over R; `complete` False when it stopped on the clock."""

    J: float
    complete: bool
    states: int
    seconds: float
    stays: tuple[tuple[int, float, float], ...] = ()  # the best walk: (position, arrival, departure)


def applies(inst: Instance) -> bool:
    """Grid instances (with a free end or a named one)."""
    return not inst.explicit and inst.n_divisions > 0


class _Views:
    """Valid views as bits: bit `p·L + l` is "face p seen validly from position l"."""

    def __init__(self, inst: Instance, pairs: Pairs | None = None) -> None:
        ab = absolute_ratings(inst)
        L, T, P = inst.n_positions, inst.n_divisions, inst.n_faces
        self.L, self.T, self.P = L, T, P
        self.at = [[sum(1 << (p * L + l) for p in range(P) if ab.view_ok[l, p] and ab.sun_ok[t, p])
                    for t in range(T)] for l in range(L)]
        cap = np.asarray(inst.cap, dtype=float)
        self.first = [float(x) for x in np.minimum(cap, np.asarray(inst.step, dtype=float))]
        self.pair = [float(c) - f for c, f in zip(cap, self.first)]
        # per face, per position: the positions whose view pairs with its (none asked: no pairs)
        self.mates = [self._mates(inst, ab, p, pairs) if pairs is not None else [0] * L for p in range(P)]
        self._values: dict[int, float] = {}
        self._pairs: list[dict[int, bool]] = [{} for _ in range(P)]
        # since[l][k]: the views at l in divisions k and after (a stay to the end)
        self.since = [[0] * (T + 1) for _ in range(L)]
        for l in range(L):
            for t in range(T - 1, -1, -1):
                self.since[l][t] = self.since[l][t + 1] | self.at[l][t]

    def onwards(self, l: int, lo: float) -> int:
        """The views at position l from `lo` (in divisions) to the end of the mission."""
        return self.since[l][min(self.T, max(0, math.ceil(lo - 1 - EPS)))]

    def _mates(self, inst: Instance, ab: Any, p: int, pairs: Pairs) -> list[int]:
        ratings = [ViewRating(inst.view_u[l, p], None, inst.view_xy[l, p], None) if ab.view_ok[l, p]
                   else None for l in range(self.L)]
        return [0 if ra is None else
                sum(1 << b for b, rb in enumerate(ratings) if rb is not None and pairs(inst, ra, rb))
                for ra in ratings]

    def during(self, l: int, lo: float, hi: float) -> int:
        """The views at position l over [lo, hi] (in divisions)."""
        bits = 0
        for t in range(max(0, math.ceil(lo - 1 - EPS)), min(self.T - 1, math.floor(hi + EPS)) + 1):
            bits |= self.at[l][t]
        return bits

    def value(self, seen: int) -> float:
        known = self._values.get(seen)
        if known is not None:
            return known
        full, total = (1 << self.L) - 1, 0.0
        for p in range(self.P):
            block = (seen >> (p * self.L)) & full
            if block:
                total += self.first[p]
                if self.pair[p] > 0 and self._paired(p, block):
                    total += self.pair[p]
        self._values[seen] = total
        return total

    def _paired(self, p: int, block: int) -> bool:
        """Whether two of the positions in `block` (bits) see face p as a stereo pair."""
        known = self._pairs[p].get(block)
        if known is None:
            known = self._pairs[p][block] = any(self.mates[p][l] & block for l in _bits(block))
        return known


def _bits(x: int) -> list[int]:
    out = []
    while x:
        low = x & -x
        out.append(low.bit_length() - 1)
        x ^= low
    return out


class _Search:
    def __init__(self, inst: Instance, d: np.ndarray, pairs: Pairs, lower_J: float, deadline: float) -> None:
        self.views = _Views(inst, pairs)
        self.d = d
        length = inst.spec.divisions.length_s  # type: ignore[union-attr]
        self.unit = inst.v_eff * length  # metres per division of driving
        budget = inst.rover.time_budget_s
        self.budget = math.inf if inst.rover.total_distance_m is None else inst.rover.total_distance_m
        L, end = self.views.L, inst.spec.positions.end
        # the way on to a named end (metres), and the latest image start at each position (in
        # divisions): the mission's end, or with a named end the time budget less the drive
        # there; -inf where the end cannot be reached at all (no stay there is of any use)
        self.home = [0.0 if end is None else float(d[l, end]) for l in range(L)]
        self.last = [-math.inf if not math.isfinite(home) else float(inst.n_divisions) if budget is None else
                     min(float(inst.n_divisions), (budget - home / inst.v_eff) / length) for home in self.home]
        self.best = lower_J
        self.deadline = deadline
        self.states = 0
        self.memo: dict[tuple[int, float, float], list[int]] = {}
        self.same: dict[tuple[int, int], list[tuple[float, float]]] = {}
        # each position's others, nearest first
        self.near = [sorted((float(d[l, m]), m) for m in range(L) if m != l and math.isfinite(d[l, m]))
                     for l in range(L)]
        self.walk: list[tuple[int, float, float]] = []  # the stays before the current one
        self.best_walk: tuple[tuple[int, float, float], ...] = ()
        self.out_of_time = False  # or too deep: either way the search did not finish

    def run(self, start: int) -> None:
        self._visit(start, 0.0, 0.0, 0, first=True)

    def _dominated(self, l: int, a: float, driven: float, seen: int) -> bool:
        same = self.same.setdefault((l, seen), [])
        if any(a2 <= a and d2 <= driven for a2, d2 in same):
            return True  # cut 4: the same views, here no later and having driven no more
        same.append((a, driven))
        known = self.memo.setdefault((l, a, driven), [])
        if any(seen | other == other for other in known):
            return True  # cut 4
        known.append(seen)
        return False

    def _reach(self, l: int, a: float, driven: float) -> list[tuple[int, float]]:
        """Positions the rover can drive to next, leaving at `a`: by their latest image start,
        and with the way on to the end (if named) still within the distance budget."""
        left, out = self.budget - driven + 1e-9, []
        for leg, m in self.near[l]:
            if leg > left:
                break
            if leg + self.home[m] <= left and a + leg / self.unit <= self.last[m] + EPS:
                out.append((m, leg))
        return out

    def _tail(self, m: int, lo: float) -> int:
        """The views a stay at m from `lo` to its latest image start takes."""
        views, h = self.views, self.last[m]
        return views.onwards(m, lo) if h >= views.T else views.during(m, lo, h)

    def _can_stay(self, l: int, a: float, driven: float) -> bool:
        """Arrived at l at `a`: an image can still start here and the end be reached."""
        return a <= self.last[l] + EPS and driven + self.home[l] <= self.budget + 1e-9

    def _visit(self, l: int, a: float, driven: float, seen: int, first: bool = False, depth: int = 0) -> None:
        self.states += 1
        if (self.states % 256 == 1 and time.perf_counter() > self.deadline) or depth > MAX_DEPTH:
            self.out_of_time = True
        if self.out_of_time or not self._can_stay(l, a, driven) or self._dominated(l, a, driven, seen):
            return
        views, h = self.views, self.last[l]
        here = seen | self._tail(l, a)
        if views.value(here) > self.best + 1e-9:
            self.best = views.value(here)
            self.best_walk = (*self.walk, (l, a, h))
        reach = self._reach(l, a, driven)
        hope = here
        for m, leg in reach:
            hope |= self._tail(m, a + leg / self.unit)
        if views.value(hope) <= self.best + 1e-9:
            return  # cut 5
        previous = None if first else seen
        for dep in [a] + [float(k) for k in range(math.ceil(a - EPS), math.floor(h + EPS) + 1) if k > a + EPS]:
            taken = seen | views.during(l, a, dep)
            if taken == previous:
                continue  # cuts 2 and 3
            previous = taken
            self.walk.append((l, a, dep))
            for m, leg in reach:
                arrival = dep + leg / self.unit
                if arrival <= self.last[m] + EPS:
                    self._visit(m, arrival, driven + leg, taken, depth=depth + 1)
            self.walk.pop()


def walk_search(inst: Instance, d: np.ndarray, pairs: Pairs, time_limit_s: float, lower_J: float = 0.0) -> WalkResult:
    """R's best value (module docstring) within `time_limit_s`, with shortest-path distances
    `d` and `pairs` saying whether two views of a face (by view direction) make a stereo pair;
    `lower_J` is the value of a plan the caller has (it only prunes: the answer is never
    below it)."""
    clock = time.perf_counter()
    search = _Search(inst, d, pairs, lower_J, clock + time_limit_s)
    search.run(inst.spec.positions.start)
    return WalkResult(search.best, not search.out_of_time, search.states, time.perf_counter() - clock,
                      search.best_walk)


def walk_plan(inst: Instance, stays: tuple[tuple[int, float, float], ...]) -> tuple[Stop, ...]:
    """The best walk as a plan: a stop at each (division, position) the walk is at, imaging
    each face seen from that position for the first time. Images take time in the real
    schedule, so the caller scores it (it may be late at a window's end)."""
    views, taken, stops = _Views(inst), 0, []
    for l, lo, hi in stays:
        for t in range(max(0, math.ceil(lo - 1 - EPS)), min(inst.n_divisions - 1, math.floor(hi + EPS)) + 1):
            new = views.at[l][t] & ~taken
            taken |= new
            faces = tuple(b // views.L for b in _bits(new))
            if faces:
                stops.append(Stop(inst.node_index(t, l), faces))
    return tuple(stops)
