"""A top view of the site in the terminal: the feature's outline, the rover positions
(numbered as in the tables and the 3D view), the route with its stops, the rays to the faces
imaged at the current step, the sun's azimuth and north.

`map_text` is plain (Rich text from a World, a PlanScore and a Timeline); `TopMap` shows it.
Terminal cells are about twice as tall as wide, so a metre east spans two columns for each
row a metre north spans.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from rich.text import Text
from textual.widgets import Static

if TYPE_CHECKING:
    from pvt_app.optwind.instance import Instance
    from pvt_app.optwind.value import PlanScore
    from pvt_app.report.timeline import Timeline
    from pvt_app.world.build import World

ARROWS = "↑↗→↘↓↙←↖"  # by azimuth, clockwise from north in 45° steps


def arrow(az_deg: float) -> str:
    return ARROWS[int(((az_deg % 360) + 22.5) // 45) % 8]


@dataclass(frozen=True)
class Frame:
    """Site metres (east, north) to cells (column, row), north up."""

    x0: float
    y1: float
    scale: float  # metres per column
    width: int
    height: int

    def cell(self, x: float, y: float) -> tuple[int, int] | None:
        c = int(round((x - self.x0) / self.scale))
        r = int(round((self.y1 - y) / (2 * self.scale)))
        return (c, r) if 0 <= c < self.width and 0 <= r < self.height else None


def frame_for(points: np.ndarray, width: int, height: int) -> Frame:
    lo, hi = points.min(axis=0), points.max(axis=0)
    span_x, span_y = max(hi[0] - lo[0], 1.0), max(hi[1] - lo[1], 1.0)
    scale = max(span_x / (width - 1), span_y / (2 * (height - 1))) * 1.04  # a margin for labels
    cx, cy = (lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2
    return Frame(cx - scale * (width - 1) / 2, cy + scale * (height - 1), scale, width, height)


class Canvas:
    def __init__(self, frame: Frame) -> None:
        self.f = frame
        self.cells = [[(" ", "")] * frame.width for _ in range(frame.height)]

    def put(self, x: float, y: float, glyph: str, style: str = "", *, over: bool = True) -> tuple[int, int] | None:
        at = self.f.cell(x, y)
        if at is not None and (over or self.cells[at[1]][at[0]][0] == " "):
            self.cells[at[1]][at[0]] = (glyph, style)
        return at

    def text_at(self, at: tuple[int, int] | None, label: str, style: str = "") -> None:
        if at is None:
            return
        c, r = at
        for i, ch in enumerate(label):
            if 0 <= c + i < self.f.width:
                self.cells[r][c + i] = (ch, style)

    def line(self, a: np.ndarray, b: np.ndarray, glyph: str, style: str = "", *, over: bool = False) -> None:
        n = max(2, int(np.hypot(*(b[:2] - a[:2])) / (self.f.scale * 0.5)))
        for s in np.linspace(0.0, 1.0, n):
            p = a[:2] + s * (b[:2] - a[:2])
            self.put(p[0], p[1], glyph, style, over=over)

    def rich(self) -> Text:
        out = Text(no_wrap=True, overflow="crop")
        for r, row in enumerate(self.cells):
            for glyph, style in row:
                out.append(glyph, style=style)
            if r < len(self.cells) - 1:
                out.append("\n")
        return out


def stop_labels(score: PlanScore) -> list[str]:
    """'stop k · pos p · t h' for each stop (arrival time), as the tables number them."""
    return [f"stop {k} · pos {s.position} · {s.arrival_s / 3600:.1f} h" for k, s in enumerate(score.stops)]


def map_text(world: World, inst: Instance, score: PlanScore, tl: Timeline | None, step: int,
             width: int, height: int) -> Text:
    from pvt_app.world.routes import route_points

    outline = world.model.footprint if world.model.footprint is not None else getattr(world.model, "sight_rim", None)
    pos = np.asarray(world.positions, float)
    pts = [pos[:, :2], np.asarray(world.faces.center, float)[:, :2]]
    if outline is not None:
        pts.append(np.asarray(outline, float)[:, :2])
    frame = frame_for(np.vstack(pts), width, height)
    cv = Canvas(frame)
    if outline is not None:
        ring = np.asarray(outline, float)
        for a, b in zip(ring, np.vstack([ring[1:], ring[:1]])):
            cv.line(a, b, "·", "rgb(150,130,110)")
    start = inst.spec.positions.start
    order = [start] + [s.position for s in score.stops]
    if inst.spec.positions.end is not None:
        order.append(inst.spec.positions.end)
    route = route_points(world, order)
    for a, b in zip(route, route[1:]):
        cv.line(a, b, "•", "rgb(255,140,26)", over=True)
    event = tl.events[step] if tl is not None and 0 <= step < len(tl) else None
    if event is not None and event.kind == "image" and event.face is not None:
        here, face = pos[event.position], np.asarray(world.faces.center[event.face], float)
        cv.line(here, face, "╌", "bold green" if event.earned > 0 else "bold red", over=True)
        cv.text_at(cv.put(face[0], face[1], "▣", "bold green"), f"▣f{event.face}", "bold green")
    on_route = set(order)
    for p, (x, y, _) in enumerate(pos):
        if p in on_route:
            cv.text_at(cv.f.cell(x, y), str(p), "bold")
        else:
            cv.put(x, y, "∘", "dim", over=False)
    if event is not None:
        x, y = pos[event.position, :2]
        cv.text_at(cv.f.cell(x, y), "◉" + str(event.position), "bold reverse")
    cv.text_at((0, 0), "N↑", "bold")
    if tl is not None and event is not None:
        az, el = float(tl.sun_az_deg[step]), float(tl.sun_el_deg[step])
        sun = f"sun {arrow(az)} az {az:.0f}° el {el:.0f}°"
        cv.text_at((max(0, frame.width - len(sun)), 0), sun, "yellow")
    scale_m = frame.scale * 10
    cv.text_at((0, frame.height - 1), f"├─10 cols = {scale_m:.0f} m", "dim")
    return cv.rich()


class TopMap(Static):
    DEFAULT_CSS = "TopMap { height: auto; width: 1fr; }"
    rows = 16

    def show(self, world: World | None, inst: Instance | None, score: PlanScore | None,
             tl: Timeline | None, step: int) -> None:
        if world is None or inst is None or score is None:
            self.update("map: no plan selected")
            return
        width = max(30, (self.size.width or 60) - 1)
        text = map_text(world, inst, score, tl, step, width, self.rows)
        legend = _legend(score, tl, step)
        self.update(Text.assemble(text, "\n", legend))


def _legend(score: PlanScore, tl: Timeline | None, step: int) -> Text:
    out = Text(no_wrap=True, overflow="ellipsis")
    out.append("◉ rover  • route  · outline  ╌ ray to the face imaged  numbers: positions\n", style="dim")
    current = tl.events[step].stop if tl is not None and 0 <= step < len(tl) else None
    labels = stop_labels(score)
    for k, label in enumerate(labels):
        out.append(("▶ " if k == current else "  ") + label + ("\n" if k < len(labels) - 1 else ""),
                   style="bold" if k == current else "")
    return out
