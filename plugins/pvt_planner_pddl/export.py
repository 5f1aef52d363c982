"""`pvt export-pddl`: write an instance's PDDL (domain.pddl, problem.pddl) in either
encoding, for planners outside pvt.

The files say everything the `pddl` planner gives its engines, with one difference in the
goals, since PDDL has no plain way to write unified-planning's oversubscription metric:

- temporal: every level each face can earn is a hard goal (a plan that reaches them all
  earns the achievable maximum, which routing often makes impossible);
- discrete: the soft goals are compiled into action costs (`collect` / `forgo`, see
  `encode.compile_soft_goals`), so any cost-optimising planner reads them.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from pvt_app.optwind.instance import Instance

ENCODINGS = ("temporal", "discrete")


def export_pddl(
    inst: Instance, out_dir: str | Path, encoding: str = "discrete", *, clock: str = "ticks", ticks: int = 0
) -> list[Path]:
    """Write `domain.pddl` and `problem.pddl` for `inst` into `out_dir`; return the paths.

    `clock` and `ticks` apply to the discrete encoding: 'ticks' (classical PDDL, legs rounded
    up to ticks of Δ / ticks; 0 = as the planner chooses) or 'numeric' (clock and odometer
    fluents).
    """
    from unified_planning.io import PDDLWriter

    from pvt_app.files.atomic import write_text_atomic
    from pvt_planner_pddl.encode import compile_soft_goals, encode, views_of

    enc = encode(inst, encoding, clock, ticks)
    goals = list(views_of(inst).goals)
    if encoding == "temporal":
        for g in goals:
            enc.problem.add_goal(enc.goal_facts[g])
    else:
        compile_soft_goals(enc, inst, goals)
    writer = PDDLWriter(enc.problem)
    out = Path(out_dir)
    return [
        write_text_atomic(out / "domain.pddl", writer.get_domain()),
        write_text_atomic(out / "problem.pddl", writer.get_problem()),
    ]


def add_export_pddl_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("instance", metavar="SITE_OR_INSTANCE", help="an .optwind.json file, or a site")
    parser.add_argument("-o", "--output", required=True, metavar="DIR", help="folder for domain.pddl and problem.pddl")
    parser.add_argument("--encoding", choices=ENCODINGS, default="discrete",
                        help="temporal (durative moves, timed literals) or discrete (default)")
    parser.add_argument("--clock", choices=("ticks", "numeric"), default="ticks",
                        help="discrete encoding: classical ticks (default) or numeric clock fluents")
    parser.add_argument("--ticks", type=int, default=0,
                        help="ticks per division for --clock ticks (default 0: 4, fewer on big instances)")


def cmd_export_pddl(args: argparse.Namespace) -> int:
    from pvt_app.commands.common import load_instance
    from pvt_app.errors import InputError

    if args.ticks < 0:
        raise InputError(None, "--ticks", f"expected an integer >= 0, got {args.ticks}")
    inst = load_instance(args.instance)
    paths = export_pddl(inst, args.output, args.encoding, clock=args.clock, ticks=args.ticks)
    print(f"wrote {', '.join(str(p) for p in paths)} ({args.encoding} encoding, instance {inst.hash})")
    return 0
