"""The OPTWIND seen as a table of views, and an exact, fast walk of a node sequence.

`ViewModel` precomputes, once per instance, everything the value function (DESIGN §5)
looks up while walking a plan: per node the faces that pass the absolute thresholds there
and what each earns, and per face which of its valid views pair with which (a bitmask per
view). `ViewModel.walk` then values a node sequence with integer and float arithmetic only,
choosing images the way `pvt_app.optwind.sequence.realize` does, and gives the schedule
slack a planner needs to test insertions in O(1).

It mirrors `PlanWalk.peek`/`view` and `schedule.reach`/`can_finish`; the planner re-scores
what it returns with `score_plan`, and a test compares the two on the built-in sites.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from pvt_app.optwind.instance import Instance
from pvt_app.optwind.thresholds import ComponentThresholds
from pvt_app.optwind.value import TOL, absolute_ratings

EPS_T = 1e-9  # seconds: the schedule rules' tolerance (schedule.py, value.py)
ROOM = 1e-12  # a face with less room than this is complete (value.py)


# ---------------------------------------------------------------------------------------
# Which valid views of a face pair with which


def _angles(u: np.ndarray) -> np.ndarray:
    """Pairwise angles (degrees) between unit vectors u[n, 3]."""
    return np.degrees(np.arccos(np.clip(u @ u.T, -1.0, 1.0)))


def view_pairs(inst: Instance, view_u: np.ndarray, view_xy: np.ndarray) -> np.ndarray:
    """[n, n] bool: the view directions of two views meet the relative view thresholds."""
    th = inst.thresholds
    lo, hi = th.relative_view_deg
    rel = _angles(view_u)
    ok = (rel >= lo - TOL) & (rel <= hi + TOL)
    if isinstance(th, ComponentThresholds):
        diff = np.abs(view_xy[:, None, :] - view_xy[None, :, :])
        ok &= np.all(diff <= np.array(th.relative_view_max_deg) + TOL, axis=-1)
    return ok


def sun_pairs(inst: Instance, sun_u: np.ndarray, sun_xy: np.ndarray) -> np.ndarray:
    """[n, n] bool: the sun directions of two views meet the relative illumination limit.
    Rows with no sun rating (NaN) pair with everything, as in `pair_reason`."""
    th = inst.thresholds
    n = len(sun_u)
    known = np.isfinite(sun_u[:, 0])
    both = known[:, None] & known[None, :]
    if isinstance(th, ComponentThresholds):
        per_axis = th.relative_illumination_max_deg
        if per_axis is None:
            return np.ones((n, n), bool)
        with np.errstate(invalid="ignore"):
            diff = np.abs(sun_xy[:, None, :] - sun_xy[None, :, :])
            ok = np.all(diff <= np.array(per_axis) + TOL, axis=-1)
    else:
        limit = th.relative_illumination_max_deg
        if limit is None:
            return np.ones((n, n), bool)
        with np.errstate(invalid="ignore"):
            ok = _angles(np.nan_to_num(sun_u)) <= limit + TOL
    return np.where(both, ok, True)


def _bitmask(row: np.ndarray) -> int:
    return int.from_bytes(np.packbits(row, bitorder="little").tobytes(), "little")


# ---------------------------------------------------------------------------------------
# The model


@dataclass
class Walked:
    """A node sequence walked under the schedule rules, with what each stop imaged.

    Per stop: position, arrival/start/depart seconds, images, the latest start that keeps
    every image inside its window, and the slack (how much later the stop's *arrival*
    could be without breaking a rule later on, MaxShift plus the stop's own wait).
    """

    nodes: list[int]
    faces: list[tuple[int, ...]]
    J: float
    EJ: float
    feasible: bool
    position: list[int] = field(default_factory=list)
    arrival: list[float] = field(default_factory=list)
    start: list[float] = field(default_factory=list)
    depart: list[float] = field(default_factory=list)
    driven: list[float] = field(default_factory=list)  # after the leg to the stop
    slack: list[float] = field(default_factory=list)
    total_m: float = 0.0
    end_arrival: float = 0.0
    #: per face, the valid views imaged in order: (stop index, view id, gain, weighted gain)
    face_views: dict[int, list[tuple[int, int, float, float]]] = field(default_factory=dict)
    earned: list[float] = field(default_factory=list)


class ViewModel:
    """Lookup tables of one instance for fast walks (see the module docstring)."""

    def __init__(self, inst: Instance, anchors: bool = True) -> None:
        self.inst = inst
        self.anchors = anchors
        nodes = inst.nodes
        self.n_nodes = len(nodes)
        self.pos = [n.position for n in nodes]
        self.open = [n.open_s for n in nodes]
        self.close = [n.close_s for n in nodes]
        self.service = [n.service_s for n in nodes]
        self.cap = [float(c) for c in inst.cap]
        self.dist = inst.dist
        self.dist_rows = [list(map(float, row)) for row in inst.dist]
        self.v = inst.v_eff
        self.start_pos = inst.spec.positions.start
        self.end_pos = inst.spec.positions.end
        self.budget = inst.rover.time_budget_s
        self.d_limit = inst.rover.total_distance_m
        self.lt = inst.spec.failure.lambda_t_per_h
        self.ld = inst.spec.failure.lambda_d_per_m
        # per node: ((face, view id, score), ...) for the faces valid there, and a lookup
        self.cands: list[tuple[tuple[int, int, float], ...]] = [() for _ in nodes]
        self.vid: list[dict[int, tuple[int, float]]] = [{} for _ in nodes]
        self.compat: list[list[int]] = [[] for _ in range(inst.n_faces)]
        if inst.explicit:
            self._explicit_views()
        else:
            self._grid_views()

    # -- building -------------------------------------------------------------------------
    def _grid_views(self) -> None:
        inst = self.inst
        ratings = absolute_ratings(inst)
        L = inst.n_positions
        cands: list[list[tuple[int, int, float]]] = [[] for _ in range(self.n_nodes)]
        for f in range(inst.n_faces):
            ls = np.flatnonzero(ratings.view_ok[:, f])
            ts = np.flatnonzero(ratings.sun_ok[:, f])
            if len(ls) == 0 or len(ts) == 0:
                continue
            vp = view_pairs(inst, inst.view_u[ls, f], inst.view_xy[ls, f])
            sp = sun_pairs(inst, inst.sun_u[ts, f], inst.sun_xy[ts, f])
            nl = len(ls)
            rows = [_bitmask(r) for r in vp]
            step = float(inst.step[f])
            masks = []
            for it, t in enumerate(ts):
                sun_ok = np.flatnonzero(sp[it])
                for il, l in enumerate(ls):
                    mask = 0
                    for jt in sun_ok:
                        mask |= rows[il] << (int(jt) * nl)
                    masks.append(mask)
                    vid = it * nl + il
                    node = int(t) * L + int(l)
                    cands[node].append((f, vid, step))
                    self.vid[node][f] = (vid, step)
            self.compat[f] = masks
        self.cands = [tuple(c) for c in cands]

    def _explicit_views(self) -> None:
        inst = self.inst
        assert inst.spec.nodes is not None
        per_face: list[list[tuple[int, object, object]]] = [[] for _ in range(inst.n_faces)]
        cands: list[list[tuple[int, int, float]]] = [[] for _ in range(self.n_nodes)]
        for i, node in enumerate(inst.spec.nodes):
            for v in node.views:
                if v.face in self.vid[i]:
                    continue  # check_view uses a node's first entry for a face
                vid = len(per_face[v.face])
                per_face[v.face].append((i, v.view, v.sun))
                self.vid[i][v.face] = (vid, float(v.score))
                cands[i].append((v.face, vid, float(v.score)))
        from pvt_app.optwind.instance import xy_to_unit

        for f, views in enumerate(per_face):
            if len(views) < 2:
                self.compat[f] = [0] * len(views)
                continue
            vxy = np.array([v if v is not None else (np.nan, np.nan) for _, v, _ in views], float)
            sxy = np.array([s if s is not None else (np.nan, np.nan) for _, _, s in views], float)
            rated = np.isfinite(vxy[:, 0])
            vu, su = xy_to_unit(vxy), xy_to_unit(sxy)
            with np.errstate(invalid="ignore"):
                ok = view_pairs(inst, np.nan_to_num(vu), np.nan_to_num(vxy)) & sun_pairs(inst, su, sxy)
            ok &= rated[:, None] & rated[None, :]  # no ratings: never a pair
            self.compat[f] = [_bitmask(r) for r in ok]
        self.cands = [tuple(c) for c in cands]

    # -- walking ---------------------------------------------------------------------------
    def latest_start(self, node: int, n_images: int) -> float:
        """The latest start at `node` that keeps `n_images` image starts inside the rules."""
        close = self.close[node]
        if self.budget is not None and self.end_pos is None:
            close = min(close, self.budget)
        return close - max(n_images - 1, 0) * self.service[node]

    def slots(self, node: int, start: float) -> int:
        """How many images can start at `node` from `start` (schedule.reach)."""
        s = self.service[node]
        if s <= 0:
            return 1 << 30
        n = int(math.floor((self.close[node] - start) / s + 1e-9)) + 1
        if self.budget is not None and self.end_pos is None:
            n = min(n, int(math.floor((self.budget - start) / s + 1e-9)) + 1)
        return max(n, 0)

    def walk(self, nodes: list[int], fixed: dict[int, tuple[int, ...]] | None = None,
             detail: bool = False) -> Walked:
        """Walk `nodes`; `fixed` maps a sequence index to the faces a locked stop images."""
        cap, compat = self.cap, self.compat
        earned = [0.0] * len(cap)
        anchors = [0] * len(cap)
        pos, clock, driven = self.start_pos, 0.0, 0.0
        J = EJ = 0.0
        out = Walked(list(nodes), [], 0.0, 0.0, False)
        face_views: dict[int, list[tuple[int, int, float, float]]] = {}
        d_limit = self.d_limit
        for i, node in enumerate(nodes):
            p = self.pos[node]
            leg = self.dist_rows[pos][p]
            if leg == math.inf:
                return out
            if d_limit is not None and driven + leg > d_limit + 1e-9:
                return out
            arrival = clock + leg / self.v
            if arrival > self.close[node] + EPS_T:
                return out
            start = max(arrival, self.open[node])
            if self.budget is not None and self.end_pos is None and start > self.budget + EPS_T:
                return out
            slots = self.slots(node, start)
            driven += leg
            if fixed is not None and i in fixed:
                chosen = fixed[i]
                if len(chosen) > slots:
                    return out
            else:
                chosen = self._choose(node, earned, anchors, slots)
            service = self.service[node]
            weight_d = math.exp(-self.ld * driven) if self.ld else 1.0
            t = start
            lookup = self.vid[node]
            for f in chosen:
                hit = lookup.get(f)
                if hit is not None:
                    vid, score = hit
                    room = cap[f] - earned[f]
                    a = anchors[f]
                    gain = 0.0
                    if room > ROOM and not a >> vid & 1 and (not a or compat[f][vid] & a):
                        gain = score if score < room else room
                    anchors[f] = a | (1 << vid)
                    w = 0.0
                    if gain > 0.0:
                        w = gain * (math.exp(-self.lt * t / 3600.0) if self.lt else 1.0) * weight_d
                        earned[f] += gain
                        J += gain
                        EJ += w
                    if detail:
                        face_views.setdefault(f, []).append((i, vid, gain, w))
                t += service
            clock = start + len(chosen) * service
            pos = p
            out.faces.append(tuple(chosen))
            if detail:
                out.position.append(p)
                out.arrival.append(arrival)
                out.start.append(start)
                out.depart.append(clock)
                out.driven.append(driven)
        total, end_arrival = driven, clock
        if self.end_pos is not None:
            leg = self.dist_rows[pos][self.end_pos]
            if leg == math.inf:
                return out
            if d_limit is not None and driven + leg > d_limit + 1e-9:
                return out
            end_arrival = clock + leg / self.v
            if self.budget is not None and end_arrival > self.budget + EPS_T:
                return out
            total += leg
        out.J, out.EJ, out.feasible = J, EJ, True
        out.total_m, out.end_arrival = total, end_arrival
        if detail:
            out.face_views = face_views
            out.earned = earned
            out.slack = self._slack(out)
        return out

    def _choose(self, node: int, earned: list[float], anchors: list[int], slots: int) -> tuple[int, ...]:
        """realize()'s choice: faces that add value, largest gain first; then, with slots
        to spare, valid views of unfinished faces that earn nothing yet but may pair later."""
        cap, compat = self.cap, self.compat
        paying: list[tuple[float, int]] = []
        spare: list[int] = []
        for f, vid, score in self.cands[node]:
            room = cap[f] - earned[f]
            if room <= ROOM:
                continue
            a = anchors[f]
            if a >> vid & 1:
                continue  # the same view again adds nothing (k views per face, docs/optwind.md)
            if not a or compat[f][vid] & a:
                paying.append((score if score < room else room, f))
            elif self.anchors:
                spare.append(f)
        paying.sort(key=lambda g: -g[0])
        chosen = [f for _, f in paying[:slots]]
        if spare and len(chosen) < slots:
            chosen += spare[: slots - len(chosen)]
        return tuple(chosen)

    def _slack(self, w: Walked) -> list[float]:
        """Per stop, how much later it could be *reached* with every later rule still met."""
        n = len(w.nodes)
        slack = [0.0] * n
        if self.end_pos is not None and self.budget is not None:
            after = self.budget - w.end_arrival  # MaxShift of the end
        else:
            after = math.inf
        for k in range(n - 1, -1, -1):
            node = w.nodes[k]
            own = self.latest_start(node, len(w.faces[k])) - w.start[k]
            ms = min(own, after)
            slack[k] = (w.start[k] - w.arrival[k]) + ms
            after = slack[k]
        return slack
