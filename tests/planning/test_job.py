"""Planner jobs: a failure, a cancel and a hard stop each end in an outcome that says so."""

from __future__ import annotations

import threading
import time

import pytest

from pvt_app.planning.job import PlanJob, run_job
from pvt_app.planning.run import parse_spec
from pvt_app.plugins import PluginHost
from pvt_app.testing import chord_distances, grid_instance
from tests.tui.planners import PLUGIN


@pytest.fixture(scope="module")
def host():
    return PluginHost(extra=(PLUGIN,))


@pytest.fixture(scope="module")
def inst():
    view = [[(5.0, 0.0), None], [None, (5.0, 0.0)]]
    sun = [[(50.0, 0.0), (50.0, 0.0)]]
    return grid_instance(view, sun, chord_distances([0, 90], 10.0))


def job(name, inst, host):
    spec, _ = parse_spec(name, host)
    return PlanJob(spec, inst, host, time_limit_s=5)


@pytest.mark.parametrize("mode", ["process", "thread"])
def test_done(mode, inst, host):
    out = run_job(job("greedy", inst, host), mode=mode)
    assert out.status == "done" and out.plan is not None and out.plan.n_views == 2


@pytest.mark.parametrize("mode", ["process", "thread"])
def test_a_raising_planner_fails_with_its_message(mode, inst, host):
    out = run_job(job("exploding:message=kaput", inst, host), mode=mode)
    assert out.status == "failed" and out.plan is None
    assert "exploding" in out.message and "RuntimeError: kaput" in out.message


@pytest.mark.parametrize("mode", ["process", "thread"])
def test_cancel_keeps_the_best_plan(mode, inst, host):
    flag = threading.Event()
    threading.Timer(0.3, flag.set).start()
    seen = []
    out = run_job(job("patient", inst, host), mode=mode, cancelled=flag.is_set,
                  progress=lambda v, t: seen.append(t))
    assert out.status == "cancelled" and out.plan is not None and len(out.plan.stops) == 1
    assert "kept the best plan" in out.message and "thinking" in seen


def test_a_planner_that_ignores_the_cancel_is_stopped_hard(inst, host):
    clock = time.perf_counter()
    out = run_job(job("stubborn", inst, host), mode="process", cancelled=lambda: True, grace_s=0.5)
    assert out.status == "cancelled" and out.plan is None and "stopped hard" in out.message
    assert time.perf_counter() - clock < 10
