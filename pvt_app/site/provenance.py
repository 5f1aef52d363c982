"""The site a plan file was made for: `made_for` in pvt-plan/1 (the field is declared in
`optwind/plan.py`; files without it load as before). It names the site, its file, a sha256
over the site file and the files it names, and the start, so the commands that read a plan
need no `--site` and refuse a plan for another site (issue 17, provenance).

Here, not in `optwind`: recording a site means resolving and reading site files, which the
OPTWIND problem must not know about.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import yaml

from pvt_app.errors import InputError
from pvt_app.files.cache import files_named_in
from pvt_app.site.loader import resolve_site


def site_files(site_path: str | Path) -> list[Path]:
    """The site file, then the files it names (a mesh, a DEM, kernels …), as the caches
    key them (`files.cache.referenced_files`)."""
    path = Path(site_path)
    try:
        return [path, *files_named_in(path)]
    except (OSError, yaml.YAMLError):  # loading the site reports what is wrong with it
        return [path]


def site_digest(site_path: str | Path) -> str:
    """sha256 over the site file's content and the files it names (name and content, by
    name): a copy of the site under another name or folder is the same site."""
    site, *named = site_files(site_path)
    h = hashlib.sha256(site.read_bytes() + b"\0")
    for f in sorted(named, key=lambda p: p.name):
        h.update(f.name.encode() + b"\0" + f.read_bytes() + b"\0")
    return h.hexdigest()


def made_for(site: str | Path, start: int | None) -> dict[str, object]:
    """The `made_for` record a plan file carries: the site (name, file, digest) and the start."""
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
    record = plan_made_for(plan_path) if plan_path else None
    if record is None:
        return site or default
    recorded = record["site"]
    if site is None:
        file = Path(str(recorded.get("file", "")))
        if file.is_file():
            return str(file)
        try:
            return str(resolve_site(str(recorded.get("name", ""))))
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
