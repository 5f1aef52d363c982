"""The plugin host: built-ins through entry points, broken plugins reported and skipped."""

from __future__ import annotations

from importlib.metadata import EntryPoint
from pathlib import Path

import pytest

from pvt_app import plugins
from pvt_app.errors import InputError
from pvt_app.hookspecs import Register, hookimpl
from pvt_app.plugins import PluginHost

ROOT = Path(__file__).resolve().parents[1]


def test_every_plugin_folder_is_a_declared_builtin_and_nothing_else():
    folders = {p.name for p in (ROOT / "plugins").iterdir() if (p / "__init__.py").is_file()}
    assert set(plugins.builtin_plugins()) == folders
    declared = {ep.name: ep.value for ep in plugins.entry_points(group="pvt_app")}
    assert all(declared[name] == name for name in folders)  # entry point name = its module


def test_builtin_kinds_are_registered():
    host = PluginHost()
    assert {"cylinder", "outline"} <= set(host.registry("coarse_models"))
    assert "analytic" in host.registry("sun_models")
    assert "greedy" in host.registry("planners")
    assert "sim" in host.registry("rover_drivers")
    assert host.problems == []


def test_a_plugin_that_fails_to_import_is_reported_and_skipped(monkeypatch):
    real = plugins.entry_points

    def with_broken(group):
        broken = EntryPoint("broken_thing", "pvt_no_such_module_xyz", "pvt_app")
        return [*real(group=group), broken]

    monkeypatch.setattr(plugins, "entry_points", with_broken)
    host = PluginHost()
    assert "cylinder" in host.registry("coarse_models")
    assert len(host.problems) == 1
    assert "broken_thing" in host.problems[0] and "pvt_no_such_module_xyz" in host.problems[0]


def test_a_plugin_that_fails_while_registering_is_reported():
    class Exploding:
        @hookimpl
        def pvt_register_planners(self, register):
            raise RuntimeError("boom")

    host = PluginHost(extra=(Exploding(),))
    assert "greedy" in host.registry("planners")
    assert any("boom" in p for p in host.problems)


def test_blocking_a_plugin_by_environment(monkeypatch):
    monkeypatch.setenv("PVT_BLOCK_PLUGINS", "pvt_planner_greedy")
    host = PluginHost()
    assert "greedy" not in host.registry("planners")
    assert "cylinder" in host.registry("coarse_models")


def test_duplicate_names_are_refused():
    register: Register[object] = Register("planner")

    class P:
        name = "same"

    register.current_owner = "first"
    register(P())
    register.current_owner = "second"
    with pytest.raises(ValueError, match="'same' from second is already registered by first"):
        register(P())


def test_unknown_name_lists_what_is_installed():
    with pytest.raises(InputError, match="unknown planner 'nope'; installed: .*greedy"):
        PluginHost().get("planners", "nope", "cli", "--planner")


def test_a_third_party_cannot_take_over_a_builtin_name():
    class Impostor:
        name = "greedy"

    class Plugin:
        @hookimpl
        def pvt_register_planners(self, register):
            register(Impostor())

    host = PluginHost(extra=(Plugin(),))
    assert not isinstance(host.registry("planners")["greedy"], Impostor)
    assert any("'greedy'" in p and "already registered by pvt_planner_greedy" in p for p in host.problems)
