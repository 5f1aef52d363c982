"""`pvt sun SITE`: the sun's azimuth/elevation over a window, and sunrise/sunset times."""

from __future__ import annotations

import argparse
import sys

from pvt_app.commands.common import emit
from pvt_app.errors import InputError
from pvt_app.hookspecs import CommandRegister


def add_sun_arguments(sp: argparse.ArgumentParser) -> None:
    sp.add_argument("site", help="site file or built-in site name")
    sp.add_argument("--from", dest="t_from", help="ISO-8601 UTC (or a mission time such as 2h); "
                    "default the mission start")
    sp.add_argument("--to", dest="t_to", help="ISO-8601 UTC (or a mission time); default the mission end")
    sp.add_argument("--step", default="1h", help="sample spacing, e.g. 30m, 10min, 1h (default 1h)")
    sp.add_argument("--json", action="store_true", help="samples and events, machine-readable")
    sp.add_argument("-o", "--output", help="also write the JSON to this file")
    sp.add_argument("--compare-analytic", action="store_true",
                    help="also: the analytic sun's error against this one over the first daylight in the window "
                         "(δ = 0, the sun on the equator; its t0 set from the sunrise found)")
    sp.add_argument("--write-kernels", metavar="FILE",
                    help="write the packaged SPICE kernel set for this site as a meta-kernel (to edit and "
                         "name in sun.kernels), then stop")


def cmd_sun(args: argparse.Namespace) -> int:
    from pvt_app.site import load_site
    from pvt_app.site.schema import parse_duration
    from pvt_app.world.sunclock import mission_clock, sun_track, track_json, track_text

    loaded = load_site(args.site)
    if args.write_kernels:
        return _write_kernels(loaded, args.write_kernels)
    clock = mission_clock(loaded)
    t_from = _when(args.t_from, clock, "--from", 0.0)
    t_to = _when(args.t_to, clock, "--to", loaded.site.mission.duration)
    step = _duration(parse_duration, args.step, "--step")
    track = sun_track(loaded, t_from, t_to, step)
    title = f"{loaded.site.name}: sun model {loaded.site.sun.model}, {loaded.site.body} " \
            f"{loaded.site.location.lat_deg:.4f}°, {loaded.site.location.lon_deg:.4f}°"
    data, text = track_json(track), track_text(track, title)
    if args.compare_analytic:
        data["analytic_comparison"], more = _comparison(loaded, t_from, t_to, step, clock)
        text += "\n" + more
    emit(args, data, text)
    return 0


def _comparison(loaded, t_from: float, t_to: float, step: float, clock) -> tuple[dict, str]:  # type: ignore[no-untyped-def]
    from dataclasses import asdict

    from pvt_app.world.sunclock import compare_analytic, mission_to_utc

    c = compare_analytic(loaded, t_from, t_to, step)
    when = (lambda t: mission_to_utc(clock, t)) if clock else (lambda t: f"t = {t:.0f} s")
    text = (f"analytic sun (δ = {c.declination_deg:g}°: the sun on the equator, where this sun's declination "
            f"at midday is {c.sun_declination_deg:.1f}°; P = {c.solar_day_s / 3600:.1f} h, sunrise at "
            f"{when(c.sunrise_s)}) vs {loaded.site.sun.model} until sunset {when(c.sunset_s)}: "
            f"max {c.max_deg:.2f}°, median {c.median_deg:.2f}° over {c.samples} samples")
    return asdict(c), text


def _when(text: str | None, clock, option: str, default: float) -> float:  # type: ignore[no-untyped-def]
    from pvt_app.site.schema import parse_duration
    from pvt_app.world.sunclock import utc_to_mission

    if text is None:
        return default
    try:
        return float(parse_duration(_minutes(text)))
    except ValueError:
        pass
    if clock is None:
        raise InputError(None, option, f"expected a mission time such as 2h (the site gives no mission.start), got {text!r}")
    return utc_to_mission(clock, text, option)


def _minutes(text: str) -> str:
    """On the command line a bare `m` after a number is minutes (`30m`); a site file keeps
    `m` for metres, so the site's duration parser refuses it."""
    head = text.strip()
    return head[:-1] + "min" if head.lower().endswith("m") and head[:-1].strip()[-1:].isdigit() else text


def _duration(parse, text: str, option: str) -> float:  # type: ignore[no-untyped-def]
    try:
        return float(parse(_minutes(text)))
    except (ValueError, TypeError):
        raise InputError(None, option, f"expected a duration such as 30m, 10min or 1h, got {text!r}") from None


def _write_kernels(loaded, path: str) -> int:  # type: ignore[no-untyped-def]
    """Ask the sun plugin for its kernel list as a meta-kernel (only kernel-based models have one)."""
    from pvt_app.files.atomic import write_text_atomic

    meta_kernel = getattr(loaded.sun_plugin, "meta_kernel", None)
    if meta_kernel is None:
        raise InputError(loaded.path, "sun.model", f"expected a kernel-based sun model (spice) for "
                         f"--write-kernels, not {loaded.site.sun.model!r}")
    text = meta_kernel(loaded.sun_config, loaded.site)
    write_text_atomic(path, text)
    print(f"wrote {path}", file=sys.stderr)
    return 0


def add_commands(commands: CommandRegister) -> None:
    add_sun_arguments(commands.add("sun", cmd_sun, "the sun's azimuth/elevation over a window, with sunrise and sunset"))
