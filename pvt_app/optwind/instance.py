"""The OPTWIND instance: what a planner consumes (format `optwind/1`, DESIGN §6).

Two ways to give nodes:

- *grid*: nodes are (division, position) pairs. Per (position, face) the view direction
  relative to the face as (θx, θy) degrees or null (not visible); per (division, face) the
  sun direction likewise or null (unlit). Validity follows from the thresholds.
- *explicit*: a list of nodes, each with a position, its own window, a service time and the
  faces it earns score for (the absolute constraints already applied); optional ratings
  per face allow relative constraints. Plain OPTW instances are written this way.

Angles are degrees, times seconds, distances metres. Unreachable distance is null.
"""

from __future__ import annotations

import hashlib
import json
import math
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import Annotated, Any, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from pvt_app.errors import InputError, key_path
from pvt_app.files.atomic import read_json
from pvt_app.optwind.thresholds import ComponentThresholds, Thresholds, VectorThresholds

FORMAT = "optwind/1"
NonNeg = Annotated[float, Field(ge=0.0)]
Pos = Annotated[float, Field(gt=0.0)]
MAX_SCORE = 1e6  # per view and per face: sums over every face stay finite
ScoreValue = Annotated[float, Field(gt=0.0, le=MAX_SCORE)]
Deg = Annotated[float, Field(gt=-90.0, lt=90.0)]
AngleXY = tuple[Deg, Deg]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


class DivisionsSpec(_Strict):
    count: Annotated[int, Field(ge=0)]
    length_s: Pos


class PositionsSpec(_Strict):
    count: Annotated[int, Field(ge=1)]
    dist: list[list[NonNeg | None]] = Field(description="positions x positions, metres; null = unreachable")
    start: Annotated[int, Field(ge=0)] = 0
    end: Annotated[int, Field(ge=0)] | None = None
    names: list[str] | None = None
    triangle_inequality: Literal["check", "as-given"] = Field(
        "check",
        description="'check': refuse a `dist` that breaks the triangle inequality (naming the "
        "pair and the shorter way round); 'as-given': take it as it is (benchmark sets whose "
        "truncated distances define the problem)",
    )


class FaceSpec(_Strict):
    step: ScoreValue = 0.5
    cap: ScoreValue = 1.0
    name: str | None = None


class RoverSpec(_Strict):
    speed_mps: Pos
    division_distance_m: Pos | None = None
    total_distance_m: Pos | None = None
    time_budget_s: Pos | None = None
    service_s: NonNeg = 0.0


class FailureSpec(_Strict):
    lambda_t_per_h: NonNeg = 0.0
    lambda_d_per_m: NonNeg = 0.0


class NodeView(_Strict):
    face: Annotated[int, Field(ge=0)]
    score: Pos
    view: AngleXY | None = None
    sun: AngleXY | None = None


class NodeSpec(_Strict):
    position: Annotated[int, Field(ge=0)]
    open_s: NonNeg
    close_s: NonNeg
    service_s: NonNeg | None = None
    views: list[NodeView] = []


OVERLAP_FORMAT = "overlap/1"
Overlap = Annotated[float, Field(gt=0.0, le=1.0)]


class ViewOverlapSpec(_Strict):
    """Which views' footprints on the coarse model overlap (docs/optwind.md).

    A view is a (position, face) pair: the camera at the position aimed at the face. Links
    hold pairs of indices into `views` whose footprints share at least `min_overlap` of the
    smaller one and whose relative view angle is within the instance's ceiling; whether two
    *pictures* (with their divisions) link also needs the relative illumination limit,
    which the reader evaluates from the `sun` table.
    """

    format: Literal["overlap/1"]
    min_overlap: Overlap = Field(description="the shared share of the smaller footprint the world required")
    views: list[tuple[Annotated[int, Field(ge=0)], Annotated[int, Field(ge=0)]]] = Field(
        description="(position, face) pairs")
    links: list[tuple[Annotated[int, Field(ge=0)], Annotated[int, Field(ge=0)], Overlap]] = Field(
        description="(view index, view index, overlap): shared area / smaller footprint")


class InstanceFile(_Strict):
    """The JSON document; `docs/optwind.schema.json` is generated from this model."""

    format: Literal["optwind/1"]
    name: str = ""
    divisions: DivisionsSpec | None = None
    positions: PositionsSpec
    faces: list[FaceSpec]
    view: list[list[AngleXY | None]] | None = None
    sun: list[list[AngleXY | None]] | None = None
    nodes: list[NodeSpec] | None = None
    thresholds: Thresholds = VectorThresholds()
    rover: RoverSpec
    failure: FailureSpec = FailureSpec()
    view_overlap: ViewOverlapSpec | None = None

    @model_validator(mode="after")
    def _shapes(self) -> InstanceFile:
        n_pos, n_faces = self.positions.count, len(self.faces)
        _check_matrix(self.positions.dist, n_pos, n_pos, "positions.dist")
        if self.positions.triangle_inequality == "check":
            _check_metric(self.positions.dist)
        for name in ("start", "end"):
            value = getattr(self.positions, name)
            if value is not None and value >= n_pos:
                raise ValueError(f"positions.{name}: expected an index < {n_pos}, got {value}")
        if self.nodes is None:
            if self.divisions is None or self.view is None or self.sun is None:
                raise ValueError("expected `divisions`, `view` and `sun` (grid form) or `nodes`")
            _check_matrix(self.view, n_pos, n_faces, "view")
            _check_matrix(self.sun, self.divisions.count, n_faces, "sun")
        else:
            for i, node in enumerate(self.nodes):
                if node.position >= n_pos:
                    raise ValueError(f"nodes[{i}].position: expected an index < {n_pos}")
                if node.close_s < node.open_s:
                    raise ValueError(f"nodes[{i}]: expected open_s <= close_s")
                for v in node.views:
                    if v.face >= n_faces:
                        raise ValueError(f"nodes[{i}].views: face {v.face} is not < {n_faces}")
        if self.view_overlap is not None:
            _check_overlap(self.view_overlap, n_pos, n_faces)
        return self


def _check_overlap(spec: ViewOverlapSpec, n_pos: int, n_faces: int) -> None:
    """Indices in range. Either form may carry the section (a planner that rewrites a grid
    instance with explicit nodes keeps it); only grid instances link pictures with it."""
    for i, (l, p) in enumerate(spec.views):
        if l >= n_pos or p >= n_faces:
            raise ValueError(f"view_overlap.views[{i}]: expected (position < {n_pos}, face < {n_faces}), got [{l}, {p}]")
    n = len(spec.views)
    for k, (i, j, _) in enumerate(spec.links):
        if not i < j < n:
            raise ValueError(f"view_overlap.links[{k}]: expected view indices i < j < {n}, got [{i}, {j}]")


def _check_matrix(rows: list[list[Any]], n_rows: int, n_cols: int, name: str) -> None:
    if len(rows) != n_rows or any(len(r) != n_cols for r in rows):
        raise ValueError(f"{name}: expected a {n_rows} x {n_cols} table")


METRIC_TOL = 1e-9  # relative: float noise in path lengths is not a shorter way round


def _check_metric(rows: list[list[float | None]]) -> None:
    """Refuse distances with a shorter way between two positions through a third.

    Planners and the schedule rules take a leg as the shortest drive: with a shorter way
    round, a plan that stops (imaging nothing) at the intermediate position would beat
    what a planner believes optimal. We refuse rather than close the table, so that a
    plan's legs are always the file's distances.
    """
    d = np.array([[np.inf if x is None else x for x in row] for row in rows], float)
    for k in range(len(d)):
        via = d[:, k, None] + d[None, k, :]
        with np.errstate(invalid="ignore"):
            excess = d - via - METRIC_TOL * np.maximum(1.0, via)
        excess[~np.isfinite(excess)] = -1.0
        i, j = np.unravel_index(int(np.argmax(excess)), excess.shape)
        if excess[i, j] > 0:
            raise ValueError(
                f"positions.dist: dist[{i}][{j}] = {d[i, j]:g} is longer than the way through "
                f"position {k}, dist[{i}][{k}] + dist[{k}][{j}] = {via[i, j]:g}; expected shortest "
                "driving distances (the triangle inequality), or positions.triangle_inequality: "
                "\"as-given\""
            )


def xy_to_unit(xy: np.ndarray) -> np.ndarray:
    """(θx, θy) degrees, shape (..., 2), to unit vectors (x_p, y_p, n_p) components (..., 3).

    θx = atan2(u·y, u·n) and θy = atan2(u·x, u·n), so u ∝ (tan θy, tan θx, 1) for a
    direction in front of the face. NaN in, NaN out.
    """
    t = np.tan(np.radians(xy))
    raw = np.stack([t[..., 1], t[..., 0], np.ones(t.shape[:-1])], axis=-1)
    return raw / np.linalg.norm(raw, axis=-1, keepdims=True)


def _table(rows: list[list[Any]] | None, shape: tuple[int, int]) -> np.ndarray:
    out = np.full(shape + (2,), np.inf)
    for i, row in enumerate(rows or []):
        for j, cell in enumerate(row):
            if cell is not None:
                out[i, j] = cell
    return out


@dataclass(frozen=True)
class Node:
    """One place-and-time the rover may stop: a window on the start of each image."""

    position: int
    open_s: float
    close_s: float
    service_s: float


@dataclass(frozen=True, eq=False)
class Instance:
    """An OPTWIND instance in memory. Tables use `inf` for not visible / unlit."""

    spec: InstanceFile
    source: str = "<memory>"

    # -- sizes and plain fields --------------------------------------------------------
    @property
    def n_positions(self) -> int:
        return self.spec.positions.count

    @property
    def n_faces(self) -> int:
        return len(self.spec.faces)

    @property
    def n_divisions(self) -> int:
        return self.spec.divisions.count if self.spec.divisions else 0

    @property
    def explicit(self) -> bool:
        return self.spec.nodes is not None

    @property
    def thresholds(self) -> VectorThresholds | ComponentThresholds:
        return self.spec.thresholds

    @property
    def rover(self) -> RoverSpec:
        return self.spec.rover

    @cached_property
    def dist(self) -> np.ndarray:
        """Path lengths [L, L] in metres; inf = unreachable."""
        return np.array(
            [[np.inf if d is None else d for d in row] for row in self.spec.positions.dist], float
        )

    @cached_property
    def step(self) -> np.ndarray:
        return np.array([f.step for f in self.spec.faces], float)

    @cached_property
    def cap(self) -> np.ndarray:
        return np.array([f.cap for f in self.spec.faces], float)

    @cached_property
    def view_xy(self) -> np.ndarray:
        """[L, P, 2] view direction components in degrees; inf = not visible."""
        return _table(self.spec.view, (self.n_positions, self.n_faces))

    @cached_property
    def sun_xy(self) -> np.ndarray:
        """[T, P, 2] sun direction components in degrees; inf = unlit."""
        return _table(self.spec.sun, (self.n_divisions, self.n_faces))

    @cached_property
    def view_u(self) -> np.ndarray:
        return xy_to_unit(np.where(np.isfinite(self.view_xy), self.view_xy, np.nan))

    @cached_property
    def sun_u(self) -> np.ndarray:
        return xy_to_unit(np.where(np.isfinite(self.sun_xy), self.sun_xy, np.nan))

    @cached_property
    def nodes(self) -> list[Node]:
        """All nodes: explicit ones, or (division, position) pairs as t * L + l."""
        service = self.rover.service_s
        if self.spec.nodes is not None:
            return [
                Node(n.position, n.open_s, n.close_s, service if n.service_s is None else n.service_s)
                for n in self.spec.nodes
            ]
        length = self.spec.divisions.length_s  # type: ignore[union-attr]
        return [
            Node(l, t * length, (t + 1) * length, service)
            for t in range(self.n_divisions)
            for l in range(self.n_positions)
        ]

    def node_index(self, division: int, position: int) -> int:
        return division * self.n_positions + position

    @property
    def v_eff(self) -> float:
        """Effective speed, m/s: the per-division distance is an average-speed cap."""
        r, div = self.rover, self.spec.divisions
        if r.division_distance_m is None or div is None:
            return r.speed_mps
        return min(r.speed_mps, r.division_distance_m / div.length_s)

    @cached_property
    def hash(self) -> str:
        """Content hash that plan files carry, so a plan is checked against its instance."""
        doc = self.spec.model_dump(mode="json")
        if doc["positions"]["triangle_inequality"] == "check":
            # the default leaves the hash as it was before the key existed: old plans still match
            del doc["positions"]["triangle_inequality"]
        if doc["view_overlap"] is None:
            del doc["view_overlap"]  # optional section: absent leaves the hash as it was
        canonical = json.dumps(doc, sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(canonical.encode()).hexdigest()[:16]

    def to_json(self) -> dict[str, Any]:
        doc = self.spec.model_dump(mode="json", exclude_none=False)
        if doc["view_overlap"] is None:
            del doc["view_overlap"]  # files without the section read as before
        return doc


def instance_from_dict(data: Any, source: str = "<memory>") -> Instance:
    try:
        return Instance(InstanceFile.model_validate(data), source)
    except ValidationError as exc:
        raise _first_error(exc, source) from None


def load_instance(path: str | Path) -> Instance:
    path = Path(path)
    data = read_json(path)
    return instance_from_dict(data, str(path))


def _first_error(exc: ValidationError, source: str) -> InputError:
    err = exc.errors()[0]
    loc = [p for p in err["loc"] if not (isinstance(p, str) and p in ("vector", "components"))]
    got = err.get("input")
    msg = err["msg"].removeprefix("Value error, ")
    shown = "" if err["type"] in ("missing", "value_error") else f", got {_short(got)}"
    return InputError(source, key_path(loc) if loc else None, f"{msg}{shown}")


def _short(value: Any) -> str:
    text = json.dumps(value, default=str)
    return text if len(text) <= 40 else text[:37] + "..."


def finite(value: float) -> float | None:
    """JSON-friendly: inf/nan become null."""
    return value if math.isfinite(value) else None
