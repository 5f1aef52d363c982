"""`pvt simulate`: execute a plan with a rover driver plugin."""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

from pvt_app.commands.common import DEFAULT_SITE, open_project
from pvt_app.errors import InputError
from pvt_app.hookspecs import CommandRegister


def _driver_option(text: str) -> tuple[str, Any]:
    name, sep, value = text.partition("=")
    if not sep or not name:
        raise InputError(None, "--option", f"expected NAME=VALUE, got {text!r}")
    try:
        return name.replace("-", "_"), json.loads(value)
    except json.JSONDecodeError:
        return name.replace("-", "_"), value


def cmd_simulate(args: argparse.Namespace) -> int:
    from pvt_app.optwind.plan import load_plan
    from pvt_app.rover.execute import parse_pixels, simulate
    from pvt_app.site.provenance import site_for_plan, start_for_plan

    options: dict[str, Any] = dict(_driver_option(text) for text in args.option or [])
    for name in ("truth", "fault", "workers"):
        value = getattr(args, name)
        if value is not None:
            options[name] = value
    project = open_project(site_for_plan(args.plan, args.site, DEFAULT_SITE)).starting_at(
        start_for_plan(args.plan, args.start))
    plan = load_plan(args.plan, project.instance)
    outcome = simulate(project, plan, args.output, plan_path=args.plan, driver_name=args.driver, seed=args.seed,
                       pixels=parse_pixels(args.pixels), options=options, overwrite=args.overwrite,
                       resume=args.resume,
                       progress=None if args.quiet else (lambda line: print(line, file=sys.stderr)))
    faults = "".join(f"\n  fault: {f['kind']} at stop {f['stop']}: {f['message']}" for f in outcome.faults)
    print(f"{outcome.status}: {outcome.images} of {outcome.planned_images} images in {outcome.run_dir}{faults}")
    return 0


def add_commands(commands: CommandRegister) -> None:
    sp = commands.add("simulate", cmd_simulate, "execute a plan with a rover driver (default: the simulated rover)")
    sp.add_argument("plan", help="plan JSON (pvt-plan/1) made for the site's instance")
    sp.add_argument("--site", help=f"the plan's site, file or built-in name (default: the one the plan records, else {DEFAULT_SITE})")
    sp.add_argument("--start", type=int, help="the start position the plan was made from (default: the one the "
                    "plan records, as pvt plan --start)")
    sp.add_argument("-o", "--output", required=True, help="run folder to write (empty or new)")
    sp.add_argument("--seed", type=int, default=0, help="truth terrain and sensor noise seed")
    sp.add_argument("--pixels", help="WIDTHxHEIGHT instead of the site camera's (same fields of view)")
    sp.add_argument("--truth", help="a truth mesh file (site metres) instead of the generated terrain")
    sp.add_argument("--fault", help="inject a fault: drive@K or image@K (K a 0-based stop index)")
    sp.add_argument("--workers", type=int, help="render the pictures as tasks on a local Dask cluster of N "
                    "workers, or on $PVT_DASK_SCHEDULER's (default 1: here, one by one)")
    sp.add_argument("--driver", default="sim", help="rover driver (default sim)")
    sp.add_argument("--option", action="append", metavar="NAME=VALUE",
                    help="a driver option (repeatable), e.g. detail=0.5 or ambient=0.02")
    sp.add_argument("--overwrite", action="store_true", help="start again; the previous run is moved to previous/N/")
    sp.add_argument("--resume", action="store_true", help="go on with an interrupted run from its last picture")
    sp.add_argument("-q", "--quiet", action="store_true", help="no per-image progress lines")
