"""`pvt thresholds lab`: run the in-silico Appendix A lab and print its fits beside the thesis."""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import asdict, replace
from typing import Any

import numpy as np

from pvt_app.errors import InputError


def add_lab_arguments(sp: argparse.ArgumentParser) -> None:
    sp.add_argument("--grid", default="default", help="preset: default (153 pictures), quick (20), tiny (6)")
    sp.add_argument("--views", help="view angles, deg, comma-separated (overrides the preset)")
    sp.add_argument("--illums", help="illumination angles, deg, comma-separated (overrides the preset)")
    sp.add_argument("--sun-azimuths", help="sun azimuths, deg from the view tilt direction, comma-separated")
    sp.add_argument("--pixels", type=int, help="picture size, px (square)")
    sp.add_argument("--relief", type=float, help="RMS relief of the patch, m (default 0.003)")
    sp.add_argument("--albedo-contrast", type=float, help="albedo texture contrast, 0..1 (default 0.35)")
    sp.add_argument("--seed", type=int, default=0, help="terrain and sensor-noise seed")
    sp.add_argument("--workers", type=int, default=1, help="render processes")
    sp.add_argument("--view-max", type=float, default=43.0, help="crop for the illumination interval, deg")
    sp.add_argument("--detect-pct", type=float, default=60.0, help="target percent of peak detections")
    sp.add_argument("-o", "--output", help="write the fits (and the detectability surface) as JSON here")
    sp.add_argument("--save-surface", help="write only the detectability surface (pvt-detectability/1) here")
    # SUPPRESS: `pvt thresholds --json lab` keeps the parent's flag.
    sp.add_argument("--json", action="store_true", default=argparse.SUPPRESS)
    sp.add_argument("-q", "--quiet", action="store_true", help="no per-picture progress lines")


def _angles(text: str | None, option: str, lo: float, hi: float) -> tuple[float, ...] | None:
    if text is None:
        return None
    try:
        values = tuple(float(v) for v in text.split(",") if v.strip())
    except ValueError:
        raise InputError(option, None, f"expected comma-separated numbers, got {text!r}") from None
    if not values or not all(lo <= v <= hi for v in values):
        raise InputError(option, None, f"expected angles in [{lo:g}, {hi:g}] deg, got {text!r}")
    return values


def lab_setup(args: argparse.Namespace):  # type: ignore[no-untyped-def]
    """The grid and terrain the options ask for."""
    from pvt_rover_sim.lab import GRIDS, Terrain

    if args.grid not in GRIDS:
        raise InputError("--grid", None, f"expected one of {', '.join(GRIDS)}, got {args.grid!r}")
    grid = GRIDS[args.grid]
    changes: dict[str, Any] = {}
    for key, option, lo, hi in (("view_deg", "views", 0, 80), ("illum_deg", "illums", 0, 89),
                                ("sun_azimuth_deg", "sun_azimuths", -360, 360)):
        values = _angles(getattr(args, option), "--" + option.replace("_", "-"), lo, hi)
        if values is not None:
            changes[key] = values
    if args.pixels is not None:
        if not 32 <= args.pixels <= 2048:
            raise InputError("--pixels", None, f"expected 32..2048, got {args.pixels}")
        changes["pixels"] = args.pixels
    terrain = Terrain()
    if args.relief is not None:
        if not 0 < args.relief < 0.05:
            raise InputError("--relief", None, f"expected an RMS relief in (0, 0.05) m, got {args.relief:g}")
        terrain = replace(terrain, relief_m=args.relief)
    if args.albedo_contrast is not None:
        if not 0 <= args.albedo_contrast <= 1:
            raise InputError("--albedo-contrast", None, f"expected 0..1, got {args.albedo_contrast:g}")
        terrain = replace(terrain, albedo_contrast=args.albedo_contrast)
    grid = replace(grid, **changes)
    if getattr(args, "save_surface", None):
        from pvt_rover_sim.lab import DETECTABILITY_MIN_PICTURES

        n = len(grid.view_deg) * len(grid.suns())
        if n < DETECTABILITY_MIN_PICTURES:
            raise InputError("--save-surface", None, f"expected a grid of at least {DETECTABILITY_MIN_PICTURES} "
                             f"pictures to fit a surface, got {n}")
    return grid, terrain


def cmd_lab(args: argparse.Namespace) -> int:
    from pvt_rover_sim.lab import run_lab

    grid, terrain = lab_setup(args)
    progress = None if args.quiet else (lambda line: print(line, file=sys.stderr))
    result = run_lab(grid, terrain, seed=args.seed, workers=args.workers, progress=progress)
    data = lab_json(result, args.view_max, args.detect_pct)
    if args.output:
        from pvt_app.files.atomic import write_json_atomic

        write_json_atomic(args.output, data)
    if args.save_surface:
        _save_surface(args, data)
    if getattr(args, "json", False):
        print(json.dumps(data, indent=1))
    else:
        print(lab_text(data))
        if args.output:
            print(f"wrote {args.output} (use it with: pvt thresholds --detectability {args.output} …)")
    return 0


def _save_surface(args: argparse.Namespace, data: dict[str, Any]) -> None:
    from pvt_app.files.atomic import write_json_atomic

    if data["detectability"] is None:
        raise InputError("--save-surface", None, "expected at least 10 pictures to fit a surface")
    surface = dict(data["detectability"])
    surface["provenance"] = {"grid": data["grid"], "terrain": data["terrain"], "seed": data["seed"],
                             "k_view": data["fit"]["k_view"], "k_illum": data["fit"]["k_illum"],
                             "made_by": "pvt thresholds lab"}
    write_json_atomic(args.save_surface, surface)


def match_by_relative_view(result) -> list[dict[str, float]]:  # type: ignore[no-untyped-def]
    """Mean match percentage of same-sun pairs, per relative view angle (deg)."""
    rows: dict[float, list[float]] = {}
    for p in result.pairs:
        if p.relative_illum_deg < 1e-6:
            rows.setdefault(round(p.relative_view_deg, 1), []).append(p.match_pct)
    return [{"relative_view_deg": k, "mean_match_pct": float(np.mean(v)), "pairs": len(v)}
            for k, v in sorted(rows.items())]


def lab_json(result, view_max: float, detect_pct: float) -> dict[str, Any]:  # type: ignore[no-untyped-def]
    from pvt_app.thresholds.coverage import TABLE_4_1
    from pvt_app.thresholds.detectability import illumination_interval

    interval = None
    if result.detectability is not None:
        found = illumination_interval(result.detectability, view_max, detect_pct)
        interval = None if found is None else asdict(found)
    return {
        "format": "pvt-lab/1",
        "grid": asdict(result.grid), "terrain": asdict(result.terrain), "seed": result.seed,
        "pictures": [{"view_deg": p.view_deg, "illum_deg": p.illum_deg, "sun_azimuth_deg": p.sun_azimuth_deg,
                      "features": p.n_features, "mask_px": p.mask_px, "features_per_px": p.features_per_px}
                     for p in result.pictures],
        "pairs": [asdict(p) for p in result.pairs],
        "match_by_relative_view": match_by_relative_view(result),
        "fit": {"k_view": result.decay.k_view, "k_illum": result.decay.k_illum},
        "table_4_1": {k: {"k_view": v.k_view, "k_illum": v.k_illum} for k, v in TABLE_4_1.items()},
        "detectability": None if result.detectability is None else result.detectability.to_json(),
        "illumination_interval": interval,
    }


def lab_text(data: dict[str, Any]) -> str:
    lines = [f"{len(data['pictures'])} pictures, {len(data['pairs'])} pairs "
             f"(seed {data['seed']}, {data['grid']['pixels']} px)",
             "eq. 4.3 fit              k_view   k_illum"]
    fit = data["fit"]
    lines.append(f"  this lab (in silico)   {fit['k_view']:.3f}    {fit['k_illum']:.3f}")
    for name, k in data["table_4_1"].items():
        lines.append(f"  Table 4.1 {name:<12} {k['k_view']:.3f}    {k['k_illum']:.3f}")
    lines.append("matches by relative view angle (same sun): " + ", ".join(
        f"{r['relative_view_deg']:g}° {r['mean_match_pct']:.0f}%" for r in data["match_by_relative_view"]))
    iv = data["illumination_interval"]
    if data["detectability"] is None:
        lines.append("detectability: too few pictures to fit (need 10)")
    elif iv is None:
        lines.append("detectability: the fit never reaches the target percentage")
    else:
        lines.append(f"illumination interval for ≥ {iv['target_pct']:g} % of peak features/px at view ≤ "
                     f"{iv['view_max_deg']:g}°: [{iv['min_deg']:.1f}°, {iv['max_deg']:.1f}°] "
                     f"(peak {iv['peak_illum_deg']:.1f}°; Table 7.1: [36°, 78°])")
    return "\n".join(lines)
