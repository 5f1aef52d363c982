"""The plugin host: built-ins and third parties, all found through the `pvt_app`
entry-point group, loaded lazily and once. A plugin that fails to import or to register is
reported (which, why) and skipped. `PVT_BLOCK_PLUGINS=name,name` blocks plugins by
entry-point name.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from importlib.metadata import PackageNotFoundError, distribution, entry_points
from types import ModuleType
from typing import Any

import pluggy

from pvt_app import hookspecs
from pvt_app.commands.register import CommandRegister
from pvt_app.errors import InputError
from pvt_app.interfaces import Register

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


KINDS = {
    "coarse_models": ("coarse model", "pvt_register_coarse_models"),
    "sun_models": ("sun model", "pvt_register_sun_models"),
    "planners": ("planner", "pvt_register_planners"),
    "rover_drivers": ("rover driver", "pvt_register_rover_drivers"),
    "reconstructors": ("reconstructor", "pvt_register_reconstructors"),
}


@dataclass
class PluginHost:
    extra: tuple[ModuleType | object, ...] = ()
    manager: pluggy.PluginManager | None = None
    problems: list[str] = field(default_factory=list)
    _registry: dict[str, Register[Any]] = field(default_factory=dict)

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

    def registry(self, kind: str) -> dict[str, Any]:
        """Name → plugin object for one kind ('planners', 'coarse_models', …)."""
        if kind not in self._registry:
            label, hook_name = KINDS[kind]
            register: Register[Any] = Register(label)
            pm = self.load()
            for impl in getattr(pm.hook, hook_name).get_hookimpls():
                register.current_owner = pm.get_name(impl.plugin) or repr(impl.plugin)
                try:
                    impl.function(register=register)
                except Exception as exc:
                    self.problems.append(f"plugin {register.current_owner!r} failed to register {label}s: {exc}")
            self._registry[kind] = register
        return self._registry[kind].items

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
        items = self.registry(kind)
        if name not in items:
            label = KINDS[kind][0]
            known = ", ".join(sorted(items)) or "none"
            broken = f" ({len(self.problems)} plugin(s) failed to load: see `pvt plugins`)" if self.problems else ""
            raise InputError(source, key, f"unknown {label} {name!r}; installed: {known}{broken}")
        return items[name]


_default: PluginHost | None = None


def default_host() -> PluginHost:
    global _default
    if _default is None:
        _default = PluginHost()
    return _default
