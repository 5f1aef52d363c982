"""One cluster for the several fan-outs of a command: started once, on first need, and
never when every result is kept."""

from __future__ import annotations

import contextlib
import os
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

import pvt_app.tasks.runner as runner
from pvt_app.tasks.runner import ResultStore, RunnerOptions, SharedCluster, Task, run_tasks


def worker_pid(n: int) -> dict[str, int]:
    return {"n": n, "pid": os.getpid()}


@pytest.fixture
def started(monkeypatch: pytest.MonkeyPatch) -> list[int]:
    """Counts the clusters started (each `dask_client` entered)."""
    real, count = runner.dask_client, []

    @contextlib.contextmanager
    def counted(options: RunnerOptions) -> Iterator[Any]:
        count.append(1)
        with real(options) as client:
            yield client

    monkeypatch.setattr(runner, "dask_client", counted)
    return count


def test_the_steps_of_a_command_share_one_cluster_and_its_workers(tmp_path: Path, started: list[int]) -> None:
    store, options = ResultStore(tmp_path), RunnerOptions(workers=1, quiet=True)
    with SharedCluster(options) as cluster:
        first = run_tasks([Task("a-1", worker_pid, (1,))], store, options, "first", cluster=cluster)
        second = run_tasks([Task("b-1", worker_pid, (2,), priority=5)], store, options, "second", cluster=cluster)
    assert started == [1]
    assert first[0]["pid"] == second[0]["pid"] != os.getpid()  # the same worker process ran both


def test_a_cluster_is_started_only_when_a_task_must_run(tmp_path: Path, started: list[int]) -> None:
    store, options = ResultStore(tmp_path), RunnerOptions(workers=1, quiet=True)
    store.put("a-1", {"n": 1, "pid": 0})
    with SharedCluster(options) as cluster:
        assert run_tasks([Task("a-1", worker_pid, (1,))], store, options, "kept", cluster=cluster) == [{"n": 1, "pid": 0}]
    assert started == []


def test_without_a_shared_cluster_each_call_starts_its_own(tmp_path: Path, started: list[int]) -> None:
    store, options = ResultStore(tmp_path), RunnerOptions(workers=1, quiet=True)
    run_tasks([Task("a-1", worker_pid, (1,))], store, options, "first")
    run_tasks([Task("b-1", worker_pid, (2,))], store, options, "second")
    assert started == [1, 1]
