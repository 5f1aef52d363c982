"""`pvt bench sun`: how long sun directions take per batch of epochs, for the SPICE sun on
each body and the analytic sun side by side (medians of `repeat` runs; the first, kernel-
loading call is timed apart)."""

from __future__ import annotations

import platform
import time

import numpy as np

#: (label, built-in site): one dated site per body, and an analytic one for scale.
BENCH_SITES = (
    ("earth (SPICE, ITRF93)", "kings-bowl"),
    ("moon (SPICE, MOON_ME)", "lacus-mortis"),
    ("mars (SPICE, IAU_MARS)", "mars-rock"),
    ("moon (analytic)", "simple-pit"),
)


def bench_sun(epochs: int = 1000, repeat: int = 5) -> dict:
    from pvt_app.site import load_site

    rows = []
    for label, site in BENCH_SITES:
        loaded = load_site(site)
        times = np.linspace(0.0, loaded.site.mission.duration, epochs)
        first = _timed(loaded, times)
        runs = [_timed(loaded, times) for _ in range(repeat)]
        median = float(np.median(runs))
        rows.append({"label": label, "site": site, "epochs": epochs, "first_call_s": first,
                     "median_s": median, "per_epoch_us": median / epochs * 1e6})
    return {"epochs": epochs, "repeat": repeat, "machine": platform.processor() or platform.machine(),
            "rows": rows}


def _timed(loaded, times: np.ndarray) -> float:  # type: ignore[no-untyped-def]
    clock = time.perf_counter()
    loaded.sun_plugin.directions(loaded.sun_config, loaded.site, times)
    return time.perf_counter() - clock


def bench_sun_text(result: dict) -> str:
    lines = [f"sun directions, {result['epochs']} epochs, median of {result['repeat']} runs",
             f"{'model':<26} {'site':<14} {'first call (s)':>14} {'median (ms)':>12} {'µs/epoch':>9}"]
    for r in result["rows"]:
        lines.append(f"{r['label']:<26} {r['site']:<14} {r['first_call_s']:14.3f} {r['median_s'] * 1e3:12.2f} "
                     f"{r['per_epoch_us']:9.2f}")
    return "\n".join(lines)
