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


# ---------------------------------------------------------------------------------------
# The site a plan file was made for (`made_for` in pvt-plan/1; files without it load as before)


def site_files(site_path: str | Path) -> list[Path]:
    """The site file and the files it names (a mesh, a DEM, kernels …): every string value
    in it that is the name of an existing file next to it or absolute."""
    import yaml

    path = Path(site_path)
    try:
        data = yaml.safe_load(path.read_text())
    except (OSError, yaml.YAMLError):
        return [path]
    found: list[Path] = [path]

    def walk(value: object) -> None:
        if isinstance(value, dict):
            for v in value.values():
                walk(v)
        elif isinstance(value, list):
            for v in value:
                walk(v)
        elif isinstance(value, str) and len(value) < 500 and ("/" in value or "." in value):
            candidate = Path(value) if Path(value).is_absolute() else path.parent / value
            if candidate.is_file() and candidate not in found:
                found.append(candidate)

    walk(data)
    return found


def site_digest(site_path: str | Path) -> str:
    """sha256 over the site file's content and the files it names (name and content), in
    the order named: a copy of the site under another name is the same site."""
    site, *named = site_files(site_path)
    h = hashlib.sha256(site.read_bytes() + b"\0")
    for f in named:
        h.update(f.name.encode() + b"\0" + f.read_bytes() + b"\0")
    return h.hexdigest()


def made_for(site: str | Path, start: int | None) -> dict[str, object]:
    """The `made_for` record a plan file carries: the site (name, file, digest) and the start."""
    import yaml

    from pvt_app.site.loader import resolve_site

    path = resolve_site(site).resolve()
    try:
        name = str((yaml.safe_load(path.read_text()) or {}).get("name") or path.stem)
    except (OSError, yaml.YAMLError, AttributeError):
        name = path.stem
    return {"site": {"name": name, "file": str(path), "sha256": site_digest(path)}, "start": start}


def plan_made_for(plan_path: str | Path) -> dict | None:  # type: ignore[type-arg]
    """The plan file's `made_for` record, or None (an older file, or not a plan document)."""
    try:
        data = json.loads(Path(plan_path).read_text())
    except (OSError, json.JSONDecodeError):
        return None  # load_plan reports a bad file itself, naming it
    record = data.get("made_for") if isinstance(data, dict) else None
    return record if isinstance(record, dict) and isinstance(record.get("site"), dict) else None


def site_for_plan(plan_path: str | Path | None, site: str | None, default: str) -> str:
    """The site to load for a plan: `site` when given (refused when the plan was made for
    another site), else the one the plan records, else `default` (older plan files)."""
    from pvt_app.site.loader import resolve_site

    record = plan_made_for(plan_path) if plan_path else None
    if record is None:
        return site or default
    recorded = record["site"]
    if site is None:
        file = Path(str(recorded.get("file", "")))
        if file.is_file():
            return str(file)
        name = str(recorded.get("name", ""))
        try:
            return str(resolve_site(name))
        except InputError:
            raise InputError(plan_path, "made_for.site.file",
                             f"expected the site the plan was made for ({file}) to exist; give it with --site") from None
    given = resolve_site(site).resolve()
    same_file = str(given) == str(recorded.get("file"))
    if not same_file and site_digest(given) != recorded.get("sha256"):
        raise InputError(plan_path, "made_for.site",
                         f"this plan was made for site {recorded.get('name')} ({recorded.get('file')}), not {site}; "
                         "leave out --site to use that one")
    return site


def start_for_plan(plan_path: str | Path | None, start: int | None) -> int | None:
    """`start` when given, else the start the plan file records (None: the instance's)."""
    if start is not None or not plan_path:
        return start
    record = plan_made_for(plan_path)
    value = record.get("start") if record else None
    return int(value) if isinstance(value, int) else None


def check_run_for_plan(run_dir: str | Path, plan: Plan, inst: Instance) -> str | None:
    """Refuse (InputError) a run that executed another plan; the doubt, when it cannot tell."""
    verdict, why = run_plan_problem(run_dir, plan, inst)
    if verdict == "other":
        raise InputError(run_dir, "run.json", f"expected a run of this plan: {why}")
    return why or None
