"""Products kept between processes (the simulator's truth terrain, rendered pictures) are
keyed by what they were made from: the bytes of the site file, of every file it references
(meshes, outlines, DEMs, kernels) and the versions of the plugins that made them. So an
edited site or mesh never meets a stale product; an entry that does not read back is
rebuilt, never trusted.
"""

from __future__ import annotations

import hashlib
import json
import os
import sys
from collections.abc import Iterator, Mapping
from functools import lru_cache
from importlib.metadata import PackageNotFoundError, packages_distributions, version
from pathlib import Path
from typing import Any

import yaml

from pvt_app.site.contract import LoadedSite


def cache_root(kind: str) -> Path:
    """`$XDG_CACHE_HOME/pvt/<kind>` (default `~/.cache/pvt/<kind>`)."""
    root = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(root) / "pvt" / kind


def referenced_files(loaded: LoadedSite) -> list[Path]:
    """Every file the site file names (any string value that is an existing file, relative
    to the site's folder or absolute), sorted: whatever a plugin reads, pvt need not know."""
    data = yaml.safe_load(loaded.path.read_text())
    found = {p.resolve() for p in _files_named(data, loaded.base_dir)}
    return sorted(found - {loaded.path.resolve()})


def _files_named(value: Any, base: Path) -> Iterator[Path]:
    if isinstance(value, dict):
        for v in value.values():
            yield from _files_named(v, base)
    elif isinstance(value, list):
        for v in value:
            yield from _files_named(v, base)
    elif isinstance(value, str) and value and "\n" not in value and len(value) < 4096:
        path = Path(value).expanduser()
        path = path if path.is_absolute() else base / path
        try:
            if path.is_file():
                yield path
        except OSError:  # a string too odd to be a path
            return


@lru_cache(maxsize=1)
def _distributions() -> Mapping[str, list[str]]:
    return packages_distributions()


def plugin_version(obj: object) -> str:
    """`distribution==version` of the package a plugin object comes from."""
    top = type(obj).__module__.split(".")[0]
    names = _distributions().get(top, [top])
    try:
        return f"{names[0]}=={version(names[0])}"
    except PackageNotFoundError:  # a module on sys.path only (a test's plugin)
        module = sys.modules.get(type(obj).__module__)
        return f"{top}=={getattr(module, '__version__', 'unversioned')}"


def site_fingerprint(loaded: LoadedSite) -> str:
    """sha256 (hex) of the site file, the files it references and its coarse and sun
    plugins' versions."""
    h = hashlib.sha256()
    h.update(loaded.path.read_bytes())
    for path in referenced_files(loaded):
        h.update(str(path.name).encode() + b"\0" + path.read_bytes())
    for plugin in (loaded.coarse_plugin, loaded.sun_plugin):
        h.update(plugin_version(plugin).encode())
    return h.hexdigest()


def product_key(loaded: LoadedSite, maker: object, **settings: Any) -> str:
    """The cache key of a product of `loaded` made by plugin `maker` with `settings`."""
    h = hashlib.sha256(site_fingerprint(loaded).encode())
    h.update(plugin_version(maker).encode())
    h.update(json.dumps(settings, sort_keys=True, default=str).encode())
    return h.hexdigest()[:24]
