"""Iterated local search on the OPTW route model (`optw.RouteModel`).

One iteration: shake (remove a run of consecutive visits, Vansteenwegen et al. 2009), refill by insertion — first, with some probability, without the
nodes just removed, so the route must change — then shorten the route (relocations and
reversals that cut travel time), swap visits in place for richer unrouted nodes (every
pair tested at once from the route's slack, O(1) each), and refill. The
ratio value^power / shift is drawn per iteration from a few powers and jittered, so
refills differ.

Acceptance: a route no worse than the current one replaces it; a worse one with
probability exp(−loss / T), T cooling linearly from `anneal` × the best score to 0 over the
budget (simulated-annealing-like; `anneal` = 0 gives a plain random walk); every `restart`
iterations without a new best, the search goes back to the best. Orienteering routes
often get stuck in one region of the map, so for the first `explore` part of the budget a
route that has not improved for `patience` iterations is dropped for a new one grown
around a random node, and a regrown route is not sent back to the best (it has until
`patience` runs out to beat it, in its own region); afterwards the search intensifies
from the best found.
"""

from __future__ import annotations

import random
from dataclasses import dataclass

import numpy as np

from pvt_app.optwind.instance import Instance
from pvt_app.optwind.plan import Stop
from pvt_planner_ils.optw import Additive, Route, RouteModel, check_locked, shorten
from pvt_planner_ils.search import Budget, Objective


@dataclass
class Tuning:
    """Knobs of the route search, measured on the Solomon and Cordeau OPTW sets."""

    powers: tuple[float, ...] = (1.0, 2.0, 2.0, 3.0)
    noise: float = 0.3  # ratio jitter: × U(1 − noise, 1 + noise)
    tabu: float = 0.3  # chance that a refill first leaves out the nodes just removed
    window: int = 12  # relocations and reversals span at most this many places
    replace: bool = True
    shake_share: float = 0.5  # the shake removes at most this share of the free visits
    anneal: float = 0.005  # temperature at the start, as a share of the best score (0: off)
    explore: float = 0.7  # part of the budget in which stuck routes are regrown
    patience: int = 150  # iterations without improving a route before regrowing it


def goes_back_to_best(stale: int, restart: int, settled: bool, regrown: bool) -> bool:
    """Every `restart` iterations without a new best the search goes back to the best,
    except while it explores from a regrown route (which keeps its own way until
    `patience` runs out)."""
    return stale > 0 and stale % restart == 0 and (settled or not regrown)


class RouteSearch:
    """ILS for plain OPTW; `run` returns the stops of the best route."""

    def __init__(self, inst: Instance, add: Additive, objective: Objective, rng: random.Random,
                 locked: tuple[Stop, ...] = (), restart: int = 30, tuning: Tuning | None = None) -> None:
        self.m = RouteModel(inst, add, locked)
        self.obj = objective
        self.rng = rng
        self.np_rng = np.random.default_rng(rng.getrandbits(63))
        self.restart = restart
        self.tune = tuning or Tuning()
        n_points = len(self.m.value)
        self.is_free = np.zeros(n_points, bool)
        self.is_free[: self.m.n] = True
        self.is_locked = np.zeros(n_points, bool)
        self.is_locked[self.m.n + 2:] = True

    # -- moves -------------------------------------------------------------------------------
    def fill(self, route: Route, power: float = 2.0, noise: float = 0.0,
             tabu: np.ndarray | None = None) -> Route:
        """Insert the best value^power / shift node until none fits.

        Insertions only shrink the slack of existing gaps, so a node that fits nowhere
        stays out except in the two gaps each insertion creates: only those are re-tested
        for it."""
        m = self.m
        out: np.ndarray = np.zeros(len(m.value), bool)
        out[route.pts] = True
        if tabu is not None:
            out[tabu] = True
        pool = m.free[~out[m.free]]
        if len(pool) == 0:
            return route
        weight = m.value[pool] ** power
        if noise > 0:
            weight = weight * (1.0 + noise * (2.0 * self.np_rng.random(len(pool)) - 1.0))
        shift, ok = route.insertion_table(pool)
        alive = np.asarray(ok.any(axis=1))
        shift, ok = shift[alive], ok[alive]
        placed = np.zeros(len(pool), bool)
        while alive.any():
            live = np.flatnonzero(alive)
            sh = np.where(ok, shift, np.inf)
            gap = np.argmin(sh, axis=1)
            best = sh[np.arange(len(live)), gap]
            r = int(np.argmax(weight[live] / np.maximum(best, 1e-6)))
            node, g = int(pool[live[r]]), int(gap[r])
            route.insert(node, g)
            alive[live[r]] = False
            placed[live[r]] = True
            dead = np.flatnonzero(~alive & ~placed)
            if len(dead):
                _, ok_new = route.insertion_table(pool[dead], np.array([g, g + 1]))
                alive[dead[ok_new.any(axis=1)]] = True
            live = np.flatnonzero(alive)
            if len(live) == 0:
                break
            shift, ok = route.insertion_table(pool[live])
            still = ok.any(axis=1)
            alive[live[~still]] = False
            shift, ok = shift[still], ok[still]
        return route

    def replace(self, route: Route) -> bool:
        """Swap one visit, in its place, for an unrouted node worth more where that fits
        (the largest gain first), while such a swap exists: every pair at once, O(1) each
        from the route's slack."""
        m = self.m
        changed = False
        for _ in range(10):
            out: np.ndarray = np.zeros(len(m.value), bool)
            out[route.pts] = True
            pool = m.free[~out[m.free]]
            at = np.flatnonzero(self.is_free[route.pts])
            if len(pool) == 0 or len(at) == 0:
                return changed
            gain = m.value[pool][:, None] - m.value[np.asarray(route.pts)[at]][None, :]
            worth = gain > 1e-9
            if not worth.any():
                return changed
            ok = route.replacement_table(pool, at) & worth
            if not ok.any():
                return changed
            c, a = np.unravel_index(int(np.argmax(np.where(ok, gain, -np.inf))), ok.shape)
            route.pts[int(at[a])] = int(pool[c])
            route.update()
            changed = True
        return changed

    def shake(self, route: Route, at: int, strength: int) -> tuple[int, np.ndarray]:
        """Remove `strength` consecutive free visits from the `at`-th on; returns how many
        free visits there were and the points removed."""
        free_pos = np.flatnonzero(self.is_free[route.pts])
        if not len(free_pos):
            return 0, free_pos
        at %= len(free_pos)
        gone = free_pos[at: at + strength]
        removed = np.asarray(route.pts)[gone]
        route.remove(gone)
        return len(free_pos), removed

    def construct(self, seed_node: int | None = None, power: float = 2.0, noise: float = 0.0) -> Route:
        """A route grown by insertion, optionally around one given node first."""
        m = self.m
        route = Route(m, [m.S, *m.locked_points(), m.E])
        if seed_node is not None:
            shift, ok = route.insertion_table(np.array([seed_node]))
            if ok.any():
                route.insert(seed_node, int(np.argmin(np.where(ok[0], shift[0], np.inf))))
        return self.fill(route, power, noise)

    def improve(self, route: Route, removed: np.ndarray) -> Route:
        tune = self.tune
        power = self.rng.choice(tune.powers)
        if self.rng.random() < tune.tabu:
            route = self.fill(route, power, tune.noise, removed)
        route = self.fill(route, power, tune.noise)
        if shorten(route, self.is_locked, tune.window):
            route = self.fill(route, power, tune.noise)
        if tune.replace and self.replace(route):
            route = self.fill(route, power, tune.noise)
        return route

    def _accept(self, new: Route, old: Route, best: Route, spent: float) -> bool:
        """Simulated-annealing-like: a worse route is kept with probability
        exp(-loss / T), T cooling linearly from `anneal` × best score to 0."""
        loss = old.score - new.score
        if loss <= 1e-9:
            return True
        temp = self.tune.anneal * best.score * (1.0 - spent)
        return temp > 0 and self.rng.random() < float(np.exp(-loss / temp))

    # -- the search ------------------------------------------------------------------------
    def run(self, budget: Budget) -> tuple[Stop, ...]:
        m, tune = self.m, self.tune
        check_locked(Route(m, [m.S, *m.locked_points(), m.E]))
        route = self.construct()
        best = route.copy()
        budget.report(self.obj, best)
        total = float(m.value[m.free].sum() + m.value[m.n + 2:].sum())
        strength, at, stale = 1, 0, 0
        grown_best, grown_stale, regrown, settled = route.score, 0, False, False
        while not budget.done() and best.score < total - 1e-9:
            if budget.fraction() < tune.explore:
                if grown_stale >= tune.patience and len(m.free):
                    seed_node = int(self.np_rng.choice(m.free))
                    route = self.construct(seed_node, self.rng.choice(tune.powers), tune.noise)
                    grown_best, grown_stale, stale, regrown = route.score, 0, 0, True
            elif not settled:
                settled = True
                if regrown:
                    route = best.copy()
            before = route.copy() if tune.anneal else route
            n_free, removed = self.shake(route, at, strength)
            route = self.improve(route, removed)
            budget.tick()
            if tune.anneal and not self._accept(route, before, best, budget.fraction()):
                route = before
            if route.score > grown_best + 1e-9:
                grown_best, grown_stale = route.score, 0
            else:
                grown_stale += 1
            if self.obj.better(self.obj.key(route), self.obj.key(best)):
                best = route.copy()
                strength, stale = 1, 0
                budget.report(self.obj, best)
            else:
                strength += 1
                stale += 1
            at += strength
            if strength > max(1, int(n_free * tune.shake_share)):
                strength = 1
            if goes_back_to_best(stale, self.restart, settled, regrown):
                route = best.copy()
        return tuple(m.stop(int(p)) for p in best.visits)
