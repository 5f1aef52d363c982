"""`pvt bench trajectories`: the wall time of `pvt experiment trajectories` on one worker
against more, measured from outside.

Each run is a whole `pvt experiment trajectories` process (start-up, planning and the
cluster included) in a fresh work folder, so nothing is resumed. The worker counts take
turns (1, 2, 1, 2, …), so that a drift in the machine's speed falls on all of them, and the
ratio to the first count is taken round by round; medians are reported. Wall time is a
monotonic clock around the process; CPU (user + system) and peak memory are the operating
system's accounting of the process and the workers it waited for (`os.wait4`).

`--plans-from DIR` seeds every fresh work folder with the plans kept in DIR (an earlier
run's `--workdir`), so that every run renders and reconstructs the same pictures: a
planner under a time limit need not make the same plan twice, and the bench then times
the task runner rather than two different plans. Every run's JSON is compared with the
first one's, leaving out what must differ (`seconds`, the work-folder paths); the result
says whether they agree.
"""

from __future__ import annotations

import json
import os
import shlex
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from pvt_app.errors import InputError

#: Options the bench sets itself on every run.
OWN_OPTIONS = ("--workers", "--workdir", "--scheduler", "-o", "--output", "--json", "--figure")
#: Row fields that name a file in the run's work folder.
PATH_FIELDS = ("run", "model", "covered")


def experiment_options(text: str) -> list[str]:
    """The `--experiment` string as arguments, refused if it sets what the bench sets."""
    try:
        words = shlex.split(text)
    except ValueError as exc:
        raise InputError(None, "--experiment", f"expected options as a shell splits them ({exc})") from None
    for word in words:
        if word.split("=")[0] in OWN_OPTIONS:
            raise InputError(None, "--experiment", f"{word.split('=')[0]} is set by the bench on every run")
    return words


def comparable(result: dict[str, Any]) -> dict[str, Any]:
    """The experiment's JSON without what differs between equal runs."""
    rows = [{k: v for k, v in row.items() if k not in PATH_FIELDS} for row in result.get("trajectories", [])]
    return {**{k: v for k, v in result.items() if k not in ("seconds", "trajectories")}, "trajectories": rows}


def seed_plans(source: Path, work: Path) -> int:
    """Copy the plans kept in the work folder `source` (plan files and their task results)
    into `work`; returns how many plan results were copied."""
    (work / "plans").mkdir(parents=True)
    (work / "tasks").mkdir()
    for plan in (source / "plans").glob("*.json"):
        shutil.copy2(plan, work / "plans" / plan.name)
    results = list((source / "tasks").glob("plan-*.json"))
    for r in results:
        shutil.copy2(r, work / "tasks" / r.name)
    return len(results)


def run_once(site: str, options: list[str], workers: int, folder: Path) -> dict[str, Any]:
    """One experiment process on `workers` workers in `folder`: its wall, CPU and peak
    memory, and its JSON (or the last line it printed when it failed)."""
    out = folder / "out.json"
    argv = [sys.executable, "-c", "import sys; from pvt_app.cli import main; sys.exit(main())",
            "experiment", "trajectories", site, *options, "--workers", str(workers), "--workdir", str(folder / "W"),
            "--json", "-o", str(out)]
    with open(folder / "stderr.txt", "wb") as err:
        started = time.monotonic()
        proc = subprocess.Popen(argv, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=err)
        _pid, status, usage = os.wait4(proc.pid, 0)
        wall = time.monotonic() - started
    proc.returncode = os.waitstatus_to_exitcode(status)
    run: dict[str, Any] = {"workers": workers, "exit": proc.returncode, "wall_s": wall,
                           "cpu_s": usage.ru_utime + usage.ru_stime, "peak_mib": usage.ru_maxrss / 1024}
    if proc.returncode != 0:
        lines = (folder / "stderr.txt").read_text(errors="replace").strip().splitlines()
        run["problem"] = lines[-1].removeprefix("pvt: error: ") if lines else f"exit status {proc.returncode}"
    else:
        run["result"] = json.loads(out.read_text())
    return run


def bench_trajectories(site: str, options: list[str], counts: tuple[int, ...], repeat: int,
                       plans_from: Path | None = None, progress: Any = None) -> dict[str, Any]:
    """`repeat` rounds of one run per worker count in `counts`, in turn (module docstring)."""
    say = progress or (lambda _m: None)
    runs: list[dict[str, Any]] = []
    for rnd in range(repeat):
        for workers in counts:
            with tempfile.TemporaryDirectory(prefix="pvt-bench-trajectories-") as tmp:
                folder = Path(tmp)
                seeded = seed_plans(plans_from, folder / "W") if plans_from else 0
                run = run_once(site, options, workers, folder)
            run["round"], run["plans_seeded"] = rnd, seeded
            say(f"round {rnd}: {workers} worker(s) {run['wall_s']:.1f} s wall, {run['cpu_s']:.1f} s CPU"
                + (f" — failed: {run['problem']}" if run["exit"] else ""))
            if run["exit"] == 2 and not runs:  # the experiment refused its options: say so, once
                raise InputError(None, "--experiment", run["problem"])
            runs.append(run)
    ok = [r for r in runs if r["exit"] == 0]
    first = comparable(ok[0]["result"]) if ok else None
    same = bool(ok) and len(ok) == len(runs) and all(comparable(r["result"]) == first for r in ok)
    return {"site": site, "options": options, "counts": list(counts), "repeat": repeat,
            "plans_from": str(plans_from) if plans_from else None, "same_results": same,
            "summary": summarise(runs, counts),
            "runs": [{k: v for k, v in r.items() if k != "result"} for r in runs]}


def summarise(runs: list[dict[str, Any]], counts: tuple[int, ...]) -> list[dict[str, Any]]:
    """Per worker count: wall min / median / max, CPU and peak medians, and the median and
    range of the round-by-round wall ratio to the first count (failed runs left out)."""
    ok = [r for r in runs if r["exit"] == 0]
    base = {r["round"]: r["wall_s"] for r in ok if r["workers"] == counts[0]}
    rows: list[dict[str, Any]] = []
    for workers in counts:
        mine = [r for r in ok if r["workers"] == workers]
        if not mine:
            rows.append({"workers": workers, "runs": 0})
            continue
        walls = [r["wall_s"] for r in mine]
        ratios = [r["wall_s"] / base[r["round"]] for r in mine if r["round"] in base]
        rows.append({"workers": workers, "runs": len(mine), "wall_min_s": min(walls),
                     "wall_median_s": statistics.median(walls), "wall_max_s": max(walls),
                     "cpu_median_s": statistics.median(r["cpu_s"] for r in mine),
                     "peak_median_mib": statistics.median(r["peak_mib"] for r in mine),
                     "ratio_median": statistics.median(ratios) if ratios else None,
                     "ratio_min": min(ratios) if ratios else None, "ratio_max": max(ratios) if ratios else None})
    return rows


def bench_trajectories_text(result: dict[str, Any]) -> str:
    lines = [f"pvt experiment trajectories {result['site']} {shlex.join(result['options'])}",
             f"{result['repeat']} round(s), worker counts in turn; plans "
             + (f"seeded from {result['plans_from']}" if result["plans_from"] else "made in every run"),
             "",
             "| workers | runs | wall min | wall median | wall max | CPU median | peak median | wall / "
             f"{result['counts'][0]} worker(s): median (range) |",
             "|---|---|---|---|---|---|---|---|"]
    for r in result["summary"]:
        if not r["runs"]:
            lines.append(f"| {r['workers']} | 0 | – | – | – | – | – | – |")
            continue
        ratio = (f"{r['ratio_median']:.2f} ({r['ratio_min']:.2f}–{r['ratio_max']:.2f})"
                 if r["ratio_median"] is not None else "–")
        lines.append(f"| {r['workers']} | {r['runs']} | {r['wall_min_s']:.1f} s | {r['wall_median_s']:.1f} s | "
                     f"{r['wall_max_s']:.1f} s | {r['cpu_median_s']:.1f} s | {r['peak_median_mib']:.0f} MiB | {ratio} |")
    failed = [r for r in result["runs"] if r["exit"]]
    lines.append("")
    lines.append("every run's results are the same (apart from seconds and paths)" if result["same_results"]
                 else f"results differ between runs{f', or {len(failed)} run(s) failed' if failed else ''}")
    lines += [f"  round {r['round']}, {r['workers']} worker(s): exit {r['exit']}: {r['problem']}" for r in failed]
    return "\n".join(lines)
