"""The one task runner (DESIGN §12): whatever fans out is a list of pure tasks submitted to
dask.distributed.

By default the command starts a `LocalCluster` sized to the machine — worker processes, one
thread each, the machine's memory split between them, listening on 127.0.0.1 only — and
stops it when it is done. `--scheduler tcp://HOST:PORT` (or `PVT_DASK_SCHEDULER`) uses a
running cluster instead; its workers need pvt installed and nothing else, since a task
carries its inputs (file contents, plan, options, seed).

Each finished task's result is kept in a `ResultStore` under the output directory, written
atomically by this process (never by a worker), so a rerun of the same command skips what
is done, a worker lost mid-task only costs that task (Dask runs it again elsewhere), and
Ctrl-C stops the cluster with every finished result intact.
"""

from __future__ import annotations

import argparse
import contextlib
import hashlib
import json
import os
import sys
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TextIO

from pvt_app.errors import InputError
from pvt_app.files.atomic import write_json_atomic

SCHEDULER_ENV = "PVT_DASK_SCHEDULER"
CONNECT_TIMEOUT_S = 10
#: Thread pools of the numeric libraries a task may use: one thread each, so that a worker
#: is one core and the cluster's size says how many cores a command takes.
ONE_THREAD_ENV = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1",
                  "NUMEXPR_NUM_THREADS": "1", "OPENCV_FOR_THREADS_NUM": "1"}


@dataclass(frozen=True)
class RunnerOptions:
    """Where tasks run: `scheduler` (an address) or a LocalCluster of `workers` processes."""

    scheduler: str | None = None
    workers: int | None = None
    dashboard: bool = False
    quiet: bool = False

    @classmethod
    def from_args(cls, args: argparse.Namespace) -> RunnerOptions:
        scheduler = getattr(args, "scheduler", None) or os.environ.get(SCHEDULER_ENV) or None
        workers = getattr(args, "workers", None)
        if workers is not None and workers < 1:
            raise InputError(None, "--workers", f"expected at least 1, got {workers}")
        if scheduler and not scheduler.startswith(("tcp://", "tls://", "inproc://", "ucx://")):
            raise InputError(None, "--scheduler", f"expected an address such as tcp://HOST:8786, got {scheduler!r}")
        return cls(scheduler, workers, bool(getattr(args, "dashboard", False)), bool(getattr(args, "json", False)))


def add_runner_arguments(p: argparse.ArgumentParser) -> None:
    """The flags every fanning-out command takes."""
    g = p.add_argument_group("task runner (dask.distributed)")
    g.add_argument("--scheduler", metavar="ADDRESS",
                   help=f"a running Dask scheduler, tcp://HOST:PORT (default: ${SCHEDULER_ENV}, else a local cluster)")
    g.add_argument("--workers", type=int, metavar="N",
                   help="local cluster: worker processes, one thread each (default: one per core)")
    g.add_argument("--dashboard", action="store_true",
                   help="local cluster: serve Dask's dashboard on 127.0.0.1 and print its address")


@dataclass(frozen=True)
class Task:
    """One pure task: `fn(*args)` returns a small JSON-able dict. `key` is the content hash
    of everything the result depends on, so equal inputs share one result."""

    key: str
    fn: Callable[..., dict[str, Any]]
    args: tuple[Any, ...] = field(default=())
    label: str = ""
    #: Higher runs first when workers are busy: give long tasks a higher one, so that the
    #: last task to finish is not a long one started late.
    priority: int = 0


def task_key(kind: str, *parts: Any) -> str:
    """A stable key for a task of `kind` from JSON-able parts (hashes, options, seeds)."""
    text = json.dumps([kind, *parts], sort_keys=True, default=str)
    return f"{kind}-{hashlib.sha256(text.encode()).hexdigest()[:20]}"


class ResultStore:
    """Finished task results, one JSON file each under `root`; `written.jsonl` logs every
    write (one line per key, so a test can show nothing was written twice)."""

    def __init__(self, root: str | Path) -> None:
        self.root = Path(root)

    def path(self, key: str) -> Path:
        return self.root / f"{key}.json"

    def get(self, key: str) -> dict[str, Any] | None:
        try:
            data = json.loads(self.path(key).read_text())
        except (FileNotFoundError, json.JSONDecodeError):
            return None  # not done (an atomic write leaves no half file; a stray one is redone)
        return data if isinstance(data, dict) else None

    def put(self, key: str, result: dict[str, Any]) -> None:
        # The result file and its log line go together: a Ctrl-C between the two would leave
        # a result the log does not name.
        with _ctrl_c_held_back():
            write_json_atomic(self.path(key), result)
            with open(self.root / "written.jsonl", "a") as log:
                log.write(json.dumps({"key": key, "at": time.time()}) + "\n")


@contextlib.contextmanager
def _ctrl_c_held_back() -> Iterator[None]:
    """A Ctrl-C during the block takes effect when the block is done (main thread only:
    elsewhere no signal handler runs anyway)."""
    import signal
    import threading

    if threading.current_thread() is not threading.main_thread():
        yield
        return
    hits: list[int] = []
    previous = signal.signal(signal.SIGINT, lambda signum, _frame: hits.append(signum))
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)
    if hits and callable(previous):
        previous(signal.SIGINT, None)  # the default handler raises KeyboardInterrupt here


class Progress:
    """`done/total, elapsed, ETA` on stderr, at most once a second (and at the end)."""

    def __init__(self, what: str, total: int, done: int = 0, quiet: bool = False, stream: TextIO | None = None) -> None:
        self.what, self.total, self.done, self.quiet = what, total, done, quiet
        self.stream = stream or sys.stderr
        self.started = time.perf_counter()
        self.resumed = done
        self.last = 0.0

    def advance(self, label: str = "") -> None:
        self.done += 1
        now = time.perf_counter()
        if not self.quiet and (now - self.last >= 1.0 or self.done == self.total):
            self.last = now
            print(self.line(label), file=self.stream, flush=True)

    def line(self, label: str = "") -> str:
        elapsed = time.perf_counter() - self.started
        ran = self.done - self.resumed
        left = self.total - self.done
        eta = f"ETA {_clock(elapsed / ran * left)}" if ran and left else ("done" if not left else "ETA ?")
        tail = f"  ({label})" if label else ""
        return f"{self.what}: {self.done}/{self.total} done, {_clock(elapsed)} elapsed, {eta}{tail}"


def _clock(seconds: float) -> str:
    m, s = divmod(int(round(seconds)), 60)
    h, m = divmod(m, 60)
    return f"{h}:{m:02d}:{s:02d}" if h else f"{m}:{s:02d}"


def pinned(fn: Callable[..., Any], *args: Any) -> Any:
    """Run `fn(*args)` in a worker with the numeric libraries held to one thread."""
    pin_threads()
    return fn(*args)


def pin_threads() -> None:
    """One thread for OpenMP/BLAS (through the environment, for libraries loaded from now
    on and for child processes) and for OpenCV (its own setting)."""
    os.environ.update(ONE_THREAD_ENV)
    with contextlib.suppress(ImportError):
        import cv2

        cv2.setNumThreads(1)


@contextlib.contextmanager
def dask_client(options: RunnerOptions) -> Iterator[Any]:
    """A Client on the named scheduler, or on a LocalCluster this command starts and stops."""
    import logging

    from distributed import Client, LocalCluster

    if options.scheduler:
        try:
            client = Client(options.scheduler, timeout=f"{CONNECT_TIMEOUT_S}s")
        except OSError as exc:  # refused, unreachable or timed out
            raise InputError(None, "--scheduler", f"cannot reach a Dask scheduler at {options.scheduler} "
                             f"within {CONNECT_TIMEOUT_S} s ({type(exc).__name__})") from None
        with client:
            yield client
        return
    workers = options.workers or os.cpu_count() or 1
    dashboard = _dashboard_address(options)
    with (_worker_environment(),
          LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, memory_limit="auto",
                       host="127.0.0.1", dashboard_address=dashboard, silence_logs=logging.CRITICAL,
                       # The scheduler serves health and metrics over HTTP even without the
                       # dashboard: on 127.0.0.1 too, at a free port.
                       scheduler_kwargs=None if dashboard else {"dashboard_address": "127.0.0.1:0"}) as cluster,
          Client(cluster) as client):
        if dashboard and not options.quiet:
            print(f"dask dashboard: {client.dashboard_link}", file=sys.stderr)
        yield client


def _dashboard_address(options: RunnerOptions) -> str | None:
    if not options.dashboard:
        return None
    import importlib.util

    if importlib.util.find_spec("bokeh") is None:  # Dask serves its dashboard with bokeh
        print("dask dashboard unavailable: it needs bokeh (pip install bokeh)", file=sys.stderr)
        return None
    return "127.0.0.1:0"


@contextlib.contextmanager
def _worker_environment() -> Iterator[None]:
    """Worker processes start with one thread per numeric library (Dask's nanny passes
    `distributed.nanny.pre-spawn-environ` to each worker before it imports anything)."""
    import dask

    with dask.config.set({"distributed.nanny.pre-spawn-environ": {**ONE_THREAD_ENV, "MALLOC_TRIM_THRESHOLD_": 65536}}):
        yield


class SharedCluster:
    """One cluster held open across a command: for its several fan-outs
    (`run_tasks(..., cluster=)`), so that the workers start and import once, and for tasks
    whose results come back in memory (`share`, `submit`: the pictures of a simulated run)
    rather than into a result store. It starts when a first task must run (a rerun that
    finds every result kept starts none) and stops at `close` or the end of its `with`."""

    def __init__(self, options: RunnerOptions) -> None:
        self.options = options
        self._stack = contextlib.ExitStack()
        self._client: Any = None

    def client(self) -> Any:
        if self._client is None:
            self._client = self._stack.enter_context(dask_client(self.options))
        return self._client

    def share(self, value: Any) -> Any:
        """`value` sent once to every worker; pass what this returns to `submit`."""
        return self.client().scatter(value, broadcast=True, hash=False)

    def submit(self, fn: Callable[..., Any], *args: Any) -> Any:
        """A future of `fn(*args)`, run pinned to one thread."""
        return self.client().submit(pinned, fn, *args, pure=False)

    def close(self) -> None:
        self._stack.close()
        self._client = None

    def __enter__(self) -> SharedCluster:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class Interrupted(SystemExit):
    """Ctrl-C during a fan-out: the cluster is stopped, finished results are kept."""


def run_tasks(tasks: Sequence[Task], store: ResultStore, options: RunnerOptions, what: str,
              describe: Callable[[dict[str, Any]], str] | None = None,
              cluster: SharedCluster | None = None) -> list[dict[str, Any]]:
    """Results of `tasks` in order: from the store where done, else computed on the cluster
    (`cluster`'s, else one started for this call) and stored as each finishes
    (`describe(result)` names it in the progress line, else the task's label). A task that
    raises stops the run (its error is raised here); results finished before it stay in
    the store."""
    results: dict[str, dict[str, Any]] = {}
    for t in tasks:
        found = store.get(t.key)
        if found is not None:
            results[t.key] = found
    todo = list({t.key: t for t in tasks if t.key not in results}.values())
    progress = Progress(what, len({t.key for t in tasks}), len(results), options.quiet)
    if todo:
        try:
            _compute(todo, store, options, results, progress, describe, cluster)
        except KeyboardInterrupt:
            print(f"{what}: interrupted with {progress.done}/{progress.total} done; finished results are kept "
                  f"in {store.root} and a rerun resumes from them", file=sys.stderr)
            raise Interrupted(130) from None
    return [results[t.key] for t in tasks]


def _compute(todo: list[Task], store: ResultStore, options: RunnerOptions, results: dict[str, dict[str, Any]],
             progress: Progress, describe: Callable[[dict[str, Any]], str] | None,
             cluster: SharedCluster | None) -> None:
    from distributed import as_completed

    labels = {t.key: t.label for t in todo}
    with contextlib.nullcontext(cluster.client()) if cluster else dask_client(options) as client:
        futures = [client.submit(pinned, t.fn, *t.args, key=t.key, pure=False, priority=t.priority) for t in todo]
        try:
            for future in as_completed(futures):
                result = future.result()  # a task's own error is raised here, with its message
                store.put(future.key, result)
                results[future.key] = result
                progress.advance(describe(result) if describe else labels.get(future.key, ""))
        finally:
            client.cancel([f for f in futures if not f.done()])
