"""`pvt sweep SITE`: what-if over site keys × planners × seeds, one task per point.

`--set divisions=6,12,24 --set thresholds=table-7.1,section-3.3` makes a grid (every
combination) or, with `--sample N`, N points drawn from it; each point builds its world from
the site with those keys set, plans, and scores with `score_plan`. Results: a table sorted
by value, `points.parquet` and `points.csv` in the output directory, and `--json`.
"""

from __future__ import annotations

import argparse
import itertools
import json
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from pvt_app.errors import InputError
from pvt_app.tasks.inputs import SiteBundle, cached_world, site_bundle
from pvt_app.tasks.runner import ResultStore, RunnerOptions, Task, add_runner_arguments, run_tasks, task_key

COLUMNS = ("planner", "seed", "value_pct", "expected_value_pct", "J", "J_max", "seconds")


@dataclass(frozen=True)
class SweepPoint:
    settings: dict[str, Any]
    planner: str
    seed: int
    bundle: SiteBundle


def split_values(text: str) -> list[str]:
    """`6,12,24` → ['6', '12', '24']; commas inside [] or {} stay (`[60,45],[90,60]`)."""
    out, depth, start = [], 0, 0
    for i, ch in enumerate(text):
        depth += ch in "[{"
        depth -= ch in "]}"
        if ch == "," and depth == 0:
            out.append(text[start:i])
            start = i + 1
    out.append(text[start:])
    return [v.strip() for v in out if v.strip()]


def parse_sets(items: list[str]) -> dict[str, list[Any]]:
    """`--set KEY=V1,V2,…` options → key → values (YAML scalars: 6 is a number)."""
    from pvt_app.site.edit import parse_value

    grid: dict[str, list[Any]] = {}
    for item in items:
        key, eq, values = item.partition("=")
        if not eq or not key.strip() or not split_values(values):
            raise InputError(None, "--set", f"expected KEY=VALUE[,VALUE…], got {item!r}")
        grid[key.strip()] = [parse_value(v) for v in split_values(values)]
    return grid


def sweep_points(site: str, grid: dict[str, list[Any]], planners: list[str], seeds: list[int],
                 sample: int | None, sample_seed: int) -> list[SweepPoint]:
    """The grid's points in a fixed order (or `sample` of them drawn with `sample_seed`);
    each setting combination's site is checked before anything runs."""
    combos = [dict(zip(grid, values)) for values in itertools.product(*grid.values())]
    bundles = [_checked_bundle(site, c) for c in combos]
    points = [SweepPoint(c, p, s, b) for c, b in zip(combos, bundles) for p in planners for s in seeds]
    if sample is not None and sample < len(points):
        picks = np.random.default_rng(sample_seed).choice(len(points), sample, replace=False)
        points = [points[i] for i in sorted(picks)]
    return points


def _checked_bundle(site: str, settings: dict[str, Any]) -> SiteBundle:
    from pvt_app.site import load_site
    from pvt_app.site.loader import resolve_site
    from pvt_app.tasks.inputs import materialise

    bundle = site_bundle(site, settings)
    try:
        load_site(materialise(bundle))
    except InputError as exc:
        shown = ", ".join(f"{k}={v}" for k, v in settings.items())
        raise InputError(resolve_site(site), exc.key, f"{exc.expected} (with {shown})") from None
    return bundle


def sweep_task(bundle: SiteBundle, planner: str, seed: int, time_limit_s: float | None) -> dict[str, Any]:
    """One point: the world (cached per worker), the planner's plan, its score."""
    from pvt_app.planning.run import run_planner

    clock = time.perf_counter()
    _, inst = cached_world(bundle)
    result = run_planner(planner, inst, seed=seed, time_limit_s=time_limit_s)
    s = result.score
    return {"value_pct": s.value_pct, "expected_value_pct": s.expected_value_pct, "J": s.J, "J_max": s.J_max,
            "feasible": s.feasible, "n_views": s.n_views, "plan_seconds": result.seconds,
            "seconds": time.perf_counter() - clock}


def run_sweep(site: str, points: list[SweepPoint], time_limit_s: float | None, out: Path,
              options: RunnerOptions) -> dict[str, Any]:
    clock = time.perf_counter()
    tasks = [Task(task_key("sweep", p.bundle.hash, p.planner, p.seed, time_limit_s), sweep_task,
                  (p.bundle, p.planner, p.seed, time_limit_s), f"{p.planner} seed {p.seed} {_shown(p.settings)}")
             for p in points]
    results = run_tasks(tasks, ResultStore(out / "tasks"), options, "sweep")
    rows = [{"settings": p.settings, "planner": p.planner, "seed": p.seed, **r} for p, r in zip(points, results)]
    rows.sort(key=lambda r: (-r["value_pct"], -r["expected_value_pct"], r["planner"], r["seed"],
                             json.dumps(r["settings"], sort_keys=True, default=str)))
    data = {"site": site, "keys": sorted({k for p in points for k in p.settings}), "time_limit_s": time_limit_s,
            "points": rows, "seconds": time.perf_counter() - clock}
    write_results(out, data)
    return data


def _shown(settings: dict[str, Any]) -> str:
    return " ".join(f"{k}={json.dumps(v) if not isinstance(v, str) else v}" for k, v in settings.items())


def results_frame(data: dict[str, Any]) -> Any:
    """The points as a pandas DataFrame: a `set.KEY` column per key (values as text where
    they are not numbers), then the scores."""
    import pandas as pd

    records = []
    for r in data["points"]:
        record = {f"set.{k}": _cell(r["settings"].get(k)) for k in data["keys"]}
        record.update({c: r[c] for c in COLUMNS})
        records.append(record)
    return pd.DataFrame.from_records(records, columns=[*(f"set.{k}" for k in data["keys"]), *COLUMNS])


def _cell(value: Any) -> Any:
    return value if isinstance(value, int | float | str) and not isinstance(value, bool) else json.dumps(value)


def write_results(out: Path, data: dict[str, Any]) -> None:
    """`points.parquet`, `points.csv` and `sweep.json` in `out`, each written atomically."""
    import io

    from pvt_app.files.atomic import write_bytes_atomic, write_json_atomic, write_text_atomic

    frame = results_frame(data)
    buffer = io.BytesIO()
    frame.to_parquet(buffer, index=False)
    write_bytes_atomic(out / "points.parquet", buffer.getvalue())
    write_text_atomic(out / "points.csv", frame.to_csv(index=False))
    write_json_atomic(out / "sweep.json", data)


def sweep_text(data: dict[str, Any], out: Path) -> str:
    keys = data["keys"]
    head = "  ".join(f"{k:<14}" for k in keys)
    lines = [f"site {data['site']}: {len(data['points'])} points, sorted by value",
             f"{head}  {'planner':<22} {'seed':>4} {'value %':>8} {'expected %':>10} {'J':>6} {'J_max':>6} {'s':>7}"]
    for r in data["points"]:
        cells = "  ".join(f"{_text(r['settings'].get(k)):<14}" for k in keys)
        lines.append(f"{cells}  {r['planner']:<22} {r['seed']:>4} {r['value_pct']:>8.2f} "
                     f"{r['expected_value_pct']:>10.2f} {r['J']:>6.2f} {r['J_max']:>6.2f} {r['seconds']:>7.2f}")
    lines.append(f"results: {out / 'points.parquet'}, {out / 'points.csv'} ({data['seconds']:.1f} s)")
    return "\n".join(lines)


def _text(value: Any) -> str:
    return value if isinstance(value, str) else json.dumps(value)


def add_sweep_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("site", help="site file or built-in name")
    p.add_argument("--set", action="append", default=[], metavar="KEY=V1,V2,…",
                   help="site key and its values (dotted for nested keys: rover.speed_mps; a bare name that "
                        "is the last part of one key, such as divisions, is that key); repeat for a grid")
    p.add_argument("--planners", default="tointrep", help="comma-separated NAME[:OPTION=VALUE]… (default tointrep)")
    p.add_argument("--seeds", default="0", help="comma-separated planner seeds (default 0)")
    p.add_argument("--sample", type=int, metavar="N", help="N points drawn at random from the grid")
    p.add_argument("--sample-seed", type=int, default=0, help="seed of the --sample draw (default 0)")
    p.add_argument("--time-limit", type=float, default=30.0, help="seconds per planner run (default 30)")
    p.add_argument("-o", "--out", metavar="DIR", help="results and finished tasks (default sweep-SITE); "
                   "a rerun with the same DIR skips the points already done")
    p.add_argument("--json", action="store_true", help="the points as JSON on stdout; no progress")
    add_runner_arguments(p)
