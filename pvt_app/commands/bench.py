"""`pvt bench world`, `optw`, `sun`, `tui`: the core's benchmarks (docs/benchmarks.md)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from pvt_app.commands.common import emit
from pvt_app.errors import InputError
from pvt_app.hookspecs import CommandRegister


def cmd_bench_world(args: argparse.Namespace) -> int:
    from pvt_app.bench.world import bench_world, bench_world_text

    result = bench_world(faces=(args.angular, args.vertical), positions=args.positions,
                         divisions=args.divisions, repeat=args.repeat)
    emit(args, result, bench_world_text(result))
    return 0


def cmd_bench_optw(args: argparse.Namespace) -> int:
    from pvt_app.bench.optw import bench_optw, bench_optw_text
    from pvt_app.bench.optw_files import OPTW_DIR_ENV, locate_optw
    from pvt_app.commands.output import emit_result

    root = locate_optw(args.root) if args.root is None else Path(args.root)
    if root is None:
        raise InputError(None, "ROOT", f"give the optw benchmark folder, or set ${OPTW_DIR_ENV}")
    result = bench_optw(root, args.planner, args.time_limit, only=args.only, seeds=args.seeds,
                        peers=args.peers, progress=lambda line: print(line, file=sys.stderr, flush=True))
    emit_result(result, lambda: bench_optw_text(result), as_json=args.json, output=args.output)
    return 0


def cmd_bench_sun(args: argparse.Namespace) -> int:
    from pvt_app.bench.sun import bench_sun, bench_sun_text

    result = bench_sun(epochs=args.epochs, repeat=args.repeat)
    emit(args, result, bench_sun_text(result))
    return 0


def cmd_bench_tui(args: argparse.Namespace) -> int:
    from pvt_app.tui.bench import cmd_bench_tui as run

    return run(args)


def add_commands(commands: CommandRegister) -> None:
    commands.add("bench", None, "benchmarks (results go in docs/benchmarks.md)")
    bw = commands.add("world", cmd_bench_world, "world-building time and ray throughput vs raw embree", group="bench")
    bw.add_argument("--angular", type=int, default=100)
    bw.add_argument("--vertical", type=int, default=20)
    bw.add_argument("--positions", type=int, default=400)
    bw.add_argument("--divisions", type=int, default=48)
    bw.add_argument("--repeat", type=int, default=3, help="runs; medians are reported")
    bw.add_argument("--json", action="store_true")
    bw.add_argument("-o", "--output")
    bo = commands.add("optw", cmd_bench_optw, "OPTW benchmark sets: gap to best-known, with peers side by side",
                      group="bench")
    from pvt_app.bench.optw import add_bench_optw_arguments

    add_bench_optw_arguments(bo)
    bt = commands.add("tui", cmd_bench_tui, "key-to-update latency of the terminal app while a planner runs",
                      group="bench")
    bt.add_argument("--site", default="pit-24")
    bt.add_argument("--planner", default="ils:objective=expected",
                    help="a planner that runs until its time limit (NAME[:OPTION=VALUE]…)")
    bt.add_argument("--keys", type=int, default=60, help="key presses per mode")
    bt.add_argument("--modes", default="process,thread", help="planner modes to measure side by side")
    bt.add_argument("--json", action="store_true")
    bs = commands.add("sun", cmd_bench_sun, "sun directions per second: SPICE on each body vs the analytic sun",
                      group="bench")
    bs.add_argument("--epochs", type=int, default=1000)
    bs.add_argument("--repeat", type=int, default=5, help="runs; medians are reported")
    bs.add_argument("--json", action="store_true")
    bs.add_argument("-o", "--output")
