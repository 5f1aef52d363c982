"""The report's time strip (`timestrip.png`): the plan's day as lanes over mission hours —
divisions, each stop's window, drives, waits, images per face, the sun's elevation and the
distance driven against the rover's budget; a broken rule drawn red with its reason in
hours. The same picture of the day as the app's time strip."""

from __future__ import annotations

import numpy as np

from pvt_app.optwind.instance import Instance
from pvt_app.optwind.plan import Plan
from pvt_app.optwind.value import PlanScore
from pvt_app.optwind.wording import in_hours, violation_stop
from pvt_app.world.build import World

MAX_FACE_LANES = 12


def timestrip_png(world: World, inst: Instance, plan: Plan, score: PlanScore) -> bytes:
    from pvt_app.report.figures import _figure, _png
    from pvt_app.report.timeline import build_timeline, sun_az_el

    tl = build_timeline(world, inst, plan, score)
    end_h = max(e.t_end_s for e in tl.events) / 3600 or 1.0
    faces = sorted({e.face for e in tl.events if e.kind == "image" and e.face is not None})[:MAX_FACE_LANES]
    lanes = ["divisions", "windows", "drive", "wait", *[f"face {f}" for f in faces]]
    fig = _figure(9.0, 2.2 + 0.28 * len(lanes))
    ax, sun_ax, dist_ax = fig.subplots(3, 1, sharex=True, height_ratios=[len(lanes), 1.6, 1.6])
    y = {name: len(lanes) - 1 - i for i, name in enumerate(lanes)}
    if inst.spec.divisions is not None:
        d = inst.spec.divisions.length_s / 3600
        for t in range(inst.n_divisions):
            ax.broken_barh([(t * d, d)], (y["divisions"] - 0.35, 0.7), color="#c9d6ea" if t % 2 else "#9fb4d6")
            ax.text(t * d + d / 2, y["divisions"], str(t), ha="center", va="center", fontsize=6, clip_on=True)
    broken = violation_stop(score.violation)
    for k, stop in enumerate(plan.stops):
        node = inst.nodes[stop.node]
        colour = "#d62728" if k == broken else "#bbbbbb"
        ax.broken_barh([(node.open_s / 3600, (node.close_s - node.open_s) / 3600)],
                       (y["windows"] - 0.35 + 0.1 * (k % 3), 0.2), color=colour)
        if k == broken:
            ax.plot(score.stops[k].arrival_s / 3600, y["windows"], "x", color="#d62728", ms=8, mew=2)
    for e in tl.events:
        t0, dt = e.t_start_s / 3600, (e.t_end_s - e.t_start_s) / 3600
        if e.kind == "drive":
            ax.broken_barh([(t0, max(dt, end_h / 800))], (y["drive"] - 0.35, 0.7), color="#1f9bb4")
        elif e.kind == "wait":
            ax.broken_barh([(t0, dt)], (y["wait"] - 0.35, 0.7), color="#c77dc7")
            ax.text(t0 + dt / 2, y["wait"], f"{dt:.1f} h", ha="center", va="center", fontsize=5.5)
        elif e.kind == "image" and e.face in faces:
            ax.plot(t0, y[f"face {e.face}"], "s", ms=4, color="#2ca02c" if e.earned > 0 else "#aaaaaa")
    ax.set_yticks(range(len(lanes)), list(reversed(lanes)), fontsize=7)
    ax.set_ylim(-0.6, len(lanes) - 0.4)
    title = f"the day of {plan.planner or 'the plan'}: value {score.value_pct:.1f} %"
    if not score.feasible:
        title += f"\nINFEASIBLE: {in_hours(score.violation or '')}"
    ax.set_title(title, fontsize=8, color="#d62728" if not score.feasible else "black")

    times = np.linspace(0.0, end_h * 3600, 240)
    sun = world.loaded.sun_plugin.directions(world.loaded.sun_config, world.site, times)
    _, el = sun_az_el(np.asarray(sun, float))
    sun_ax.plot(times / 3600, el, color="#e6a700")
    sun_ax.axhline(0, color="#888888", lw=0.5)
    sun_ax.set_ylabel("sun el (°)", fontsize=7)

    starts = np.array([e.t_start_s / 3600 for e in tl.events])
    driven = np.array([e.driven_m for e in tl.events])
    dist_ax.step(starts, driven, where="post", color="#2ca02c", label="driven")
    budget = inst.rover.total_distance_m
    if budget:
        dist_ax.axhline(budget, color="#d62728", lw=0.8, ls="--", label=f"budget {budget:g} m")
        dist_ax.legend(fontsize=6, loc="upper left")
    time_budget = inst.rover.time_budget_s
    for a in (ax, sun_ax, dist_ax):
        if time_budget:
            a.axvline(time_budget / 3600, color="#d62728", lw=0.8, ls=":")
        a.tick_params(labelsize=7)
    dist_ax.set_ylabel("distance (m)", fontsize=7)
    dist_ax.set_xlabel("mission time (h)" + ("; UTC from " + world.site.mission.start if world.site.mission.start else ""),
                       fontsize=7)
    dist_ax.set_xlim(0, end_h)
    return _png(fig)
