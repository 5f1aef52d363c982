"""The `pddl` planner (DESIGN §7): the OPTWIND as PDDL through unified-planning, solved by
TAMER or LPG (temporal encoding) or Fast Downward or ENHSP (discrete-time encoding).

The engine runs in a child process of its own session, so a time limit or a cancel can stop
it (TAMER ignores timeouts; the others run their own subprocesses). Each plan the engine
finds is read back into stops — (division, position) and the faces imaged there, in order —
and the best by the value function is returned. The engine's own metric is never reported:
`run_planner` scores the plan with `score_plan`.

How the goals are posed (`goals`):

- `oversubscription`: soft goals, one per level a face can earn, worth that level's value,
  through unified-planning's oversubscription planner. It tries goal subsets best first —
  up to 2^n of them — so it is used for at most `OSP_MAX_GOALS` goals.
- `compiled`: the soft goals as action costs (`encode.compile_soft_goals`); the engine runs
  anytime and every improved plan is kept.
- `grow`: hard goals, grown while the engine still solves: first the levels a greedy plan
  earns (a set known to be reachable), then the others, in batches that double after a
  success and halve after a failure; a single goal that fails is dropped.
- `auto`: oversubscription for the discrete encoding when it has few enough goals, else grow.
"""

from __future__ import annotations

import contextlib
import json
import os
import signal
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Callable, Mapping
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from pvt_app.errors import InputError, PlanError
from pvt_app.export.contract import PlanExporter
from pvt_app.hookspecs import CommandRegister, Register, hookimpl
from pvt_app.optwind.contract import Option, PlannerPlugin, PlanRequest
from pvt_app.optwind.instance import Instance
from pvt_app.optwind.plan import Plan, Stop
from pvt_app.optwind.schedule import can_finish, reach

ENGINES = ("fast-downward", "enhsp", "tamer", "lpg")
GOAL_MODES = ("auto", "oversubscription", "compiled", "grow")
DEFAULT_ENCODING = {"tamer": "temporal", "lpg": "temporal", "fast-downward": "discrete", "enhsp": "discrete"}
DEFAULT_CLOCK = {"fast-downward": "ticks", "enhsp": "numeric", "tamer": "numeric", "lpg": "numeric"}
ANYTIME_NAME = {"fast-downward": "fast-downward", "enhsp": "enhsp-any"}
OSP_MAX_GOALS = 12
DEFAULT_TIME_LIMIT_S = 60.0
GRACE_S = 1.0  # after the deadline, before the child is killed
MARK = "PVT-PDDL "


@dataclass(frozen=True)
class Job:
    """One engine run: what to encode, which goals (in the order `grow` tries them), when to stop."""

    engine: str
    encoding: str
    clock: str
    ticks: int
    mode: str  # oversubscription | compiled | grow
    goals: tuple[tuple[int, int], ...]  # (face, level)
    seeded: int  # grow: how many leading goals a greedy plan reaches
    deadline_epoch: float  # time.time() by which the child must have answered
    random_seed: int = 0  # LPG's


@dataclass
class Outcome:
    status: str  # solved | timeout | cancelled | no-plan | error | ...
    plans: list[list[list[Any]]] = field(default_factory=list)  # each: [name, [params], start] per action
    steps: list[str] = field(default_factory=list)
    message: str = ""


class PddlPlanner:
    name = "pddl"
    description = "PDDL through unified-planning: temporal (TAMER, LPG) or discrete-time (Fast Downward, ENHSP)."
    options: tuple[Option, ...] = (
        Option("engine", str, "fast-downward", "unified-planning engine", choices=ENGINES),
        Option("encoding", str, "auto", "auto = temporal for tamer/lpg, discrete for fast-downward/enhsp",
               choices=("auto", "temporal", "discrete")),
        Option("clock", str, "auto", "discrete encoding's clock: numeric fluents (exact) or ticks (classical); "
               "auto = ticks for fast-downward, numeric otherwise", choices=("auto", "numeric", "ticks")),
        Option("ticks", int, 0, "ticks per division for clock=ticks; 0 = 4, or fewer on big instances",
               minimum=0, maximum=64),
        Option("goals", str, "auto", "soft goals through the oversubscription planner, soft goals compiled "
               f"into costs, or hard goals grown; auto = oversubscription up to {OSP_MAX_GOALS} goals, else grow",
               choices=GOAL_MODES),
        Option("goal_seed", str, "greedy", "goals=grow: first the goals a greedy plan reaches, or none",
               choices=("greedy", "none")),
    )

    def plan(self, instance: Instance, request: PlanRequest) -> Plan:
        from pvt_planner_pddl.encode import views_of

        limit = request.time_limit_s if request.time_limit_s is not None else DEFAULT_TIME_LIMIT_S
        deadline = time.time() + limit
        opts = request.options
        engine = str(opts.get("engine", "fast-downward"))
        if engine not in ENGINES:
            raise PlanError(f"pddl: engine {engine!r} is not one of {', '.join(ENGINES)}")
        encoding = str(opts.get("encoding", "auto"))
        encoding = DEFAULT_ENCODING[engine] if encoding == "auto" else encoding
        clock = str(opts.get("clock", "auto"))
        clock = DEFAULT_CLOCK[engine] if clock == "auto" else clock
        goals = list(views_of(instance).goals)
        if not goals:
            raise PlanError("pddl: no face has a valid view, so there is nothing to plan for")
        mode = _goal_mode(str(opts.get("goals", "auto")), encoding, engine, len(goals))
        seed: list[Any] = []
        if mode == "grow" and opts.get("goal_seed", "greedy") == "greedy":
            seed = _greedy_goals(instance, goals, request.planners)
        order = sorted(seed, key=_goal_order) + sorted((g for g in goals if g not in seed), key=_goal_order)
        job = Job(engine, encoding, clock, int(opts.get("ticks", 0)), mode,
                  tuple((g.face, g.level) for g in order), len(seed), deadline, request.seed)
        outcome = call_engine(instance, job, request.cancelled)
        return _best_plan(instance, job, outcome, request)


def _goal_order(goal: Any) -> tuple[int, int]:
    return (goal.level, goal.face)  # every first view before any pair


def _goal_mode(mode: str, encoding: str, engine: str, n_goals: int) -> str:
    if mode == "auto":
        return "oversubscription" if encoding == "discrete" and n_goals <= OSP_MAX_GOALS else "grow"
    if mode == "oversubscription" and n_goals > OSP_MAX_GOALS:
        raise PlanError(
            f"pddl: {n_goals} soft goals is too many for unified-planning's oversubscription planner "
            f"(it tries up to 2^{n_goals} goal subsets); use goals=compiled or goals=grow"
        )
    if mode == "compiled" and engine not in ANYTIME_NAME:
        raise PlanError(f"pddl: goals=compiled needs an anytime cost-optimising engine "
                        f"({', '.join(ANYTIME_NAME)}), not {engine}")
    return mode


def _greedy_goals(inst: Instance, goals: list[Any], planners: Mapping[str, PlannerPlugin]) -> list[Any]:
    """The levels the greedy planner's plan earns (none if the calling host has no greedy)."""
    from pvt_app.optwind.value import score_plan

    greedy = planners.get("greedy")
    if greedy is None:
        return []
    earned = score_plan(inst, greedy.plan(inst, PlanRequest(options={}))).face_scores
    out: list[Any] = []
    total: dict[int, float] = {}
    for g in sorted(goals, key=lambda g: (g.face, g.level)):
        total[g.face] = total.get(g.face, 0.0) + g.utility
        if total[g.face] <= earned[g.face] + 1e-9:
            out.append(g)
    return out


def _best_plan(inst: Instance, job: Job, outcome: Outcome, request: PlanRequest) -> Plan:
    from pvt_app.optwind.value import score_plan

    best: Plan | None = None
    best_value = -1.0
    for actions in outcome.plans:
        plan = plan_from_actions(inst, actions, job.engine)
        value = score_plan(inst, plan).J
        if value > best_value:
            best, best_value = plan, value
    what = f"{job.engine} ({job.encoding} encoding, goals={job.mode})"
    if best is None:
        detail = f": {outcome.message}" if outcome.message else ""
        steps = f" [{'; '.join(outcome.steps)}]" if outcome.steps else ""
        raise PlanError(f"pddl: {what} found no plan: {outcome.status}{detail}{steps}")
    if request.progress:
        request.progress(best_value, what)
    meta = {**best.meta, "encoding": job.encoding, "clock": job.clock if job.encoding == "discrete" else None,
            "goals": job.mode, "engine_status": outcome.status, "engine_steps": outcome.steps}
    return Plan(best.stops, best.planner, best.instance_hash, meta)


# ---------------------------------------------------------------------------------------
# Reading a plan back


def plan_from_actions(inst: Instance, actions: list[list[Any]], engine: str) -> Plan:
    """Image actions, in time order, become stops; a stop the schedule rules reject is
    dropped (and counted in `meta`), so the plan returned is feasible."""
    views: list[tuple[int, int, int]] = []  # (division, position, face)
    for name, params, _start in sorted(actions, key=lambda a: a[2]):
        if name.startswith("image"):
            views.append((_index(params[2]), _index(params[0]), _index(params[1])))
    stops: list[Stop] = []
    for t, l, p in views:
        node = inst.node_index(t, l)
        if stops and stops[-1].node == node:
            stops[-1] = Stop(node, stops[-1].faces + (p,))
        else:
            stops.append(Stop(node, (p,)))
    kept, dropped = _schedule(inst, stops)
    meta = {"engine": engine, "engine_views": len(views), "dropped_views": dropped}
    return Plan(tuple(kept), planner="pddl", meta=meta)


def _index(name: str) -> int:
    return int(name.lstrip("ltpvkc"))


def _schedule(inst: Instance, stops: list[Stop]) -> tuple[list[Stop], int]:
    """Keep the stops the schedule rules allow, in order; then drop stops from the end until
    the end position (if any) can still be reached in distance and time."""
    position, clock, driven = inst.spec.positions.start, 0.0, 0.0
    kept: list[tuple[Stop, int, float, float]] = []  # stop and the rover's state after it
    dropped = 0
    for stop in stops:
        node = inst.nodes[stop.node]
        arrival = reach(inst, position, clock, driven, node)
        if arrival is None or arrival.slots <= 0:
            dropped += len(stop.faces)
            continue
        faces = stop.faces[: arrival.slots]
        dropped += len(stop.faces) - len(faces)
        position, driven = node.position, driven + arrival.leg_m
        clock = arrival.start_s + len(faces) * node.service_s
        kept.append((Stop(stop.node, faces), position, clock, driven))
    while kept and not can_finish(inst, *kept[-1][1:]):
        dropped += len(kept.pop()[0].faces)
    return [k[0] for k in kept], dropped


# ---------------------------------------------------------------------------------------
# The engine run, in a child process


def call_engine(inst: Instance, job: Job, cancelled: Callable[[], bool] | None) -> Outcome:
    """Run `job` in a child process; kill it (and the engine it runs) once the deadline has
    passed or on cancel, keeping every plan it reported before."""
    if job.deadline_epoch - time.time() <= 0.2:
        return Outcome("timeout", message="no time left")
    payload = json.dumps({"instance": inst.to_json(), "job": asdict(job)})
    cmd = [sys.executable, "-c", "from pvt_planner_pddl import worker_main; worker_main()"]
    with tempfile.TemporaryDirectory(prefix="pvt-pddl-") as scratch:  # engines leave files in their cwd
        return _run_child(cmd, payload, scratch, job, cancelled)


def _run_child(cmd: list[str], payload: str, cwd: str, job: Job, cancelled: Callable[[], bool] | None) -> Outcome:
    proc = subprocess.Popen(cmd, stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, start_new_session=True, cwd=cwd)
    lines: list[str] = []
    errors: list[str] = []
    readers = [threading.Thread(target=_pump, args=(proc.stdout, lines), daemon=True),
               threading.Thread(target=_pump, args=(proc.stderr, errors), daemon=True)]
    for r in readers:
        r.start()
    assert proc.stdin is not None
    proc.stdin.write(payload)
    proc.stdin.close()
    stopped = ""
    while proc.poll() is None:
        if cancelled and cancelled():
            stopped = "cancelled"
        elif time.time() > job.deadline_epoch + GRACE_S:
            stopped = "timeout"
        if stopped:
            _kill(proc)
            break
        time.sleep(0.05)
    for r in readers:
        r.join(timeout=2.0)
    return _outcome(lines, errors, stopped)


def _pump(stream: Any, sink: list[str]) -> None:
    for line in stream:
        sink.append(line)


def _kill(proc: subprocess.Popen[str]) -> None:
    """SIGTERM lets the child stop its engine, which unified-planning starts in a session of
    its own (out of the child's group); SIGKILL on the child's group is the fallback."""
    with contextlib.suppress(ProcessLookupError):
        proc.send_signal(signal.SIGTERM)
    with contextlib.suppress(subprocess.TimeoutExpired):
        proc.wait(timeout=2.0)
    with contextlib.suppress(ProcessLookupError):  # the child leads its own session: this is its group
        os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()


def _outcome(lines: list[str], errors: list[str], stopped: str) -> Outcome:
    records = [json.loads(line[len(MARK):]) for line in lines if line.startswith(MARK)]
    plans = [r["actions"] for r in records if r["kind"] == "plan"]
    steps = [r["text"] for r in records if r["kind"] == "step"]
    final = next((r for r in reversed(records) if r["kind"] == "status"), None)
    if final is not None:
        return Outcome(final["status"], plans, steps, final["message"])
    if stopped:
        return Outcome(stopped, plans, steps, "stopped at the time limit" if stopped == "timeout" else "")
    tail = "".join(errors).strip().splitlines()[-3:]
    return Outcome("error", plans, steps, "engine process died: " + (" / ".join(tail) or "no output"))


def worker_main() -> None:
    """Child process: read an instance and a job on stdin, solve, print marked JSON lines."""
    data = json.loads(sys.stdin.read())
    _guard_engines(float(data["job"]["deadline_epoch"]))
    try:
        _Worker(data).run()
    except Exception as exc:  # reported to the parent, which raises PlanError
        _emit({"kind": "status", "status": "error", "message": f"{type(exc).__name__}: {exc}"})


_ENGINE_PIDS: list[int] = []


def _guard_engines(deadline_epoch: float) -> None:
    """Engines the child starts die with it: on SIGTERM, when the parent is gone, or well
    past the deadline. unified-planning starts each in a new session, so each pid is its
    own process group."""
    popen_init = subprocess.Popen.__init__

    def recording_init(self: subprocess.Popen[Any], *args: Any, **kwargs: Any) -> None:
        popen_init(self, *args, **kwargs)
        _ENGINE_PIDS.append(self.pid)

    subprocess.Popen.__init__ = recording_init  # type: ignore[method-assign]
    signal.signal(signal.SIGTERM, lambda *_: _stop_engines(143))
    parent = os.getppid()

    def watch() -> None:
        while os.getppid() == parent and time.time() < deadline_epoch + 10 * GRACE_S:
            time.sleep(0.2)
        _stop_engines(3)

    threading.Thread(target=watch, daemon=True).start()


def _stop_engines(code: int) -> None:
    for pid in _ENGINE_PIDS:
        with contextlib.suppress(OSError):
            os.killpg(pid, signal.SIGKILL)
        with contextlib.suppress(OSError):
            os.kill(pid, signal.SIGKILL)
    os._exit(code)


def _emit(record: dict[str, Any]) -> None:
    sys.stdout.write(MARK + json.dumps(record) + "\n")
    sys.stdout.flush()


class _Worker:
    """The child's side: encode, pose the goals, call the engine, report each plan."""

    def __init__(self, data: dict[str, Any]) -> None:
        import warnings

        import unified_planning.shortcuts as up
        from unified_planning.engines import PlanGenerationResultStatus

        from pvt_app.optwind.instance import instance_from_dict
        from pvt_planner_pddl.encode import encode, views_of

        warnings.filterwarnings("ignore")
        up.get_environment().credits_stream = None
        self.up, self.Status = up, PlanGenerationResultStatus
        self.inst = instance_from_dict(data["instance"])
        job = data["job"]
        self.job = Job(**{**job, "goals": tuple(tuple(g) for g in job["goals"])})
        self.enc = encode(self.inst, self.job.encoding, self.job.clock, self.job.ticks)
        by_key = {(g.face, g.level): g for g in views_of(self.inst).goals}
        self.goals = [by_key[k] for k in self.job.goals if k in by_key]

    def left(self) -> float:
        return self.job.deadline_epoch - time.time() - 1.0

    def run(self) -> None:
        getattr(self, "_" + self.job.mode)()

    def _oversubscription(self) -> None:
        from pvt_planner_pddl.encode import add_oversubscription

        add_oversubscription(self.enc, self.goals)
        res = self._solve(f"oversubscription[{self.job.engine}]", self.enc.problem)
        self._finish(self._status(res.status), res)

    def _compiled(self) -> None:
        from pvt_planner_pddl.encode import compile_soft_goals

        compile_soft_goals(self.enc, self.inst, self.goals)
        status, found = "no-plan", False
        with self.up.AnytimePlanner(name=ANYTIME_NAME[self.job.engine]) as planner:
            for res in planner.get_solutions(self.enc.problem, timeout=max(1.0, self.left())):
                status = self._status(res.status)
                if res.plan is not None:
                    found = True
                    _emit({"kind": "plan", "actions": _actions(res.plan)})
                    forgone = sum(a.action.name == "forgo" for a in res.plan.actions)
                    _emit({"kind": "step", "text": f"plan forgoing {forgone} of {len(self.goals)} goals"})
                    if not forgone:
                        break  # every goal collected: later plans would only drive less
        _emit({"kind": "status", "status": "solved" if found else status, "message": ""})

    def _grow(self) -> None:
        pb = self.enc.problem
        base = list(pb.goals)
        chosen: list[Any] = []
        queue = list(self.goals)
        # TAMER cannot be stopped by a timeout, so it starts with one goal, not the seed.
        size = 1 if self.job.engine == "tamer" else max(1, self.job.seeded)
        solved_any, status = False, "timeout"
        while queue and self.left() > 1.0:
            batch = queue[:size]
            pb.clear_goals()
            for g in base:
                pb.add_goal(g)
            for g in chosen + batch:
                pb.add_goal(self.enc.goal_facts[g])
            res = self._solve(self.job.engine, pb, timeout=min(self.left(), max(5.0, self.left() / 3)))
            status = self._status(res.status)
            _emit({"kind": "step", "text": f"{len(chosen) + len(batch)} goals: {status}"})
            if status == "solved":
                _emit({"kind": "plan", "actions": _actions(res.plan)})
                solved_any = True
                chosen += batch
                del queue[:size]
                size = max(1, min(2 * size, len(queue)))
            elif status == "error":
                break
            elif size > 1:
                size = max(1, size // 2)
            else:
                dropped = queue.pop(0)
                queue = [g for g in queue if g.face != dropped.face]  # its later levels need it
        self._finish("solved" if solved_any else status if self.goals else "no-plan", None)

    def _solve(self, name: str, problem: Any, timeout: float | None = None) -> Any:
        with _lpg(self.job.random_seed) if name == "lpg" else self.up.OneshotPlanner(name=name) as planner:
            return planner.solve(problem, timeout=max(1.0, timeout if timeout is not None else self.left()))

    def _status(self, status: Any) -> str:
        S = self.Status
        if status in (S.SOLVED_SATISFICING, S.SOLVED_OPTIMALLY):
            return "solved"
        if status == S.TIMEOUT:
            return "timeout"
        if status in (S.UNSOLVABLE_PROVEN, S.UNSOLVABLE_INCOMPLETELY):
            return "no-plan"
        return str(status.name).lower().replace("_", "-")

    def _finish(self, status: str, res: Any) -> None:
        if res is not None and res.plan is not None and status == "solved":
            _emit({"kind": "plan", "actions": _actions(res.plan)})
        log = " ".join(m.message for m in (res.log_messages or [])) if res is not None else ""
        _emit({"kind": "status", "status": status, "message": log[-300:]})


def _lpg(seed: int) -> Any:
    """up-lpg's engine, reading LPG-td's plan lines as it writes them with timed initial
    literals (`0.0003: (MOVE L0 L2) [86.6030])`, one `)` too many), and told that LPG-td
    handles those literals, which up-lpg does not declare."""
    import re
    from pathlib import Path

    from up_lpg.lpg_planner import LPGEngine

    class LpgWithTimedLiterals(LPGEngine):  # type: ignore[misc]
        def _plan_from_file(self, problem: Any, plan_filename: str, get_item_named: Any) -> Any:
            path = Path(plan_filename)
            path.write_text(re.sub(r"\]\)\s*$", "]", path.read_text(), flags=re.M))
            return super()._plan_from_file(problem, plan_filename, get_item_named)

    engine = LpgWithTimedLiterals(**{"-seed": seed})
    engine.skip_checks = True
    return engine


def _actions(plan: Any) -> list[list[Any]]:
    if hasattr(plan, "timed_actions"):
        items = [(float(start), ai) for start, ai, _ in plan.timed_actions]
    else:
        items = [(float(i), ai) for i, ai in enumerate(plan.actions)]
    return [[ai.action.name, [str(p) for p in ai.actual_parameters], start] for start, ai in items]


@hookimpl
def pvt_register_planners(register: Register[PlannerPlugin]) -> None:
    register(PddlPlanner())


@hookimpl
def pvt_register_commands(commands: CommandRegister) -> None:
    from pvt_planner_pddl.export import add_export_pddl_arguments, cmd_export_pddl

    sp = commands.add("export-pddl", cmd_export_pddl, "write the problem as PDDL (domain.pddl + problem.pddl)")
    add_export_pddl_arguments(sp)


class PddlExporter:
    """`pvt export --format pddl -o DIR`: the problem as domain.pddl + problem.pddl."""

    name = "pddl"
    description = "the planning problem as PDDL (domain.pddl + problem.pddl in a folder)"
    suffixes: tuple[str, ...] = ()
    needs_world = False

    def write(self, plan: Plan, instance: Instance, world: object, path: Path) -> list[Path]:
        try:
            from pvt_planner_pddl.export import export_pddl
        except ImportError as exc:
            raise InputError(None, "--format", f"pddl export needs unified-planning "
                             f"(pip install 'pvt[pddl]'): {exc}") from None
        return export_pddl(instance, path)


@hookimpl
def pvt_register_exporters(register: Register[PlanExporter]) -> None:
    register(PddlExporter())
