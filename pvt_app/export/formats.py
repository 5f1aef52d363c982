"""Plans out of pvt: JSON (pvt-plan/1), CSV image events, GeoJSON and KML maps, each a
`PlanExporter` registered through `pvt_register_exporters` like a plugin's (PDDL comes with
the pddl planner plugin); `write_plan` writes any registered format.

Geographic formats convert the site frame (ENU metres at `location`, DESIGN §3) to latitude,
longitude and height: WGS84 for Earth, a sphere of 1737.4 km for the Moon, a sphere of the
IAU mean radius 3389.5 km for Mars (planetocentric latitude, east longitude; on a sphere
planetocentric and planetographic latitude agree). Longitudes are written in −180…180.
Every file is written atomically.
"""

from __future__ import annotations

import csv
import io
from collections.abc import Callable
from dataclasses import dataclass
from datetime import UTC, datetime, timedelta
from pathlib import Path
from typing import Any
from xml.etree import ElementTree as ET

import numpy as np

from pvt_app.errors import InputError
from pvt_app.export.contract import PlanExporter
from pvt_app.files.atomic import write_json_atomic, write_text_atomic
from pvt_app.hookspecs import Register, hookimpl
from pvt_app.optwind.instance import Instance
from pvt_app.optwind.plan import Plan, plan_to_dict
from pvt_app.optwind.value import PlanScore, score_plan
from pvt_app.plugins import EXPORTERS, PluginHost, default_host
from pvt_app.world.build import World

BODY_RADIUS_M = {"moon": 1737.4e3, "mars": 3389.5e3}
CSV_COLUMNS = (
    "stop", "division", "position", "node", "arrival_s", "start_s", "utc", "x_m", "y_m", "z_m",
    "camera_z_m", "face", "earned", "expected", "reason",
)


def write_plan(plan: Plan, instance: Instance, world: World | None, path: str | Path, fmt: str,
               host: PluginHost | None = None) -> list[Path]:
    """Write `plan` (made for `instance`, built from `world`) to `path` with the exporter
    `fmt` of `host`; return the files written. 'pddl' writes domain.pddl and problem.pddl
    into the folder `path`; csv, geojson and kml need the world (positions, site location)."""
    exporter = _host(host).one(EXPORTERS, fmt, None, "--format")
    if exporter.needs_world and world is None:
        raise InputError(None, "--site", f"{fmt} export needs the site's world (positions, location)")
    return exporter.write(plan, instance, world, Path(path))


def format_for(path: str | Path, fmt: str | None, host: PluginHost | None = None) -> str:
    """`fmt`, or the format the file name's suffix implies."""
    if fmt:
        return fmt
    exporters = _host(host).exporters()
    suffix = Path(path).suffix.lower()
    found = [name for name, e in exporters.items() if suffix and suffix in e.suffixes]
    if not found:
        raise InputError(None, "--format", f"expected --format ({', '.join(sorted(exporters))}): "
                         f"the suffix of {str(path)!r} names none")
    return found[0]


def _host(host: PluginHost | None) -> PluginHost:
    return host or default_host()


@dataclass
class _Format:
    """One of pvt's own formats: `write` is the function that writes it."""

    name: str
    description: str
    suffixes: tuple[str, ...]
    needs_world: bool
    writer: Callable[[Plan, Instance, World | None, Path], list[Path]]

    def write(self, plan: Plan, instance: Instance, world: World | None, path: Path) -> list[Path]:
        return self.writer(plan, instance, world, path)


def _json(plan: Plan, inst: Instance, world: World | None, path: Path) -> list[Path]:
    return [write_json_atomic(path, plan_to_dict(plan, inst))]


def _csv(plan: Plan, inst: Instance, world: World | None, path: Path) -> list[Path]:
    assert world is not None
    return [write_text_atomic(path, plan_csv(world, inst, score_plan(inst, plan)))]


def _geojson(plan: Plan, inst: Instance, world: World | None, path: Path) -> list[Path]:
    assert world is not None
    return [write_json_atomic(path, plan_geojson(world, inst, plan, score_plan(inst, plan)))]


def _kml(plan: Plan, inst: Instance, world: World | None, path: Path) -> list[Path]:
    assert world is not None
    return [write_text_atomic(path, plan_kml(world, plan_geojson(world, inst, plan, score_plan(inst, plan))))]


CORE_FORMATS = (
    _Format("json", "the plan itself (pvt-plan/1)", (".json",), False, _json),
    _Format("csv", "one row per image: time, place, face, what it earned", (".csv",), True, _csv),
    _Format("geojson", "the route and stops on the map", (".geojson",), True, _geojson),
    _Format("kml", "the route and stops for Google Earth", (".kml",), True, _kml),
)


@hookimpl
def pvt_register_exporters(register: Register[PlanExporter]) -> None:
    for fmt in CORE_FORMATS:
        register(fmt)


# ---------------------------------------------------------------------------------------
# Image events


def mission_start_utc(world: World) -> datetime | None:
    """The site's `mission.start` as an aware UTC datetime, or None when it gives none."""
    text = world.site.mission.start
    if text is None:
        return None
    try:
        start = datetime.fromisoformat(text)
    except ValueError:
        raise InputError(world.loaded.path, "mission.start",
                         f"expected an ISO-8601 UTC time such as 2026-03-01T06:00:00Z, got {text!r}") from None
    return start.replace(tzinfo=UTC) if start.tzinfo is None else start.astimezone(UTC)


def _utc(start: datetime | None, seconds: float) -> str:
    if start is None or not np.isfinite(seconds):
        return ""
    return (start + timedelta(seconds=float(seconds))).isoformat().replace("+00:00", "Z")


def image_events(world: World, inst: Instance, score: PlanScore) -> list[dict[str, Any]]:
    """One row per image the plan takes, in order (the scorer's per-view results)."""
    start = mission_start_utc(world)
    rows = []
    for i, stop in enumerate(score.stops):
        division = stop.node // inst.n_positions
        x, y, z = (float(c) for c in world.positions[stop.position])
        for view in stop.views:
            rows.append({
                "stop": i, "division": division, "position": stop.position, "node": stop.node,
                "arrival_s": stop.arrival_s, "start_s": view.start_s, "utc": _utc(start, view.start_s),
                "x_m": x, "y_m": y, "z_m": z, "camera_z_m": float(world.cameras[stop.position, 2]),
                "face": view.face, "earned": view.earned, "expected": view.expected, "reason": view.reason,
            })
    return rows


def plan_csv(world: World, inst: Instance, score: PlanScore) -> str:
    out = io.StringIO()
    writer = csv.DictWriter(out, fieldnames=CSV_COLUMNS, lineterminator="\n")
    writer.writeheader()
    for row in image_events(world, inst, score):
        writer.writerow({k: _csv_number(k, v) for k, v in row.items()})
    return out.getvalue()


def _csv_number(column: str, value: Any) -> Any:
    """Millisecond times, 0.1 mm coordinates, value to 6 significant digits (exact when short)."""
    if not isinstance(value, float):
        return value
    if column.endswith("_s"):
        return f"{value:.3f}"
    if column.endswith("_m"):
        return f"{value:.4f}"
    return f"{value:.6g}"


# ---------------------------------------------------------------------------------------
# Geodetic maps


def body_ellipsoid(world: World):  # type: ignore[no-untyped-def]
    """The pymap3d ellipsoid of the site's body; InputError for body 'other'."""
    import pymap3d

    body = world.site.body
    if body == "earth":
        return pymap3d.Ellipsoid.from_name("wgs84")
    if body in BODY_RADIUS_M:
        r = BODY_RADIUS_M[body]
        return pymap3d.Ellipsoid(r, r, name=body, model=body)
    raise InputError(world.loaded.path, "body",
                     f"expected earth, moon or mars for a map export (latitude/longitude); body {body!r} "
                     "has no known shape: export csv or json instead")


def enu_to_geodetic(world: World, enu: np.ndarray) -> np.ndarray:
    """Site ENU metres [N, 3] → (lat°, lon° in −180…180, height m above the body's
    reference surface) [N, 3]."""
    import pymap3d

    ell, loc = body_ellipsoid(world), world.site.location
    enu = np.asarray(enu, float).reshape(-1, 3)
    lat, lon, h = pymap3d.enu2geodetic(enu[:, 0], enu[:, 1], enu[:, 2], loc.lat_deg, loc.lon_deg,
                                       loc.elevation_m, ell=ell, deg=True)
    lon = (np.asarray(lon) + 180.0) % 360.0 - 180.0
    return np.column_stack([lat, lon, h])


def geodetic_to_enu(world: World, llh: np.ndarray) -> np.ndarray:
    """Inverse of `enu_to_geodetic`: (lat°, lon°, height m) [N, 3] → site ENU metres [N, 3]."""
    import pymap3d

    ell, loc = body_ellipsoid(world), world.site.location
    llh = np.asarray(llh, float).reshape(-1, 3)
    e, n, u = pymap3d.geodetic2enu(llh[:, 0], llh[:, 1], llh[:, 2], loc.lat_deg, loc.lon_deg,
                                   loc.elevation_m, ell=ell, deg=True)
    return np.column_stack([e, n, u])


def _lon_lat_h(llh: np.ndarray) -> list[list[float]]:
    return [[float(lon), float(lat), float(h)] for lat, lon, h in llh]


def plan_geojson(world: World, inst: Instance, plan: Plan, score: PlanScore) -> dict[str, Any]:
    """A FeatureCollection: one Point per stop (the rover's ground position) and the route
    as a LineString along the driven legs. Coordinates are [lon, lat, height]."""
    from pvt_app.world.routes import route_points

    start_pos = inst.spec.positions.start
    order = [start_pos] + [s.position for s in score.stops]
    end = inst.spec.positions.end
    if end is not None:
        order.append(end)
    line = _lon_lat_h(enu_to_geodetic(world, route_points(world, order)))
    ground = _lon_lat_h(enu_to_geodetic(world, world.positions[[s.position for s in score.stops]]))
    t0 = mission_start_utc(world)
    features = [{
        "type": "Feature",
        "geometry": {"type": "LineString", "coordinates": line},
        "properties": {"kind": "route", "planner": plan.planner, "path_length_m": score.path_length_m,
                       "value_pct": score.value_pct, "expected_value_pct": score.expected_value_pct},
    }]
    for i, (stop, coords) in enumerate(zip(score.stops, ground)):
        features.append({
            "type": "Feature",
            "geometry": {"type": "Point", "coordinates": coords},
            "properties": {
                "kind": "stop", "stop": i, "division": stop.node // inst.n_positions, "position": stop.position,
                "arrival_s": stop.arrival_s, "start_s": stop.start_s, "utc": _utc(t0, stop.start_s) or None,
                "enu_m": [float(c) for c in world.positions[stop.position]],
                "faces": [v.face for v in stop.views], "reasons": [v.reason for v in stop.views],
                "earned": sum(v.earned for v in stop.views),
                "cumulative_value_pct": stop.cumulative_value_pct,
            },
        })
    body = world.site.body
    datum = "WGS84" if body == "earth" else f"sphere of radius {BODY_RADIUS_M[body]:.0f} m"
    return {"type": "FeatureCollection", "name": world.site.name, "pvt_body": body, "pvt_datum": datum,
            "features": features}


KML_NS = "http://www.opengis.net/kml/2.2"


def plan_kml(world: World, geojson: dict[str, Any]) -> str:
    """KML 2.2 of `plan_geojson`'s features (a Moon or Mars site carries the
    `hint="target=…"` that globe viewers use to pick the body)."""
    ET.register_namespace("", KML_NS)
    root = ET.Element(f"{{{KML_NS}}}kml")
    if world.site.body != "earth":
        root.set("hint", f"target={world.site.body}")
    doc = ET.SubElement(root, f"{{{KML_NS}}}Document")
    ET.SubElement(doc, f"{{{KML_NS}}}name").text = f"{world.site.name} plan"
    for feature in geojson["features"]:
        props, geom = feature["properties"], feature["geometry"]
        mark = ET.SubElement(doc, f"{{{KML_NS}}}Placemark")
        if props["kind"] == "route":
            ET.SubElement(mark, f"{{{KML_NS}}}name").text = "route"
            shape = ET.SubElement(mark, f"{{{KML_NS}}}LineString")
            coords = geom["coordinates"]
        else:
            ET.SubElement(mark, f"{{{KML_NS}}}name").text = f"stop {props['stop']} (position {props['position']})"
            ET.SubElement(mark, f"{{{KML_NS}}}description").text = _stop_description(props)
            shape = ET.SubElement(mark, f"{{{KML_NS}}}Point")
            coords = [geom["coordinates"]]
        ET.SubElement(shape, f"{{{KML_NS}}}altitudeMode").text = "clampToGround"
        ET.SubElement(shape, f"{{{KML_NS}}}coordinates").text = " ".join(
            f"{lon!r},{lat!r},{h!r}" for lon, lat, h in coords)
    ET.indent(root)
    return '<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="unicode") + "\n"


def _stop_description(props: dict[str, Any]) -> str:
    when = props["utc"] or f"t = {props['start_s']:.0f} s"
    faces = ", ".join(f"{f} ({r})" for f, r in zip(props["faces"], props["reasons"])) or "none"
    return f"division {props['division']}, imaging from {when}; faces: {faces}"


# ---------------------------------------------------------------------------------------
