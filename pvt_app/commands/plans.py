"""`pvt score`, `plan`, `compare`, `rehearse`, `export`, `report`, `view`: plans of a site."""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

from pvt_app.commands.common import DEFAULT_SITE, emit, load_instance, site_project
from pvt_app.errors import InputError
from pvt_app.hookspecs import CommandRegister


def cmd_score(args: argparse.Namespace) -> int:
    from pvt_app.optwind.plan import load_plan
    from pvt_app.optwind.textout import score_text
    from pvt_app.optwind.value import score_plan

    inst = load_instance(args.instance)
    plan = load_plan(args.plan, inst)
    score = score_plan(inst, plan)
    data = {"plan": _plan_json(plan, inst), "score": score.to_json(inst, plan)}
    args.output = None
    emit(args, data, score_text(inst, plan, score))
    return 0 if score.feasible or not args.strict else 1


def _plan_json(plan, inst):  # type: ignore[no-untyped-def]
    from pvt_app.optwind.plan import plan_to_dict

    return plan_to_dict(plan, inst)


class _CtrlC:
    """First Ctrl-C asks the planner to stop and return its best plan; a second one quits."""

    def __init__(self) -> None:
        self.hit = False

    def __enter__(self) -> _CtrlC:
        import signal

        self.previous = signal.signal(signal.SIGINT, self._handle)
        return self

    def _handle(self, *_: Any) -> None:
        if self.hit:
            raise KeyboardInterrupt
        self.hit = True
        print("pvt: stopping the planner (Ctrl-C again to quit)", file=sys.stderr)

    def __exit__(self, *_: Any) -> None:
        import signal

        signal.signal(signal.SIGINT, self.previous)


def _locked_stops(args: argparse.Namespace, inst):  # type: ignore[no-untyped-def]
    if not getattr(args, "lock", None):
        return ()
    from pvt_app.optwind.plan import load_plan

    plan = load_plan(args.lock, inst)
    return tuple(s for s in plan.stops if s.locked) or plan.stops


def cmd_plan(args: argparse.Namespace) -> int:
    from pvt_app.files.atomic import write_json_atomic
    from pvt_app.optwind.plan import plan_to_dict
    from pvt_app.optwind.textout import score_text
    from pvt_app.planning.run import parse_spec, run_planner, with_start

    inst = load_instance(args.instance)
    spec, _ = parse_spec(args.planner)
    locked = _locked_stops(args, with_start(inst, args.start))
    with _CtrlC() as ctrl_c:
        result = run_planner(spec, inst, start=args.start, seed=args.seed, time_limit_s=args.time_limit,
                             locked=locked, cancelled=lambda: ctrl_c.hit)
    plan_doc = plan_to_dict(result.plan, result.instance)
    score_doc = result.score.to_json(result.instance, result.plan)
    if args.json:
        from pvt_app.planning.gaps import result_bound_fields

        score_doc.update(result_bound_fields(result))
    data = {"planner": result.label, "start": result.start, "seconds": result.seconds, "plan": plan_doc,
            "score": score_doc}
    if args.output:
        write_json_atomic(args.output, plan_doc)
    if args.json:
        print(json.dumps(data, indent=1))
    else:
        print(f"planner {result.label}   start {result.start}   {result.seconds:.2f} s")
        print(score_text(result.instance, result.plan, result.score))
        if args.output:
            print(f"wrote {args.output}")
    return 0


def cmd_compare(args: argparse.Namespace) -> int:
    from pvt_app.planning.compare import compare, rows_csv, rows_markdown, rows_text

    inst = load_instance(args.instance)
    starts = list(range(inst.n_positions)) if args.all_starts else [args.start]
    specs = [s for s in args.planners.split(",") if s.strip()]
    rows = compare(inst, specs, starts, seed=args.seed, time_limit_s=args.time_limit,
                   progress=lambda row: print(rows_text([row], header=False), file=sys.stderr))
    if args.csv:
        from pvt_app.files.atomic import write_text_atomic

        write_text_atomic(args.csv, rows_csv(rows))
    if args.markdown:
        from pvt_app.files.atomic import write_text_atomic

        write_text_atomic(args.markdown, rows_markdown(rows))
    if args.json:
        print(json.dumps({"rows": rows}, indent=1))
    else:
        print(rows_text(rows))
    return 0


def cmd_rehearse(args: argparse.Namespace) -> int:
    from pvt_app.optwind.plan import load_plan
    from pvt_app.optwind.value import score_plan
    from pvt_app.report.timeline import build_timeline

    project = site_project(args)
    world, inst = project.world, project.instance
    plan = load_plan(args.plan, inst)
    tl = build_timeline(world, inst, plan, score_plan(inst, plan))
    print("step  time (h)  utc                  sun az  sun el  event                                      value %")
    for k, e in enumerate(tl.events):
        utc = tl.utc(e.t_start_s)
        print(f"{k:<5} {e.t_start_s / 3600:8.2f}  {f'{utc:%Y-%m-%d %H:%M:%S}' if utc else '-':<19}  "
              f"{tl.sun_az_deg[k]:6.1f}  {tl.sun_el_deg[k]:6.1f}  {e.summary:<42} {e.cumulative_value_pct:6.2f}")
    return 0


def cmd_export(args: argparse.Namespace) -> int:
    from pvt_app.export.formats import body_ellipsoid, format_for, write_plan
    from pvt_app.optwind.plan import load_plan

    fmt = format_for(args.output, args.format)
    project = site_project(args)
    world, inst = project.world, project.instance
    if fmt in ("geojson", "kml"):
        body_ellipsoid(world)  # a site on an unknown body fails before the plan is read
    plan = load_plan(args.plan, inst)
    for path in write_plan(plan, inst, world, args.output, fmt):
        print(f"wrote {path}")
    return 0


def cmd_report(args: argparse.Namespace) -> int:
    from pvt_app.optwind.plan import load_plan
    from pvt_app.report import write_report

    project = site_project(args)
    world, inst = project.world, project.instance
    path = write_report(world, inst, load_plan(args.plan, inst), args.output)
    print(f"wrote {path} (figures beside it)")
    return 0


def cmd_view(args: argparse.Namespace) -> int:
    from pvt_app.viewer import MODES, SceneViewer

    project = site_project(args)
    world, inst = project.world, project.instance
    plan = score = None
    if args.plan:
        from pvt_app.optwind.plan import load_plan
        from pvt_app.optwind.value import score_plan

        plan = load_plan(args.plan, inst)
        score = score_plan(inst, plan)
    _check_view_args(args, world, score, MODES)
    with SceneViewer(world, inst) as viewer:
        _draw_view(viewer, args, inst, plan, score)
        if args.html:
            print(f"wrote {viewer.save_html(args.html)}")
            return 0
        print(f"scene at {viewer.url} (127.0.0.1 only); press Enter to stop the viewer")
        if not args.no_browser:
            viewer.open_browser()
        import contextlib

        with contextlib.suppress(EOFError, KeyboardInterrupt):
            input()
    return 0


def _check_view_args(args: argparse.Namespace, world, score, modes) -> None:  # type: ignore[no-untyped-def]
    if args.mode not in modes:
        raise InputError(None, "--mode", f"expected one of {', '.join(modes)}, got {args.mode!r}")
    if args.mode == "value" and score is None:
        raise InputError(None, "--mode", "'value' colours the value a plan earns: give a PLAN")
    if not 0 <= args.division < world.n_divisions:
        raise InputError(None, "--division", f"expected 0..{world.n_divisions - 1}, got {args.division}")
    if args.step is not None and (score is None or not 0 <= args.step < len(score.stops)):
        n = 0 if score is None else len(score.stops)
        raise InputError(None, "--step", f"expected a stop index 0..{n - 1} of the plan, got {args.step}")


def _draw_view(viewer, args: argparse.Namespace, inst, plan, score) -> None:  # type: ignore[no-untyped-def]
    values = score.face_scores if score is not None else None
    viewer.show_faces(args.mode, args.division, values if args.mode == "value" else None)
    if plan is not None:
        viewer.show_plan(plan, colour_faces=False)
        if args.step is not None:
            viewer.show_stop(plan, args.step)


def _plan_of_site(commands: CommandRegister, name: str, run, help: str) -> argparse.ArgumentParser:  # type: ignore[no-untyped-def]
    """A command on a plan file of a site, made from `--start` (as `pvt plan --start`)."""
    sp = commands.add(name, run, help)
    sp.add_argument("plan", help="plan JSON (pvt-plan/1)")
    sp.add_argument("--site", default=DEFAULT_SITE, help=f"the plan's site, file or built-in name (default {DEFAULT_SITE})")
    sp.add_argument("--start", type=int, help="the start position the plan was made from (as pvt plan --start)")
    return sp


def add_commands(commands: CommandRegister) -> None:
    sp = commands.add("score", cmd_score, "value, expected value and feasibility of a plan")
    sp.add_argument("instance", help="an .optwind.json file, or a site")
    sp.add_argument("plan", help="plan JSON: {stops: [{division, position, faces}, ...]}")
    sp.add_argument("--json", action="store_true")
    sp.add_argument("--strict", action="store_true", help="exit 1 when the plan breaks a schedule rule")

    sp = commands.add("plan", cmd_plan, "plan with one planner and score the plan")
    sp.add_argument("instance", help="an .optwind.json file, or a site")
    sp.add_argument("--planner", default="tointrep", help="NAME[:OPTION[=VALUE]]…, e.g. tointrep:failure-rate")
    sp.add_argument("--start", type=int, help="start position (default: the instance's)")
    sp.add_argument("--seed", type=int, default=0)
    sp.add_argument("--time-limit", type=float, help="seconds")
    sp.add_argument("--lock", help="a plan file whose locked stops (or all stops) must be kept")
    sp.add_argument("-o", "--output", help="write the plan here")
    sp.add_argument("--json", action="store_true")

    sp = commands.add("compare", cmd_compare, "run several planners side by side (thesis Table 6.1)")
    sp.add_argument("instance", help="an .optwind.json file, or a site")
    sp.add_argument("--planners", default="greedy,tointrep,tointrep:failure-rate")
    sp.add_argument("--start", type=int, help="start position (default: the instance's)")
    sp.add_argument("--all-starts", action="store_true", help="every start position in turn")
    sp.add_argument("--seed", type=int, default=0)
    sp.add_argument("--time-limit", type=float, default=30.0, help="seconds per planner run")
    sp.add_argument("--csv", help="also write the table as CSV")
    sp.add_argument("--markdown", help="also write the table as Markdown")
    sp.add_argument("--json", action="store_true")

    _plan_of_site(commands, "rehearse", cmd_rehearse,
                  "a plan's day as a timeline: drives, images, what each earned, the sun")

    sp = _plan_of_site(commands, "export", cmd_export, "write a plan as json, csv (image events), geojson, kml or pddl")
    sp.add_argument("--format", help="a registered plan format: json, csv, geojson, kml, pddl, … (default: from "
                    "the output's suffix; pddl writes domain.pddl and problem.pddl into -o DIR)")
    sp.add_argument("-o", "--output", required=True, metavar="FILE")

    sp = _plan_of_site(commands, "report", cmd_report, "write a Markdown report of a plan, with PNG figures")
    sp.add_argument("-o", "--output", required=True, metavar="DIR", help="folder for report.md and its figures")

    sp = commands.add("view", cmd_view, "show the site (and a plan) in the 3D viewer in a web browser")
    sp.add_argument("plan", nargs="?", help="plan JSON (pvt-plan/1) whose route to draw")
    sp.add_argument("--site", default=DEFAULT_SITE, help=f"site file or built-in name (default {DEFAULT_SITE})")
    sp.add_argument("--mode", default="lit", help="face colours: lit, views or value (default lit)")
    sp.add_argument("--division", type=int, default=0, help="division for lit/views colours (default 0)")
    sp.add_argument("--step", type=int, help="show the rover at this stop of the plan (0-based)")
    sp.add_argument("--html", metavar="FILE", help="write the scene as one standalone HTML file and exit")
    sp.add_argument("--no-browser", action="store_true", help="print the URL, do not open a browser")
    sp.add_argument("--start", type=int, help="the start position the plan was made from (as pvt plan --start)")
