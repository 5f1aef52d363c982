"""`pvt planners` and `pvt plugins`: what the plugin host found."""

from __future__ import annotations

import argparse
import sys

from pvt_app.hookspecs import CommandRegister


def cmd_planners(args: argparse.Namespace) -> int:
    from pvt_app.plugins import default_host

    host = default_host()
    for name, planner in sorted(host.planners().items()):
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


def cmd_plugins(args: argparse.Namespace) -> int:
    from pvt_app.plugins import ALL_KINDS, default_host

    host = default_host()
    for kind in ALL_KINDS:
        owners = host.owners(kind)
        names = ", ".join(f"{n} ({owners[n]})" for n in sorted(owners)) or "none"
        print(f"{kind.label + 's':<16} {names}")
    for problem in host.problems:
        print(f"problem: {problem}", file=sys.stderr)
    return 0


def add_commands(commands: CommandRegister) -> None:
    commands.add("planners", cmd_planners, "the installed planners, with their options")
    commands.add("plugins", cmd_plugins, "list installed plugins by kind, and any that failed to load")
