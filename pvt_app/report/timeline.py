"""Rehearse the rover day: a plan's score turned into a timeline of drive and image events.

Pure core (no Textual): the app steps through it, the CLI and tests read it. Every number
comes from `score_plan` (value, reasons, clock, odometer) and the World (sun, positions);
nothing is scored a second time here.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, replace
from datetime import UTC, datetime, timedelta
from pathlib import Path
from typing import Literal, TypedDict

import numpy as np

from pvt_app.errors import InputError
from pvt_app.optwind.instance import Instance
from pvt_app.optwind.plan import Plan
from pvt_app.optwind.value import PlanScore

EventKind = Literal["start", "drive", "wait", "image", "stop", "end"]
EARNING = ("first view", "stereo pair")


@dataclass(frozen=True)
class RehearsalEvent:
    """One step of the day. Times are mission seconds; `stop` indexes the plan's stops.

    `outcome` is "first view", "stereo pair" or "nothing" for an image; `reason` says why
    (the scorer's reason). Cumulative values are percentages of J_max after this event.
    """

    kind: EventKind
    t_start_s: float
    t_end_s: float
    position: int
    stop: int | None = None
    from_position: int | None = None
    face: int | None = None
    leg_m: float = 0.0
    earned: float = 0.0
    expected: float = 0.0
    outcome: str = ""
    reason: str = ""
    driven_m: float = 0.0
    cumulative_value_pct: float = 0.0
    cumulative_expected_pct: float = 0.0

    @property
    def summary(self) -> str:
        """One line for a timeline list."""
        if self.kind == "drive":
            return f"drive {self.from_position} → {self.position} ({self.leg_m:.0f} m)"
        if self.kind == "wait":
            return f"wait at {self.position} for the window"
        if self.kind == "image":
            return f"image face {self.face}: {self.outcome}" + (
                f" ({self.reason})" if self.outcome == "nothing" else "")
        if self.kind == "stop":
            return f"stop {self.stop} at {self.position}: no images"
        return "start of the day" if self.kind == "start" else "end of the day"


@dataclass(frozen=True)
class Timeline:
    """The events of one plan, in time order, with the sun at each event's start."""

    events: tuple[RehearsalEvent, ...]
    sun_az_deg: np.ndarray
    sun_el_deg: np.ndarray
    mission_start_utc: datetime | None

    def __len__(self) -> int:
        return len(self.events)

    def utc(self, t_s: float) -> datetime | None:
        """UTC at mission time `t_s`, when the site gives a start date."""
        return None if self.mission_start_utc is None else self.mission_start_utc + timedelta(seconds=t_s)

    def index_at(self, t_s: float) -> int:
        """The last event that starts at or before mission time `t_s` (0 before the first)."""
        starts = np.array([e.t_start_s for e in self.events])
        return max(0, int(np.searchsorted(starts, t_s, side="right")) - 1)

    def last_event_of_stop(self, stop: int) -> int:
        return max(i for i, e in enumerate(self.events) if e.stop == stop)


def build_timeline(world, inst: Instance, plan: Plan, score: PlanScore) -> Timeline:  # type: ignore[no-untyped-def]
    """Events for `plan` as scored by `score`; the sun from the World's own sun model."""
    events = _events(inst, plan, score)
    times = np.array([e.t_start_s for e in events])
    sun = world.loaded.sun_plugin.directions(world.loaded.sun_config, world.site, times)
    az, el = sun_az_el(np.asarray(sun, float))
    return Timeline(tuple(events), az, el, mission_start(world.site))


def sun_az_el(sun: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Azimuth (clockwise from north) and elevation, degrees, of ENU directions [N, 3]."""
    sun = sun / np.linalg.norm(sun, axis=1, keepdims=True)
    az = np.mod(np.degrees(np.arctan2(sun[:, 0], sun[:, 1])), 360.0)
    el = np.degrees(np.arcsin(np.clip(sun[:, 2], -1.0, 1.0)))
    return az, el


def mission_start(site) -> datetime | None:  # type: ignore[no-untyped-def]
    """The site's `mission.start` as an aware UTC datetime, or None."""
    if not site.mission.start:
        return None
    try:
        start = datetime.fromisoformat(site.mission.start.replace("Z", "+00:00"))
    except ValueError:
        raise InputError(None, "mission.start", f"expected an ISO-8601 UTC time, got {site.mission.start!r}") from None
    # The schema documents the start as UTC: a time without an offset is UTC.
    return start.astimezone(UTC) if start.tzinfo else start.replace(tzinfo=UTC)


def _events(inst: Instance, plan: Plan, score: PlanScore) -> list[RehearsalEvent]:
    jm = score.J_max
    pct = (lambda x: 100.0 * x / jm) if jm > 0 else (lambda x: 0.0)
    here = inst.spec.positions.start
    events = [RehearsalEvent("start", 0.0, 0.0, here)]
    earned = expected = 0.0
    clock = 0.0
    for k, (stop, s) in enumerate(zip(plan.stops, score.stops)):
        if s.position != here or s.leg_m > 0:
            events.append(RehearsalEvent("drive", clock, s.arrival_s, s.position, from_position=here,
                                         leg_m=s.leg_m, cumulative_value_pct=pct(earned),
                                         cumulative_expected_pct=pct(expected), stop=k, driven_m=s.driven_m))
        if s.start_s > s.arrival_s + 1e-9:
            events.append(RehearsalEvent("wait", s.arrival_s, s.start_s, s.position,
                                         cumulative_value_pct=pct(earned),
                                         cumulative_expected_pct=pct(expected), stop=k, driven_m=s.driven_m))
        service = inst.nodes[stop.node].service_s
        for v in s.views:
            earned += v.earned
            expected += v.expected
            events.append(RehearsalEvent(
                "image", v.start_s, v.start_s + service, s.position, face=v.face, earned=v.earned,
                expected=v.expected, outcome=v.reason if v.earned > 0 else "nothing", reason=v.reason,
                cumulative_value_pct=pct(earned), cumulative_expected_pct=pct(expected),
                stop=k, driven_m=s.driven_m))
        if not s.views:
            events.append(RehearsalEvent("stop", s.start_s, s.depart_s, s.position,
                                         cumulative_value_pct=pct(earned),
                                         cumulative_expected_pct=pct(expected), stop=k, driven_m=s.driven_m))
        # The scorer's running total is the reference: pin the stop's last event to it.
        last = events[-1]
        events[-1] = _with_totals(last, s.cumulative_value_pct, s.cumulative_expected_pct)
        here, clock = s.position, s.depart_s
    return events + _final(inst, score, here, clock)


def _with_totals(e: RehearsalEvent, value_pct: float, expected_pct: float) -> RehearsalEvent:
    return replace(e, cumulative_value_pct=value_pct, cumulative_expected_pct=expected_pct)


class _Totals(TypedDict):
    """The day's totals that the closing events carry (percent of J_max, metres)."""

    cumulative_value_pct: float
    cumulative_expected_pct: float
    driven_m: float


def _final(inst: Instance, score: PlanScore, here: int, clock: float) -> list[RehearsalEvent]:
    out: list[RehearsalEvent] = []
    end = inst.spec.positions.end
    totals = _Totals(cumulative_value_pct=score.value_pct, cumulative_expected_pct=score.expected_value_pct,
                     driven_m=score.path_length_m)
    if end is not None and end != here:
        leg = float(inst.dist[here, end])
        arrive = clock + leg / inst.v_eff
        out.append(RehearsalEvent("drive", clock, arrive, end, from_position=here, leg_m=leg, **totals))
        clock, here = arrive, end
    out.append(RehearsalEvent("end", clock, clock, here, **totals))
    return out


# ---------------------------------------------------------------------------------------
# Pictures from a simulated-rover run directory


def load_captures(run_dir: str | Path) -> dict[tuple[int, int], Path]:
    """(stop, face) → image file, from a run directory's `capture.jsonl`.

    Lines other than `{"event": "capture", ...}` are skipped; a malformed line is an
    InputError naming the file and line.
    """
    run_dir = Path(run_dir)
    log = run_dir / "capture.jsonl"
    if not log.is_file():
        raise InputError(run_dir, "capture.jsonl", "expected a simulated-rover run directory with capture.jsonl")
    out: dict[tuple[int, int], Path] = {}
    from pvt_app.boundary import read_text
    from pvt_app.rover.runstate import inside

    for n, line in enumerate(read_text(log).splitlines(), 1):
        if not line.strip():
            continue
        try:
            rec = json.loads(line)
        except json.JSONDecodeError as exc:
            raise InputError(log, f"line {n}", f"expected a JSON object ({exc.msg})") from None
        if not isinstance(rec, dict) or rec.get("event") != "capture":
            continue
        try:
            key = (int(rec["stop"]), int(rec["face"]))
        except (KeyError, TypeError, ValueError):
            raise InputError(log, f"line {n}", "expected a capture with integer `stop`, `face` and an `image` path") from None
        out[key] = inside(run_dir, rec.get("image"), log, f"line {n}: image")
    return out
