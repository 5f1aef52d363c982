"""`pvt bench optw`: a pvt planner on the public OPTW (and OP) benchmark sets, scored
against the best-known scores, with peer solvers measured side by side.

Every solver — the pvt planner and each peer — runs on the same instance with the same time
limit, in the same loop (the order rotates from one run to the next, so machine noise hits
all alike), and every route is scored by `score_plan`: one value function judges all. A
route that breaks a schedule rule scores 0. Scores and seconds are medians over seeds;
gap_pct = 100 · (bks − score) / bks; family and overall means are over instances with a bks.
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
from collections.abc import Callable, Iterable
from datetime import date
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path
from typing import Any

from pvt_app.bench.optw_files import (
    OPTW_DIR_ENV,
    benchmark_sets,
    read_bks,
    read_ils_reference,
    read_instance,
)
from pvt_app.errors import InputError, PlanError
from pvt_app.optwind.instance import Instance
from pvt_app.optwind.value import score_plan

Progress = Callable[[str], None]


def select_files(root: Path, only: Iterable[str] | None) -> list[tuple[str, Path]]:
    """(family, path) of the benchmark files under `root`; `only` keeps those whose name,
    family or folder (e.g. `solomon`, `cordeau`, `op`) is listed."""
    sets = [(family, path) for family, paths in benchmark_sets(root).items() for path in paths]
    if only is None:
        return sets
    wanted = {w.strip().lower() for w in only if w.strip()}

    def keys(family: str, path: Path) -> set[str]:
        folders = {part.lower() for part in path.relative_to(root).parent.parts}
        return {path.stem.lower(), family.lower()} | folders

    unmatched = wanted - set().union(*(keys(f, p) for f, p in sets)) if sets else wanted
    if unmatched:
        raise InputError(root, "--only", f"no benchmark instance, family or folder named {', '.join(sorted(unmatched))}")
    return [(f, p) for f, p in sets if keys(f, p) & wanted]


def gap_pct(score: float, bks: float | None) -> float | None:
    return None if bks is None or bks <= 0 else 100.0 * (bks - score) / bks


def solver_run(solver: str, inst: Instance, planner_spec: str, time_limit_s: float, seed: int) -> dict[str, Any]:
    """One run of the pvt planner (`solver == "pvt"`) or a peer, scored by `score_plan`."""
    from pvt_app.bench.peers import run_peer
    from pvt_app.planning.run import run_planner

    try:
        if solver == "pvt":
            result = run_planner(planner_spec, inst, time_limit_s=time_limit_s, seed=seed)
            score, seconds = result.score, result.seconds
        else:
            plan, seconds = run_peer(solver, inst, time_limit_s, seed)
            score = score_plan(inst, plan)
    except PlanError as exc:
        return {"score": 0.0, "feasible": False, "seconds": None, "violation": f"failed: {exc}"}
    return {"score": score.J if score.feasible else 0.0, "feasible": score.feasible,
            "seconds": seconds, "violation": score.violation}


def summarise_runs(runs: list[dict[str, Any]], bks: float | None) -> dict[str, Any]:
    """Medians over seeds of one solver on one instance."""
    seconds = [r["seconds"] for r in runs if r["seconds"] is not None]
    score = statistics.median(r["score"] for r in runs)
    return {
        "score": score,
        "gap_pct": gap_pct(score, bks),
        "seconds": statistics.median(seconds) if seconds else None,
        "feasible": all(r["feasible"] for r in runs),
        "violation": next((r["violation"] for r in runs if r["violation"]), None),
        "scores": [r["score"] for r in runs],
    }


def bench_instance(inst: Instance, family: str, planner_spec: str, time_limit_s: float,
                   seeds: tuple[int, ...], peers: tuple[str, ...], bks: float | None,
                   ils: float | None, turn: int) -> dict[str, Any]:
    """All solvers on one instance, interleaved: per seed each solver once, order rotated."""
    solvers = ("pvt", *peers)
    runs: dict[str, list[dict[str, Any]]] = {s: [] for s in solvers}
    for k, seed in enumerate(seeds):
        shift = (turn + k) % len(solvers)
        for solver in solvers[shift:] + solvers[:shift]:
            runs[solver].append(solver_run(solver, inst, planner_spec, time_limit_s, seed))
    ours = summarise_runs(runs["pvt"], bks)
    return {
        "name": inst.spec.name,
        "family": family,
        "n_customers": len(inst.nodes),
        "bks": bks,
        "planner": planner_spec,
        **ours,
        "ils": ils,
        "ils_gap_pct": None if ils is None else gap_pct(ils, bks),
        "peers": {p: summarise_runs(runs[p], bks) for p in peers},
    }


def _mean(values: Iterable[float | None]) -> float | None:
    kept = [v for v in values if v is not None]
    return statistics.fmean(kept) if kept else None


def family_summary(rows: list[dict[str, Any]], peers: tuple[str, ...]) -> dict[str, Any]:
    """Means over the rows of one family (gaps over the rows that have a bks)."""
    return {
        "instances": len(rows),
        "with_bks": sum(r["bks"] is not None for r in rows),
        "mean_score": _mean(r["score"] for r in rows),
        "mean_gap_pct": _mean(r["gap_pct"] for r in rows),
        "mean_seconds": _mean(r["seconds"] for r in rows),
        "infeasible": sum(not r["feasible"] for r in rows),
        "ils_mean_gap_pct": _mean(r["ils_gap_pct"] for r in rows),
        "peers": {p: {"mean_score": _mean(r["peers"][p]["score"] for r in rows),
                      "mean_gap_pct": _mean(r["peers"][p]["gap_pct"] for r in rows),
                      "mean_seconds": _mean(r["peers"][p]["seconds"] for r in rows),
                      "infeasible": sum(not r["peers"][p]["feasible"] for r in rows)} for p in peers},
    }


def bench_optw(root: str | Path, planner_spec: str, time_limit_s: float, only: Iterable[str] | None = None,
               seeds: Iterable[int] = (0,), peers: Iterable[str] = (), progress: Progress | None = None
               ) -> dict[str, Any]:
    """Run `planner_spec` (and `peers`, side by side) on every selected benchmark instance
    under `root` with `time_limit_s` seconds each; see the module docstring for the rules."""
    from pvt_app.bench.peers import check_peers
    from pvt_app.planning.run import parse_spec

    root, seeds, peers = Path(root), tuple(seeds), tuple(peers)
    if time_limit_s <= 0:
        raise InputError(None, "--time-limit", f"expected a positive number of seconds, got {time_limit_s}")
    if not seeds:
        raise InputError(None, "--seeds", "expected at least one seed")
    parse_spec(planner_spec)  # an unknown planner or option fails before any run
    check_peers(peers)
    files = select_files(root, only)
    bks, ils = read_bks(root), read_ils_reference(root)
    rows = []
    for turn, (family, path) in enumerate(files):
        inst = read_instance(path)
        name = inst.spec.name
        rows.append(bench_instance(inst, family, planner_spec, time_limit_s, seeds, peers,
                                   bks.get(name), ils.get(name), turn))
        if progress:
            progress(_progress_line(turn + 1, len(files), rows[-1], peers))
    return {
        "instances": rows,
        "mean_gap_pct": _mean(r["gap_pct"] for r in rows),
        "by_family": {f: family_summary([r for r in rows if r["family"] == f], peers)
                      for f in dict.fromkeys(r["family"] for r in rows)},
        "peers_mean_gap_pct": {p: _mean(r["peers"][p]["gap_pct"] for r in rows) for p in peers},
        "ils_mean_gap_pct": _mean(r["ils_gap_pct"] for r in rows),
        "infeasible": sum(not r["feasible"] for r in rows),
        **setup(root, planner_spec, time_limit_s, only, seeds, peers),
    }


def _progress_line(k: int, n: int, row: dict[str, Any], peers: tuple[str, ...]) -> str:
    parts = [f"{row['planner']} {row['score']:g}"] + [f"{p} {row['peers'][p]['score']:g}" for p in peers]
    bks = "" if row["bks"] is None else f" (bks {row['bks']:g})"
    return f"[{k}/{n}] {row['name']}: {', '.join(parts)}{bks}"


def _version(package: str) -> str | None:
    try:
        return version(package)
    except PackageNotFoundError:
        return None


def setup(root: Path, planner_spec: str, time_limit_s: float, only: Iterable[str] | None,
          seeds: tuple[int, ...], peers: tuple[str, ...]) -> dict[str, Any]:
    """What was measured, where and when, and the command that measures it again."""
    from pvt_app.bench.world import cpu_name

    return {
        "planner": planner_spec,
        "root": str(root),
        "time_limit_s": time_limit_s,
        "seeds": list(seeds),
        "peers": list(peers),
        "only": None if only is None else list(only),
        "cpu": cpu_name(),
        "cores": os.cpu_count(),
        "date": date.today().isoformat(),
        "software": {"python": platform.python_version(), "pyvrp": _version("pyvrp"),
                     "ortools": _version("ortools")},
        "command": bench_command(root, planner_spec, time_limit_s, only, seeds, peers),
    }


def bench_command(root: Path | str, planner_spec: str, time_limit_s: float, only: Iterable[str] | None,
                  seeds: tuple[int, ...], peers: tuple[str, ...]) -> str:
    """The `pvt` command line that runs this configuration again."""
    parts = ["pvt bench optw", str(root), "--planner", planner_spec, "--time-limit", f"{time_limit_s:g}"]
    if only is not None:
        parts += ["--only", ",".join(only)]
    if seeds != (0,):
        parts += ["--seeds", ",".join(str(s) for s in seeds)]
    if peers:
        parts += ["--peers", ",".join(peers)]
    return " ".join(parts)


# ---------------------------------------------------------------------------------------
# Text


def _num(value: float | None, spec: str = ".1f") -> str:
    return "-" if value is None else format(value, spec)


def _cell(run: dict[str, Any]) -> tuple[str, str]:
    mark = "" if run["feasible"] else "*"
    return f"{run['score']:g}{mark}", _num(run["gap_pct"], ".2f")


def bench_optw_text(result: dict[str, Any]) -> str:
    """Per-instance rows, then per-family means and the overall mean (medians over seeds)."""
    r, peers = result, result["peers"]
    solvers = [r["planner"], *peers]
    head = ["instance", "family", "bks"] + [h for s in solvers for h in (s, "gap%")] + ["ILS", "gap%"]
    rows = [[row["name"], row["family"], _num(row["bks"], "g"), *_cell(row),
             *(c for p in peers for c in _cell(row["peers"][p])),
             _num(row["ils"], "g"), _num(row["ils_gap_pct"], ".2f")] for row in r["instances"]]
    fam_head = ["family", "n"] + [h for s in solvers for h in (f"{s} gap%", "score", "s")] + ["ILS gap%"]
    fams = [[name, str(f["instances"]), *_family_cells(f), *(c for p in peers for c in _family_cells(f["peers"][p])),
             _num(f["ils_mean_gap_pct"], ".2f")] for name, f in r["by_family"].items()]
    fams.append(["all", str(len(r["instances"])), _num(r["mean_gap_pct"], ".2f"), "", "",
                 *(c for p in peers for c in (_num(r["peers_mean_gap_pct"][p], ".2f"), "", "")),
                 _num(r["ils_mean_gap_pct"], ".2f")])
    lines = [
        f"OPTW benchmark: {r['planner']}" + (f" vs {', '.join(peers)}" if peers else "")
        + f", {r['time_limit_s']:g} s each, seeds {','.join(map(str, r['seeds']))} (medians)",
        "", _table(head, rows), "", _table(fam_head, fams), "",
        "gap% = 100·(bks − score)/bks; * = infeasible route, scored 0; ILS = published score "
        "(ils_reference.csv), not run here; s = mean seconds",
        f"machine  {r['cpu']}, {r['cores']} cores, {r['date']}",
        f"command  {r['command']}",
    ]
    return "\n".join(lines)


def _family_cells(f: dict[str, Any]) -> list[str]:
    return [_num(f["mean_gap_pct"], ".2f"), _num(f["mean_score"], ".1f"), _num(f["mean_seconds"], ".2f")]


def _table(head: list[str], rows: list[list[str]]) -> str:
    widths = [max(len(x) for x in col) for col in zip(head, *rows)]
    fmt = [f"<{w}" if i < 2 else f">{w}" for i, w in enumerate(widths)]
    return "\n".join("  ".join(format(c, f) for c, f in zip(line, fmt)).rstrip() for line in [head, *rows])


# ---------------------------------------------------------------------------------------
# Command line (wired into `pvt bench optw` by pvt_app/commands/bench.py)


def _csv(text: str) -> list[str]:
    return [t.strip() for t in text.split(",") if t.strip()]


def _seeds(text: str) -> list[int]:
    try:
        return [int(t) for t in _csv(text)]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected whole numbers separated by commas, got {text!r}") from None


def add_bench_optw_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("root", nargs="?", default=None,
                        help=f"the optw benchmark folder or a subfolder (default ${OPTW_DIR_ENV})")
    parser.add_argument("--planner", default="greedy", help="pvt planner spec, e.g. greedy or ils:iterations=5000")
    parser.add_argument("--time-limit", type=float, default=10.0, help="seconds per solver per instance")
    parser.add_argument("--only", type=_csv, default=None,
                        help="comma-separated instance names, families (c1, pr, ...) or folders (solomon, cordeau)")
    parser.add_argument("--seeds", type=_seeds, default=[0], help="comma-separated seeds; medians are reported")
    parser.add_argument("--peers", type=_csv, default=[], help="peer solvers run side by side: pyvrp,ortools")
    parser.add_argument("--json", action="store_true", help="print the result as JSON")
    parser.add_argument("-o", "--output", help="also write the JSON to this file")
