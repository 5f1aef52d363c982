"""The value of a plan (DESIGN §5, thesis §3.3 and §5.2) and the schedule rules (DESIGN §6).

One function, `score_plan`, is *the* value function: planners, the CLI and the app all call
it, so a plan is never scored two ways.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Any
from weakref import WeakKeyDictionary

import numpy as np

from pvt_app.optwind.instance import Instance, Node, finite
from pvt_app.optwind.plan import Plan, stop_to_dict
from pvt_app.optwind.thresholds import ComponentThresholds

TOL = 1e-9  # degrees: rating intervals are closed


# ---------------------------------------------------------------------------------------
# Absolute ratings, vectorised over the whole instance


@dataclass(frozen=True)
class AbsoluteRatings:
    """Which views meet the absolute thresholds (grid instances).

    `view_ok[L, P]`: visible and not too oblique; `sun_ok[T, P]`: lit within the
    illumination interval. `view_reason` / `sun_reason` hold the reason where not ok.
    """

    view_ok: np.ndarray
    sun_ok: np.ndarray
    view_reason: np.ndarray
    sun_reason: np.ndarray


def angle_to_normal(u: np.ndarray) -> np.ndarray:
    """Single angle (degrees) of face-frame unit vectors (..., 3); NaN stays NaN."""
    return np.degrees(np.arccos(np.clip(u[..., 2], -1.0, 1.0)))


@lru_cache(maxsize=16)
def absolute_ratings(inst: Instance) -> AbsoluteRatings:
    th = inst.thresholds
    vis = np.isfinite(inst.view_xy[..., 0])
    lit = np.isfinite(inst.sun_xy[..., 0])
    view_single = angle_to_normal(inst.view_u)
    sun_single = angle_to_normal(inst.sun_u)
    with np.errstate(invalid="ignore"):
        if isinstance(th, ComponentThresholds):
            view_in = np.all(np.abs(inst.view_xy) <= np.array(th.view_max_deg) + TOL, axis=-1)
            sun_in = np.all(np.abs(inst.sun_xy) <= np.array(th.illumination_max_deg) + TOL, axis=-1)
            sun_in &= sun_single >= th.illumination_min_deg - TOL
        else:
            view_in = view_single <= th.view_max_deg + TOL
            lo, hi = th.illumination_deg
            sun_in = (sun_single >= lo - TOL) & (sun_single <= hi + TOL)
    view_reason = np.where(vis, np.where(view_in, "", "too oblique"), "not visible")
    sun_reason = np.where(lit, np.where(sun_in, "", "illumination out of range"), "unlit")
    return AbsoluteRatings(vis & view_in, lit & sun_in, view_reason, sun_reason)


# ---------------------------------------------------------------------------------------
# Relative ratings between two views of one face


@dataclass(frozen=True)
class ViewRating:
    """A valid view of a face: directions in the face frame (None where not given)."""

    view_u: np.ndarray | None
    sun_u: np.ndarray | None
    view_xy: np.ndarray | None
    sun_xy: np.ndarray | None


def _angle_between(a: np.ndarray, b: np.ndarray) -> float:
    dot = float(a[0] * b[0] + a[1] * b[1] + a[2] * b[2])
    return math.degrees(math.acos(max(-1.0, min(1.0, dot))))


def pair_reason(inst: Instance, a: ViewRating, b: ViewRating) -> str:
    """'' if views a and b of one face meet every relative threshold, else why not."""
    if a.view_u is None or b.view_u is None:
        return "no ratings to pair"
    th = inst.thresholds
    lo, hi = th.relative_view_deg
    rel_view = _angle_between(a.view_u, b.view_u)
    if not lo - TOL <= rel_view <= hi + TOL:
        return "pair angle out of range"
    if isinstance(th, ComponentThresholds):
        assert a.view_xy is not None and b.view_xy is not None
        if np.any(np.abs(a.view_xy - b.view_xy) > np.array(th.relative_view_max_deg) + TOL):
            return "pair angle out of range"
        limit_xy = th.relative_illumination_max_deg
        if limit_xy is not None and a.sun_xy is not None and b.sun_xy is not None:
            if np.any(np.abs(a.sun_xy - b.sun_xy) > np.array(limit_xy) + TOL):
                return "relative illumination out of range"
    else:
        limit = th.relative_illumination_max_deg
        if limit is not None and a.sun_u is not None and b.sun_u is not None:
            if _angle_between(a.sun_u, b.sun_u) > limit + TOL:
                return "relative illumination out of range"
    return ""


# ---------------------------------------------------------------------------------------
# One view at one node


@dataclass(frozen=True)
class ViewCheck:
    reason: str  # '' when valid
    score: float
    rating: ViewRating


_CHECKS: WeakKeyDictionary[Instance, dict[tuple[int, int], ViewCheck]] = WeakKeyDictionary()


def check_view(inst: Instance, node_index: int, face: int) -> ViewCheck:
    """Absolute check of imaging `face` at node `node_index` (memoised per instance:
    planners ask the same question many times)."""
    cache = _CHECKS.setdefault(inst, {})
    key = (node_index, face)
    found = cache.get(key)
    if found is None:
        found = cache[key] = _check_view(inst, node_index, face)
    return found


def _check_view(inst: Instance, node_index: int, face: int) -> ViewCheck:
    if inst.explicit:
        assert inst.spec.nodes is not None
        for v in inst.spec.nodes[node_index].views:
            if v.face == face:
                rating = _explicit_rating(v.view, v.sun)
                return ViewCheck("", v.score, rating)
        return ViewCheck("no score at this node", 0.0, ViewRating(None, None, None, None))
    t, l = divmod(node_index, inst.n_positions)
    abs_ = absolute_ratings(inst)
    reason = abs_.view_reason[l, face] or abs_.sun_reason[t, face]
    rating = ViewRating(inst.view_u[l, face], inst.sun_u[t, face], inst.view_xy[l, face], inst.sun_xy[t, face])
    return ViewCheck(str(reason), float(inst.step[face]), rating)


def _explicit_rating(view: Any, sun: Any) -> ViewRating:
    from pvt_app.optwind.instance import xy_to_unit

    vx = None if view is None else np.array(view, float)
    sx = None if sun is None else np.array(sun, float)
    return ViewRating(
        None if vx is None else xy_to_unit(vx), None if sx is None else xy_to_unit(sx), vx, sx
    )


# ---------------------------------------------------------------------------------------
# Maxima


@lru_cache(maxsize=16)
def j_max(inst: Instance) -> float:
    """Eq. 3.6: the sum of caps over faces with at least one valid (position, division)."""
    return float(inst.cap[_faces_with_valid_view(inst)].sum())


def _faces_with_valid_view(inst: Instance) -> np.ndarray:
    if inst.explicit:
        mask = np.zeros(inst.n_faces, bool)
        for node in inst.spec.nodes or []:
            for v in node.views:
                mask[v.face] = True
        return mask
    abs_ = absolute_ratings(inst)
    return np.logical_and(abs_.view_ok.any(axis=0), abs_.sun_ok.any(axis=0))


@lru_cache(maxsize=16)
def achievable_max(inst: Instance) -> float:
    """An upper bound on J ignoring routing and time order.

    A face counts its cap if some pair of valid views meets the relative thresholds, else
    its step if it has a valid view at all. Exact when the cap is at most two steps;
    otherwise an over-estimate (still an upper bound).
    """
    total = 0.0
    valid = _faces_with_valid_view(inst)
    for face in np.flatnonzero(valid):
        pair = _has_valid_pair(inst, int(face))
        total += float(inst.cap[face]) if pair else min(float(inst.cap[face]), _single(inst, int(face)))
    return total


def _single(inst: Instance, face: int) -> float:
    if not inst.explicit:
        return float(inst.step[face])
    return max(v.score for n in inst.spec.nodes or [] for v in n.views if v.face == face)


def _has_valid_pair(inst: Instance, face: int) -> bool:
    if inst.explicit:
        ratings = [
            _explicit_rating(v.view, v.sun)
            for n in inst.spec.nodes or []
            for v in n.views
            if v.face == face
        ]
        return any(
            pair_reason(inst, a, b) == "" for i, a in enumerate(ratings) for b in ratings[i:]
        )
    # Two views at the same division have the same sun, so the relative illumination limit
    # never rules a pair out on its own: only the view pair matters.
    abs_ = absolute_ratings(inst)
    ls = np.flatnonzero(abs_.view_ok[:, face])
    ts = np.flatnonzero(abs_.sun_ok[:, face])
    if len(ts) == 0 or len(ls) == 0:
        return False
    u = inst.view_u[ls, face]
    rel = np.degrees(np.arccos(np.clip(u @ u.T, -1.0, 1.0)))
    lo, hi = inst.thresholds.relative_view_deg
    ok = (rel >= lo - TOL) & (rel <= hi + TOL)
    th = inst.thresholds
    if isinstance(th, ComponentThresholds):
        xy = inst.view_xy[ls, face]
        diff = np.abs(xy[:, None, :] - xy[None, :, :])
        ok &= np.all(diff <= np.array(th.relative_view_max_deg) + TOL, axis=-1)
    return bool(ok.any())


# ---------------------------------------------------------------------------------------
# Scoring a plan


@dataclass(frozen=True)
class ViewScore:
    face: int
    start_s: float
    earned: float
    expected: float
    reason: str


@dataclass(frozen=True)
class StopScore:
    node: int
    position: int
    leg_m: float
    driven_m: float
    arrival_s: float
    start_s: float
    depart_s: float
    views: tuple[ViewScore, ...]
    cumulative_value_pct: float
    cumulative_expected_pct: float


@dataclass(frozen=True)
class PlanScore:
    J: float
    expected_J: float
    J_max: float
    achievable_max: float
    path_length_m: float
    n_views: int
    feasible: bool
    violation: str | None
    stops: tuple[StopScore, ...]
    face_scores: np.ndarray = field(repr=False)

    @property
    def value_pct(self) -> float:
        return 100.0 * self.J / self.J_max if self.J_max > 0 else 0.0

    @property
    def expected_value_pct(self) -> float:
        return 100.0 * self.expected_J / self.J_max if self.J_max > 0 else 0.0

    @property
    def achievable_pct(self) -> float:
        return 100.0 * self.achievable_max / self.J_max if self.J_max > 0 else 0.0

    def to_json(self, inst: Instance, plan: Plan) -> dict[str, Any]:
        return {
            "value_pct": self.value_pct,
            "expected_value_pct": self.expected_value_pct,
            "J": self.J,
            "expected_J": self.expected_J,
            "J_max": self.J_max,
            "achievable_max": self.achievable_max,
            "achievable_pct": self.achievable_pct,
            "n_views": self.n_views,
            "path_length_m": finite(self.path_length_m),
            "feasible": self.feasible,
            "violation": self.violation,
            "face_scores": [float(x) for x in self.face_scores],
            "stops": [
                {
                    **stop_to_dict(stop, inst),
                    "arrival_s": finite(s.arrival_s),
                    "start_s": finite(s.start_s),
                    "depart_s": finite(s.depart_s),
                    "leg_m": finite(s.leg_m),
                    "driven_m": finite(s.driven_m),
                    "views": [
                        {"face": v.face, "start_s": finite(v.start_s), "earned": v.earned,
                         "expected": v.expected, "reason": v.reason}
                        for v in s.views
                    ],
                    "cumulative_value_pct": s.cumulative_value_pct,
                    "cumulative_expected_pct": s.cumulative_expected_pct,
                }
                for stop, s in zip(plan.stops, self.stops)
            ],
        }


class PlanWalk:
    """The rover's clock, odometer and the faces' earnings while walking a plan.

    Planners use it incrementally: `peek` says what a view would earn now, `view` takes it.
    """

    def __init__(self, inst: Instance) -> None:
        self.inst = inst
        self.position = inst.spec.positions.start
        self.clock = 0.0
        self.driven = 0.0
        self.violation: str | None = None
        self.earned = np.zeros(inst.n_faces)
        self.expected = 0.0
        self.valid_views: dict[int, list[ViewRating]] = {}

    def violate(self, message: str) -> None:
        if self.violation is None:
            self.violation = message

    def drive_to(self, position: int, label: str) -> float:
        leg = float(self.inst.dist[self.position, position])
        if not math.isfinite(leg):
            self.violate(f"{label}: position {position} is unreachable from position {self.position}")
        self.driven += leg
        limit = self.inst.rover.total_distance_m
        if limit is not None and self.driven > limit + 1e-9:
            self.violate(f"{label}: total distance {self.driven:.1f} m exceeds the budget {limit:g} m")
        self.clock += leg / self.inst.v_eff
        self.position = position
        return leg

    def copy(self) -> PlanWalk:
        other = PlanWalk.__new__(PlanWalk)
        other.__dict__.update(self.__dict__)
        other.earned = self.earned.copy()
        other.valid_views = {k: list(v) for k, v in self.valid_views.items()}
        return other

    def peek(self, node_index: int, face: int) -> tuple[float, str, ViewCheck]:
        """What imaging `face` at `node_index` would earn now, and why; nothing changes."""
        inst = self.inst
        check = check_view(inst, node_index, face)
        if check.reason:
            return 0.0, check.reason, check
        earlier = self.valid_views.get(face, [])
        room = float(inst.cap[face]) - float(self.earned[face])
        if room <= 1e-12:
            return 0.0, "face complete", check
        if earlier:
            why = [pair_reason(inst, e, check.rating) for e in earlier]
            if "" not in why:
                return 0.0, _most_telling(why), check
            return min(check.score, room), "stereo pair", check
        return min(check.score, room), "first view", check

    def view(self, node_index: int, face: int, start_s: float) -> ViewScore:
        gain, reason, check = self.peek(node_index, face)
        if not check.reason:
            self.valid_views.setdefault(face, []).append(check.rating)
        if gain <= 0.0:
            return ViewScore(face, start_s, 0.0, 0.0, reason)
        inst = self.inst
        weight = math.exp(-inst.spec.failure.lambda_t_per_h * start_s / 3600.0) * math.exp(
            -inst.spec.failure.lambda_d_per_m * self.driven
        )
        self.earned[face] += gain
        self.expected += gain * weight
        return ViewScore(face, start_s, gain, gain * weight, reason)


def _most_telling(reasons: list[str]) -> str:
    for r in ("relative illumination out of range", "pair angle out of range"):
        if r in reasons:
            return r
    return reasons[0]


def score_plan(inst: Instance, plan: Plan) -> PlanScore:
    """Walk the plan under the schedule rules; value every view (DESIGN §5–6).

    The plan is scored as written even when a rule is broken; `feasible` is False and
    `violation` names the first broken rule.
    """
    walk = PlanWalk(inst)
    jm = j_max(inst)
    budget = inst.rover.time_budget_s
    stops: list[StopScore] = []
    for i, stop in enumerate(plan.stops):
        node: Node = inst.nodes[stop.node]
        label = f"stop {i}"
        leg = walk.drive_to(node.position, label)
        arrival = walk.clock
        if arrival > node.close_s + 1e-9:
            walk.violate(f"{label}: arrives at {arrival:.1f} s, after its window closes at {node.close_s:g} s")
        start = max(arrival, node.open_s)
        views = []
        for k, face in enumerate(stop.faces):
            t = start + k * node.service_s
            if t > node.close_s + 1e-9:
                walk.violate(
                    f"{label}: image of face {face} would start at {t:.1f} s, after the window closes at {node.close_s:g} s"
                )
            if budget is not None and inst.spec.positions.end is None and t > budget + 1e-9:
                walk.violate(f"{label}: image of face {face} starts at {t:.1f} s, past the time budget {budget:g} s")
            views.append(walk.view(stop.node, face, t))
        walk.clock = start + len(stop.faces) * node.service_s
        stops.append(
            StopScore(
                stop.node, node.position, leg, walk.driven, arrival, start, walk.clock, tuple(views),
                100.0 * walk.earned.sum() / jm if jm > 0 else 0.0,
                100.0 * walk.expected / jm if jm > 0 else 0.0,
            )
        )
    end = inst.spec.positions.end
    if end is not None:
        walk.drive_to(end, "return to the end position")
        if budget is not None and walk.clock > budget + 1e-9:
            walk.violate(f"reaches the end position {end} at {walk.clock:.1f} s, past the time budget {budget:g} s")
    return PlanScore(
        J=float(walk.earned.sum()),
        expected_J=walk.expected,
        J_max=jm,
        achievable_max=achievable_max(inst),
        path_length_m=walk.driven,
        n_views=plan.n_views,
        feasible=walk.violation is None,
        violation=walk.violation,
        stops=tuple(stops),
        face_scores=walk.earned.copy(),
    )
