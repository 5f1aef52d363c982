"""The time strip: the rover day as lanes over mission time, as mission tools show a plan
(Aerie's timeline, OpenMCT's time strips) — divisions, each stop's window, drives, waits,
images per face, the sun's elevation and the distance used against its budget; the current
step marked, a broken rule drawn red with its reason in hours.

`strip_text` is plain (Rich text from a Timeline and a PlanScore); `TimeStrip` shows it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from rich.text import Text
from textual.widgets import Static

from pvt_app.tui.texts import in_hours, violation_stop

if TYPE_CHECKING:
    from pvt_app.optwind.instance import Instance
    from pvt_app.optwind.plan import Plan
    from pvt_app.optwind.value import PlanScore
    from pvt_app.report.timeline import Timeline
    from pvt_app.world.build import World

LABEL = 12  # width of the lane names
SPARK = "▁▂▃▄▅▆▇█"
ZOOMS = (1, 2, 4, 8, 16)
FACE_LANES = 6


@dataclass(frozen=True)
class View:
    """The shown span of mission time and the columns it is drawn on."""

    t0: float
    t1: float
    width: int

    def col(self, t: float) -> int | None:
        if t < self.t0 - 1e-9 or t > self.t1 + 1e-9 or self.t1 <= self.t0:
            return None
        return min(self.width - 1, int((t - self.t0) / (self.t1 - self.t0) * self.width))

    def span(self, a: float, b: float) -> range:
        """The columns an interval [a, b] covers (at least one when it is in view)."""
        lo, hi = max(a, self.t0), min(b, self.t1)
        if hi < lo:
            return range(0)
        first, last = self.col(lo), self.col(hi)
        return range(first or 0, (last if last is not None else self.width - 1) + 1)

    def time_at(self, col: float) -> float:
        return self.t0 + (col + 0.5) / self.width * (self.t1 - self.t0)


def day_view(tl: Timeline, t_now: float, width: int, zoom: int = 1) -> View:
    """The whole day at zoom 1; zoomed, a span around the current step."""
    end = max((e.t_end_s for e in tl.events), default=0.0) or 1.0
    span = end / zoom
    t0 = min(max(0.0, t_now - span / 2), max(0.0, end - span))
    return View(t0, t0 + span, max(10, width))


def local_solar_hours(az_deg: float, el_deg: float, lat_deg: float) -> float:
    """Local solar time (hours of the local solar day) from the sun's azimuth (clockwise
    from north), elevation and the site's latitude: 12 + hour angle / 15°."""
    az, el, lat = (math.radians(x) for x in (az_deg, el_deg, lat_deg))
    ha = math.atan2(-math.sin(az) * math.cos(el),
                    math.cos(lat) * math.sin(el) - math.sin(lat) * math.cos(el) * math.cos(az))
    return (12.0 + math.degrees(ha) / 15.0) % 24.0


def _hhmm(hours: float) -> str:
    h, m = divmod(int(round(hours * 60)) % (24 * 60), 60)
    return f"{h:02d}:{m:02d}"


class _Lanes:
    """Rows of cells (glyph, style) under the lane names."""

    def __init__(self, width: int) -> None:
        self.width = width
        self.rows: list[tuple[str, list[list[str]]]] = []

    def lane(self, name: str) -> list[list[str]]:
        cells = [[" ", ""] for _ in range(self.width)]
        self.rows.append((name, cells))
        return cells

    @staticmethod
    def put(cells: list[list[str]], cols: range | list[int], glyph: str, style: str = "") -> None:
        for c in cols:
            if 0 <= c < len(cells):
                cells[c] = [glyph, style]


@dataclass(frozen=True)
class Strip:
    text: Text
    marker_col: int | None  # the column of the current step (None: outside the view)
    view: View


def strip_text(world: World, inst: Instance, plan: Plan, score: PlanScore, tl: Timeline, step: int,
               width: int, zoom: int = 1) -> Strip:
    width = max(10, width - LABEL)
    event = tl.events[max(0, min(step, len(tl) - 1))]
    view = day_view(tl, event.t_start_s, width, zoom)
    lanes = _Lanes(width)
    broken = violation_stop(score.violation)
    _divisions(lanes.lane("divisions"), inst, view)
    _windows(lanes.lane("windows"), inst, plan, score, view, event.stop, broken)
    _moves(lanes, tl, view)
    faces = sorted({e.face for e in tl.events if e.kind == "image" and e.face is not None})
    groups = [([f], f"face {f}") for f in faces[:FACE_LANES]]
    if len(faces) > FACE_LANES:  # the strip stays one screen high: the rest share a lane
        groups[-1] = (faces[FACE_LANES - 1:], f"faces {faces[FACE_LANES - 1]}+")
    for members, name in groups:
        cells = lanes.lane(name)
        for e in tl.events:
            if e.kind == "image" and e.face in members:
                lanes.put(cells, [c for c in [view.col(e.t_start_s)] if c is not None],
                          "■" if e.earned > 0 else "□", "green" if e.earned > 0 else "dim")
    _sun(lanes.lane("sun el"), world, view)
    budget = inst.rover.total_distance_m
    _distance(lanes.lane(f"dist/{budget:g}m" if budget else "distance"), inst, tl, view)
    marker = view.col(event.t_start_s)
    return Strip(_compose(lanes, view, marker, broken, score, event, tl, world, step), marker, view)


def _divisions(cells: list[list[str]], inst: Instance, view: View) -> None:
    if inst.spec.divisions is None:  # an explicit-node instance has no divisions
        return
    d = inst.spec.divisions.length_s
    for t in range(inst.n_divisions):
        cols = view.span(t * d, (t + 1) * d - 1e-6)
        _Lanes.put(cells, cols, "░" if t % 2 else "▒", "blue")
        if cols:
            for i, ch in enumerate(str(t)):
                if cols.start + i < cols.stop:
                    cells[cols.start + i] = [ch, "bold"]


def _windows(cells: list[list[str]], inst: Instance, plan: Plan, score: PlanScore, view: View,
             current: int | None, broken: int | None) -> None:
    for k, stop in enumerate(plan.stops):
        node = inst.nodes[stop.node]
        style = "bold red" if k == broken else ("bold yellow" if k == current else "dim")
        if k in (current, broken) or current is None:
            _Lanes.put(cells, view.span(node.open_s, node.close_s), "═" if k == current else "─", style)
        if k == broken:  # where the rule broke: the arrival after the window closed
            arrive = view.col(score.stops[k].arrival_s)
            if arrive is not None:
                cells[arrive] = ["✗", "bold red"]


def _moves(lanes: _Lanes, tl: Timeline, view: View) -> None:
    drive, wait = lanes.lane("drive"), lanes.lane("wait")
    for e in tl.events:
        if e.kind == "drive":
            lanes.put(drive, view.span(e.t_start_s, e.t_end_s), "▬", "cyan")
        elif e.kind == "wait":
            lanes.put(wait, view.span(e.t_start_s, e.t_end_s), "·", "magenta")
            start = view.col(e.t_start_s)
            label = f"{(e.t_end_s - e.t_start_s) / 3600:.1f}h"
            if start is not None and len(view.span(e.t_start_s, e.t_end_s)) > len(label):
                for i, ch in enumerate(label):
                    wait[start + i] = [ch, "magenta"]


def _sun(cells: list[list[str]], world: World, view: View) -> None:
    from pvt_app.report.timeline import sun_az_el

    times = np.array([view.time_at(c) for c in range(view.width)])
    sun = world.loaded.sun_plugin.directions(world.loaded.sun_config, world.site, times)
    _, el = sun_az_el(np.asarray(sun, float))
    top = max(1.0, float(np.max(el)))
    for c, e in enumerate(el):
        cells[c] = ["_", "dim"] if e <= 0 else [SPARK[min(7, int(e / top * 7.999))], "yellow"]


def _distance(cells: list[list[str]], inst: Instance, tl: Timeline, view: View) -> None:
    budget = inst.rover.total_distance_m
    total = max((e.driven_m for e in tl.events), default=0.0)
    scale = budget if budget else max(total, 1.0)
    for c in range(view.width):
        e = tl.events[tl.index_at(view.time_at(c))]
        share = e.driven_m / scale
        cells[c] = [SPARK[min(7, int(min(share, 1.0) * 7.999))], "red" if budget and share > 1 else "green"]


def _compose(lanes: _Lanes, view: View, marker: int | None, broken: int | None, score: PlanScore,
             event: Any, tl: Timeline, world: World, step: int) -> Text:
    out = Text(no_wrap=True, overflow="crop")
    out.append(" " * LABEL)
    head = [" "] * view.width
    if marker is not None:
        head[marker] = "▼"
    out.append("".join(head), style="bold")
    out.append("\n")
    for name, cells in lanes.rows:
        out.append(f"{name[:LABEL - 1]:<{LABEL}}", style="bold")
        for c, (glyph, style) in enumerate(cells):
            out.append(glyph, style=(style + " reverse").strip() if c == marker else style)
        out.append("\n")
    out.append(f"{'mission h':<{LABEL}}")
    out.append(_axis(view))
    out.append("\n")
    out.append(_now_line(event, tl, world, step, score), style="bold")
    if not score.feasible:
        out.append("\n")
        out.append(f"broken rule{f' at stop {broken}' if broken is not None else ''}: "
                   f"{in_hours(score.violation or '')}", style="bold red")
    return out


def _axis(view: View) -> str:
    hours = (view.t1 - view.t0) / 3600
    step = next((s for s in (0.25, 0.5, 1, 2, 5, 10, 20, 50, 100, 200, 500) if hours / s <= view.width / 8), 1000)
    cells = [" "] * view.width
    t = math.ceil(view.t0 / 3600 / step) * step
    while t * 3600 <= view.t1:
        c = view.col(t * 3600)
        label = f"{t:g}"
        if c is not None and c + len(label) <= view.width and all(x == " " for x in cells[max(0, c - 1):c + len(label)]):
            cells[c:c + len(label)] = list(label)
        t += step
    return "".join(cells)


def _now_line(event: Any, tl: Timeline, world: World, step: int, score: PlanScore) -> str:
    t = event.t_start_s
    parts = [f"step {step + 1}/{len(tl)}: {event.summary}", f"t = {t / 3600:.2f} h"]
    utc = tl.utc(t)
    if utc is not None:
        parts.append(f"UTC {utc:%Y-%m-%d %H:%M}")
    body = str(getattr(world.site, "body", "")).lower()
    if body in ("mars", "moon"):
        k = tl.index_at(t)
        lst = local_solar_hours(float(tl.sun_az_deg[k]), float(tl.sun_el_deg[k]), world.site.location.lat_deg)
        parts.append(f"local solar time {_hhmm(lst)} ({body.capitalize()})")
    parts.append(f"driven {event.driven_m:.0f} m")
    if event.stop is not None and event.stop < len(score.stops):
        s = score.stops[event.stop]
        parts.append(f"stop {event.stop}: arrive {s.arrival_s / 3600:.2f} h, start {s.start_s / 3600:.2f} h")
    return "   ".join(parts)


class TimeStrip(Static):
    """The strip for the workspace's selected plan at a step; `zoom` is one of ZOOMS."""

    DEFAULT_CSS = "TimeStrip { height: auto; padding: 0 1; }"

    def __init__(self, **kwargs: Any) -> None:
        super().__init__("", **kwargs)
        self.zoom = 1
        self.strip: Strip | None = None

    def show(self, world: World | None, inst: Instance | None, plan: Plan | None, score: PlanScore | None,
             tl: Timeline | None, step: int) -> None:
        if world is None or inst is None or plan is None or score is None or tl is None or not len(tl):
            self.strip = None
            self.update("time strip: no plan selected")
            return
        width = (self.size.width or self.app.size.width) - 2
        self.strip = strip_text(world, inst, plan, score, tl, step, width, self.zoom)
        self.update(self.strip.text)

    def zoom_by(self, by: int) -> int:
        i = ZOOMS.index(self.zoom) if self.zoom in ZOOMS else 0
        self.zoom = ZOOMS[max(0, min(len(ZOOMS) - 1, i + by))]
        return self.zoom
