"""The report's figures as PNG bytes (matplotlib's Agg canvas, imported lazily; no global
backend is set, so a front end's own matplotlib use is left alone)."""

from __future__ import annotations

import io

import numpy as np

from pvt_app.optwind.instance import Instance
from pvt_app.optwind.value import PlanScore
from pvt_app.world.build import World
from pvt_app.world.routes import route_points

DPI = 110


def _figure(width_in: float, height_in: float):  # type: ignore[no-untyped-def]
    from matplotlib.figure import Figure

    return Figure(figsize=(width_in, height_in), dpi=DPI, layout="constrained")


def _png(fig) -> bytes:  # type: ignore[no-untyped-def]
    out = io.BytesIO()
    fig.savefig(out, format="png")
    return out.getvalue()


def lit_table_png(world: World, inst: Instance, score: PlanScore) -> bytes:
    """Faces (rows) × divisions (columns): lit yellow, in shadow dark; the plan's images
    as dots (white: earned value, red: earned nothing)."""
    from matplotlib.colors import ListedColormap

    lit = world.lit.T.astype(float)  # [P, T]
    n_faces, n_div = lit.shape
    fig = _figure(min(max(5.0, 2.0 + 0.45 * n_div), 12.0), min(max(3.0, 1.5 + 0.28 * n_faces), 14.0))
    ax = fig.add_subplot()
    ax.imshow(lit, aspect="auto", interpolation="nearest", origin="upper",
              cmap=ListedColormap([(0.16, 0.19, 0.32), (1.0, 0.82, 0.30)]), vmin=0, vmax=1)
    for stop in score.stops:
        division = stop.node // inst.n_positions
        for v in stop.views:
            ax.plot(division, v.face, "o", ms=5, mec="black",
                    mfc="white" if v.earned > 0 else (0.85, 0.2, 0.2))
    ax.set_xlabel("division")
    ax.set_ylabel("face")
    ax.set_title("lit (yellow) or in shadow; images: white earned, red not", fontsize=9)
    _integer_ticks(ax.xaxis, n_div)
    _integer_ticks(ax.yaxis, n_faces)
    return _png(fig)


def _integer_ticks(axis, n: int) -> None:  # type: ignore[no-untyped-def]
    step = max(1, int(np.ceil(n / 20)))
    axis.set_ticks(range(0, n, step))


def path_png(world: World, inst: Instance, score: PlanScore) -> bytes:
    """The route seen from above (north up, metres) over the feature's footprint, its faces
    and the rover positions (numbered as in the tables and the 3D view); each stop labelled
    "stop k · pos p · t h", stops at one position in one label, set outward from the feature
    so labels do not print over each other or the pit."""
    fig = _figure(6.5, 6.0)
    ax = fig.add_subplot()
    outline = world.model.footprint if world.model.footprint is not None else world.model.sight_rim
    if outline is not None:
        ring = np.vstack([outline, outline[:1]])
        ax.fill(ring[:, 0], ring[:, 1], color=(0.78, 0.74, 0.70), label="feature footprint")
    centres = world.faces.center
    ax.scatter(centres[:, 0], centres[:, 1], s=8, c="#6b4f3a", marker="s", label="face centres")
    pos = world.positions
    ax.scatter(pos[:, 0], pos[:, 1], s=14, c="#999999", label="rover positions (numbered)")
    for p, (x, y) in enumerate(pos[:, :2]):
        ax.annotate(str(p), (x, y), textcoords="offset points", xytext=(-3, -9), fontsize=6, color="#666666")
    start = inst.spec.positions.start
    order = [start] + [s.position for s in score.stops]
    if inst.spec.positions.end is not None:
        order.append(inst.spec.positions.end)
    route = route_points(world, order)
    ax.plot(route[:, 0], route[:, 1], "-", color="#ff8c1a", lw=2, label="route")
    ax.scatter(pos[start, 0], pos[start, 1], s=60, c="#33bb44", zorder=3, label=f"start (position {start})")
    _stop_labels(ax, pos, score, centres.mean(axis=0)[:2])
    _north_arrow(ax)
    ax.set_aspect("equal")
    ax.set_xlabel("east (m)")
    ax.set_ylabel("north (m)")
    ax.set_title(f"route, {score.path_length_m:.0f} m")
    ax.legend(loc="best", fontsize=7)
    return _png(fig)


def stop_label_lines(score: PlanScore) -> dict[int, str]:
    """position → its stops' labels, one line per stop: 'stop k · pos p · t h' (arrival)."""
    lines: dict[int, list[str]] = {}
    for k, s in enumerate(score.stops):
        lines.setdefault(s.position, []).append(f"stop {k} · pos {s.position} · {s.arrival_s / 3600:.1f} h")
    return {p: "\n".join(v) for p, v in lines.items()}


def _stop_labels(ax, pos: np.ndarray, score: PlanScore, centre: np.ndarray) -> None:  # type: ignore[no-untyped-def]
    for p, text in stop_label_lines(score).items():
        out = pos[p, :2] - centre
        out = out / (np.linalg.norm(out) or 1.0)
        ax.annotate(text, pos[p, :2], textcoords="offset points", xytext=tuple(out * 28), fontsize=6.5,
                    ha="left" if out[0] >= 0 else "right", va="bottom" if out[1] >= 0 else "top",
                    color="#8a4b00", bbox={"boxstyle": "round,pad=0.2", "fc": "white", "ec": "#ff8c1a", "lw": 0.6},
                    arrowprops={"arrowstyle": "-", "color": "#ff8c1a", "lw": 0.6})


def _north_arrow(ax) -> None:  # type: ignore[no-untyped-def]
    ax.annotate("N", xy=(0.95, 0.97), xytext=(0.95, 0.86), xycoords="axes fraction", ha="center", va="center",
                fontsize=9, fontweight="bold", arrowprops={"arrowstyle": "-|>", "color": "black"})


def value_curve(score: PlanScore) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(hours [N+1], value % [N+1], expected value % [N+1]) after each image in time order,
    starting at (0, 0, 0)."""
    views = sorted((v for s in score.stops for v in s.views), key=lambda v: v.start_s)
    t = np.array([0.0] + [v.start_s / 3600.0 for v in views])
    scale = 100.0 / score.J_max if score.J_max > 0 else 0.0
    value = np.concatenate([[0.0], np.cumsum([v.earned for v in views])]) * scale
    expected = np.concatenate([[0.0], np.cumsum([v.expected for v in views])]) * scale
    return t, value, expected


def value_curve_png(world: World, score: PlanScore) -> bytes:
    """Cumulative value % (and expected value %) over mission time, divisions shaded."""
    fig = _figure(7.0, 3.6)
    ax = fig.add_subplot()
    t, value, expected = value_curve(score)
    end_h = world.n_divisions * world.division_s / 3600.0
    for d in range(0, world.n_divisions, 2):
        lo, hi = world.division_bounds(d)
        ax.axvspan(lo / 3600.0, hi / 3600.0, color=(0.93, 0.93, 0.96), lw=0)
    ax.step(np.append(t, end_h), np.append(value, value[-1]), where="post", color="#1f77b4", label="value")
    ax.step(np.append(t, end_h), np.append(expected, expected[-1]), where="post", color="#d62728",
            ls="--", label="expected value")
    ax.set_xlim(0, end_h)
    ax.set_ylim(0, 105)
    ax.set_xlabel("mission time (h); shaded: even divisions")
    ax.set_ylabel("% of J_max")
    ax.set_title(f"value {score.value_pct:.1f} %, expected {score.expected_value_pct:.1f} %")
    ax.legend(loc="lower right", fontsize=8)
    return _png(fig)


def covered_wall_png(points: np.ndarray, target: np.ndarray, panels: list[tuple[str, np.ndarray]],
                     centre: np.ndarray, observable: np.ndarray | None = None, max_points: int = 40_000) -> bytes:
    """The covered wall of the §7.1 experiment: per panel row (a title and a covered mask
    over the truth samples `points` [N, 3]), the samples from above and the wall unrolled
    (azimuth around `centre` [2] × height), coloured covered (green), in the target wall,
    sunlit and in sight but not covered (orange), in the target wall but never both sunlit
    and in sight (purple; `observable` mask, all of the target when not given), or none of
    these (grey)."""
    points = np.asarray(points, float)
    keep = np.random.default_rng(0).permutation(len(points))[:max_points]  # the same samples in every panel
    xyz, wanted = points[keep], np.asarray(target, bool)[keep]
    seeable = wanted if observable is None else np.asarray(observable, bool)[keep]
    azimuth = np.degrees(np.arctan2(xyz[:, 1] - centre[1], xyz[:, 0] - centre[0])) % 360
    fig = _figure(11.0, 2.0 + 2.6 * max(1, len(panels)))
    axes = fig.subplots(max(1, len(panels)), 2, squeeze=False)
    grey, purple, orange, green = (0.78, 0.78, 0.78), (0.55, 0.35, 0.7), (0.95, 0.6, 0.15), (0.1, 0.6, 0.25)
    for (title, hit), (top, unrolled) in zip(panels, axes, strict=False):
        hit = np.asarray(hit, bool)[keep]
        for mask, colour, label in ((~hit & ~wanted, grey, "not in the target wall"),
                                    (~hit & wanted & ~seeable, purple, "target, never sunlit and in sight"),
                                    (~hit & seeable, orange, "observable, not covered"), (hit, green, "covered")):
            top.scatter(xyz[mask, 0], xyz[mask, 1], s=0.3, color=colour, label=label, rasterized=True)
            unrolled.scatter(azimuth[mask], xyz[mask, 2], s=0.3, color=colour, rasterized=True)
        top.set_aspect("equal")
        top.set_title(title, fontsize=8)
        top.set_xlabel("east (m)")
        top.set_ylabel("north (m)")
        unrolled.set_xlabel("azimuth around the pit (°)")
        unrolled.set_ylabel("height (m)")
        unrolled.set_xlim(0, 360)
    axes[0][0].legend(loc="upper right", fontsize=7, markerscale=12)
    return _png(fig)
