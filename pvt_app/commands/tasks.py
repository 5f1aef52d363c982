"""`pvt sweep` and `pvt rehearse --monte-carlo`: whole tasks fanned out on the Dask runner
(the computing is in `pvt_app.tasks`; here the arguments are checked and the result printed)."""

from __future__ import annotations

import argparse
from pathlib import Path

from pvt_app.commands.output import emit_result
from pvt_app.errors import InputError
from pvt_app.hookspecs import CommandRegister


def cmd_sweep(args: argparse.Namespace) -> int:
    from pvt_app.planning.run import parse_spec
    from pvt_app.site.loader import resolve_site
    from pvt_app.tasks.runner import RunnerOptions
    from pvt_app.tasks.sweep import parse_sets, run_sweep, sweep_points, sweep_text

    planners = [s.strip() for s in args.planners.split(",") if s.strip()]
    for spec in planners:
        parse_spec(spec)  # an unknown planner or option is an error before any work
    try:
        seeds = [int(s) for s in args.seeds.split(",") if s.strip()]
    except ValueError:
        raise InputError(None, "--seeds", f"expected comma-separated integers, got {args.seeds!r}") from None
    if args.sample is not None and args.sample < 1:
        raise InputError(None, "--sample", f"expected at least 1, got {args.sample}")
    options = RunnerOptions.from_args(args)
    points = sweep_points(args.site, parse_sets(args.set), planners, seeds, args.sample, args.sample_seed)
    out = Path(args.out or f"sweep-{resolve_site(args.site).stem}")
    data = run_sweep(args.site, points, args.time_limit, out, options)
    emit_result(data, lambda: sweep_text(data, out), as_json=args.json)
    return 0


def cmd_monte_carlo(args: argparse.Namespace) -> int:
    """`pvt rehearse PLAN --monte-carlo N`: the plan executed N times with random faults."""
    import tempfile

    from pvt_app.commands.common import DEFAULT_SITE
    from pvt_app.site.provenance import site_for_plan, start_for_plan
    from pvt_app.tasks.montecarlo import monte_carlo, monte_carlo_text
    from pvt_app.tasks.runner import RunnerOptions

    if args.monte_carlo < 2:
        raise InputError(None, "--monte-carlo", f"expected at least 2 executions, got {args.monte_carlo}")
    if not 0.0 <= args.drive_noise <= 10.0:
        raise InputError(None, "--drive-noise", f"expected a relative standard deviation in [0, 10], got {args.drive_noise}")
    options = RunnerOptions.from_args(args)
    with tempfile.TemporaryDirectory(prefix="pvt-mc-") as tmp:
        out = Path(args.out) if args.out else Path(tmp)
        site, start = site_for_plan(args.plan, args.site, DEFAULT_SITE), start_for_plan(args.plan, args.start)
        result = monte_carlo(site, args.plan, start, args.monte_carlo, args.fault_model, args.drive_noise,
                             args.seed, out, options)
    emit_result(result, lambda: monte_carlo_text(result), as_json=args.json)
    return 0


def add_commands(commands: CommandRegister) -> None:
    from pvt_app.tasks.sweep import add_sweep_arguments

    add_sweep_arguments(commands.add("sweep", cmd_sweep, "what-if over site keys × planners × seeds, on a Dask cluster"))
