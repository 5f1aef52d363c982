"""`pvt bench optw`: the harness on a few small instances, and the peers judged by score_plan.

No timing assertions: times are measured, not tested (results go in docs/benchmarks.md).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import pytest

from pvt_app.bench.optw import add_bench_optw_arguments, bench_optw, bench_optw_text
from pvt_app.bench.optw_files import locate_optw, read_bks, read_op, read_optw
from pvt_app.bench.peers import integer_data, run_peer
from pvt_app.commands.bench import cmd_bench_optw
from pvt_app.errors import InputError
from pvt_app.optwind.value import score_plan
from pvt_app.testing import optw_instance

ROOT = Path(__file__).resolve().parents[2] / ".." / "shared" / "benchmarks" / "optw"
SMALL = ["tsiligirides_problem_2_budget_15", "50_c101", "c101"]


@pytest.fixture(scope="module")
def optw() -> Path:
    root = locate_optw(ROOT)
    if root is None:
        pytest.skip(f"OPTW benchmark data not found: set $PVT_OPTW_DIR or put it at {ROOT.resolve()}")
    return root


@pytest.fixture(scope="module")
def greedy_result(optw: Path) -> dict:
    return bench_optw(optw, "greedy", 1.0, only=SMALL, seeds=(0, 1))


def test_harness_reports_every_instance_with_feasible_greedy_scores(greedy_result: dict) -> None:
    r = greedy_result
    assert {"instances", "mean_gap_pct", "by_family", "peers_mean_gap_pct", "time_limit_s", "seeds",
            "command"} <= set(r)
    assert [row["name"] for row in r["instances"]] == ["c101", "50_c101", "tsiligirides_problem_2_budget_15"]
    for row in r["instances"]:
        assert {"name", "family", "score", "bks", "gap_pct", "seconds", "planner", "feasible", "peers"} <= set(row)
        assert row["feasible"] and row["score"] > 0 and row["planner"] == "greedy"
        assert len(row["scores"]) == 2  # one per seed; score is their median
    c101, half, tsi = r["instances"]
    assert c101["bks"] == 320 and 0 <= c101["gap_pct"] <= 100
    assert c101["gap_pct"] == pytest.approx(100 * (320 - c101["score"]) / 320)
    assert half["bks"] is None and half["gap_pct"] is None  # solomon50 is not in bks.csv
    assert tsi["family"] == "tsiligirides_2" and tsi["gap_pct"] is None
    assert r["mean_gap_pct"] == c101["gap_pct"]  # the mean is over instances with a bks
    assert set(r["by_family"]) == {"c1", "50_c1", "tsiligirides_2"}
    assert r["by_family"]["c1"]["mean_gap_pct"] == c101["gap_pct"]
    assert r["command"].startswith("pvt bench optw ") and "--planner greedy --time-limit 1" in r["command"]


def test_text_table_names_instances_families_and_the_command(greedy_result: dict) -> None:
    text = bench_optw_text(greedy_result)
    for word in ("c101", "50_c101", "tsiligirides_2", "gap%", "all", greedy_result["command"]):
        assert word in text


@pytest.mark.parametrize("peer", ["pyvrp", "ortools"])
def test_peer_routes_are_feasible_under_score_plan_and_within_bks(optw: Path, peer: str) -> None:
    inst = read_optw(optw / "solomon" / "c101.txt")
    plan, _ = run_peer(peer, inst, 1.0, seed=0)
    score = score_plan(inst, plan)
    assert score.feasible, score.violation
    assert 0 < score.J <= read_bks(optw)["c101"] + 1e-9


def test_peers_run_side_by_side_in_the_harness(optw: Path) -> None:
    r = bench_optw(optw, "greedy", 1.0, only=["50_r101"], peers=("pyvrp", "ortools"))
    row = r["instances"][0]
    assert set(row["peers"]) == {"pyvrp", "ortools"} == set(r["peers_mean_gap_pct"])
    for peer in row["peers"].values():
        assert peer["feasible"] and peer["score"] > 0 and peer["gap_pct"] is None


def test_op_instances_go_to_the_peers_conservatively(optw: Path) -> None:
    """Plain Euclidean OP distances are not whole in any power of ten: the peers get them
    rounded up (×1000), so their route is still feasible for score_plan."""
    inst = read_op(optw / "op" / "Tsiligirides_1" / "tsiligirides_problem_1_budget_20.txt")
    data = integer_data(inst)
    assert (data.scale, data.exact, data.start, data.end) == (1000, False, 0, 1)
    plan, _ = run_peer("pyvrp", inst, 0.5)
    score = score_plan(inst, plan)
    assert score.feasible and score.J > 0


def test_scaling_is_exact_for_truncated_families(optw: Path) -> None:
    assert (integer_data(read_optw(optw / "solomon" / "c101.txt")).scale,
            integer_data(read_optw(optw / "cordeau" / "pr01.txt")).scale) == (10, 100)
    data = integer_data(read_optw(optw / "solomon" / "c101.txt"))
    assert data.exact and data.horizon == 12360 and data.dist[0, 1] == 186
    assert data.prize_factor > data.horizon  # one point of score outweighs any route's length


def test_peers_refuse_instances_that_are_not_plain_optw() -> None:
    both_faces = [{"face": 0, "score": 1}, {"face": 1, "score": 1}]
    inst = optw_instance([[0, 1], [1, 0]], [(1, 0, 9, None, both_faces)], faces=[{"step": 1, "cap": 1}] * 2,
                         end=0, time_budget_s=10)
    with pytest.raises(InputError, match="one view per node"):
        integer_data(inst)


def test_only_names_instances_families_or_folders(optw: Path) -> None:
    with pytest.raises(InputError, match="--only: no benchmark instance, family or folder named c999"):
        bench_optw(optw, "greedy", 1.0, only=["c999"])
    with pytest.raises(InputError, match="unknown peer 'gurobi'"):
        bench_optw(optw, "greedy", 1.0, only=["c101"], peers=("gurobi",))


def test_command_writes_json(optw: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    parser = argparse.ArgumentParser()
    add_bench_optw_arguments(parser)
    out = tmp_path / "optw.json"
    args = parser.parse_args([str(optw / "op"), "--time-limit", "1", "--only", "tsiligirides_problem_2_budget_15",
                              "--json", "-o", str(out)])
    assert cmd_bench_optw(args) == 0
    printed = json.loads(capsys.readouterr().out)
    assert printed == json.loads(out.read_text())
    assert printed["instances"][0]["name"] == "tsiligirides_problem_2_budget_15"
