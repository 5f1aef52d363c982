"""Saved sessions (`pvt-session/1`): the site, the plans side by side, the selected plan and
where the rehearsal stood. Strict on load (a typo in a key is an error naming it), written
atomically. Plans are stored as `pvt-plan/1` documents and checked against the instance.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError

from pvt_app.errors import InputError, key_path
from pvt_app.files.atomic import read_json, write_json_atomic
from pvt_app.optwind.instance import Instance
from pvt_app.optwind.plan import Plan, plan_from_dict, plan_to_dict

SESSION_FORMAT = "pvt-session/1"
Index = Annotated[int, Field(ge=0)]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid")


class _SavedPlan(_Strict):
    label: str
    seconds: float = 0.0
    note: str = ""
    plan: dict[str, Any]


class _SessionFile(_Strict):
    format: Literal["pvt-session/1"]
    site: str
    run_dir: str | None = None
    plans: list[_SavedPlan] = []
    selected: Index | None = None
    rehearsal_step: Index = 0


@dataclass(frozen=True)
class SavedPlan:
    """One plan of the comparison: its label, how long it took (s) and a note (e.g. why it
    was cancelled)."""

    label: str
    plan: Plan
    seconds: float = 0.0
    note: str = ""


@dataclass(frozen=True)
class Session:
    site: str
    plans: tuple[SavedPlan, ...] = ()
    selected: int | None = None
    rehearsal_step: int = 0
    run_dir: str | None = None


def session_to_dict(session: Session, inst: Instance) -> dict[str, Any]:
    return {
        "format": SESSION_FORMAT,
        "site": session.site,
        "run_dir": session.run_dir,
        "plans": [{"label": p.label, "seconds": p.seconds, "note": p.note, "plan": plan_to_dict(p.plan, inst)}
                  for p in session.plans],
        "selected": session.selected,
        "rehearsal_step": session.rehearsal_step,
    }


def save_session(path: str | Path, session: Session, inst: Instance) -> Path:
    return write_json_atomic(path, session_to_dict(session, inst))


def read_session_file(path: str | Path) -> dict[str, Any]:
    """The raw document, checked against the session schema (plans not yet resolved)."""
    path = Path(path)
    data = read_json(path)
    try:
        _SessionFile.model_validate(data)
    except ValidationError as exc:
        err = exc.errors()[0]
        msg = "unknown key" if err["type"] == "extra_forbidden" else err["msg"]
        raise InputError(path, key_path(err["loc"]), f"{msg} (expected a {SESSION_FORMAT} file)") from None
    return data


def session_from_dict(data: dict[str, Any], inst: Instance, source: str) -> Session:
    """Resolve a checked session document against the instance its site builds."""
    spec = _SessionFile.model_validate(data)
    plans = []
    for i, saved in enumerate(spec.plans):
        plan = plan_from_dict(saved.plan, inst, f"{source}: plans[{i}].plan")
        if plan.instance_hash is not None and plan.instance_hash != inst.hash:
            raise InputError(source, f"plans[{i}].plan.instance_hash",
                             f"made for instance {plan.instance_hash}, but the site now builds {inst.hash} "
                             "(the site changed since the session was saved)")
        plans.append(SavedPlan(saved.label, plan, saved.seconds, saved.note))
    if spec.selected is not None and spec.selected >= len(plans):
        raise InputError(source, "selected", f"expected a plan index < {len(plans)}, got {spec.selected}")
    return Session(spec.site, tuple(plans), spec.selected, spec.rehearsal_step, spec.run_dir)
