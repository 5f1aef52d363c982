"""A plan report: Markdown with PNG figures, and the same numbers as JSON.

`write_report(world, instance, plan, out_dir)` writes `report.md`, `report.json`,
`lit.png`, `path.png` and `value.png` into `out_dir` (atomically, one file at a time) and
returns the Markdown's path. Every number comes from `score_plan`.
"""

from __future__ import annotations

from pathlib import Path

from pvt_app.files.atomic import write_bytes_atomic, write_json_atomic, write_text_atomic
from pvt_app.optwind.instance import Instance
from pvt_app.optwind.plan import Plan, plan_to_dict
from pvt_app.optwind.value import PlanScore, score_plan
from pvt_app.world.build import World

FIGURES = ("lit.png", "path.png", "value.png")


def write_report(world: World, instance: Instance, plan: Plan, out_dir: str | Path) -> Path:
    """Score `plan` and write the report into `out_dir`; return the path of report.md."""
    from pvt_app.report.figures import lit_table_png, path_png, value_curve_png

    out = Path(out_dir)
    score = score_plan(instance, plan)
    write_bytes_atomic(out / "lit.png", lit_table_png(world, instance, score))
    write_bytes_atomic(out / "path.png", path_png(world, instance, score))
    write_bytes_atomic(out / "value.png", value_curve_png(world, score))
    write_json_atomic(out / "report.json", {"site": world.site.name, "plan": plan_to_dict(plan, instance),
                                            "score": score.to_json(instance, plan)})
    return write_text_atomic(out / "report.md", report_markdown(world, instance, plan, score))


def report_markdown(world: World, inst: Instance, plan: Plan, score: PlanScore) -> str:
    """The report's text; figures are referenced by their file names beside it."""
    site = world.site
    loc = site.location
    lines = [
        f"# Plan report: {site.name}",
        "",
        f"{site.description}" if site.description else "",
        "",
        "## Site",
        "",
        f"- body {site.body}, latitude {loc.lat_deg:g}°, longitude {loc.lon_deg:g}°",
        f"- mission {site.mission.duration / 3600:g} h in {world.n_divisions} divisions of "
        f"{world.division_s / 3600:g} h" + (f", starting {site.mission.start}" if site.mission.start else ""),
        f"- {len(world.faces)} faces, {len(world.positions)} rover positions (start {inst.spec.positions.start}"
        + (f", end {inst.spec.positions.end})" if inst.spec.positions.end is not None else ")"),
        f"- instance {inst.hash}",
        "",
        "## Plan",
        "",
        "| | |",
        "|---|---|",
        f"| planner | {plan.planner or 'not recorded'} |",
        f"| value | {score.value_pct:.2f} % (J {score.J:g} of J_max {score.J_max:g}) |",
        f"| expected value | {score.expected_value_pct:.2f} % |",
        f"| achievable without routing | {score.achievable_pct:.2f} % |",
        f"| views | {score.n_views} |",
        f"| path length | {score.path_length_m:.1f} m |",
        f"| schedule | {'feasible' if score.feasible else 'INFEASIBLE: ' + str(score.violation)} |",
        "",
        "## Stops",
        "",
        *stop_table(inst, score),
        "",
        "## Figures",
        "",
        "![Lit faces per division, with the images taken](lit.png)",
        "",
        "![The route from above](path.png)",
        "",
        "![Value over mission time](value.png)",
        "",
    ]
    return "\n".join(lines)


def stop_table(inst: Instance, score: PlanScore) -> list[str]:
    """Markdown rows: one per stop, its images with what each earned and why."""
    rows = [
        "| stop | division | position | arrive (h) | start (h) | leg (m) | images (face: earned, reason) | value % |",
        "|---:|---:|---:|---:|---:|---:|---|---:|",
    ]
    for i, s in enumerate(score.stops):
        division = s.node // inst.n_positions if not inst.explicit else "-"
        views = "; ".join(f"{v.face}: {v.earned:g}, {v.reason}" for v in s.views) or "none"
        rows.append(f"| {i} | {division} | {s.position} | {s.arrival_s / 3600:.2f} | {s.start_s / 3600:.2f} "
                    f"| {s.leg_m:.1f} | {views} | {s.cumulative_value_pct:.2f} |")
    return rows
