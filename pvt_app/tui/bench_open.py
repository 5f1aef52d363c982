"""`pvt bench tui --open N`: how long opening a built-in site takes, from starting the app
(headless, Pilot) to the World screen showing its world, with the machine as it is and with
one more CPU hog on the other core ("other core busy"). Runs alternate between the two, so
both see the same background load; medians are reported."""

from __future__ import annotations

import asyncio
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any


async def _open_once(site: str, settings: Path) -> float:
    from pvt_app.tui import make_app

    clock = time.perf_counter()
    app = make_app(site, settings_file=settings)
    async with app.run_test(size=(150, 46)) as pilot:
        while not (app.workspace.world is not None and app.current_mode == "world"
                   and app.screen.query("#world-summary")
                   and app.workspace.world.site.name in str(app.screen.query_one("#world-summary").render())):
            await pilot.pause(0.01)
        seconds = time.perf_counter() - clock
    return seconds


def bench_open(site: str, repeats: int) -> dict[str, Any]:
    os.environ.setdefault("PVT_NO_AUTOSAVE", "1")  # measuring must not touch the user's autosave
    quiet: list[float] = []
    busy: list[float] = []
    with tempfile.TemporaryDirectory() as tmp:
        settings = Path(tmp) / "settings.json"
        asyncio.run(_open_once(site, settings))  # warm the imports and the disk cache once
        for _ in range(repeats):
            quiet.append(asyncio.run(_open_once(site, settings)))
            hog = subprocess.Popen([sys.executable, "-c", "while True: pass"])
            try:
                busy.append(asyncio.run(_open_once(site, settings)))
            finally:
                hog.kill()
                hog.wait()
    return {"site": site, "repeats": repeats, "as_is_s": quiet, "other_core_busy_s": busy,
            "median_as_is_s": statistics.median(quiet), "median_other_core_busy_s": statistics.median(busy)}


def bench_open_text(r: dict[str, Any]) -> str:
    ratio = r["median_other_core_busy_s"] / r["median_as_is_s"]
    return (f"site {r['site']}: app start to the World screen, {r['repeats']} runs each (after one warm-up)\n"
            f"  machine as it is:   median {r['median_as_is_s']:.2f} s  ({', '.join(f'{x:.2f}' for x in r['as_is_s'])})\n"
            f"  other core busy:    median {r['median_other_core_busy_s']:.2f} s  "
            f"({', '.join(f'{x:.2f}' for x in r['other_core_busy_s'])})  ×{ratio:.2f}")
