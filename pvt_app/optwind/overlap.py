"""Which of a plan's pictures chain into one model: the view-overlap graph of an instance.

Goes beyond the thesis (docs/optwind.md, "The model objective"). The world writes the
geometry part (`view_overlap`: (position, face) views whose footprints overlap); here two
*pictures* (division, position, face) are linked when their views are the same view or a
listed link, and the sun moved little enough between their divisions (the instance's
relative illumination limit). A *section* is a set of faces the graph can connect at all
(the faces of linked views, joined transitively): walls no picture can link are separate
sections, and a plan is asked for one connected set of pictures per section.

The model value of a plan is J_k − w · Σ_sections (components − 1), with J_k the thesis
value with each face's cap raised to k views (k = views per face; the instance's caps when
not given). No geometry here: plan + instance in, components and the term out, for any
planner's plan.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from scipy import sparse

from pvt_app.errors import PlanError
from pvt_app.optwind.instance import FaceSpec, Instance
from pvt_app.optwind.plan import Plan
from pvt_app.optwind.thresholds import ComponentThresholds
from pvt_app.optwind.value import TOL, ViewRating, check_view, pair_reason, score_plan

DEFAULT_LINK_WEIGHT = 1.0  # J per extra component: a lone pair (cap 1.0) is then worth nothing


@dataclass(frozen=True)
class Picture:
    division: int
    position: int
    face: int


@dataclass(frozen=True)
class Section:
    """One wall section: its faces, and how many of the plan's pictures image them in how
    many connected components."""

    faces: tuple[int, ...]
    pictures: int
    components: int


@dataclass(frozen=True)
class ModelReport:
    sections: tuple[Section, ...]  # only sections the plan pictures
    pictures: int
    components: int  # of all the plan's pictures

    @property
    def excess(self) -> int:
        """Components beyond one per pictured section."""
        return sum(s.components - 1 for s in self.sections)

    def term(self, weight: float = DEFAULT_LINK_WEIGHT) -> float:
        return -weight * self.excess


class _Faces:
    """Union-find over small integer sets."""

    def __init__(self, n: int) -> None:
        self.parent = list(range(n))

    def find(self, a: int) -> int:
        while self.parent[a] != a:
            self.parent[a] = self.parent[self.parent[a]]
            a = self.parent[a]
        return a

    def join(self, a: int, b: int) -> None:
        self.parent[self.find(a)] = self.find(b)


class OverlapGraph:
    """The instance's `view_overlap` section, ready to link pictures."""

    def __init__(self, inst: Instance) -> None:
        spec = inst.spec.view_overlap
        if spec is None:
            raise PlanError(f"{inst.source}: the instance has no `view_overlap` section; build it "
                            "from a site with `view_overlap:` set (docs/optwind.md)")
        self.inst = inst
        self.index = {(int(l), int(p)): i for i, (l, p) in enumerate(spec.views)}
        self.neighbours: list[set[int]] = [set() for _ in spec.views]
        faces = _Faces(inst.n_faces)
        for i, j, _ in spec.links:
            self.neighbours[i].add(j)
            self.neighbours[j].add(i)
            faces.join(spec.views[i][1], spec.views[j][1])
        self.section_of = [faces.find(p) for p in range(inst.n_faces)]
        self._sun: dict[tuple[int, int, int], bool] = {}

    @cached_property
    def sections(self) -> dict[int, tuple[int, ...]]:
        out: dict[int, list[int]] = {}
        for p, s in enumerate(self.section_of):
            out.setdefault(s, []).append(p)
        return {s: tuple(f) for s, f in out.items()}

    @cached_property
    def light(self) -> np.ndarray:
        """[P, T, T] bool: the face is lit in both divisions and the sun moved within the
        relative illumination limit between them (what `sun_close` says, as a table)."""
        inst = self.inst
        lit = np.isfinite(inst.sun_xy[..., 0]).T  # [P, T]
        both = lit[:, :, None] & lit[:, None, :]
        th = inst.thresholds
        if th.relative_illumination_max_deg is None:
            return both
        if isinstance(th, ComponentThresholds):
            xy = np.where(np.isfinite(inst.sun_xy), inst.sun_xy, 0.0).transpose(1, 0, 2)  # [P, T, 2]
            diff = np.abs(xy[:, :, None, :] - xy[:, None, :, :])
            return both & np.all(diff <= np.array(th.relative_illumination_max_deg) + TOL, axis=-1)
        limit = float(th.relative_illumination_max_deg)
        u = np.nan_to_num(inst.sun_u).transpose(1, 0, 2)  # [P, T, 3]
        cos = np.clip(np.einsum("ptk,psk->pts", u, u), -1.0, 1.0)
        return both & (np.degrees(np.arccos(cos)) <= limit + TOL)

    @cached_property
    def picture_matrix(self) -> sparse.csr_matrix:
        """Links between every lit picture, as a [T·V, T·V] matrix over ids t·V + v (v a
        view index): the `linked` rule for all pictures at once, for chain searches."""
        inst = self.inst
        spec = inst.spec.view_overlap
        assert spec is not None
        V, T = len(spec.views), inst.n_divisions
        faces = np.array([p for _, p in spec.views], int).reshape(-1)
        pairs = np.array([(i, j) for i, j, _ in spec.links] + [(v, v) for v in range(V)], int).reshape(-1, 2)
        a, b = faces[pairs[:, 0]], faces[pairs[:, 1]]
        lit = np.isfinite(inst.sun_xy[..., 0]).T  # [P, T]
        light = self.light
        both_a = lit[a][:, :, None] & lit[a][:, None, :]
        ok = light[a] | (~both_a & light[b]) | np.eye(T, dtype=bool)[None]
        ok &= lit[a][:, :, None] & lit[b][:, None, :]  # a bridge picture of a dark face is no use
        e, t1, t2 = np.nonzero(ok)
        rows = t1 * V + pairs[e, 0]
        cols = t2 * V + pairs[e, 1]
        n = T * V
        m = sparse.coo_matrix((np.ones(len(rows), bool), (rows, cols)), shape=(n, n))
        return (m + m.T).tocsr()

    def sun_close(self, t1: int, t2: int, face: int) -> bool | None:
        """Relative illumination of `face` between divisions within the limit; None when the
        face is unlit in either division (nothing to judge by)."""
        if t1 == t2:
            return True
        key = (min(t1, t2), max(t1, t2), face)
        if key not in self._sun:
            self._sun[key] = _sun_close(self.inst, key[0], key[1], face)  # type: ignore[assignment]
        return self._sun[key]

    def linked(self, a: Picture, b: Picture) -> bool:
        va, vb = self.index.get((a.position, a.face)), self.index.get((b.position, b.face))
        same = (a.position, a.face) == (b.position, b.face)
        if not same and (va is None or vb is None or vb not in self.neighbours[va]):
            return False
        for face in (a.face, b.face):
            close = self.sun_close(a.division, b.division, face)
            if close is not None:
                return close
        return False  # neither target lit in both divisions: no shared light to match under

    def _key(self, pic: Picture) -> object:
        """The view's index, or the (position, face) pair of a view the section does not list."""
        v = self.index.get((pic.position, pic.face))
        return (pic.position, pic.face) if v is None else v

    def components(self, pictures: list[Picture]) -> list[list[int]]:
        """Connected components of `pictures` (indices into the list)."""
        uf = _Faces(len(pictures))
        keys = [self._key(pic) for pic in pictures]
        by_view: dict[object, list[int]] = {}
        for k, key in enumerate(keys):
            by_view.setdefault(key, []).append(k)
        for k, pic in enumerate(pictures):
            key = keys[k]
            near = list(by_view[key])
            if isinstance(key, int):
                for n in self.neighbours[key]:
                    near.extend(by_view.get(n, ()))
            for k2 in near:
                if k2 > k and uf.find(k) != uf.find(k2) and self.linked(pic, pictures[k2]):
                    uf.join(k, k2)
        groups: dict[int, list[int]] = {}
        for k in range(len(pictures)):
            groups.setdefault(uf.find(k), []).append(k)
        return list(groups.values())

    def report(self, pictures: list[Picture]) -> ModelReport:
        comps = self.components(pictures)
        per: dict[int, list[int]] = {}
        for comp in comps:
            # a link never joins two sections, so a component lies in one
            per.setdefault(self.section_of[pictures[comp[0]].face], []).append(len(comp))
        sections = tuple(
            Section(self.sections[s], sum(sizes), len(sizes)) for s, sizes in sorted(per.items())
        )
        return ModelReport(sections, len(pictures), len(comps))


def _sun_close(inst: Instance, t1: int, t2: int, face: int) -> bool | None:
    u1, u2 = inst.sun_u[t1, face], inst.sun_u[t2, face]
    if not (np.isfinite(u1[0]) and np.isfinite(u2[0])):
        return None
    th = inst.thresholds
    if isinstance(th, ComponentThresholds):
        if th.relative_illumination_max_deg is None:
            return True
        diff = np.abs(inst.sun_xy[t1, face] - inst.sun_xy[t2, face])
        return bool(np.all(diff <= np.array(th.relative_illumination_max_deg) + TOL))
    if th.relative_illumination_max_deg is None:
        return True
    angle = np.degrees(np.arccos(np.clip(float(u1 @ u2), -1.0, 1.0)))
    return bool(angle <= th.relative_illumination_max_deg + TOL)


def plan_pictures(inst: Instance, plan: Plan) -> list[Picture]:
    """Every image a plan takes, as (division, position, face); grid instances only."""
    if inst.explicit:
        raise PlanError("the view-overlap graph needs a grid instance (divisions × positions)")
    L = inst.n_positions
    return [Picture(s.node // L, s.node % L, f) for s in plan.stops for f in s.faces]


def with_views_per_face(inst: Instance, k: int | None) -> Instance:
    """The instance with each face's cap raised to k steps (k views earn); as is for None."""
    if not k:
        return inst
    faces = [FaceSpec(step=f.step, cap=f.step * k, name=f.name) for f in inst.spec.faces]
    return Instance(inst.spec.model_copy(update={"faces": faces}), inst.source)


def k_views_value(inst: Instance, plan: Plan, k: int) -> float:
    """J with each face earning its step for up to k views (DESIGN §5's rules otherwise): a
    valid view earns when it is the face's first or pairs with an earlier valid one, and the
    same view (node, face) imaged again earns nothing (with k = 2 it never could). The
    schedule is not checked here: score_plan says whether the plan is feasible."""
    earned = np.zeros(inst.n_faces)
    seen: dict[int, list[tuple[int, ViewRating]]] = {}
    for stop in plan.stops:
        for face in stop.faces:
            check = check_view(inst, stop.node, face)
            if check.reason:
                continue
            earlier = seen.setdefault(face, [])
            repeat = any(node == stop.node for node, _ in earlier)
            room = k * float(inst.step[face]) - earned[face]
            pairs = not earlier or any(pair_reason(inst, r, check.rating) == "" for _, r in earlier)
            if not repeat and room > 1e-12 and pairs:
                earned[face] += min(check.score, room)
            earlier.append((stop.node, check.rating))
    return float(earned.sum())


@dataclass(frozen=True)
class ModelValue:
    J_k: float
    report: ModelReport
    weight: float

    @property
    def value(self) -> float:
        return self.J_k + self.report.term(self.weight)


def model_value(inst: Instance, plan: Plan, views_per_face: int | None = None,
                weight: float = DEFAULT_LINK_WEIGHT, graph: OverlapGraph | None = None) -> ModelValue:
    """The model objective of a plan (module docstring); J_k by the one value function."""
    graph = graph or OverlapGraph(inst)
    J_k = score_plan(inst, plan).J if not views_per_face else k_views_value(inst, plan, views_per_face)
    return ModelValue(J_k, graph.report(plan_pictures(inst, plan)), weight)
