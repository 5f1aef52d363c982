"""The runner on a real cluster: a scheduler and two workers as separate processes on
127.0.0.1, reached with `--scheduler`; and a worker killed in the middle of a sweep."""

from __future__ import annotations

import contextlib
import io
import json
import os
import signal
import socket
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import pytest

from pvt_app.cli import main

BIN = Path(sys.executable).parent
SWEEP = ["sweep", "simple-pit", "--set", "divisions=2,3,4,5,6,7", "--planners", "greedy,tointrep", "--json"]


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def _start(*argv: str, log: Path) -> subprocess.Popen[bytes]:
    # A session of its own, so the worker's nanny and its child are stopped together.
    return subprocess.Popen([str(BIN / "dask"), *argv], stdout=log.open("wb"), stderr=subprocess.STDOUT,
                            start_new_session=True)


def _stop(proc: subprocess.Popen[bytes]) -> None:
    with contextlib.suppress(ProcessLookupError):
        os.killpg(proc.pid, signal.SIGTERM)
    try:
        proc.wait(timeout=20)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()


@pytest.fixture
def cluster(tmp_path: Path) -> Iterator[tuple[str, list[subprocess.Popen[bytes]]]]:
    """(scheduler address, [worker processes]) — stopped at the end of the test."""
    from distributed import Client

    address = f"tcp://127.0.0.1:{_free_port()}"
    procs = [_start("scheduler", "--host", "127.0.0.1", "--port", address.rsplit(":", 1)[1], "--no-dashboard",
                    log=tmp_path / "scheduler.log")]
    try:
        for k in range(2):
            procs.append(_start("worker", address, "--nthreads", "1", "--host", "127.0.0.1", "--no-dashboard",
                                "--name", f"w{k}", log=tmp_path / f"worker{k}.log"))
        with Client(address, timeout="60s") as client:
            client.wait_for_workers(2, timeout=120)
        yield address, procs[1:]
    finally:
        for proc in reversed(procs):
            _stop(proc)


def _sweep(argv: list[str]) -> dict:
    buffer = io.StringIO()
    with contextlib.redirect_stdout(buffer):
        assert main(argv) == 0
    return json.loads(buffer.getvalue())


def _without_timings(data: dict) -> list[dict]:
    return [{k: v for k, v in p.items() if k not in ("seconds", "plan_seconds")} for p in data["points"]]


@pytest.fixture(scope="module")
def local_result(tmp_path_factory: pytest.TempPathFactory) -> dict:
    return _sweep([*SWEEP, "--workers", "2", "-o", str(tmp_path_factory.mktemp("local"))])


def test_sweep_on_a_running_cluster_gives_the_local_results(cluster, local_result: dict, tmp_path: Path) -> None:
    address, _ = cluster
    remote = _sweep([*SWEEP, "--scheduler", address, "-o", str(tmp_path / "remote")])
    assert len(remote["points"]) == 12
    assert _without_timings(remote) == _without_timings(local_result)


def _wait_until_busy(address: str, name: str, log: Path, sweep: subprocess.Popen[bytes]) -> list[str]:
    """Wait until a result is written and worker `name` is running a sweep point; its keys."""
    from distributed import Client

    deadline = time.monotonic() + 300
    with Client(address, timeout="60s") as client:
        worker = next(a for a, w in client.scheduler_info()["workers"].items() if w["name"] == name)
        while time.monotonic() < deadline and sweep.poll() is None:
            held = [str(k) for k in client.processing().get(worker, ())]
            if held and log.exists() and log.read_text().strip():
                return held
            time.sleep(0.02)
    raise AssertionError("the sweep ended before the worker could be killed with a point in hand")


def test_a_worker_killed_mid_sweep_costs_nothing(cluster, local_result: dict, tmp_path: Path) -> None:
    address, workers = cluster
    out = tmp_path / "killed"
    sweep = subprocess.Popen([str(BIN / "pvt"), *SWEEP, "--scheduler", address, "-o", str(out)],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    log = out / "tasks" / "written.jsonl"
    held = _wait_until_busy(address, "w1", log, sweep)
    done_at_kill = len(log.read_text().splitlines())
    os.killpg(workers[1].pid, signal.SIGKILL)  # the worker and its nanny, without warning
    stdout, stderr = sweep.communicate(timeout=600)
    assert sweep.returncode == 0, stderr.decode()
    assert 0 < done_at_kill < 12  # the kill came in the middle of the sweep,
    assert held  # with a point on the killed worker, which Dask then ran on the other one
    keys = [json.loads(line)["key"] for line in log.read_text().splitlines()]
    assert len(keys) == 12 and len(set(keys)) == 12  # every point written, none twice
    assert set(held) <= set(keys)  # the points the killed worker held were finished elsewhere
    assert not list((out / "tasks").glob("*.tmp")) and not list((out / "tasks").glob(".*"))  # no half file
    for key in keys:
        json.loads((out / "tasks" / f"{key}.json").read_text())
    assert _without_timings(json.loads(stdout)) == _without_timings(local_result)


def test_an_unreachable_scheduler_is_one_line_and_exit_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    address = f"tcp://127.0.0.1:{_free_port()}"  # nothing listens there
    assert main(["sweep", "simple-pit", "--planners", "greedy", "--scheduler", address, "-o", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    assert err.startswith(f"pvt: error: --scheduler: cannot reach a Dask scheduler at {address} within 10 s")


def test_ctrl_c_stops_the_cluster_and_keeps_what_is_done(local_result: dict, tmp_path: Path) -> None:
    import psutil

    out = tmp_path / "interrupted"
    argv = [str(BIN / "pvt"), *SWEEP, "--workers", "1", "-o", str(out)]
    sweep = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    log = out / "tasks" / "written.jsonl"
    deadline = time.monotonic() + 300
    while not (log.exists() and log.read_text().strip()) and time.monotonic() < deadline:
        assert sweep.poll() is None, sweep.communicate()[1].decode()
        time.sleep(0.05)
    workers = psutil.Process(sweep.pid).children(recursive=True)
    assert workers  # the local cluster's worker process (and its nanny)
    sweep.send_signal(signal.SIGINT)
    _, stderr = sweep.communicate(timeout=120)
    assert sweep.returncode == 130, stderr.decode()
    assert "finished results are kept" in stderr.decode() and "Traceback" not in stderr.decode()
    _, alive = psutil.wait_procs(workers, timeout=30)
    assert not alive  # the cluster went with the command
    kept = [json.loads(line)["key"] for line in log.read_text().splitlines()]
    assert 0 < len(kept) < 12
    resumed = subprocess.run(argv, capture_output=True, timeout=600)
    assert resumed.returncode == 0, resumed.stderr.decode()
    keys = [json.loads(line)["key"] for line in log.read_text().splitlines()]
    assert keys[:len(kept)] == kept and len(keys) == len(set(keys)) == 12  # only the rest was computed
    assert _without_timings(json.loads(resumed.stdout)) == _without_timings(local_result)
