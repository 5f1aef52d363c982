"""`pvt bench trajectories`: its options, what it compares, its ratios, its plan seeding,
and one small run measured from outside."""

from __future__ import annotations

import json

import pytest

from pvt_app.cli import main
from pvt_app.recon.bench_trajectories import (
    comparable,
    experiment_options,
    seed_plans,
    summarise,
)


def test_the_experiments_options_are_split_as_a_shell_does_and_the_benchs_own_are_refused():
    assert experiment_options("--planners 'tointrep,greedy' --pixels 160x120") == [
        "--planners", "tointrep,greedy", "--pixels", "160x120"]
    for own in ("--workers 2", "--workdir=W", "-o x.json", "--json", "--scheduler tcp://h:1"):
        with pytest.raises(Exception, match="is set by the bench on every run"):
            experiment_options(own)
    with pytest.raises(Exception, match="expected options as a shell splits them"):
        experiment_options("--planners 'tointrep")


def test_runs_compare_equal_apart_from_seconds_and_work_folder_paths():
    row = {"kind": "planned", "wall_coverage": 0.5, "run": "/tmp/a/W/runs/x", "model": "/tmp/a/m", "covered": "/a/c"}
    one = {"seconds": 10.0, "tau_m": 1.0, "trajectories": [row]}
    other = {"seconds": 12.0, "tau_m": 1.0, "trajectories": [{**row, "run": "/tmp/b/W/runs/x", "model": "/b/m",
                                                              "covered": "/b/c"}]}
    assert comparable(one) == comparable(other)
    assert comparable(one) != comparable({**other, "trajectories": [{**row, "wall_coverage": 0.51}]})
    assert comparable(one) != comparable({**other, "tau_m": 2.0})


def test_the_ratio_is_taken_round_by_round_against_the_first_count_and_failed_runs_are_left_out():
    def run(rnd, workers, wall, code=0):
        return {"round": rnd, "workers": workers, "wall_s": wall, "cpu_s": wall, "peak_mib": 100.0, "exit": code}

    runs = [run(0, 1, 10.0), run(0, 2, 6.0), run(1, 1, 20.0), run(1, 2, 8.0), run(2, 1, 12.0), run(2, 2, 3.0, 1)]
    one, two = summarise(runs, (1, 2))
    assert (one["runs"], one["wall_median_s"], one["ratio_median"]) == (3, 12.0, 1.0)
    assert (two["runs"], two["wall_min_s"], two["wall_max_s"]) == (2, 6.0, 8.0)
    assert (two["ratio_min"], two["ratio_max"], two["ratio_median"]) == (0.4, 0.6, 0.5)  # 6/10, 8/20
    assert summarise([run(0, 1, 5.0, 1)], (1,)) == [{"workers": 1, "runs": 0}]


def test_seeding_copies_the_plans_and_their_results_and_nothing_else(tmp_path):
    src = tmp_path / "src"
    for name, text in (("plans/a.json", "{}"), ("tasks/plan-1.json", '{"plan": "a.json"}'),
                       ("tasks/model-1.json", "{}"), ("tasks/render-planned-1.json", "{}")):
        (src / name).parent.mkdir(parents=True, exist_ok=True)
        (src / name).write_text(text)
    assert seed_plans(src, tmp_path / "W") == 1
    assert sorted(p.relative_to(tmp_path / "W").as_posix() for p in (tmp_path / "W").rglob("*.json")) == [
        "plans/a.json", "tasks/plan-1.json"]


def test_one_small_run_per_count_measured_from_outside_with_the_same_results(tmp_path):
    out = tmp_path / "b.json"
    assert main(["bench", "trajectories", "simple-pit", "--experiment",
                 "--planners greedy --pixels 80x60 --trials 1 --random-light lit", "--repeat", "1",
                 "--json", "-o", str(out)]) == 0
    result = json.loads(out.read_text())
    assert [r["workers"] for r in result["runs"]] == [1, 2] and all(r["exit"] == 0 for r in result["runs"])
    assert all(r["wall_s"] > 0 and r["cpu_s"] > 0 and r["peak_mib"] > 50 for r in result["runs"])
    assert all(r["plans_seeded"] == 0 for r in result["runs"])
    assert result["same_results"] is True and result["summary"][0]["ratio_median"] == 1.0


@pytest.mark.parametrize(("argv", "says"), [
    (["--workers-list", "1,1"], "--workers-list: expected distinct worker counts"),
    (["--workers-list", "0,2"], "--workers-list: expected distinct worker counts"),
    (["--repeat", "0"], "--repeat: expected at least 1, got 0"),
    (["--plans-from", "/nonexistent"], "--plans-from: expected an experiment's work folder"),
    (["--experiment", "--pixels 12by3", "--repeat", "1"], "--experiment: --pixels: expected WIDTHxHEIGHT"),
])
def test_bad_input_is_one_line_and_exit_2(argv, says, capsys):
    assert main(["bench", "trajectories", "simple-pit", *argv]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err[-1].startswith("pvt: error: ") and says in err[-1] and "Traceback" not in "\n".join(err)
