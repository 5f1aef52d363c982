"""The plan report: its numbers are score_plan's, its figures are real pictures."""

from __future__ import annotations

import json
import re
import stat

import numpy as np
import pytest
from PIL import Image

from pvt_app.cli import main
from pvt_app.export.formats import write_plan
from pvt_app.report import FIGURES, write_report
from pvt_app.report.figures import value_curve


@pytest.fixture(scope="module")
def report(simple_pit_planned, tmp_path_factory):
    world, inst, plan, score = simple_pit_planned
    out = tmp_path_factory.mktemp("report")
    return write_report(world, inst, plan, out), score, plan


def table_value(md: str, label: str) -> str:
    return re.search(rf"^\| {label} \| (.+?) \|$", md, re.M).group(1)


def test_headline_numbers_are_score_plans(report):
    path, score, plan = report
    md = path.read_text()
    assert table_value(md, "planner") == plan.planner == "greedy"
    assert table_value(md, "value").startswith(f"{score.value_pct:.2f} %")
    assert table_value(md, "expected value") == f"{score.expected_value_pct:.2f} %"
    assert table_value(md, "views") == str(score.n_views)
    assert table_value(md, "path length") == f"{score.path_length_m:.1f} m"
    assert table_value(md, "schedule") == ("feasible" if score.feasible else f"INFEASIBLE: {score.violation}")
    data = json.loads((path.parent / "report.json").read_text())
    assert data["score"]["value_pct"] == score.value_pct and data["score"]["J"] == score.J


def test_stop_table_lists_every_stop_with_reasons(report):
    path, score, _ = report
    rows = [r for r in path.read_text().splitlines() if re.match(r"^\| \d+ \|", r)]
    assert len(rows) == len(score.stops)
    for row, stop in zip(rows, score.stops):
        cells = [c.strip() for c in row.strip("|").split("|")]
        assert int(cells[2]) == stop.position
        assert float(cells[-1]) == pytest.approx(stop.cumulative_value_pct, abs=0.005)
        for v in stop.views:
            assert f"{v.face}: {v.earned:g}, {v.reason}" in cells[6]


def test_figures_exist_are_pictures_and_are_linked(report):
    path, _, _ = report
    md = path.read_text()
    for name in FIGURES:
        assert f"]({name})" in md
        file = path.parent / name
        assert file.stat().st_mode & stat.S_IRGRP  # readable by the team, not just the owner
        image = np.asarray(Image.open(file).convert("RGB"))
        assert image.shape[0] > 200 and image.shape[1] > 300
        packed = image[..., 0].astype(np.int32) << 16 | image[..., 1].astype(np.int32) << 8 | image[..., 2]
        colours = np.unique(packed)
        assert len(colours) > 20, f"{name} looks blank"


def test_value_curve_ends_at_the_plans_value(report):
    _, score, _ = report
    t, value, expected = value_curve(score)
    assert value[-1] == pytest.approx(score.value_pct) and expected[-1] == pytest.approx(score.expected_value_pct)
    assert np.all(np.diff(t) >= 0) and np.all(np.diff(value) >= 0)


def test_cli_report(simple_pit_planned, tmp_path, capsys):
    world, inst, plan, _ = simple_pit_planned
    write_plan(plan, inst, world, tmp_path / "p.json", "json")
    assert main(["report", str(tmp_path / "p.json"), "--site", "simple-pit", "-o", str(tmp_path / "r")]) == 0
    assert (tmp_path / "r" / "report.md").exists() and "wrote" in capsys.readouterr().out
    assert main(["report", str(tmp_path / "missing.json"), "-o", str(tmp_path / "r2")]) == 2
    assert "missing.json: file not found" in capsys.readouterr().err
