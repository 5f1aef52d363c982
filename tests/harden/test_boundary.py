"""The error boundary: every failure is one line and a code from the documented table."""

from __future__ import annotations

import errno
import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from pvt_app import boundary
from pvt_app.cli import main
from pvt_app.errors import InputError, OutputError, PlanError, PluginFault

SITES = Path(__file__).resolve().parents[2] / "sites"


@pytest.mark.parametrize(("exc", "code"), [
    (InputError("a.yaml", "rover", "expected a mapping"), 2),
    (OutputError("out.json", "No space left on device"), 3),
    (PluginFault("planner", "x", "raised"), 4),
    (PlanError("found nothing"), 1),
    (KeyboardInterrupt(), 130),
    (OSError(errno.ENOSPC, "No space left on device", "out.json"), 3),
    (OSError(errno.EROFS, "Read-only file system", "out.json"), 3),
    (IsADirectoryError(errno.EISDIR, "Is a directory", "in.json"), 2),
    (ZeroDivisionError("bug"), 1),
])
def test_the_exit_code_table(exc, code, capsys):
    def body() -> int:
        raise exc

    assert boundary.guard(body) == code
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("pvt: ") and "Traceback" not in err


def test_debug_adds_the_traceback(tmp_path, capsys):
    (tmp_path / "d.yaml").mkdir()
    assert main(["world", str(tmp_path / "d.yaml"), "--debug"]) == 2
    err = capsys.readouterr().err
    assert "Traceback" in err and err.strip().splitlines()[-1].endswith("d.yaml: expected a file, got a directory")


@pytest.mark.parametrize(("where", "err"), [
    ("fsync", errno.ENOSPC), ("mkstemp", errno.EROFS), ("mkstemp", errno.EACCES), ("replace", errno.ENOSPC),
])
def test_a_full_or_read_only_disk_is_exit_3_and_leaves_nothing(tmp_path, monkeypatch, capsys, where, err):
    import tempfile

    def fail(*_a, **_k):
        raise OSError(err, os.strerror(err))

    target = {"fsync": (os, "fsync"), "mkstemp": (tempfile, "mkstemp"), "replace": (os, "replace")}[where]
    monkeypatch.setattr(*target, fail)
    out = tmp_path / "out" / "pit.optwind.json"
    assert main(["instance", "simple-pit", "-o", str(out)]) == 3
    lines = capsys.readouterr().err.strip().splitlines()
    assert lines == [f"pvt: error: {out}: cannot write ({os.strerror(err)})"]
    assert not out.exists() and not [p for p in out.parent.iterdir()]  # no temporary file left


def test_infinity_is_never_written_into_json(tmp_path):
    from pvt_app.files.atomic import write_json_atomic

    with pytest.raises(OutputError, match="NaN or infinite"):
        write_json_atomic(tmp_path / "x.json", {"value": math.inf})
    assert not (tmp_path / "x.json").exists()


def test_a_site_name_cannot_lead_outside_the_output_folder(tmp_path, capsys):
    text = (SITES / "simple-pit.yaml").read_text()
    for name in ("../escaped", "/tmp/escaped-pvt", "a/b"):
        site = tmp_path / "site.yaml"
        site.write_text(text.replace("name: simple-pit", f"name: {name}"))
        assert main(["demo", "--site", str(site), "--planner", "greedy", "--out", str(tmp_path / "out")]) == 2
        assert "name: expected a plain name" in capsys.readouterr().err
    assert not (tmp_path / "escaped.optwind.json").exists() and not Path("/tmp/escaped-pvt.optwind.json").exists()
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("image", ["../secret.png", "/etc/passwd", "images/../../secret.png"])
def test_a_run_cannot_point_outside_itself(tmp_path, image):
    from pvt_app.report.timeline import load_captures
    from pvt_app.rover.runlog import read_run

    run = tmp_path / "run"
    (run / "images").mkdir(parents=True)
    (tmp_path / "secret.png").write_bytes(b"not yours")
    (run / "run.json").write_text(json.dumps({"format": "pvt-run/1", "status": "complete"}))
    (run / "capture.jsonl").write_text(json.dumps({"event": "capture", "stop": 0, "face": 0, "image": image}) + "\n")
    with pytest.raises(InputError, match=r"capture.jsonl: line 1: image: expected a path inside the run directory"):
        load_captures(run)
    with pytest.raises(InputError, match="expected a path inside the run directory"):
        read_run(run)


PLAN_WITH_TEST_PLANNERS = """
import signal, sys
signal.signal(signal.SIGINT, signal.default_int_handler)  # as at a terminal, even if our parent ignores it
from pvt_app import plugins
from pvt_app.cli import main
from tests.harden import misbehaving
plugins._default = plugins.PluginHost(extra=(misbehaving.PLUGIN,))
print("ready", flush=True)
sys.exit(main(sys.argv[1:]))
"""


@pytest.mark.parametrize("presses", [1, 2])
def test_ctrl_c_while_a_planner_ignores_it(tmp_path, presses):
    from pvt_app.files.atomic import write_json_atomic
    from pvt_app.site import load_site
    from pvt_app.world import build_world
    from pvt_app.world.instance import world_instance

    inst = write_json_atomic(tmp_path / "i.optwind.json", world_instance(build_world(load_site("simple-pit"))).to_json())
    proc = subprocess.Popen([sys.executable, "-c", PLAN_WITH_TEST_PLANNERS, "plan", str(inst), "--planner", "ignores-cancel"],
                            cwd=Path(__file__).resolve().parents[2], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert proc.stdout is not None and proc.stdout.readline().strip() == "ready"
    assert proc.stdout.readline().strip() == "planning"  # the planner runs (and will sleep 60 s)
    for _ in range(presses):
        proc.send_signal(signal.SIGINT)
        time.sleep(0.3)
    _, err = proc.communicate(timeout=60)
    assert "Traceback" not in err
    if presses == 1:  # asked to stop, it did not: stopped hard after the grace time
        assert proc.returncode == 4
        assert err.strip().splitlines()[-1].startswith("pvt: plugin fault: planner 'ignores-cancel': did not stop within")
    else:
        assert proc.returncode == 130
        assert err.strip().splitlines()[-1] == "pvt: interrupted"


def test_an_interrupted_command_gives_the_caller_its_ctrl_c_back():
    """The boundary ignores a second Ctrl-C while it reports the first, then puts the
    caller's handler back: a test or script calling `main()` in-process keeps Ctrl-C."""
    import signal

    from pvt_app import boundary

    def interrupted() -> int:
        raise KeyboardInterrupt

    before = signal.getsignal(signal.SIGINT)
    assert boundary.guard(interrupted) == 130
    assert signal.getsignal(signal.SIGINT) is before
