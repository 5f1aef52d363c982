"""The `pvt` command: thin — it parses, calls the core, prints a table or JSON.

Bad input is one line on stderr naming the file, the key and what was expected; exit 2.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from pvt_app.errors import InputError
from pvt_app.recon.commands import ReconstructionError

DEFAULT_SITE = "simple-pit"


def _load_world(site: str):  # type: ignore[no-untyped-def]
    from pvt_app.site import load_site
    from pvt_app.world import build_world
    from pvt_app.world.instance import world_instance

    world = build_world(load_site(site))
    return world, world_instance(world)


def _load_instance(path: str):  # type: ignore[no-untyped-def]
    """An `.optwind.json` file, or a site (file or built-in name) built on the fly."""
    from pvt_app.optwind.instance import load_instance

    if path.endswith(".json"):
        return load_instance(path)
    return _load_world(path)[1]


def _emit(args: argparse.Namespace, data: dict[str, Any], text: str) -> None:
    from pvt_app.output import emit_result

    emit_result(data, text, as_json=getattr(args, "json", False), output=getattr(args, "output", None))


# ---------------------------------------------------------------------------------------


def cmd_world(args: argparse.Namespace) -> int:
    from pvt_app.world.summary import world_json, world_text

    world, inst = _load_world(args.site)
    _emit(args, world_json(world, inst), world_text(world, inst))
    return 0


def cmd_instance(args: argparse.Namespace) -> int:
    from pvt_app.fileio import write_json_atomic

    _, inst = _load_world(args.site)
    write_json_atomic(args.output, inst.to_json())
    print(f"wrote {args.output}: {inst.n_faces} faces, {inst.n_positions} positions, "
          f"{inst.n_divisions} divisions (instance {inst.hash})")
    return 0


def cmd_score(args: argparse.Namespace) -> int:
    from pvt_app.optwind.plan import load_plan
    from pvt_app.optwind.textout import score_text
    from pvt_app.optwind.value import score_plan

    inst = _load_instance(args.instance)
    plan = load_plan(args.plan, inst)
    score = score_plan(inst, plan)
    data = {"plan": _plan_json(plan, inst), "score": score.to_json(inst, plan)}
    args.output = None
    _emit(args, data, score_text(inst, plan, score))
    return 0 if score.feasible or not args.strict else 1


def _plan_json(plan, inst):  # type: ignore[no-untyped-def]
    from pvt_app.optwind.plan import plan_to_dict

    return plan_to_dict(plan, inst)


def cmd_demo(args: argparse.Namespace) -> int:
    from pvt_app.fileio import write_json_atomic
    from pvt_app.optwind.plan import plan_to_dict
    from pvt_app.optwind.textout import score_text
    from pvt_app.planning.run import run_planner
    from pvt_app.world.summary import world_text

    world, inst = _load_world(args.site)
    print(world_text(world, inst))
    result = run_planner(args.planner, inst, time_limit_s=60)
    plan, score = result.plan, result.score
    print(f"\nplan from the {result.label!r} planner ({result.seconds:.2f} s):")
    print(score_text(inst, plan, score))
    if args.out:
        out = Path(args.out)
        write_json_atomic(out / f"{world.site.name}.optwind.json", inst.to_json())
        write_json_atomic(out / f"{world.site.name}.plan.json", plan_to_dict(plan, inst))
        print(f"\nwrote {out}/{world.site.name}.optwind.json and .plan.json "
              f"(try: pvt score {out}/{world.site.name}.optwind.json {out}/{world.site.name}.plan.json)")
    return 0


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
    from pvt_app.fileio import write_json_atomic
    from pvt_app.optwind.plan import plan_to_dict
    from pvt_app.optwind.textout import score_text
    from pvt_app.planning.run import parse_spec, run_planner, with_start

    inst = _load_instance(args.instance)
    spec, _ = parse_spec(args.planner)
    locked = _locked_stops(args, with_start(inst, args.start))
    with _CtrlC() as ctrl_c:
        result = run_planner(spec, inst, start=args.start, seed=args.seed, time_limit_s=args.time_limit,
                             locked=locked, cancelled=lambda: ctrl_c.hit)
    plan_doc = plan_to_dict(result.plan, result.instance)
    data = {"planner": result.label, "start": result.start, "seconds": result.seconds, "plan": plan_doc,
            "score": result.score.to_json(result.instance, result.plan)}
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


def cmd_planners(args: argparse.Namespace) -> int:
    from pvt_app.plugins import default_host

    host = default_host()
    for name, planner in sorted(host.registry("planners").items()):
        print(f"{name:<10} {planner.description}")
        for o in planner.options:
            bounds = ""
            if o.minimum is not None or o.maximum is not None:
                bounds = f" [{'' if o.minimum is None else o.minimum}..{'' if o.maximum is None else o.maximum}]"
            if o.choices:
                bounds = " {" + ", ".join(o.choices) + "}"
            print(f"    {o.name.replace('_', '-'):<18} {o.type.__name__:<6} default {o.default!r}{bounds}  {o.help}")
    for problem in host.problems:
        print(f"problem: {problem}", file=sys.stderr)
    return 0


def cmd_compare(args: argparse.Namespace) -> int:
    from pvt_app.planning.compare import compare, rows_csv, rows_markdown, rows_text

    inst = _load_instance(args.instance)
    starts = list(range(inst.n_positions)) if args.all_starts else [args.start]
    specs = [s for s in args.planners.split(",") if s.strip()]
    rows = compare(inst, specs, starts, seed=args.seed, time_limit_s=args.time_limit,
                   progress=lambda row: print(rows_text([row], header=False), file=sys.stderr))
    if args.csv:
        from pvt_app.fileio import write_text_atomic

        write_text_atomic(args.csv, rows_csv(rows))
    if args.markdown:
        from pvt_app.fileio import write_text_atomic

        write_text_atomic(args.markdown, rows_markdown(rows))
    if args.json:
        print(json.dumps({"rows": rows}, indent=1))
    else:
        print(rows_text(rows))
    return 0


def cmd_sites(args: argparse.Namespace) -> int:
    from pvt_app.site import builtin_sites, load_site

    for name, path in sorted(builtin_sites().items()):
        try:
            desc = load_site(path).site.description
        except InputError as exc:
            desc = f"(does not load: {exc.message})"
        print(f"{name:<16} {desc}")
    return 0


def cmd_plugins(args: argparse.Namespace) -> int:
    from pvt_app.plugins import KINDS, default_host

    host = default_host()
    for kind, (label, _) in KINDS.items():
        items = host.registry(kind)
        names = ", ".join(f"{n} ({host._registry[kind].owners[n]})" for n in sorted(items)) or "none"
        print(f"{label + 's':<16} {names}")
    for problem in host.problems:
        print(f"problem: {problem}", file=sys.stderr)
    return 0


def cmd_schema(args: argparse.Namespace) -> int:
    from pvt_app.optwind.instance import InstanceFile

    print(json.dumps(InstanceFile.model_json_schema(), indent=1))
    return 0


def cmd_sun(args: argparse.Namespace) -> int:
    from pvt_app.suncmd import cmd_sun as run

    return run(args, _emit)


def cmd_bench_sun(args: argparse.Namespace) -> int:
    from pvt_app.bench.sun import bench_sun, bench_sun_text

    result = bench_sun(epochs=args.epochs, repeat=args.repeat)
    _emit(args, result, bench_sun_text(result))
    return 0


def cmd_bench_world(args: argparse.Namespace) -> int:
    from pvt_app.bench.world import bench_world, bench_world_text

    result = bench_world(faces=(args.angular, args.vertical), positions=args.positions,
                         divisions=args.divisions, repeat=args.repeat)
    _emit(args, result, bench_world_text(result))
    return 0


def cmd_export_pddl(args: argparse.Namespace) -> int:
    from pvt_planner_pddl.export import cmd_export_pddl as run

    return run(args)


def _site_world(args: argparse.Namespace):  # type: ignore[no-untyped-def]
    """The site's world and instance, started where `--start` says (as `pvt plan --start`)."""
    from pvt_app.planning.run import with_start

    world, inst = _load_world(args.site)
    return world, with_start(inst, args.start)


def cmd_export(args: argparse.Namespace) -> int:
    from pvt_app.export import body_ellipsoid, format_for, write_plan
    from pvt_app.optwind.plan import load_plan

    fmt = format_for(args.output, args.format)
    world, inst = _site_world(args)
    if fmt in ("geojson", "kml"):
        body_ellipsoid(world)  # a site on an unknown body fails before the plan is read
    plan = load_plan(args.plan, inst)
    for path in write_plan(plan, inst, world, args.output, fmt):
        print(f"wrote {path}")
    return 0


def cmd_report(args: argparse.Namespace) -> int:
    from pvt_app.optwind.plan import load_plan
    from pvt_app.report import write_report

    world, inst = _site_world(args)
    path = write_report(world, inst, load_plan(args.plan, inst), args.output)
    print(f"wrote {path} (figures beside it)")
    return 0


def cmd_view(args: argparse.Namespace) -> int:
    from pvt_app.viewer import MODES, SceneViewer

    world, inst = _site_world(args)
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
def cmd_site_new(args: argparse.Namespace) -> int:
    from pvt_coarse_geo.site_new import cmd_site_new as run

    return run(args)


def cmd_bench_optw(args: argparse.Namespace) -> int:
    from pvt_app.bench.optw import cmd_bench_optw as run

    return run(args)


def cmd_bench_render(args: argparse.Namespace) -> int:
    from pvt_rover_sim.bench import bench_render, bench_render_text, parse_configs

    from pvt_app.rover.execute import parse_pixels

    try:
        counts = tuple(int(x) for x in args.images.split(","))
    except ValueError:
        raise InputError(None, "--images", f"expected batch sizes such as 16,32, got {args.images!r}") from None
    pixels = parse_pixels(args.pixels)
    assert pixels is not None
    result = bench_render(args.site, pixels, counts, args.repeat, parse_configs(args.configs))
    _emit(args, result, bench_render_text(result))
    return 0


def _driver_option(text: str) -> tuple[str, Any]:
    name, sep, value = text.partition("=")
    if not sep or not name:
        raise InputError(None, "--option", f"expected NAME=VALUE, got {text!r}")
    try:
        return name.replace("-", "_"), json.loads(value)
    except json.JSONDecodeError:
        return name.replace("-", "_"), value


def cmd_simulate(args: argparse.Namespace) -> int:
    from pvt_app.rover.execute import parse_pixels, simulate

    options: dict[str, Any] = dict(_driver_option(text) for text in args.option or [])
    for name in ("truth", "fault", "workers"):
        value = getattr(args, name)
        if value is not None:
            options[name] = value
    outcome = simulate(args.plan, args.site, args.output, driver_name=args.driver, seed=args.seed,
                       pixels=parse_pixels(args.pixels), options=options, overwrite=args.overwrite, resume=args.resume,
                       progress=None if args.quiet else (lambda line: print(line, file=sys.stderr)))
    faults = "".join(f"\n  fault: {f['kind']} at stop {f['stop']}: {f['message']}" for f in outcome.faults)
    print(f"{outcome.status}: {outcome.images} of {outcome.planned_images} images in {outcome.run_dir}{faults}")
    return 0


def cmd_thresholds(args: argparse.Namespace) -> int:
    from pvt_app.thresholds.cli import cmd_thresholds as run

    return run(args)


def cmd_tui(args: argparse.Namespace) -> int:
    try:
        from pvt_app.tui import make_app
    except ImportError as exc:
        raise InputError(None, "pvt tui", f"the terminal app needs textual ({exc}); pip install textual") from None
    from pvt_app.site.loader import resolve_site

    if args.site:
        resolve_site(args.site)  # a wrong name is one line on stderr, before the screen opens
    if args.run and not Path(args.run, "capture.jsonl").is_file():
        raise InputError(args.run, "--run", "expected a simulated-rover run directory with capture.jsonl")
    app = make_app(args.site, run_dir=args.run, session=args.session)
    app.run()
    if app.crash is not None:  # the app's crash boundary: one line, never exit 0
        print(f"pvt: {app.crash[1]}", file=sys.stderr)
        return app.crash[0]
    return app.return_code or 0


def cmd_rehearse(args: argparse.Namespace) -> int:
    from pvt_app.optwind.plan import load_plan
    from pvt_app.optwind.value import score_plan
    from pvt_app.rehearsal import build_timeline

    world, inst = _site_world(args)
    plan = load_plan(args.plan, inst)
    tl = build_timeline(world, inst, plan, score_plan(inst, plan))
    print("step  time (h)  utc                  sun az  sun el  event                                      value %")
    for k, e in enumerate(tl.events):
        utc = tl.utc(e.t_start_s)
        print(f"{k:<5} {e.t_start_s / 3600:8.2f}  {f'{utc:%Y-%m-%d %H:%M:%S}' if utc else '-':<19}  "
              f"{tl.sun_az_deg[k]:6.1f}  {tl.sun_el_deg[k]:6.1f}  {e.summary:<42} {e.cumulative_value_pct:6.2f}")
    return 0


def cmd_bench_tui(args: argparse.Namespace) -> int:
    from pvt_app.tui.bench import cmd_bench_tui as run

    return run(args)


# ---------------------------------------------------------------------------------------


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="pvt", description="Planned-view-trajectory mission planner.",
                                epilog="exit codes: 0 done, 1 no result, 2 bad input, 3 write failed, "
                                       "4 plugin fault, 130 interrupted")
    p.add_argument("--debug", action="store_true", help="on a failure, also print the traceback (anywhere on the line)")
    sub = p.add_subparsers(dest="command", metavar="COMMAND")

    def add(name: str, fn: Callable[[argparse.Namespace], int] | None, help: str) -> argparse.ArgumentParser:
        """A command; `fn=None` makes a group whose bare use prints its help and exits 2."""
        sp = sub.add_parser(name, help=help, description=help)
        sp.set_defaults(func=fn or (lambda _args: _print_help(sp)))
        return sp

    sp = add("demo", cmd_demo, "build the default site's world, plan it and score the plan")
    sp.add_argument("--site", default=DEFAULT_SITE, help=f"site file or built-in name (default {DEFAULT_SITE})")
    sp.add_argument("--planner", default="tointrep", help="NAME[:OPTION[=VALUE]]… (default tointrep)")
    sp.add_argument("--out", help="folder to write the instance and plan to")

    sp = add("world", cmd_world, "build a site's planning world and summarise it")
    sp.add_argument("site", help="site file or built-in site name")
    sp.add_argument("--json", action="store_true", help="every table, machine-readable")
    sp.add_argument("-o", "--output", help="also write the JSON to this file")

    sp = add("instance", cmd_instance, "write a site's OPTWIND instance (geometry-free JSON)")
    sp.add_argument("site")
    sp.add_argument("-o", "--output", required=True)

    sp = add("score", cmd_score, "value, expected value and feasibility of a plan")
    sp.add_argument("instance", help="an .optwind.json file, or a site")
    sp.add_argument("plan", help="plan JSON: {stops: [{division, position, faces}, ...]}")
    sp.add_argument("--json", action="store_true")
    sp.add_argument("--strict", action="store_true", help="exit 1 when the plan breaks a schedule rule")

    sp = add("plan", cmd_plan, "plan with one planner and score the plan")
    sp.add_argument("instance", help="an .optwind.json file, or a site")
    sp.add_argument("--planner", default="tointrep", help="NAME[:OPTION[=VALUE]]…, e.g. tointrep:failure-rate")
    sp.add_argument("--start", type=int, help="start position (default: the instance's)")
    sp.add_argument("--seed", type=int, default=0)
    sp.add_argument("--time-limit", type=float, help="seconds")
    sp.add_argument("--lock", help="a plan file whose locked stops (or all stops) must be kept")
    sp.add_argument("-o", "--output", help="write the plan here")
    sp.add_argument("--json", action="store_true")

    add("planners", cmd_planners, "the installed planners, with their options")

    sp = add("compare", cmd_compare, "run several planners side by side (thesis Table 6.1)")
    sp.add_argument("instance", help="an .optwind.json file, or a site")
    sp.add_argument("--planners", default="greedy,tointrep,tointrep:failure-rate")
    sp.add_argument("--start", type=int, help="start position (default: the instance's)")
    sp.add_argument("--all-starts", action="store_true", help="every start position in turn")
    sp.add_argument("--seed", type=int, default=0)
    sp.add_argument("--time-limit", type=float, default=30.0, help="seconds per planner run")
    sp.add_argument("--csv", help="also write the table as CSV")
    sp.add_argument("--markdown", help="also write the table as Markdown")
    sp.add_argument("--json", action="store_true")

    sp = add("export-pddl", cmd_export_pddl, "write the problem as PDDL (domain.pddl + problem.pddl)")
    try:
        from pvt_planner_pddl.export import add_export_pddl_arguments
    except ImportError:  # the pddl plugin is optional; say so when the command is used
        sp.add_argument("rest", nargs="*")
    else:
        add_export_pddl_arguments(sp)

    add("sites", cmd_sites, "list the built-in sites")
    add("plugins", cmd_plugins, "list installed plugins by kind, and any that failed to load")
    add("schema", cmd_schema, "print the JSON Schema of OPTWIND instance files")

    bench = add("bench", None, "benchmarks (results go in docs/benchmarks.md)")
    bsub = bench.add_subparsers(dest="bench_command", metavar="BENCH")
    bw = bsub.add_parser("world", help="world-building time and ray throughput vs raw embree")
    bw.set_defaults(func=cmd_bench_world)
    bw.add_argument("--angular", type=int, default=100)
    bw.add_argument("--vertical", type=int, default=20)
    bw.add_argument("--positions", type=int, default=400)
    bw.add_argument("--divisions", type=int, default=48)
    bw.add_argument("--repeat", type=int, default=3, help="runs; medians are reported")
    bw.add_argument("--json", action="store_true")
    bw.add_argument("-o", "--output")
    bo = bsub.add_parser("optw", help="OPTW benchmark sets: gap to best-known, with peers side by side")
    bo.set_defaults(func=cmd_bench_optw)
    from pvt_app.bench.optw import add_bench_optw_arguments

    add_bench_optw_arguments(bo)

    sp = add("tui", cmd_tui, "the terminal app: sites, world, planners, plan editing, rehearsal")
    sp.add_argument("site", nargs="?", help="site file or built-in name (default: pick one in the app)")
    sp.add_argument("--run", help="a simulated-rover run directory (capture.jsonl) for pictures in the rehearsal")
    sp.add_argument("--session", help="a pvt-session/1 file to resume")
    sp = add("rehearse", cmd_rehearse, "a plan's day as a timeline: drives, images, what each earned, the sun")
    sp.add_argument("plan", help="plan JSON (pvt-plan/1)")
    sp.add_argument("--site", default=DEFAULT_SITE, help=f"the plan's site, file or built-in name (default {DEFAULT_SITE})")
    sp.add_argument("--start", type=int, help="the start position the plan was made from (as pvt plan --start)")
    bt = bsub.add_parser("tui", help="key-to-update latency of the terminal app while a planner runs")
    bt.set_defaults(func=cmd_bench_tui)
    bt.add_argument("--site", default="pit-24")
    bt.add_argument("--planner", default="ils:objective=expected",
                    help="a planner that runs until its time limit (NAME[:OPTION=VALUE]…)")
    bt.add_argument("--keys", type=int, default=60, help="key presses per mode")
    bt.add_argument("--modes", default="process,thread", help="planner modes to measure side by side")
    bt.add_argument("--json", action="store_true")
    sp = add("export", cmd_export, "write a plan as json, csv (image events), geojson, kml or pddl")
    sp.add_argument("plan", help="plan JSON (pvt-plan/1)")
    sp.add_argument("--site", default=DEFAULT_SITE, help=f"the plan's site, file or built-in name (default {DEFAULT_SITE})")
    sp.add_argument("--format", choices=("json", "csv", "geojson", "kml", "pddl"),
                    help="default: from the output's suffix; pddl writes domain.pddl and problem.pddl into -o DIR")
    sp.add_argument("-o", "--output", required=True, metavar="FILE")
    sp.add_argument("--start", type=int, help="the start position the plan was made from (as pvt plan --start)")

    sp = add("report", cmd_report, "write a Markdown report of a plan, with PNG figures")
    sp.add_argument("plan", help="plan JSON (pvt-plan/1)")
    sp.add_argument("--site", default=DEFAULT_SITE, help=f"the plan's site, file or built-in name (default {DEFAULT_SITE})")
    sp.add_argument("-o", "--output", required=True, metavar="DIR", help="folder for report.md and its figures")
    sp.add_argument("--start", type=int, help="the start position the plan was made from (as pvt plan --start)")

    sp = add("view", cmd_view, "show the site (and a plan) in the 3D viewer in a web browser")
    sp.add_argument("plan", nargs="?", help="plan JSON (pvt-plan/1) whose route to draw")
    sp.add_argument("--site", default=DEFAULT_SITE, help=f"site file or built-in name (default {DEFAULT_SITE})")
    sp.add_argument("--mode", default="lit", help="face colours: lit, views or value (default lit)")
    sp.add_argument("--division", type=int, default=0, help="division for lit/views colours (default 0)")
    sp.add_argument("--step", type=int, help="show the rover at this stop of the plan (0-based)")
    sp.add_argument("--html", metavar="FILE", help="write the scene as one standalone HTML file and exit")
    sp.add_argument("--no-browser", action="store_true", help="print the URL, do not open a browser")
    sp.add_argument("--start", type=int, help="the start position the plan was made from (as pvt plan --start)")
    bs = bsub.add_parser("sun", help="sun directions per second: SPICE on each body vs the analytic sun")
    bs.set_defaults(func=cmd_bench_sun)
    bs.add_argument("--epochs", type=int, default=1000)
    bs.add_argument("--repeat", type=int, default=5, help="runs; medians are reported")
    bs.add_argument("--json", action="store_true")
    bs.add_argument("-o", "--output")

    from pvt_app.suncmd import add_sun_arguments

    add_sun_arguments(add("sun", cmd_sun, "the sun's azimuth/elevation over a window, with sunrise and sunset"))

    site = add("site", None, "make site files")
    ssub = site.add_subparsers(dest="site_command", metavar="SITE_COMMAND")
    sn = ssub.add_parser("new", help="write a commented site file for a lat/lon outline or a DEM",
                         description="write a commented, valid site file for a feature given by a lat/lon outline "
                                     "(KML or GeoJSON) or a DEM; `pvt world FILE` then builds it")
    sn.set_defaults(func=cmd_site_new)
    try:
        from pvt_coarse_geo.site_new import add_site_new_arguments
    except ImportError:  # the geographic plugin is optional; say so when the command is used
        sn.add_argument("rest", nargs="*")
    else:
        add_site_new_arguments(sn)
    br = bsub.add_parser("render", help="simulated-rover rendering time, serial vs two workers")
    br.set_defaults(func=cmd_bench_render)
    try:
        from pvt_rover_sim.bench import add_bench_render_arguments
    except ImportError:  # the simulated rover is a plugin; the command says so when used
        br.add_argument("rest", nargs="*")
    else:
        add_bench_render_arguments(br)

    sp = add("simulate", cmd_simulate, "execute a plan with a rover driver (default: the simulated rover)")
    sp.add_argument("plan", help="plan JSON (pvt-plan/1) made for the site's instance")
    sp.add_argument("--site", default=DEFAULT_SITE, help=f"site file or built-in name (default {DEFAULT_SITE})")
    sp.add_argument("-o", "--output", required=True, help="run folder to write (empty or new)")
    sp.add_argument("--seed", type=int, default=0, help="truth terrain and sensor noise seed")
    sp.add_argument("--pixels", help="WIDTHxHEIGHT instead of the site camera's (same fields of view)")
    sp.add_argument("--truth", help="a truth mesh file (site metres) instead of the generated terrain")
    sp.add_argument("--fault", help="inject a fault: drive@K or image@K (K a 0-based stop index)")
    sp.add_argument("--workers", type=int, help="render processes (default 2)")
    sp.add_argument("--driver", default="sim", help="rover driver (default sim)")
    sp.add_argument("--option", action="append", metavar="NAME=VALUE",
                    help="a driver option (repeatable), e.g. detail=0.5 or ambient=0.02")
    sp.add_argument("--overwrite", action="store_true", help="start again; the previous run is moved to previous/N/")
    sp.add_argument("--resume", action="store_true", help="go on with an interrupted run from its last picture")
    sp.add_argument("-q", "--quiet", action="store_true", help="no per-image progress lines")

    sp = add("thresholds", cmd_thresholds, "Chapter 4 calculator: thresholds from camera, resolution and lab data")
    from pvt_app.thresholds.cli import add_thresholds_arguments

    add_thresholds_arguments(sp)
    from pvt_app.recon.commands import add_recon_commands

    add_recon_commands(add, bsub)
    return p


def _print_help(parser: argparse.ArgumentParser) -> int:
    """`pvt GROUP` without its subcommand: the group's help, exit 2."""
    parser.print_help()
    return 2


def main(argv: Sequence[str] | None = None) -> int:
    """Every failure ends at the error boundary: one line, an exit code from its table."""
    from pvt_app import boundary

    boundary.register(ReconstructionError, boundary.NO_RESULT, "reconstruction failed")
    words = list(sys.argv[1:] if argv is None else argv)
    debug = "--debug" in words
    previous = os.environ.get("PVT_DEBUG")
    if debug:
        os.environ["PVT_DEBUG"] = "1"  # the app and child processes keep tracebacks too
    try:
        return boundary.guard(lambda: _dispatch(argv, [w for w in words if w != "--debug"]), debug=debug)
    finally:
        if debug and previous is None:
            del os.environ["PVT_DEBUG"]


def _dispatch(argv: Sequence[str] | None, words: list[str]) -> int:
    from pvt_app.boundary import run_command

    parser = build_parser()
    args = parser.parse_args(words)
    if not getattr(args, "func", None):
        if argv is None and sys.stdin.isatty() and sys.stdout.isatty():
            args = parser.parse_args(["tui"])  # bare `pvt` at a terminal opens the app
        else:
            parser.print_help()
            return 0
    return run_command(args.func, args)

if __name__ == "__main__":
    raise SystemExit(main())
