"""Runs one planner job at a time in a worker, with a progress bar and a cancel."""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

from textual.app import ComposeResult
from textual.containers import Vertical
from textual.message import Message
from textual.widgets import ProgressBar, Static

from pvt_app.planning.job import JobOutcome, PlanJob, run_job
from pvt_app.tui.texts import outcome_line, progress_line


class JobControl(Vertical):
    """`start(job, label, purpose)`; posts `PlanFinished` when the job ends, however it ends."""

    @dataclass
    class PlanFinished(Message):
        outcome: JobOutcome
        label: str
        purpose: str
        job: PlanJob

    @dataclass
    class PlanProgressed(Message):
        value: float
        text: str

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self._cancel = False
        self.running: str | None = None
        self._started = 0.0
        self._limit: float | None = None

    def compose(self) -> ComposeResult:
        yield ProgressBar(total=100, show_eta=False, id="job-progress")
        yield Static("No planner running.", id="job-status")

    def start(self, job: PlanJob, label: str, purpose: str = "plan") -> bool:
        if self.running:
            self.app.notify(f"{self.running} is still running; cancel it first (c)", severity="warning")
            return False
        self._cancel, self.running, self._started = False, label, time.perf_counter()
        self._limit = job.time_limit_s
        bar = self.query_one(ProgressBar)
        bar.update(total=job.time_limit_s, progress=0)
        self._status(f"running {label}…")
        self.run_worker(lambda: self._work(job, label, purpose), thread=True, exclusive=True, group="planner")
        self._ticker = self.set_interval(0.25, self._tick)
        return True

    def cancel(self) -> bool:
        if not self.running:
            return False
        self._cancel = True
        self._status(f"cancelling {self.running}…")
        return True

    def _work(self, job: PlanJob, label: str, purpose: str) -> None:
        last = [0.0]

        def progress(value: float, text: str) -> None:
            now = time.perf_counter()
            if now - last[0] > 0.1:
                last[0] = now
                self.post_message(self.PlanProgressed(value, text))

        mode = getattr(self.app, "planner_mode", "process")
        grace = getattr(self.app, "cancel_grace_s", 3.0)
        outcome = run_job(job, mode=mode, progress=progress, cancelled=lambda: self._cancel, grace_s=grace)
        self.post_message(self.PlanFinished(outcome, label, purpose, job))

    def _tick(self) -> None:
        if self.running and self._limit:
            self.query_one(ProgressBar).update(progress=min(self._limit, time.perf_counter() - self._started))

    def on_job_control_plan_progressed(self, event: PlanProgressed) -> None:
        if self.running and not self._cancel:
            self._status(progress_line(self.running, event.value, event.text))

    def on_job_control_plan_finished(self, event: PlanFinished) -> None:
        # Runs first (on this widget), then the message bubbles to the screen.
        self.running = None
        self._ticker.stop()
        bar = self.query_one(ProgressBar)
        bar.update(total=100, progress=100 if event.outcome.status == "done" else 0)
        o = event.outcome
        self._status(f"{event.label}: {outcome_line(o.status, o.message, o.seconds, event.job.time_limit_s)}")

    def _status(self, text: str) -> None:
        self.query_one("#job-status", Static).update(text)
