"""The `pvt` command: thin — it parses, calls the core, prints a table or JSON.

The commands live in `pvt_app/commands/` by area; plugins add theirs through the
`pvt_register_commands` hook. Bad input is one line on stderr naming the file, the key and
what was expected; exit 2.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from pvt_app.commands import bench, plans, plugins, recon, rover, sun, tasks, thresholds, tui, world
from pvt_app.errors import InputError, PlanError
from pvt_app.hookspecs import CommandRegister
from pvt_app.recon.reconstruct import ReconstructionError

#: The core's command modules, in the order `pvt --help` lists them.
CORE_COMMANDS = (world, plans, plugins, bench, tui, sun, rover, thresholds, recon, tasks)


def _version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return f"pvt {version('pvt')}"
    except PackageNotFoundError:  # run from a source tree that was never installed
        return "pvt (version unknown: not installed)"


def build_parser(host=None) -> argparse.ArgumentParser:  # type: ignore[no-untyped-def]
    """The core's commands, then those the plugins of `host` (default: the default host) add."""
    from pvt_app.plugins import default_host

    parser = argparse.ArgumentParser(prog="pvt", description="Planned-view-trajectory mission planner.")
    parser.add_argument("--version", action="version", version=_version())
    commands = CommandRegister(parser.add_subparsers(dest="command", metavar="COMMAND"))
    for module in CORE_COMMANDS:
        module.add_commands(commands)
    (host or default_host()).register_commands(commands)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        if argv is None and sys.stdin.isatty() and sys.stdout.isatty():
            args = parser.parse_args(["tui"])  # bare `pvt` at a terminal opens the app
        else:
            parser.print_help()
            return 0
    try:
        return int(args.func(args))
    except InputError as exc:
        print(f"pvt: error: {exc.message}", file=sys.stderr)
        return 2
    except PlanError as exc:
        print(f"pvt: planner failed: {exc}", file=sys.stderr)
        return 1
    except ReconstructionError as exc:
        print(f"pvt: reconstruction failed: {exc}", file=sys.stderr)
        return 1
    except BrokenPipeError:
        return 0


if __name__ == "__main__":
    raise SystemExit(main())
