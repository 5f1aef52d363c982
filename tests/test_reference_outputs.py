"""Four commands print what they printed before the architecture change (issue 11).

The fixtures in tests/fixtures/reference/ were recorded from the code before the layout
moved; only timing fields (a planner's seconds) and the output folder are masked.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from pvt_app.cli import main

REFERENCE = Path(__file__).resolve().parent / "fixtures" / "reference"


def _printed(capsys, argv: list[str]) -> str:
    assert main(argv) == 0
    return capsys.readouterr().out


#: the compare table's columns when the reference was recorded; `time (s)` is the 7th
REFERENCE_HEADS = ("planner", "start", "value %", "exp. value %", "views", "path (m)", "time (s)")
TIME_CELL = 6


def _compare_without_time(text: str) -> list[list[str]]:
    """The compare table's rows, cut to the reference's columns, with the seconds dropped.
    Columns added since (issue 14: `bound %`, `gap %`) come after them and are not pinned."""
    header, *rows = [line for line in text.splitlines() if line.strip()]
    assert header.split()[:len(" ".join(REFERENCE_HEADS).split())] == " ".join(REFERENCE_HEADS).split()
    return [row.split()[:TIME_CELL] for row in rows]


def _rounded(value):
    if isinstance(value, float):
        return round(value, 9)
    if isinstance(value, list):
        return [_rounded(v) for v in value]
    if isinstance(value, dict):
        return {k: _rounded(v) for k, v in value.items()}
    return value


def test_demo_and_score_print_the_reference(tmp_path, capsys):
    out = tmp_path / "demo"
    demo = _printed(capsys, ["demo", "--out", str(out)])
    demo = re.sub(r"\(\d+\.\d+ s\)", "(T s)", demo.replace(str(out), "OUT"))
    assert demo == (REFERENCE / "demo.txt").read_text()
    score = _printed(capsys, ["score", str(out / "simple-pit.optwind.json"),
                              str(out / "simple-pit.plan.json")])
    assert score == (REFERENCE / "score.txt").read_text()


def test_world_json_is_the_reference(capsys):
    data = json.loads(_printed(capsys, ["world", "pit-24", "--json"]))
    reference = json.loads((REFERENCE / "world-pit-24.json").read_text())
    for world in (data, reference):
        world["stats"].pop("seconds")  # timing
    assert _rounded(data) == _rounded(reference)


@pytest.mark.parametrize("argv", [["compare", "simple-pit", "--all-starts"]])
def test_compare_all_starts_is_the_reference(capsys, argv):
    table = _compare_without_time(_printed(capsys, argv))
    assert table == _compare_without_time((REFERENCE / "compare.txt").read_text())
