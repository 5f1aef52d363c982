"""Which plan a rover run executed: a content hash of the plan (its instance and its stops,
not its file name or planner notes), recorded in the run directory's `run.json`, and the
check that a run's pictures belong to the plan being rehearsed (issue 17, defect 2)."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

from pvt_app.errors import InputError
from pvt_app.optwind.instance import Instance
from pvt_app.optwind.plan import Plan, load_plan


def plan_digest(plan: Plan, inst: Instance) -> str:
    """sha256 of what the rover does: the instance and each stop's node and faces, in order."""
    body = {"instance_hash": inst.hash, "stops": [[s.node, list(s.faces)] for s in plan.stops]}
    return hashlib.sha256(json.dumps(body, separators=(",", ":")).encode()).hexdigest()


def run_plan_problem(run_dir: str | Path, plan: Plan, inst: Instance) -> tuple[str, str]:
    """('same', ''), ('other', why) when the run executed another plan, or ('unknown', why)
    when the run does not say which plan it executed.

    A run records the plan's digest (`plan_sha256`); older runs record only the plan file,
    which is read and hashed when it is still there.
    """
    run_dir = Path(run_dir)
    meta_path = run_dir / "run.json"
    if not meta_path.is_file():
        return "unknown", f"{run_dir} has no run.json: cannot tell which plan it executed"
    try:
        meta = json.loads(meta_path.read_text())
    except (OSError, json.JSONDecodeError) as exc:
        return "unknown", f"{meta_path}: not readable ({exc})"
    recorded = meta.get("plan_sha256")
    if recorded is None and meta.get("plan"):
        try:
            recorded = plan_digest(load_plan(meta["plan"], inst), inst)
        except (InputError, OSError):
            recorded = None
    if recorded is None:
        if meta.get("instance_hash") not in (None, inst.hash):
            return "other", f"the run in {run_dir} was made on another site or world (instance {meta['instance_hash']})"
        return "unknown", f"{meta_path} does not record which plan the run executed"
    if recorded != plan_digest(plan, inst):
        name = Path(str(meta.get("plan") or "another plan")).name
        return "other", f"the run in {run_dir} executed another plan ({name}), not this one"
    return "same", ""


def check_run_for_plan(run_dir: str | Path, plan: Plan, inst: Instance) -> str | None:
    """Refuse (InputError) a run that executed another plan; the doubt, when it cannot tell."""
    verdict, why = run_plan_problem(run_dir, plan, inst)
    if verdict == "other":
        raise InputError(run_dir, "run.json", f"expected a run of this plan: {why}")
    return why or None
