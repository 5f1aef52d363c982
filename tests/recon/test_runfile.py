"""Reading a run for reconstruction: the rover's reader underneath, a crash-cut last line
tolerated, a broken capture named."""

from __future__ import annotations

import json

import pytest

from pvt_app.errors import InputError
from pvt_app.recon.runfile import load_run
from pvt_app.recon.synthetic import write_synthetic_run


@pytest.fixture()
def run(tmp_path):
    return write_synthetic_run(tmp_path / "run", n_images=3, size=(64, 48))


def test_a_log_cut_off_mid_line_reads_as_the_captures_before_it(run):
    with open(run / "capture.jsonl", "a") as log:
        log.write('{"event": "capture", "stop": 3, "ima')  # the rover died while writing
    assert [c.stop for c in load_run(run).captures] == [0, 1, 2]


def test_a_capture_without_a_pose_is_named(run):
    lines = (run / "capture.jsonl").read_text().splitlines()
    event = json.loads(lines[1])
    del event["center"]
    lines[1] = json.dumps(event)
    (run / "capture.jsonl").write_text("\n".join(lines) + "\n")
    with pytest.raises(InputError, match="stop 1.*center"):
        load_run(run)
