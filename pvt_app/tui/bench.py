"""`pvt bench tui`: how fast the app answers a key while a planner runs.

Drives the real app headless with the Pilot: opens a site, starts a planner in its worker
(subprocess or thread mode), switches to the positions table and presses up/down. Latency is
from the key reaching the app (as the terminal driver delivers it) to the table's cursor
and the position panel showing the new position. Also measured with no planner running,
side by side.
"""

from __future__ import annotations

import argparse
import asyncio
import json
import statistics
import time
from typing import Any

PLANNER_SECONDS = 600.0  # the planner's time limit: it must outlast the measurement


async def _measure(site: str, planner: str, mode: str, keys: int, busy: bool) -> dict[str, Any]:
    from textual.widgets import DataTable

    from pvt_app.tui import make_app
    from pvt_app.tui.widgets.job_control import JobControl

    app = make_app(site, planner_mode=mode)
    async with app.run_test(size=(150, 46)) as pilot:
        while app.workspace.world is None or app.current_mode != "world":
            await pilot.pause(0.05)
        await pilot.press("3")
        while app.current_mode != "plan" or not app.screen.query(JobControl):
            await pilot.pause(0.05)
        plan_screen = app.screen
        control = plan_screen.query_one(JobControl)
        if busy:
            await _choose(pilot, plan_screen, planner)
            plan_screen.query_one("#plan-limit").value = str(PLANNER_SECONDS)  # type: ignore[attr-defined]
            await pilot.press("r")
            while control.running is None:
                await pilot.pause(0.05)
            await pilot.pause(1.0)  # let the planner get going
        await pilot.press("2", "o")
        while app.current_mode != "world" or not app.screen.query("#positions-table"):
            await pilot.pause(0.05)
        table = app.screen.query_one("#positions-table", DataTable)
        table.focus()
        await pilot.pause()
        detail = app.screen.query_one("#position-detail")
        latencies = []
        for i in range(keys):
            latencies.append(await _key_to_update(app, table, detail, "down" if i % 2 == 0 else "up"))
            await pilot.pause(0.02)  # a person types a few keys a second, not a burst
        still_running = control.running is not None
        if busy:
            control.cancel()
            while control.running is not None:
                await pilot.pause(0.05)
    return {"mode": mode, "planner": planner if busy else None, "keys": keys,
            "median_ms": statistics.median(latencies), "p90_ms": _p90(latencies), "max_ms": max(latencies),
            "planner_ran_throughout": still_running if busy else None}


async def _choose(pilot: Any, screen: Any, text: str) -> None:
    """Set the plan screen's planner and option widgets from `NAME:OPTION=VALUE…`."""
    from textual.widgets import Input, Select

    from pvt_app.planning.run import parse_spec

    spec, _ = parse_spec(text, pilot.app.host)
    screen.query_one("#planner-select", Select).value = spec.name
    while not screen.query("#options-form") or screen.query_one("#options-form").planner.name != spec.name:
        await pilot.pause(0.05)
    await pilot.pause(0.5)  # let the form's widgets finish mounting
    for key, value in spec.options.items():
        widget = screen.query_one(f"#opt-{key}")
        widget.value = str(value) if isinstance(widget, Input) else value
    await pilot.pause()


async def _key_to_update(app: Any, table: Any, detail: Any, key: str) -> float:
    """Milliseconds from the key reaching the app (as the terminal driver delivers it) to
    the table's cursor and the position panel showing the new position."""
    from textual import events

    target = table.cursor_row + (1 if key == "down" else -1)
    event = events.Key(key, None)
    event.set_sender(app)
    clock = time.perf_counter()
    app._driver.send_message(event)
    while table.cursor_row != target or f"position {target}" not in str(detail.render()):
        if time.perf_counter() - clock > 10.0:
            raise RuntimeError(f"key {key!r} did not move the table (focus: {app.focused!r})")
        await asyncio.sleep(0.0005)
    return 1000.0 * (time.perf_counter() - clock)


def _p90(values: list[float]) -> float:
    return sorted(values)[int(0.9 * (len(values) - 1))]


def bench_tui(site: str, planner: str, modes: list[str], keys: int) -> list[dict[str, Any]]:
    rows = [asyncio.run(_measure(site, planner, modes[0], keys, busy=False))]
    rows[0]["mode"] = "idle (no planner)"
    for mode in modes:
        rows.append(asyncio.run(_measure(site, planner, mode, keys, busy=True)))
    return rows


def bench_tui_text(rows: list[dict[str, Any]], site: str) -> str:
    idle = rows[0]["median_ms"]
    lines = [f"site {site}: key-to-update latency on the positions table",
             f"{'planner mode':<20}{'planner':<26}{'median ms':>10}{'p90 ms':>9}{'max ms':>9}{'× idle':>8}  ran throughout"]
    for r in rows:
        ratio = r["median_ms"] / idle if idle > 0 else float("nan")
        lines.append(f"{r['mode']:<20}{r['planner'] or '-':<26}{r['median_ms']:>10.1f}{r['p90_ms']:>9.1f}"
                     f"{r['max_ms']:>9.1f}{ratio:>8.2f}  {'-' if r['planner_ran_throughout'] is None else r['planner_ran_throughout']}")
    return "\n".join(lines)


def cmd_bench_tui(args: argparse.Namespace) -> int:
    import os

    os.environ.setdefault("PVT_NO_AUTOSAVE", "1")  # a measurement must not touch the user's autosave
    if getattr(args, "open", None):
        from pvt_app.tui.bench_open import bench_open, bench_open_text

        result = bench_open(args.site, args.open)
        print(json.dumps(result, indent=1) if args.json else bench_open_text(result))
        return 0
    modes = [m.strip() for m in args.modes.split(",") if m.strip()]
    rows = bench_tui(args.site, args.planner, modes, args.keys)
    if args.json:
        print(json.dumps({"site": args.site, "rows": rows}, indent=1))
    else:
        print(bench_tui_text(rows, args.site))
    return 0
