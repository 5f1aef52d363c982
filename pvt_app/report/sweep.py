"""A sweep's report: `pvt report --sweep DIR -o OUT` reads DIR/sweep.json (written by
`pvt sweep`) and writes `sweep.md` with one figure per swept key — value and expected
value of every point against that key's values, one marker per planner — and the best
points as a table."""

from __future__ import annotations

import argparse
import json
import re
from pathlib import Path
from typing import Any

from pvt_app.errors import InputError
from pvt_app.files.atomic import read_json, write_bytes_atomic, write_text_atomic
from pvt_app.report.figures import _figure, _png

BEST_ROWS = 10


def key_png(data: dict[str, Any], key: str) -> bytes:
    """Value % (filled) and expected value % (open) of each point against `key`'s values
    (as categories, in the order they first appear), one colour per planner."""
    points = data["points"]
    values = list(dict.fromkeys(_shown(p["settings"].get(key)) for p in points))
    planners = list(dict.fromkeys(p["planner"] for p in points))
    fig = _figure(6.0, 3.4)
    ax = fig.add_subplot()
    width = 0.6 / max(1, len(planners))
    for k, planner in enumerate(planners):
        mine = [p for p in points if p["planner"] == planner]
        x = [values.index(_shown(p["settings"].get(key))) - 0.3 + (k + 0.5) * width for p in mine]
        line = ax.plot(x, [p["value_pct"] for p in mine], "o", label=f"{planner}: value")[0]
        ax.plot(x, [p["expected_value_pct"] for p in mine], "o", mfc="none", color=line.get_color(),
                label=f"{planner}: expected")
    ax.set_xticks(range(len(values)), values)
    ax.set_xlabel(key)
    ax.set_ylabel("% of J_max")
    ax.set_ylim(0, 105)
    ax.grid(alpha=0.3)
    ax.legend(fontsize="small", ncols=2)
    return _png(fig)


def _shown(value: Any) -> str:
    return value if isinstance(value, str) else json.dumps(value)


def sweep_markdown(data: dict[str, Any], figures: dict[str, str]) -> str:
    keys = data["keys"]
    lines = [f"# Sweep of {data['site']}", "",
             f"{len(data['points'])} points over {', '.join(keys) or 'no keys'}; planners "
             f"{', '.join(dict.fromkeys(p['planner'] for p in data['points']))}.", ""]
    for key, name in figures.items():
        lines += [f"## {key}", "", f"![value against {key}]({name})", ""]
    lines += [f"## Best {min(BEST_ROWS, len(data['points']))} points", "",
              "| " + " | ".join([*keys, "planner", "seed", "value %", "expected %"]) + " |",
              "|" + "---|" * (len(keys) + 4)]
    for p in data["points"][:BEST_ROWS]:
        cells = [_shown(p["settings"].get(k)) for k in keys]
        lines.append("| " + " | ".join([*cells, p["planner"], str(p["seed"]), f"{p['value_pct']:.2f}",
                                        f"{p['expected_value_pct']:.2f}"]) + " |")
    return "\n".join(lines) + "\n"


def write_sweep_report(sweep_dir: str | Path, out_dir: str | Path) -> Path:
    """Write sweep.md and its figures into `out_dir`; return the Markdown's path."""
    source = Path(sweep_dir) / "sweep.json"
    if not source.is_file():
        raise InputError(sweep_dir, "sweep.json", "expected a folder written by `pvt sweep -o DIR`")
    data = read_json(source)
    if not isinstance(data, dict) or not isinstance(data.get("points"), list) or "keys" not in data:
        raise InputError(source, "points", "expected the JSON `pvt sweep` writes")
    out = Path(out_dir)
    figures = {}
    for key in data["keys"]:
        name = "sweep-" + re.sub(r"[^A-Za-z0-9_.-]", "_", key) + ".png"
        write_bytes_atomic(out / name, key_png(data, key))
        figures[key] = name
    return write_text_atomic(out / "sweep.md", sweep_markdown(data, figures))


def cmd_report_sweep(args: argparse.Namespace) -> int:
    path = write_sweep_report(args.sweep, args.output)
    print(f"wrote {path} (figures beside it)")
    return 0
