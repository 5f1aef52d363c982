"""The `pvt` command: thin — it parses, calls the core, prints a table or JSON.

The commands live in `pvt_app/commands/` by area; plugins add theirs through the
`pvt_register_commands` hook. Every failure, a plugin command's included, ends at the error
boundary (`pvt_app.boundary`): one line on stderr and an exit code from its table.
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Sequence

from pvt_app.commands import bench, plans, plugins, recon, rover, sun, tasks, thresholds, tui, world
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

    parser = argparse.ArgumentParser(prog="pvt", description="Planned-view-trajectory mission planner.",
                                     epilog="exit codes: 0 done, 1 no result, 2 bad input, 3 write failed, "
                                            "4 plugin fault, 130 interrupted")
    parser.add_argument("--version", action="version", version=_version())
    parser.add_argument("--debug", action="store_true",
                        help="on a failure, also print the traceback (anywhere on the line)")
    commands = CommandRegister(parser.add_subparsers(dest="command", metavar="COMMAND"))
    for module in CORE_COMMANDS:
        module.add_commands(commands)
    (host or default_host()).register_commands(commands)
    return parser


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
    """Parse and run one command (plugins' commands are built and run in here too)."""
    from pvt_app.boundary import plugin_code, run_command

    parser = build_parser()
    try:
        args = parser.parse_args(words)
    except SystemExit as exc:  # --help and --version (0), usage errors (2): argparse printed them
        return exc.code if isinstance(exc.code, int) else 2
    if not getattr(args, "func", None):
        if argv is None and sys.stdin.isatty() and sys.stdout.isatty():
            args = parser.parse_args(["tui"])  # bare `pvt` at a terminal opens the app
        else:
            parser.print_help()
            return 0
    key, owner = getattr(args, "command_owner", ("", "pvt"))
    if owner == "pvt":
        return run_command(args.func, args)
    with plugin_code(f"plugin command `pvt {key}` of", owner):  # its crash or sys.exit: exit 4, naming it
        return int(args.func(args))


if __name__ == "__main__":
    raise SystemExit(main())
