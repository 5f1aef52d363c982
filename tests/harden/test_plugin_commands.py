"""A plugin's command runs inside the error boundary, contained: its crash or sys.exit is a
plugin fault naming the plugin (exit 4); its bad-input errors stay exit 2. A driver's truth
mesh outside its run is copied in, so the run directory still names only files inside it."""

from __future__ import annotations

import sys
import types

import pytest

from pvt_app import plugins
from pvt_app.cli import main
from pvt_app.errors import InputError
from pvt_app.hookspecs import hookimpl


def _plugin(run):
    module = types.ModuleType("pvt_crashy_test")

    def pvt_register_commands(commands):
        commands.add("crashy", run, "a command that misbehaves")

    module.pvt_register_commands = hookimpl(pvt_register_commands)
    return module


def _exits(_args):
    sys.exit(0)


def _raises(_args):
    raise RuntimeError("kaput")


def _bad_input(_args):
    raise InputError("x.yaml", "key", "expected something else")


@pytest.mark.parametrize(("run", "code", "line"), [
    (_raises, 4, "pvt: plugin fault: plugin command `pvt crashy` of 'pvt_crashy_test': raised RuntimeError: kaput"),
    (_exits, 4, "pvt: plugin fault: plugin command `pvt crashy` of 'pvt_crashy_test': called sys.exit(0)"),
    (_bad_input, 2, "pvt: error: x.yaml: key: expected something else"),
])
def test_a_plugin_command_is_contained(monkeypatch, capsys, run, code, line):
    monkeypatch.setattr(plugins, "_default", plugins.PluginHost(extra=(_plugin(run),)))
    assert main(["crashy"]) == code
    assert capsys.readouterr().err.splitlines() == [line]


def test_a_truth_mesh_outside_the_run_is_copied_in(tmp_path):
    from pvt_app.rover.execute import truth_record
    from pvt_app.rover.runlog import read_run

    class Tripod:
        def __init__(self, mesh):
            self.mesh = mesh

        def truth_mesh(self):
            return self.mesh

    run = tmp_path / "run"
    run.mkdir()
    elsewhere = tmp_path / "cache" / "terrain.ply"
    elsewhere.parent.mkdir()
    elsewhere.write_bytes(b"ply\nformat ascii 1.0\nend_header\n")
    assert truth_record(Tripod(elsewhere), run) == {"truth": "truth.ply"}
    assert (run / "truth.ply").read_bytes() == elsewhere.read_bytes()
    (run / "sub").mkdir()
    (run / "sub" / "t.ply").write_bytes(b"ply")
    assert truth_record(Tripod(run / "sub" / "t.ply"), run) == {"truth": "sub/t.ply"}
    assert truth_record(object(), run) == {}  # no truth_mesh capability: nothing recorded
    # the reader still refuses a run.json naming a file elsewhere
    (run / "run.json").write_text('{"format": "pvt-run/1", "status": "complete", "truth": "../cache/terrain.ply"}')
    with pytest.raises(InputError, match="truth: expected a path inside the run directory"):
        read_run(run)
