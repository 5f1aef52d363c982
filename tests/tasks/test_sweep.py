"""`pvt sweep` on a local cluster: the points, their order, the results file, the resume."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from pvt_app.cli import main

SWEEP = ["sweep", "simple-pit", "--set", "divisions=3,5", "--set", "thresholds=table-7.1,section-3.3",
         "--planners", "greedy,tointrep", "--workers", "2", "--json"]


@pytest.fixture(scope="module")
def swept(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict]:
    out = tmp_path_factory.mktemp("sweep")
    import contextlib
    import io

    buffer = io.StringIO()
    with contextlib.redirect_stdout(buffer):
        assert main([*SWEEP, "-o", str(out)]) == 0
    return out, json.loads(buffer.getvalue())


def test_sweep_gives_every_point_sorted_by_value(swept: tuple[Path, dict]) -> None:
    _, data = swept
    points = data["points"]
    assert len(points) == 2 * 2 * 2
    combos = {(p["settings"]["divisions"], p["settings"]["thresholds"], p["planner"]) for p in points}
    assert len(combos) == 8
    for p in points:
        assert set(p) >= {"settings", "planner", "seed", "value_pct", "expected_value_pct", "J", "J_max", "seconds"}
        assert p["value_pct"] == pytest.approx(100 * p["J"] / p["J_max"])
        assert p["expected_value_pct"] <= p["value_pct"] + 1e-9  # non-zero failure rates only take value away
    values = [p["value_pct"] for p in points]
    assert values == sorted(values, reverse=True)
    # The §3.3 thresholds give the simple pit's thesis result (every lit face paired) to tointrep.
    best = points[0]
    assert best["planner"] == "tointrep" and best["settings"]["thresholds"] == "section-3.3"
    assert best["value_pct"] == pytest.approx(100.0)


def test_sweep_points_are_the_points_planned_one_by_one(swept: tuple[Path, dict]) -> None:
    from pvt_app.planning.run import run_planner
    from pvt_app.tasks.inputs import cached_world, site_bundle

    _, data = swept
    p = next(p for p in data["points"] if p["planner"] == "greedy" and p["settings"]["divisions"] == 3
             and p["settings"]["thresholds"] == "table-7.1")
    _, inst = cached_world(site_bundle("simple-pit", {"mission.divisions": 3, "thresholds": "table-7.1"}))
    assert inst.n_divisions == 3
    score = run_planner("greedy", inst, time_limit_s=30).score
    assert (p["J"], p["J_max"]) == (score.J, score.J_max)


def test_results_file_holds_the_json_rows(swept: tuple[Path, dict]) -> None:
    import pandas as pd

    out, data = swept
    frame = pd.read_parquet(out / "points.parquet")
    assert list(frame.columns[:2]) == ["set.divisions", "set.thresholds"]
    assert len(frame) == len(data["points"])
    assert list(frame["value_pct"]) == [p["value_pct"] for p in data["points"]]
    assert list(pd.read_csv(out / "points.csv")["planner"]) == [p["planner"] for p in data["points"]]


def test_a_rerun_skips_the_finished_points(swept: tuple[Path, dict], capsys: pytest.CaptureFixture[str]) -> None:
    out, data = swept
    log = (out / "tasks" / "written.jsonl").read_text().splitlines()
    capsys.readouterr()
    assert main([*SWEEP, "-o", str(out)]) == 0
    again = json.loads(capsys.readouterr().out)
    assert (out / "tasks" / "written.jsonl").read_text().splitlines() == log  # nothing recomputed
    assert [{k: v for k, v in p.items()} for p in again["points"]] == data["points"]


def test_sample_draws_that_many_points(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["sweep", "simple-pit", "--set", "divisions=2,3,4", "--planners", "greedy", "--seeds", "0,1",
                 "--sample", "2", "--workers", "1", "--json", "-o", str(tmp_path)]) == 0
    points = json.loads(capsys.readouterr().out)["points"]
    assert len(points) == 2


@pytest.mark.parametrize(("argv", "message"), [
    (["--set", "nosuchkey=1"], "simple-pit.yaml: nosuchkey: no such key in the site"),
    (["--set", "divisions=0"], "mission.divisions: Input should be greater than or equal to 1"),
    (["--set", "divisions"], "--set: expected KEY=VALUE[,VALUE…]"),
    (["--planners", "nosuch"], "nosuch"),
])
def test_bad_sweep_input_is_one_line_and_exit_2(argv: list[str], message: str, tmp_path: Path,
                                                capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["sweep", "simple-pit", *argv, "-o", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and message in err
    assert not (tmp_path / "tasks").exists()  # nothing ran


def test_bare_key_resolves_to_the_one_nested_key(tmp_path: Path) -> None:
    from pvt_app.errors import InputError
    from pvt_app.tasks.inputs import resolve_key

    data = {"mission": {"divisions": 5}, "rover": {"start": 0, "end": 1}, "camera": {"pixels": [1, 1]}}
    assert resolve_key(data, "divisions", tmp_path) == "mission.divisions"
    assert resolve_key(data, "camera.fov_deg", tmp_path) == "camera.fov_deg"
    with pytest.raises(InputError, match="no such key"):
        resolve_key(data, "speed", tmp_path)


def test_report_of_a_sweep_has_a_figure_per_key(swept: tuple[Path, dict], tmp_path: Path,
                                                capsys: pytest.CaptureFixture[str]) -> None:
    out, data = swept
    assert main(["report", "--sweep", str(out), "-o", str(tmp_path)]) == 0
    md = (tmp_path / "sweep.md").read_text()
    for key in ("divisions", "thresholds"):
        assert f"![value against {key}](sweep-{key}.png)" in md
        assert (tmp_path / f"sweep-{key}.png").read_bytes()[:4] == b"\x89PNG"
    best = data["points"][0]
    assert f"| {best['planner']} | {best['seed']} | {best['value_pct']:.2f} |" in md
    assert main(["report", "--sweep", str(tmp_path), "-o", str(tmp_path / "x")]) == 2
    assert "expected a folder written by `pvt sweep -o DIR`" in capsys.readouterr().err
