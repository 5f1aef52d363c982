"""`pvt demo`, `world`, `instance`, `sites`, `schema`: a site's world and instance."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from pvt_app.commands.common import DEFAULT_SITE, emit, open_project
from pvt_app.errors import InputError
from pvt_app.hookspecs import CommandRegister


def cmd_demo(args: argparse.Namespace) -> int:
    from pvt_app.files.atomic import write_json_atomic
    from pvt_app.optwind.plan import plan_to_dict
    from pvt_app.optwind.textout import score_text
    from pvt_app.planning.run import run_planner
    from pvt_app.world.summary import world_text

    project = open_project(args.site)
    world, inst = project.world, project.instance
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


def cmd_world(args: argparse.Namespace) -> int:
    from pvt_app.world.summary import world_json, world_text

    project = open_project(args.site)
    world, inst = project.world, project.instance
    emit(args, world_json(world, inst), world_text(world, inst))
    return 0


def cmd_instance(args: argparse.Namespace) -> int:
    from pvt_app.files.atomic import write_json_atomic

    inst = open_project(args.site).instance
    write_json_atomic(args.output, inst.to_json())
    print(f"wrote {args.output}: {inst.n_faces} faces, {inst.n_positions} positions, "
          f"{inst.n_divisions} divisions (instance {inst.hash})")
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


def cmd_schema(args: argparse.Namespace) -> int:
    from pvt_app.optwind.instance import InstanceFile

    print(json.dumps(InstanceFile.model_json_schema(), indent=1))
    return 0


def add_commands(commands: CommandRegister) -> None:
    sp = commands.add("demo", cmd_demo, "build the default site's world, plan it and score the plan")
    sp.add_argument("--site", default=DEFAULT_SITE, help=f"site file or built-in name (default {DEFAULT_SITE})")
    sp.add_argument("--planner", default="tointrep", help="NAME[:OPTION[=VALUE]]… (default tointrep)")
    sp.add_argument("--out", help="folder to write the instance and plan to")

    sp = commands.add("world", cmd_world, "build a site's planning world and summarise it")
    sp.add_argument("site", help="site file or built-in site name")
    sp.add_argument("--json", action="store_true", help="every table, machine-readable")
    sp.add_argument("-o", "--output", help="also write the JSON to this file")

    sp = commands.add("instance", cmd_instance, "write a site's OPTWIND instance (geometry-free JSON)")
    sp.add_argument("site")
    sp.add_argument("-o", "--output", required=True)

    commands.add("sites", cmd_sites, "list the built-in sites")
    commands.add("schema", cmd_schema, "print the JSON Schema of OPTWIND instance files")
    commands.add("site", None, "make site files")
