"""Run a planner as a cancellable job: in a forked subprocess (hard cancel, no GIL contention
with the caller) or in the caller's thread (cooperative cancel only).

Cancelling first asks the planner to stop (PlanRequest.cancelled) and keeps the best plan it
returns; a subprocess planner that has not returned `grace_s` seconds later is terminated.
Core code: no Textual here, so the CLI and benchmarks can use it too.
"""

from __future__ import annotations

import contextlib
import multiprocessing
import os
import queue
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Literal

from pvt_app.errors import InputError, PlanError
from pvt_app.optwind.instance import Instance
from pvt_app.optwind.plan import Plan, Stop
from pvt_app.planning.run import PlannerSpec, run_planner
from pvt_app.plugins import PluginHost

Status = Literal["done", "cancelled", "failed"]
Progress = Callable[[float, str], None]
PROGRESS_EVERY_S = 0.05
CHILD_NICENESS = 5  # the planner process runs a little below the app's priority


@dataclass(frozen=True)
class JobOutcome:
    """What became of a planner run. `plan` is None when it failed or was stopped hard."""

    status: Status
    plan: Plan | None
    seconds: float
    message: str


@dataclass(frozen=True)
class PlanJob:
    spec: PlannerSpec
    instance: Instance
    host: PluginHost | None = None
    seed: int = 0
    time_limit_s: float | None = None
    locked: tuple[Stop, ...] = ()


def default_mode() -> str:
    """'process' where fork exists (Linux), else 'thread'."""
    return "process" if sys.platform.startswith("linux") else "thread"


def run_job(job: PlanJob, *, mode: str = "process", progress: Progress | None = None,
            cancelled: Callable[[], bool] | None = None, grace_s: float = 3.0) -> JobOutcome:
    if mode == "thread":
        return _in_thread(job, progress, cancelled)
    if mode != "process":
        raise ValueError(f"mode: expected 'process' or 'thread', got {mode!r}")
    return _in_process(job, progress, cancelled, grace_s)


def _plan(job: PlanJob, progress: Progress | None, cancelled: Callable[[], bool] | None) -> tuple[Plan, float]:
    result = run_planner(job.spec, job.instance, seed=job.seed, time_limit_s=job.time_limit_s,
                         locked=job.locked, progress=progress, cancelled=cancelled, host=job.host)
    return result.plan, result.seconds


def _failure_text(exc: BaseException) -> str:
    if isinstance(exc, InputError):
        return exc.message
    if isinstance(exc, PlanError):
        return str(exc)
    return f"{type(exc).__name__}: {exc}"


def _in_thread(job: PlanJob, progress: Progress | None, cancelled: Callable[[], bool] | None) -> JobOutcome:
    clock = time.perf_counter()
    try:
        plan, seconds = _plan(job, progress, cancelled)
    except Exception as exc:  # a failing plugin must leave the caller's session usable
        return JobOutcome("failed", None, time.perf_counter() - clock, _failure_text(exc))
    if cancelled is not None and cancelled():
        return JobOutcome("cancelled", plan, seconds, f"cancelled after {seconds:.1f} s; kept the best plan so far")
    return JobOutcome("done", plan, seconds, f"finished in {seconds:.2f} s")


def _child(job: PlanJob, out: Any, stop: Any) -> None:
    # Yield the CPU to the caller (the app answering keys) when cores are scarce.
    with contextlib.suppress(OSError):
        os.nice(CHILD_NICENESS)
    last = [0.0]

    def progress(value: float, text: str) -> None:
        now = time.perf_counter()
        if now - last[0] >= PROGRESS_EVERY_S:
            last[0] = now
            out.put(("progress", float(value), str(text)))

    try:
        plan, seconds = _plan(job, progress, stop.is_set)
    except Exception as exc:
        out.put(("failed", _failure_text(exc)))
    else:
        out.put(("done", plan, seconds))


def _in_process(job: PlanJob, progress: Progress | None, cancelled: Callable[[], bool] | None,
                grace_s: float) -> JobOutcome:
    ctx = multiprocessing.get_context("fork")
    out, stop = ctx.Queue(), ctx.Event()
    proc = ctx.Process(target=_child, args=(job, out, stop), daemon=True)
    clock = time.perf_counter()
    proc.start()
    asked_at: float | None = None
    try:
        while True:
            try:
                msg = out.get(timeout=0.02)
            except queue.Empty:
                msg = None
            if msg is not None and msg[0] == "progress":
                if progress:
                    progress(msg[1], msg[2])
                continue
            if msg is not None:
                return _finished(msg, asked_at is not None, time.perf_counter() - clock)
            if asked_at is None and cancelled is not None and cancelled():
                stop.set()
                asked_at = time.perf_counter()
            if asked_at is not None and time.perf_counter() - asked_at > grace_s:
                return JobOutcome("cancelled", None, time.perf_counter() - clock,
                                  f"stopped hard: the planner did not return within {grace_s:g} s of the cancel")
            if not proc.is_alive() and out.empty():
                return JobOutcome("failed", None, time.perf_counter() - clock,
                                  f"the planner process died (exit code {proc.exitcode})")
    finally:
        if proc.is_alive():
            proc.terminate()
        proc.join(timeout=2.0)
        out.close()


def _finished(msg: tuple[Any, ...], was_cancelled: bool, elapsed: float) -> JobOutcome:
    if msg[0] == "failed":
        return JobOutcome("failed", None, elapsed, msg[1])
    plan, seconds = msg[1], msg[2]
    if was_cancelled:
        return JobOutcome("cancelled", plan, seconds, f"cancelled after {seconds:.1f} s; kept the best plan so far")
    return JobOutcome("done", plan, seconds, f"finished in {seconds:.2f} s")
