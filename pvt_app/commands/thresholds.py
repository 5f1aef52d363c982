"""`pvt thresholds …`: the Chapter 4 calculator (`pvt thresholds lab`, the in-silico lab,
comes with the simulated rover plugin, whose renderer it uses)."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from pvt_app.errors import InputError
from pvt_app.hookspecs import CommandRegister


def add_thresholds_arguments(sp: argparse.ArgumentParser) -> None:
    """The calculator's options on `sp`."""
    sp.add_argument("--resolution", type=float, help="target 3D resolution, metres (required)")
    sp.add_argument("--camera", help="camera name: canon-t3-100mm, or 'site' for the site's own "
                    "(default: 'site' with --site, else canon-t3-100mm)")
    sp.add_argument("--p-ratio", type=float, default=3.0, help="image pixels per 3D point along an axis (default 3)")
    sp.add_argument("--match-pct", type=float, default=5.0,
                    help="target percent of features matched between a pair (default 5, Table 7.1's)")
    sp.add_argument("--rock", default="all", help="Table 4.1 row for k_view, k_illum: basalt, lava, lace, all")
    sp.add_argument("--k", nargs=2, type=float, metavar=("K_VIEW", "K_ILLUM"),
                    help="measured eq. 4.3 rates per degree (e.g. from `pvt thresholds lab`) instead of --rock")
    sp.add_argument("--relative-view-max", type=float,
                    help="fix the relative view ceiling (deg); eq. 4.4 gives the illumination one")
    sp.add_argument("--localisation-px", type=float, default=0.2,
                    help="feature localisation precision, pixels (default 0.2)")
    sp.add_argument("--distance", type=float, help="expected viewing distance, m: sets the max view angle (eq. 4.2)")
    sp.add_argument("--detectability", help="detection-rate surface: JSON from `pvt thresholds lab -o`, a CSV of "
                    "view_deg, illumination_deg, features_per_px, or 'none' (default: the surface of the in-silico "
                    "lab's default run, a synthetic rock)")
    sp.add_argument("--detect-pct", type=float, default=60.0,
                    help="target percent of the peak detection rate for the illumination interval (default 60)")
    sp.add_argument("--site", help="site file or built-in name: its camera and thresholds")
    sp.add_argument("-o", "--output", help="with --site: write a copy of the site with thresholds filled here")
    sp.add_argument("--json", action="store_true")


def cmd_thresholds(args: argparse.Namespace) -> int:
    """Run the calculator."""
    from pvt_app.thresholds.calculator import calculate, report_text

    loaded = _load_site(args.site)
    inputs = _inputs(args, loaded)
    try:
        report = calculate(inputs)
    except ValueError as exc:
        raise InputError("pvt thresholds", None, str(exc)) from None
    changes: list[str] = []
    if args.output:
        if loaded is None:
            raise InputError("-o", None, "expected --site SITE too: -o writes a copy of that site")
        from pvt_app.thresholds.sitefill import write_filled_site

        changes = write_filled_site(loaded.path, loaded.site, report, Path(args.output))
    if args.json:
        data = report.to_json() | ({"wrote": args.output, "changes": changes} if args.output else {})
        print(json.dumps(data, indent=1))
    else:
        print(report_text(report))
        if args.output:
            print(f"wrote {args.output}" + "".join(f"\n  {c}" for c in changes))
    return 0


def _load_site(name: str | None):  # type: ignore[no-untyped-def]
    if name is None:
        return None
    from pvt_app.site import load_site

    return load_site(name)


def _inputs(args: argparse.Namespace, loaded):  # type: ignore[no-untyped-def]
    from pvt_app.thresholds.calculator import CalculatorInputs
    from pvt_app.thresholds.cameras import camera_by_name, site_camera
    from pvt_app.thresholds.coverage import TABLE_4_1

    if args.resolution is None:
        raise InputError("--resolution", None, "expected a target 3D resolution in metres, e.g. --resolution 0.1")
    if not args.resolution > 0:
        raise InputError("--resolution", None, f"expected a 3D resolution > 0 m, got {args.resolution:g}")
    if args.rock not in TABLE_4_1:
        raise InputError("--rock", None, f"expected one of {', '.join(TABLE_4_1)}, got {args.rock!r}")
    decay = None
    if args.k is not None:
        from pvt_app.thresholds.coverage import MatchDecay

        try:
            decay = MatchDecay(*args.k)
        except ValueError as exc:
            raise InputError("--k", None, str(exc)) from None
    site_cam = site_camera(loaded.site.camera) if loaded is not None else None
    camera = camera_by_name(args.camera or ("site" if loaded is not None else "canon-t3-100mm"), site_cam)
    detect, source = None, ""
    if args.detectability != "none":
        from pvt_app.thresholds.detectability import default_detectability, load_detectability

        detect = load_detectability(args.detectability) if args.detectability else default_detectability()
        source = args.detectability or "the in-silico lab's default run (a synthetic rock; give your own)"
    view_max = None
    if loaded is not None and loaded.site.thresholds.angle_mode == "vector":
        view_max = loaded.site.thresholds.view_max_deg
    return CalculatorInputs(camera=camera, resolution_m=args.resolution, p_ratio=args.p_ratio,
                            match_pct=args.match_pct, localisation_px=args.localisation_px, rock=args.rock, decay=decay,
                            distance_m=args.distance, relative_view_max_deg=args.relative_view_max,
                            view_max_deg=view_max, detectability=detect, detect_pct=args.detect_pct,
                            detectability_source=source)


def add_commands(commands: CommandRegister) -> None:
    sp = commands.add("thresholds", cmd_thresholds,
                      "Chapter 4 calculator: thresholds from camera, resolution and lab data")
    add_thresholds_arguments(sp)
