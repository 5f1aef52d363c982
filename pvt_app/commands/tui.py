"""`pvt tui`: the terminal app (Textual is imported only when it runs)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from pvt_app.errors import InputError
from pvt_app.hookspecs import CommandRegister


def cmd_tui(args: argparse.Namespace) -> int:
    try:
        from pvt_app.tui import make_app
    except ImportError as exc:
        raise InputError(None, "pvt tui", f"the terminal app needs textual ({exc}); pip install textual") from None
    from pvt_app.site.loader import resolve_site

    if not args.site and args.plan:  # the site the first plan was made for
        from pvt_app.commands.common import DEFAULT_SITE
        from pvt_app.site.provenance import site_for_plan

        args.site = site_for_plan(args.plan[0], None, DEFAULT_SITE)
    if args.site:
        resolve_site(args.site)  # a wrong name is one line on stderr, before the screen opens
    if args.run and not Path(args.run, "capture.jsonl").is_file():
        raise InputError(args.run, "--run", "expected a simulated-rover run directory with capture.jsonl")
    app = make_app(args.site, run_dir=args.run, session=args.session, plans=tuple(args.plan or ()))
    app.run()
    if app.crash is not None:  # the app's crash boundary: one line, never exit 0
        print(f"pvt: {app.crash[1]}", file=sys.stderr)
        return app.crash[0]
    return app.return_code or 0


def add_commands(commands: CommandRegister) -> None:
    sp = commands.add("tui", cmd_tui, "the terminal app: sites, world, planners, plan editing, rehearsal")
    sp.add_argument("site", nargs="?", help="site file or built-in name (default: pick one in the app)")
    sp.add_argument("--run", help="a simulated-rover run directory (capture.jsonl) for pictures in the rehearsal")
    sp.add_argument("--session", help="a pvt-session/1 file to resume")
    sp.add_argument("--plan", nargs="+", metavar="FILE", help="plan files (pvt-plan/1) to import for the site")
