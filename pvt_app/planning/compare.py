"""Planners side by side on one instance, shaped like the thesis's Table 6.1. A planner that
fails gets a row saying why; the others go on. Each row also shows the best upper bound
known for its start and the plan's gap to it (`planning/gaps.py`)."""

from __future__ import annotations

import csv
import io
from collections.abc import Callable
from typing import Any

from pvt_app.errors import InputError, PlanError
from pvt_app.optwind.bounds import gap_pct
from pvt_app.optwind.instance import Instance
from pvt_app.planning.gaps import bound_fields, tighten
from pvt_app.planning.run import run_planner

COLUMNS = ("planner", "start", "value_pct", "expected_value_pct", "n_views", "path_length_m", "seconds",
           "bound_pct", "gap_pct")
HEADS = ("planner", "start", "value %", "exp. value %", "views", "path (m)", "time (s)", "bound %", "gap %")


def compare(inst: Instance, specs: list[str], starts: list[int | None], *, seed: int = 0,
            time_limit_s: float | None = None,
            progress: Callable[[dict[str, Any]], None] | None = None) -> list[dict[str, Any]]:
    rows = []
    for start in starts:
        group = []
        for spec in specs:
            group.append(_row(inst, spec.strip(), start, seed, time_limit_s))
            if progress:
                progress(group[-1])
        rows += _to_best_bound(group)
    return rows


def _to_best_bound(rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Gaps of one start's rows to the tightest bound any of them knew (exact may have
    tightened it after the rows before it were printed)."""
    known = [r for r in rows if r.get("bound_J") is not None]
    if not known:
        return rows
    best = min(known, key=lambda r: r["bound_J"])
    for r in known:
        r["bound_pct"], r["bound_J"], r["bound_source"] = best["bound_pct"], best["bound_J"], best["bound_source"]
        r["gap_pct"] = gap_pct(r["J"], best["bound_J"])
    return rows


def _row(inst: Instance, spec: str, start: int | None, seed: int, limit: float | None) -> dict[str, Any]:
    try:
        r = run_planner(spec, inst, start=start, seed=seed, time_limit_s=limit)
    except (PlanError, InputError) as exc:
        message = exc.message if isinstance(exc, InputError) else str(exc)
        return {"planner": spec, "start": start if start is not None else inst.spec.positions.start,
                "error": message, **{k: None for k in COLUMNS[2:]}}
    s = r.score
    row = {"planner": r.label, "start": r.start, "value_pct": s.value_pct,
           "expected_value_pct": s.expected_value_pct, "n_views": s.n_views,
           "path_length_m": s.path_length_m, "seconds": r.seconds, "feasible": s.feasible, "J": s.J}
    bound = tighten(r.instance, s.J if s.feasible else 0.0, r.label, r.plan.meta)
    fields = bound_fields(r.instance, s.J if s.feasible else 0.0, bound)
    row.update(bound_pct=fields["bound"], bound_J=bound.J, bound_source=bound.source, gap_pct=fields["gap_pct"])
    if r.plan.meta:
        row["meta"] = r.plan.meta
    return row


def _cells(row: dict[str, Any]) -> list[str]:
    if row.get("error"):
        return [row["planner"], str(row["start"]), f"failed: {row['error']}"]
    return [row["planner"], str(row["start"]), f"{row['value_pct']:.1f}", f"{row['expected_value_pct']:.1f}",
            str(row["n_views"]), f"{row['path_length_m']:.0f}", f"{row['seconds']:.2f}",
            f"{row['bound_pct']:.1f}", f"{row['gap_pct']:.1f}"]


def rows_text(rows: list[dict[str, Any]], header: bool = True) -> str:
    widths = (24, 6, 8, 13, 6, 9, 9, 8, 6)
    lines = ["".join(h.ljust(w) for h, w in zip(HEADS, widths))] if header else []
    lines += ["".join(c.ljust(w) for c, w in zip(_cells(r), widths)).rstrip() for r in rows]
    return "\n".join(lines)


def rows_markdown(rows: list[dict[str, Any]]) -> str:
    lines = ["| " + " | ".join(HEADS) + " |", "|" + "---|" * len(HEADS)]
    for r in rows:
        cells = _cells(r)
        cells += [""] * (len(HEADS) - len(cells))
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def rows_csv(rows: list[dict[str, Any]]) -> str:
    out = io.StringIO()
    writer = csv.DictWriter(out, fieldnames=[*COLUMNS, "error"], extrasaction="ignore")
    writer.writeheader()
    writer.writerows(rows)
    return out.getvalue()
