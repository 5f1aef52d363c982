"""Load a site file: YAML (safe), the strict schema, then each plugin's own schema."""

from __future__ import annotations

from importlib import resources
from pathlib import Path
from typing import TYPE_CHECKING, Any

from pydantic import BaseModel, ValidationError

from pvt_app.boundary import reading
from pvt_app.errors import InputError, excerpt, key_path
from pvt_app.files.limits import site_problem
from pvt_app.site.contract import LoadedSite
from pvt_app.site.schema import Site

if TYPE_CHECKING:
    from pvt_app.plugins import PluginHost

__all__ = ["LoadedSite", "builtin_sites", "load_site", "resolve_site"]


def builtin_sites() -> dict[str, Path]:
    """Site name → file, for the sites installed with pvt."""
    root = resources.files("pvt_sites")
    return {
        Path(str(entry)).stem: Path(str(entry))
        for entry in root.iterdir()
        if str(entry).endswith(".yaml")
    }


def resolve_site(name_or_path: str | Path) -> Path:
    path = Path(name_or_path)
    if path.exists():
        return path
    sites = builtin_sites()
    if str(name_or_path) in sites:
        return sites[str(name_or_path)]
    known = ", ".join(sorted(sites))
    raise InputError(name_or_path, None, f"no such file, and no built-in site of that name (built-in: {known})")


def load_site(name_or_path: str | Path, host: PluginHost | None = None) -> LoadedSite:
    # imported here: the host imports the contracts, which live in this package
    from pvt_app.plugins import default_host

    host = host or default_host()
    path = resolve_site(name_or_path)
    with reading(path):
        return _load(path, host)


def _load(path: Path, host: PluginHost) -> LoadedSite:
    from pvt_app.plugins import COARSE_MODELS, SUN_MODELS

    data = _read_yaml(path)
    site = _validate(Site, data, path, ())
    if problem := site_problem(site):  # before any plugin allocates the world
        raise InputError(path, *problem)
    coarse_plugin = host.one(COARSE_MODELS, site.coarse_model.type, str(path), "coarse_model.type")
    coarse_config = _validate(coarse_plugin.config, dict(site.coarse_model.model_extra or {}), path, ("coarse_model",))
    sun_plugin = host.one(SUN_MODELS, site.sun.model, str(path), "sun.model")
    sun_config = _validate(sun_plugin.config, dict(site.sun.model_extra or {}), path, ("sun",),
                           {"site": site, "path": path})
    _check_indices(site, path)
    return LoadedSite(site, path, coarse_plugin, coarse_config, sun_plugin, sun_config)


def _read_yaml(path: Path) -> Any:
    from pvt_app.files.yamlload import read_yaml

    data = read_yaml(path)
    if not isinstance(data, dict):
        raise InputError(path, None, "expected a mapping of site settings at the top level")
    return data


def _validate(model: type[BaseModel], data: Any, path: Path, prefix: tuple[Any, ...],
              context: dict[str, Any] | None = None) -> Any:
    """Validate `data`; a plugin's schema gets `context` {"site", "path"} to check it against the site."""
    try:
        return model.model_validate(data, context=context)
    except ValidationError as exc:
        raise site_error(exc, path, prefix) from None


def site_error(exc: ValidationError, path: Path | str, prefix: tuple[Any, ...] = ()) -> InputError:
    errors = exc.errors()
    # A misspelt key also makes the right one "missing": name the misspelling first.
    err = next((e for e in errors if e["type"] == "extra_forbidden"), errors[0])
    # Drop the tag pydantic adds for a discriminated union member.
    loc = [p for p in err["loc"] if p not in ("synthesize", "ring", "grid", "list", "vector", "components")]
    loc = [p for p in loc if not (isinstance(p, str) and p.startswith("function-"))]
    msg = err["msg"].removeprefix("Value error, ")
    kind = err["type"]
    if kind == "extra_forbidden":
        msg = "unknown key (check the spelling; see docs/sites.md)"
    elif kind == "missing":
        msg = "missing required field"
    elif kind not in ("value_error", "union_tag_invalid", "literal_error") or kind == "literal_error":
        msg = f"{msg}, got {excerpt(err.get('input'))}"
    return InputError(path, key_path((*prefix, *loc)), msg)


def _check_indices(site: Site, path: Path) -> None:
    """Indices into the position list can only be checked once positions exist; those with
    an explicit list are checked here so the error names the key."""
    if site.positions.mode != "list":
        return
    n = len(site.positions.points)
    for key in ("start", "end"):
        value = getattr(site.rover, key)
        if value is not None and value >= n:
            raise InputError(path, f"rover.{key}", f"expected a position index < {n}, got {value}")
    for i, (a, b, _) in enumerate(site.rover.path_edges or []):
        if a >= n or b >= n:
            raise InputError(path, f"rover.path_edges[{i}]", f"expected position indices < {n}")
