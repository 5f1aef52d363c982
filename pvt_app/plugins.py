"""The plugin host: built-ins and third parties, all found through the `pvt_app`
entry-point group, loaded lazily and once. A plugin that fails to import or to register is
reported (which, why) and skipped. `PVT_BLOCK_PLUGINS=name,name` blocks plugins by
entry-point name.
"""

from __future__ import annotations

import importlib
import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from importlib.metadata import PackageNotFoundError, distribution, entry_points
from pathlib import Path
from types import ModuleType
from typing import Any, Generic, TypeVar

import pluggy

from pvt_app import hookspecs
from pvt_app.errors import InputError
from pvt_app.export.contract import PlanExporter
from pvt_app.hookspecs import CommandRegister, Register
from pvt_app.optwind.contract import PlannerPlugin
from pvt_app.recon.contract import ReconstructorPlugin
from pvt_app.rover.contract import RoverDriverPlugin
from pvt_app.site.contract import CoarseModelPlugin, SunModelPlugin

T = TypeVar("T")

GROUP = "pvt_app"
DISTRIBUTION = "pvt"


def builtin_plugins() -> tuple[str, ...]:
    """Entry-point names of the plugins this distribution ships, in declaration order.

    pyproject.toml's `[project.entry-points.pvt_app]` is the one list; built-ins are loaded
    first so a third party cannot take over a built-in name."""
    try:
        declared = distribution(DISTRIBUTION).entry_points
    except PackageNotFoundError:  # a source checkout that was never installed
        return ()
    return tuple(ep.name for ep in declared if ep.group == GROUP)


#: Core modules that implement hooks like any plugin (the plan formats pvt writes itself).
CORE_HOOKS = ("pvt_app.export.formats",)


@dataclass(frozen=True)
class Kind(Generic[T]):
    """One kind of plugin: its key, the label errors use, its registration hook."""

    key: str
    label: str
    hook: str


COARSE_MODELS: Kind[CoarseModelPlugin[Any]] = Kind("coarse_models", "coarse model", "pvt_register_coarse_models")
SUN_MODELS: Kind[SunModelPlugin[Any]] = Kind("sun_models", "sun model", "pvt_register_sun_models")
PLANNERS: Kind[PlannerPlugin] = Kind("planners", "planner", "pvt_register_planners")
ROVER_DRIVERS: Kind[RoverDriverPlugin] = Kind("rover_drivers", "rover driver", "pvt_register_rover_drivers")
RECONSTRUCTORS: Kind[ReconstructorPlugin] = Kind("reconstructors", "reconstructor", "pvt_register_reconstructors")
EXPORTERS: Kind[PlanExporter] = Kind("exporters", "plan exporter", "pvt_register_exporters")
ALL_KINDS: tuple[Kind[Any], ...] = (COARSE_MODELS, SUN_MODELS, PLANNERS, ROVER_DRIVERS, RECONSTRUCTORS, EXPORTERS)
#: key → (label, hook name), for listing every kind (`pvt plugins`)
KINDS = {k.key: (k.label, k.hook) for k in ALL_KINDS}
_BY_KEY = {k.key: k for k in ALL_KINDS}


@dataclass
class PluginHost:
    extra: tuple[ModuleType | object, ...] = ()
    manager: pluggy.PluginManager | None = None
    problems: list[str] = field(default_factory=list)
    _registry: dict[str, Register[Any]] = field(default_factory=dict)

    # --- typed accessors: name → plugin of one kind ------------------------------------

    def coarse_models(self) -> Mapping[str, CoarseModelPlugin[Any]]:
        return self._items(COARSE_MODELS)

    def sun_models(self) -> Mapping[str, SunModelPlugin[Any]]:
        return self._items(SUN_MODELS)

    def planners(self) -> Mapping[str, PlannerPlugin]:
        return self._items(PLANNERS)

    def rover_drivers(self) -> Mapping[str, RoverDriverPlugin]:
        return self._items(ROVER_DRIVERS)

    def reconstructors(self) -> Mapping[str, ReconstructorPlugin]:
        return self._items(RECONSTRUCTORS)

    def exporters(self) -> Mapping[str, PlanExporter]:
        return self._items(EXPORTERS)

    def owners(self, kind: Kind[Any]) -> Mapping[str, str]:
        """Name → the plugin that registered it, for one kind."""
        self._items(kind)
        return self._registry[kind.key].owners

    def one(self, kind: Kind[T], name: str, source: str | Path | None = None, key: str | None = None) -> T:
        """The plugin `name` of `kind`, or an InputError naming what is installed."""
        items = self._items(kind)
        if name not in items:
            known = ", ".join(sorted(items)) or "none"
            broken = f" ({len(self.problems)} plugin(s) failed to load: see `pvt plugins`)" if self.problems else ""
            raise InputError(source, key, f"unknown {kind.label} {name!r}; installed: {known}{broken}")
        return items[name]

    def load(self) -> pluggy.PluginManager:
        if self.manager is not None:
            return self.manager
        pm = pluggy.PluginManager(GROUP)
        pm.add_hookspecs(hookspecs)
        blocked = {b.strip() for b in os.environ.get("PVT_BLOCK_PLUGINS", "").split(",") if b.strip()}
        # Built-ins first, so a third party cannot take over a built-in name: its
        # registration is the one refused as a duplicate.
        builtins = builtin_plugins()
        found = {ep.name: ep for ep in entry_points(group=GROUP)}
        for name in [*builtins, *sorted(set(found) - set(builtins))]:
            ep = found.get(name)
            if name not in blocked and ep is not None and pm.get_plugin(name) is None:
                label = name if name in builtins else f"{name} ({ep.value})"
                self._register(pm, label, ep.load, name=name)
        for module_name in CORE_HOOKS:
            self._register(pm, module_name, lambda m=module_name: importlib.import_module(m))
        for obj in self.extra:
            self._register(pm, repr(obj), lambda o=obj: o)
        self.manager = pm
        return pm

    def _register(self, pm: pluggy.PluginManager, label: str, load: Any, name: str | None = None) -> None:
        try:
            plugin = load()
            if not pm.is_registered(plugin):
                pm.register(plugin, name=name)
        except Exception as exc:  # a broken plugin must not take the app down
            self.problems.append(f"plugin {label} failed to load: {exc!r}")

    def _items(self, kind: Kind[T]) -> dict[str, T]:
        if kind.key not in self._registry:
            register: Register[T] = Register(kind.label)
            pm = self.load()
            for impl in getattr(pm.hook, kind.hook).get_hookimpls():
                register.current_owner = pm.get_name(impl.plugin) or repr(impl.plugin)
                try:
                    impl.function(register=register)
                except Exception as exc:
                    self.problems.append(f"plugin {register.current_owner!r} failed to register {kind.label}s: {exc}")
            self._registry[kind.key] = register
        return self._registry[kind.key].items

    def registry(self, kind: str) -> dict[str, Any]:
        """Name → plugin of the kind keyed `kind` ('planners', …): the untyped form, for code
        that lists every kind; prefer the typed accessors (`planners()`, …)."""
        return self._items(_BY_KEY[kind])

    def register_commands(self, commands: CommandRegister) -> None:
        """Let every plugin add its commands (`pvt_register_commands`); a plugin whose
        commands fail to register is reported and the others go on."""
        pm = self.load()
        for impl in pm.hook.pvt_register_commands.get_hookimpls():
            commands.current_owner = pm.get_name(impl.plugin) or repr(impl.plugin)
            try:
                impl.function(commands=commands)
            except Exception as exc:
                self.problems.append(f"plugin {commands.current_owner!r} failed to add its commands: {exc}")

    def get(self, kind: str, name: str, source: str | None = None, key: str | None = None) -> Any:
        """`one` for a kind given by its key (untyped); prefer `one(PLANNERS, …)`."""
        return self.one(_BY_KEY[kind], name, source, key)


_default: PluginHost | None = None


def default_host() -> PluginHost:
    global _default
    if _default is None:
        _default = PluginHost()
    return _default
