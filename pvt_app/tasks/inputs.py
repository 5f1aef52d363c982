"""A site as a task input: the site file's text and the bytes of every file it names, hashed.

A worker needs nothing but pvt and these bytes: it writes them once into its cache
directory under the content hash and builds the world from there, keeping the world in
memory for the next task of the same site (`cached_world`).
"""

from __future__ import annotations

import copy
import hashlib
import os
import tempfile
from collections import OrderedDict
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from pvt_app.errors import InputError
from pvt_app.files.atomic import write_bytes_atomic

CACHE_ENV = "PVT_TASK_CACHE"
WORLDS_KEPT = 4  # worlds a worker keeps in memory (a sweep point's world is rebuilt otherwise)


@dataclass(frozen=True)
class SiteBundle:
    """The site file (`name`, `text`) and the files it references, relative to it."""

    name: str
    text: str
    files: tuple[tuple[str, bytes], ...] = ()

    @property
    def hash(self) -> str:
        h = hashlib.sha256(self.name.encode() + b"\0" + self.text.encode())
        for rel, data in self.files:
            h.update(b"\0" + rel.encode() + b"\0" + hashlib.sha256(data).digest())
        return h.hexdigest()[:24]


def site_bundle(site: str | Path, settings: dict[str, Any] | None = None) -> SiteBundle:
    """The bundle of a site file or built-in name, with `settings` (dotted key → value)
    written into its YAML."""
    from pvt_app.site.loader import _read_yaml, resolve_site

    path = resolve_site(site)
    text = path.read_text()
    data = _read_yaml(path)
    if settings:
        data = apply_settings(data, settings, path)
        text = yaml.safe_dump(data, sort_keys=False)
    return SiteBundle(path.name, text, referenced_files(data, path.parent))


def referenced_files(data: Any, base: Path) -> tuple[tuple[str, bytes], ...]:
    """(relative name, bytes) of every string in the site that names a file beside it."""
    found: dict[str, bytes] = {}
    for value in _strings(data):
        rel = Path(value)
        if rel.is_absolute() or ".." in rel.parts or not rel.suffix:
            continue
        if (base / rel).is_file():
            found[rel.as_posix()] = (base / rel).read_bytes()
    return tuple(sorted(found.items()))


def _strings(data: Any) -> list[str]:
    if isinstance(data, str):
        return [data]
    if isinstance(data, dict):
        return [s for v in data.values() for s in _strings(v)]
    if isinstance(data, list):
        return [s for v in data for s in _strings(v)]
    return []


def apply_settings(data: dict[str, Any], settings: dict[str, Any], path: Path) -> dict[str, Any]:
    """A copy of the site mapping with each dotted key set (keys from `resolve_key`)."""
    out = copy.deepcopy(data)
    for dotted, value in settings.items():
        *parents, last = resolve_key(out, dotted, path).split(".")
        node = out
        for part in parents:
            node = node.setdefault(part, {})
            if not isinstance(node, dict):
                raise InputError(path, dotted, f"expected {part} to be a mapping to set a key in")
        node[last] = value
    return out


def resolve_key(data: dict[str, Any], key: str, path: Path) -> str:
    """A dotted key as given, or a bare name (`divisions`) that is the last part of exactly
    one key present in the site (`mission.divisions`)."""
    if "." in key or key in data:
        return key
    from pvt_app.site.schema import Site

    matches = sorted({k for k in _dotted_keys(data) if k.endswith("." + key)})
    if len(matches) == 1:
        return matches[0]
    if len(matches) > 1:
        raise InputError(path, key, f"ambiguous key: say which of {', '.join(matches)}")
    if key in Site.model_fields:
        return key
    raise InputError(path, key, "no such key in the site (give a dotted key such as mission.divisions)")


def _dotted_keys(data: Any, prefix: str = "") -> list[str]:
    if not isinstance(data, dict):
        return []
    out = []
    for k, v in data.items():
        out.append(prefix + str(k))
        out.extend(_dotted_keys(v, prefix + str(k) + "."))
    return out


# ---------------------------------------------------------------------------------------
# On a worker


def cache_root() -> Path:
    return Path(os.environ.get(CACHE_ENV) or Path(tempfile.gettempdir()) / "pvt-task-cache")


def materialise(bundle: SiteBundle) -> Path:
    """The bundle's site file on this machine (written once under its hash)."""
    root = cache_root() / bundle.hash
    site = root / bundle.name
    for rel, data in bundle.files:
        if not (root / rel).is_file():
            write_bytes_atomic(root / rel, data)
    if not site.is_file():
        write_bytes_atomic(site, bundle.text.encode())
    return site


_WORLDS: OrderedDict[str, Any] = OrderedDict()


def cached_world(bundle: SiteBundle) -> tuple[Any, Any]:
    """(World, Instance) of the bundle, built once per worker process and hash."""
    found = _WORLDS.get(bundle.hash)
    if found is None:
        from pvt_app.site import load_site
        from pvt_app.world import build_world
        from pvt_app.world.instance import world_instance

        world = build_world(load_site(materialise(bundle)))
        found = _WORLDS[bundle.hash] = (world, world_instance(world))
        while len(_WORLDS) > WORLDS_KEPT:
            _WORLDS.popitem(last=False)
    _WORLDS.move_to_end(bundle.hash)
    return found
