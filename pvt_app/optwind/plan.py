"""Plans: an ordered list of stops, each a node and the faces imaged there, in order."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from pvt_app.errors import InputError, key_path
from pvt_app.files.atomic import read_json
from pvt_app.optwind.instance import Instance

PLAN_FORMAT = "pvt-plan/1"
Index = Annotated[int, Field(ge=0)]


@dataclass(frozen=True)
class Stop:
    """A visit to node `node` (grid: division * L + position), imaging `faces` in order."""

    node: int
    faces: tuple[int, ...] = ()
    locked: bool = False


@dataclass(frozen=True)
class Plan:
    stops: tuple[Stop, ...] = ()
    planner: str | None = None
    instance_hash: str | None = None
    meta: dict[str, Any] = field(default_factory=dict, compare=False)

    @property
    def n_views(self) -> int:
        return sum(len(s.faces) for s in self.stops)


class _StopSpec(BaseModel):
    model_config = ConfigDict(extra="forbid")
    division: Index | None = None
    position: Index | None = None
    node: Index | None = None
    faces: list[Index] = []
    locked: bool = False

    @model_validator(mode="after")
    def _one_form(self) -> _StopSpec:
        grid = self.division is not None and self.position is not None
        if grid == (self.node is not None) or (self.node is None and not grid):
            raise ValueError("expected either `division` and `position`, or `node`")
        return self


class _PlanFile(BaseModel):
    model_config = ConfigDict(extra="forbid")
    format: Literal["pvt-plan/1"] = "pvt-plan/1"
    instance_hash: str | None = None
    planner: str | None = None
    stops: list[_StopSpec]
    meta: dict[str, Any] = {}


def plan_from_dict(data: Any, instance: Instance, source: str = "<memory>") -> Plan:
    """Parse a plan document (or a bare list of stops) and check its indices against `instance`."""
    if isinstance(data, list):
        data = {"stops": data}
    try:
        spec = _PlanFile.model_validate(data)
    except ValidationError as exc:
        err = exc.errors()[0]
        raise InputError(source, key_path(err["loc"]), err["msg"].removeprefix("Value error, ")) from None
    stops = tuple(_stop(s, i, instance, source) for i, s in enumerate(spec.stops))
    return Plan(stops, spec.planner, spec.instance_hash, dict(spec.meta))


def _stop(s: _StopSpec, i: int, inst: Instance, source: str) -> Stop:
    def bad(key: str, what: str) -> InputError:
        return InputError(source, f"stops[{i}].{key}", what)

    if s.node is not None:
        if s.node >= len(inst.nodes):
            raise bad("node", f"expected a node index < {len(inst.nodes)}, got {s.node}")
        node = s.node
    else:
        if inst.explicit:
            raise bad("node", "this instance lists its nodes: give `node`, not division/position")
        assert s.division is not None and s.position is not None
        if s.division >= inst.n_divisions:
            raise bad("division", f"expected a division < {inst.n_divisions}, got {s.division}")
        if s.position >= inst.n_positions:
            raise bad("position", f"expected a position < {inst.n_positions}, got {s.position}")
        node = inst.node_index(s.division, s.position)
    for j, face in enumerate(s.faces):
        if face >= inst.n_faces:
            raise bad(f"faces[{j}]", f"expected a face index < {inst.n_faces}, got {face}")
    return Stop(node, tuple(s.faces), s.locked)


def load_plan(path: str | Path, instance: Instance) -> Plan:
    path = Path(path)
    data = read_json(path)
    plan = plan_from_dict(data, instance, str(path))
    if plan.instance_hash is not None and plan.instance_hash != instance.hash:
        raise InputError(
            path,
            "instance_hash",
            f"this plan was made for instance {plan.instance_hash}, not {instance.hash} "
            f"({instance.source}); re-plan, or remove the key to score it anyway",
        )
    return plan


def stop_to_dict(stop: Stop, inst: Instance) -> dict[str, Any]:
    out: dict[str, Any]
    if inst.explicit:
        out = {"node": stop.node}
    else:
        division, position = divmod(stop.node, inst.n_positions)
        out = {"division": division, "position": position}
    out["faces"] = list(stop.faces)
    if stop.locked:
        out["locked"] = True
    return out


def plan_to_dict(plan: Plan, inst: Instance) -> dict[str, Any]:
    return {
        "format": PLAN_FORMAT,
        "instance_hash": inst.hash,
        "planner": plan.planner,
        "stops": [stop_to_dict(s, inst) for s in plan.stops],
        "meta": plan.meta,
    }
