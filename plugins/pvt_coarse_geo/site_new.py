"""`pvt site new`: write a commented, valid site file for a feature given by a lat/lon
outline (KML or GeoJSON) or a DEM, with defaults a planner can start from.

The file is checked before it is written: it must load, and its coarse model must build
(so a bad outline or DEM is reported now, against the option that named it). It is written
atomically and never over an existing file unless `--force`.
"""

from __future__ import annotations

import argparse
import os
import tempfile
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path

from pvt_app.errors import InputError

#: Per body: (start after sunrise, duration, divisions, rover speed m/s, what it is).
MISSION_DEFAULTS = {
    "moon": ("24h", "300h", 12, 0.05, "most of the ~354 h lunar daylight, in 25 h divisions"),
    "mars": ("1h", "10h", 10, 0.04, "a 10 h working sol, in 1 h divisions"),
    "earth": ("1h", "10h", 5, 0.5, "a 10 h field day, in 2 h divisions as at King's Bowl (thesis §7.1)"),
}
BODY_NAMES = {"moon": "the Moon", "mars": "Mars", "earth": "Earth"}


def add_site_new_arguments(sp: argparse.ArgumentParser) -> None:
    sp.add_argument("--body", required=True, choices=sorted(MISSION_DEFAULTS), help="the body the feature is on")
    sp.add_argument("--lat", type=float, required=True, help="latitude of the feature centre, degrees north")
    sp.add_argument("--lon", type=float, required=True, help="longitude of the feature centre, degrees east")
    src = sp.add_mutually_exclusive_group(required=True)
    src.add_argument("--outline", help="the rim traced as a KML or GeoJSON polygon (lon/lat)")
    src.add_argument("--dem", help="an elevation raster (GeoTIFF, PDS3 .IMG, ISIS3 .cub, any GDAL raster, or .npy); "
                     "one with a CRS is read around --lat/--lon, --trim-radius × 1.25 of it")
    ext = sp.add_mutually_exclusive_group()
    ext.add_argument("--depth", type=float, help="with --outline: a pit this many metres deep")
    ext.add_argument("--height", type=float, help="with --outline: a rock or mesa this many metres high")
    sp.add_argument("--spacing", type=float, help="with --dem: sample spacing in metres (needed for .npy)")
    sp.add_argument("--face-m", type=float, help="with --dem: face size in metres (default 3 DEM samples)")
    sp.add_argument("--trim-radius", type=float, help="with --dem: radius of the coarse model in metres")
    sp.add_argument("--start", help="mission start, ISO-8601 UTC (for a date-aware sun)")
    sp.add_argument("--name", help="site name (default: the output file's name)")
    sp.add_argument("-o", "--output", required=True, help="the site file to write (.yaml)")
    sp.add_argument("--force", action="store_true", help="overwrite the output file if it exists")


@dataclass(frozen=True)
class NewSite:
    body: str
    lat: float
    lon: float
    output: Path
    name: str
    outline: Path | None = None
    dem: Path | None = None
    depth: float | None = None
    height: float | None = None
    spacing: float | None = None
    face_m: float | None = None
    trim_radius: float | None = None
    start: str | None = None


def cmd_site_new(args: argparse.Namespace) -> int:
    from pvt_app.files.atomic import write_text_atomic

    spec = new_site_from_args(args)
    text = site_text(spec)
    check_site_text(text, spec)
    write_text_atomic(spec.output, text)
    print(f"wrote {spec.output} (try: pvt world {spec.output})")
    return 0


def new_site_from_args(args: argparse.Namespace) -> NewSite:
    if not -90.0 <= args.lat <= 90.0:
        raise InputError("command line", "--lat", f"expected a latitude from -90 to 90 degrees, got {args.lat:g}")
    if not -360.0 <= args.lon <= 360.0:
        raise InputError("command line", "--lon", f"expected a longitude from -360 to 360 degrees, got {args.lon:g}")
    output = Path(args.output)
    if output.exists() and not args.force:
        raise InputError(output, None, "the file exists; expected a new file name, or --force to overwrite it")
    if output.suffix.lower() not in (".yaml", ".yml"):
        raise InputError("command line", "--output", f"expected a .yaml file name, got {output.name}")
    if args.outline and args.depth is None and args.height is None:
        raise InputError("command line", "--depth", "with --outline, expected --depth M (a pit) or --height M (a rock or mesa)")
    if args.dem and (args.depth is not None or args.height is not None):
        raise InputError("command line", "--depth" if args.depth is not None else "--height",
                         "a DEM gives the feature's depth or height itself; leave the option out")
    for key in ("depth", "height", "spacing", "face_m", "trim_radius"):
        value = getattr(args, key)
        if value is not None and not value > 0:
            raise InputError("command line", "--" + key.replace("_", "-"), f"expected a positive number of metres, got {value:g}")
    return NewSite(args.body, args.lat, args.lon, output, args.name or output.stem,
                   _existing(args.outline, "--outline"), _existing(args.dem, "--dem"), args.depth, args.height,
                   args.spacing, args.face_m, args.trim_radius, _utc(args.start))


def _existing(name: str | None, option: str) -> Path | None:
    if name is None:
        return None
    path = Path(name)
    if not path.is_file():
        raise InputError("command line", option, f"no such file: {name}")
    return path


def _utc(text: str | None) -> str | None:
    if text is None:
        return None
    try:
        when = datetime.fromisoformat(text.replace("Z", "+00:00"))
    except ValueError:
        raise InputError("command line", "--start", f"expected an ISO-8601 UTC time such as 2026-03-01T06:00:00Z, got {text!r}") from None
    when = when.replace(tzinfo=UTC) if when.tzinfo is None else when.astimezone(UTC)
    return when.strftime("%Y-%m-%dT%H:%M:%SZ")


# --------------------------------------------------------------------------------- the text


def site_text(spec: NewSite) -> str:
    return "\n".join([*_header(spec), *_place(spec), *_mission(spec), *_coarse(spec), *_positions(spec),
                      *_rover(spec), *_rest()]) + "\n"


def _rel(path: Path, spec: NewSite) -> str:
    return os.path.relpath(path.resolve(), spec.output.resolve().parent)


def _header(spec: NewSite) -> list[str]:
    stamp = datetime.now(UTC).strftime("%Y-%m-%dT%H:%M:%SZ")
    if spec.outline is None:
        what = f"the DEM {spec.dem.name if spec.dem else ''} trimmed around the feature"
    elif spec.depth is not None:
        what = f"{spec.outline.name} projected {spec.depth:g} m down (a pit)"
    else:
        what = f"{spec.outline.name} raised {spec.height:g} m (a rock or mesa)"
    return [
        f"# Written by `pvt site new` at {stamp}. Every key is explained in docs/sites.md; edit freely.",
        f"# Feature: {what}, at {abs(spec.lat):g}° {'N' if spec.lat >= 0 else 'S'}, "
        f"{abs(spec.lon):g}° {'E' if spec.lon >= 0 else 'W'} on {BODY_NAMES[spec.body]}.",
        "# The defaults below are a starting point: check the camera, the rover and the thresholds.",
        f"name: {spec.name}",
        f"description: {what} on {BODY_NAMES[spec.body]}",
    ]


def _place(spec: NewSite) -> list[str]:
    return [
        f"body: {spec.body}",
        f"location: {{lat_deg: {spec.lat:g}, lon_deg: {spec.lon:g}}}   # the site origin: the feature centre at rim level",
    ]


def _mission(spec: NewSite) -> list[str]:
    after, duration, divisions, _, what = MISSION_DEFAULTS[spec.body]
    lines = ["mission:"]
    if spec.start:
        lines.append(f'  start: "{spec.start}"   # calendar start, for a date-aware sun (the analytic sun ignores it)')
    lines += [
        f"  start_after_sunrise: {after}   # the analytic sun's t0",
        f"  duration: {duration}",
        f"  divisions: {divisions}   # {what}; `pvt world` reports the illumination change within one",
        "sun: {model: analytic}   # the sun on the equator once per solar day (thesis §3.1); a SPICE sun plugin may replace it",
    ]
    return lines


def _coarse(spec: NewSite) -> list[str]:
    if spec.outline is not None:
        extent = f"depth_m: {spec.depth:g}" if spec.depth is not None else f"height_m: {spec.height:g}"
        return [
            "coarse_model:",
            "  type: geo-outline   # a lat/lon outline converted to East-North-Up and extruded",
            f"  path: {_rel(spec.outline, spec)}",
            f"  {extent}",
            "faces: {angular: 16, vertical: 3}   # 16 columns around the outline, 3 rows top first",
        ]
    assert spec.dem is not None
    lines = ["coarse_model:", "  type: dem   # the DEM trimmed to a disc around the feature, cut into planar faces",
             f"  path: {_rel(spec.dem, spec)}"]
    if spec.spacing is not None:
        lines.append(f"  spacing_m: {spec.spacing:g}")
    lines.append(f"  face_m: {spec.face_m or 3 * (spec.spacing or _dem_spacing(spec)):g}   # face size")
    if spec.trim_radius is not None:
        lines.append(f"  trim_radius_m: {spec.trim_radius:g}")
    lines.append("  face_method: voxel   # or point-picking (thesis §6.2)")
    return lines


def _dem_spacing(spec: NewSite) -> float:
    """The DEM's own spacing at the site, from its header (a large product is not read)."""
    from pvt_coarse_geo.rasters import Place, RasterProblem, raster_spacing

    assert spec.dem is not None
    try:
        spacing = raster_spacing(spec.dem, Place(spec.lat, spec.lon, spec.body))
    except RasterProblem as problem:
        raise InputError("command line", "--dem", str(problem).replace("coarse_model.spacing_m", "--spacing M")) from None
    if spacing is None:
        raise InputError("command line", "--dem", f"{spec.dem.name}: a .npy grid carries no spacing; give --spacing M")
    return spacing


def _positions(spec: NewSite) -> list[str]:
    if spec.depth is not None:
        return ["positions: {mode: synthesize, per_column: 3, margin: 0.9}   # across the pit from each face column"]
    return ["positions: {mode: ring, count: 16, distance_from_edge_m: 5}   # around the feature"]


def _rover(spec: NewSite) -> list[str]:
    speed = MISSION_DEFAULTS[spec.body][3]
    lines = ["rover:", f"  speed_mps: {speed:g}", "  min_approach_m: 2   # how close to the feature's edge",
             "  start: 0", "  service_time: 60s   # per image"]
    if spec.dem is not None:
        lines.append("  max_slope_deg: 20   # A* paths over the DEM avoid steeper ground")
    return lines


def _rest() -> list[str]:
    return [
        "camera: {fov_deg: [60, 45], pixels: [1024, 768], height_m: 1.5}",
        "thresholds: table-7.1   # thesis Table 7.1; see docs/sites.md#thresholds",
        "scores: {step: 0.5, cap: 1.0}",
        "failure: {lambda_t_per_h: 0.0, lambda_d_per_m: 0.0}",
    ]


# -------------------------------------------------------------------------------- the check


def check_site_text(text: str, spec: NewSite) -> None:
    """Load the text as a site beside the output (so relative paths resolve) and build its
    coarse model; errors name the option that gave the bad input."""
    from pvt_app.site import load_site

    folder = spec.output.resolve().parent
    folder.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{spec.output.name}.", suffix=".check.yaml", dir=folder)
    try:
        with os.fdopen(fd, "w") as handle:
            handle.write(text)
        loaded = load_site(tmp)
        loaded.coarse_plugin.build(loaded.coarse_config, loaded)
    except InputError as exc:
        option = "--outline" if spec.outline is not None else "--dem"
        if exc.key and exc.key.startswith("coarse_model"):
            raise InputError("command line", option, exc.expected) from None
        raise InputError(spec.output, exc.key, exc.expected) from None
    finally:
        Path(tmp).unlink(missing_ok=True)
