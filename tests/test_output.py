"""pvt_app.commands.output: a command's result as JSON or text on stdout, and as JSON in `-o`."""

from __future__ import annotations

import json

import pytest

from pvt_app.commands.output import emit_result

DATA = {"J": 1.5, "faces": [0, 2]}


def test_json_on_stdout_and_the_same_bytes_in_the_file(tmp_path, capsys: pytest.CaptureFixture[str]):
    out = tmp_path / "result.json"
    emit_result(DATA, lambda: pytest.fail("text is not needed for --json"), as_json=True, output=out)
    printed = capsys.readouterr()
    assert printed.out == json.dumps(DATA, indent=1) + "\n" == out.read_text()
    assert printed.err == f"wrote {out}\n"


def test_text_on_stdout_and_a_quiet_file(tmp_path, capsys: pytest.CaptureFixture[str]):
    out = tmp_path / "sub" / "result.json"
    emit_result(DATA, "J 1.5", as_json=False, output=out, announce=False)
    assert capsys.readouterr() == ("J 1.5\n", "")
    assert json.loads(out.read_text()) == DATA


def test_no_output_writes_nothing(tmp_path, monkeypatch, capsys: pytest.CaptureFixture[str]):
    monkeypatch.chdir(tmp_path)
    emit_result(DATA, lambda: "J 1.5", as_json=False)
    assert capsys.readouterr() == ("J 1.5\n", "") and not list(tmp_path.iterdir())
