"""A finished result and its log line are written together, even under Ctrl-C."""

from __future__ import annotations

import json
import os
import signal
from pathlib import Path

import pytest

import pvt_app.tasks.runner as runner
from pvt_app.tasks.runner import ResultStore


def test_a_ctrl_c_during_a_write_lands_after_the_log_line(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    real_write = runner.write_json_atomic

    def write_then_ctrl_c(path, data):  # type: ignore[no-untyped-def]
        written = real_write(path, data)
        os.kill(os.getpid(), signal.SIGINT)  # between the result file and its log line
        return written

    monkeypatch.setattr(runner, "write_json_atomic", write_then_ctrl_c)
    store = ResultStore(tmp_path)
    with pytest.raises(KeyboardInterrupt):
        store.put("k1", {"value": 1})
    assert store.get("k1") == {"value": 1}
    assert [json.loads(line)["key"] for line in (tmp_path / "written.jsonl").read_text().splitlines()] == ["k1"]
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler  # the handler is given back
