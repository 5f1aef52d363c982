"""Outlines of a feature in latitude/longitude, from a KML file, a GeoJSON file or a YAML
list, checked and converted to the site frame.

A KML outline is a `LinearRing` (alone or as a `Polygon`'s outer boundary) or a closed
`LineString`; a GeoJSON outline is a `Polygon`'s exterior ring (in a `Feature`, a
`FeatureCollection` or bare). Both formats write longitude first and must close the ring
(the first and last points equal). A YAML list gives `[lat, lon]` pairs, each corner once:
the ring is closed implicitly (repeating the first point at the end is allowed).
Rings must not cross themselves; latitudes must lie in [−90°, 90°], longitudes in
[−360°, 360°].
"""

from __future__ import annotations

import json
import re
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from pvt_app.errors import InputError

#: Two points closer than this (degrees, ~1 mm on Earth) are the same point.
SAME_POINT_DEG = 1e-8


@dataclass(frozen=True)
class GeoRing:
    """A closed outline: latitudes and longitudes [N] in degrees, each corner once."""

    lat_deg: np.ndarray
    lon_deg: np.ndarray
    name: str = ""


class OutlineProblem(ValueError):
    """What is wrong with an outline, said so the user can fix it; the caller adds the
    file and key."""


def read_outline_file(path: Path, feature: str | None) -> GeoRing:
    """The one outline in a KML (.kml) or GeoJSON (.geojson, .json) file; `feature` picks a
    Placemark or Feature by name when the file holds several."""
    from pvt_app.boundary import reading

    suffix = path.suffix.lower()
    if not path.is_file():
        raise OutlineProblem(f"no such file: {path}")
    try:
        with reading(path, passing=(OutlineProblem,)):  # a truncated KML, odd GeoJSON: bad input naming it
            if suffix == ".kml":
                rings = _kml_rings(path)
            elif suffix in (".geojson", ".json"):
                rings = _geojson_rings(path)
            else:
                raise OutlineProblem(f"expected a .kml, .geojson or .json file, got {path.name}")
            return _pick(rings, feature, path)
    except OutlineProblem as problem:
        raise _named(path, problem) from None


def ring_from_points(points: list[Any]) -> GeoRing:
    """A YAML list of [lat, lon] pairs, closed implicitly."""
    pts = np.asarray(points, float)
    if pts.ndim != 2 or pts.shape[1] != 2:
        raise OutlineProblem("expected a list of [lat_deg, lon_deg] pairs")
    if len(pts) > 1 and np.all(np.abs(pts[0] - pts[-1]) < SAME_POINT_DEG):
        pts = pts[:-1]
    return _checked(pts[:, 0], pts[:, 1], "", "points_deg")


# --------------------------------------------------------------------------------------- KML


def _kml_rings(path: Path) -> list[GeoRing]:
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # fastkml warns when lxml is absent; not the user's business
        from fastkml import kml
        try:
            doc = kml.KML.parse(str(path))
        except Exception as exc:  # noqa: BLE001 -- XML and KML errors of many kinds
            raise OutlineProblem(f"cannot parse {path.name} as KML ({exc})") from None
    rings = []
    raw = _raw_kml_coordinates(path)
    for i, (name, geometry) in enumerate(_placemarks(doc)):
        kind = type(geometry).__name__
        if kind == "Polygon":
            coords = geometry.exterior.coords
        elif kind in ("LinearRing", "LineString"):
            coords = geometry.coords
        else:
            continue
        # pygeoif closes rings silently, so closure is checked on the file's own text.
        text = raw[i] if i < len(raw) else coords
        rings.append(_closed_ring(np.asarray(text, float), name or f"placemark {i}",
                                  "KML " + ("LinearRing" if kind != "LineString" else "LineString")))
    return rings


def _placemarks(feature: Any) -> list[tuple[str, Any]]:
    out = []
    geometry = getattr(feature, "geometry", None)
    if geometry is not None:
        out.append((getattr(feature, "name", "") or "", geometry))
    for child in getattr(feature, "features", None) or []:
        out += _placemarks(child)
    return out


def _raw_kml_coordinates(path: Path) -> list[np.ndarray]:
    """Per Placemark in document order, the first outline's coordinates as written."""
    root = ET.parse(path).getroot()
    out = []
    for placemark in root.iter():
        if not placemark.tag.endswith("Placemark"):
            continue
        for el in placemark.iter():
            if el.tag.endswith("coordinates") and el.text:
                out.append(_parse_kml_coordinates(el.text))
                break
    return out


def _parse_kml_coordinates(text: str) -> np.ndarray:
    tuples = [t for t in re.split(r"\s+", text.strip()) if t]
    return np.array([[float(v) for v in t.split(",")[:2]] for t in tuples], float)


# ------------------------------------------------------------------------------------ GeoJSON


def _geojson_rings(path: Path) -> list[GeoRing]:
    try:
        data = json.loads(path.read_text())
    except (OSError, ValueError) as exc:
        raise OutlineProblem(f"cannot parse {path.name} as GeoJSON ({exc})") from None
    rings: list[GeoRing] = []
    for name, geometry in _geojson_geometries(data):
        if geometry.get("type") != "Polygon":
            continue
        coords = geometry.get("coordinates") or []
        if not coords or not isinstance(coords[0], list):
            raise OutlineProblem(f"{name or 'a Polygon'}: expected coordinates [[[lon, lat], ...]]")
        try:
            ring = np.asarray([p[:2] for p in coords[0]], float)
        except (TypeError, ValueError, IndexError):
            raise OutlineProblem(f"{name or 'a Polygon'}: expected [lon, lat] number pairs") from None
        rings.append(_closed_ring(ring, name or f"polygon {len(rings)}", "GeoJSON ring"))
    return rings


def _geojson_geometries(data: Any) -> list[tuple[str, dict[str, Any]]]:
    if not isinstance(data, dict):
        raise OutlineProblem("expected a GeoJSON object (FeatureCollection, Feature or Polygon)")
    kind = data.get("type")
    if kind == "FeatureCollection":
        return [g for f in data.get("features") or [] for g in _geojson_geometries(f)]
    if kind == "Feature":
        name = str((data.get("properties") or {}).get("name") or "")
        geometry = data.get("geometry") or {}
        return [(name, geometry)] if isinstance(geometry, dict) else []
    return [("", data)]


# ------------------------------------------------------------------------------------ checks


def _closed_ring(lon_lat: np.ndarray, name: str, what: str) -> GeoRing:
    if lon_lat.ndim != 2 or len(lon_lat) < 4:
        raise OutlineProblem(f"{name}: expected a {what} of at least 4 points (3 corners and the first again)")
    if np.any(np.abs(lon_lat[0] - lon_lat[-1]) >= SAME_POINT_DEG):
        raise OutlineProblem(
            f"{name}: the outline is not closed: a {what} must end where it starts "
            f"(first point {_fmt(lon_lat[0])}, last {_fmt(lon_lat[-1])}, as lon,lat)"
        )
    pts = lon_lat[:-1]
    return _checked(pts[:, 1], pts[:, 0], name, name)


def _checked(lat: np.ndarray, lon: np.ndarray, name: str, label: str) -> GeoRing:
    bad = np.flatnonzero(~np.isfinite(lat) | (np.abs(lat) > 90.0))
    if len(bad):
        raise OutlineProblem(f"{label}: point {int(bad[0])} has latitude {lat[bad[0]]:g}; expected -90 to 90 degrees")
    bad = np.flatnonzero(~np.isfinite(lon) | (np.abs(lon) > 360.0))
    if len(bad):
        raise OutlineProblem(f"{label}: point {int(bad[0])} has longitude {lon[bad[0]]:g}; expected -360 to 360 degrees")
    if len(lat) < 3:
        raise OutlineProblem(f"{label}: expected at least 3 distinct corners, got {len(lat)}")
    return GeoRing(lat, lon, name)


def check_simple(xy: np.ndarray, label: str) -> None:
    """The ring [N, 2] (site metres, open) encloses an area and does not cross itself."""
    from shapely.geometry import LinearRing, Polygon
    from shapely.validation import explain_validity

    ring = LinearRing(xy)
    if not ring.is_simple:
        poly = Polygon(xy)
        raise OutlineProblem(f"{label}: the outline crosses itself ({explain_validity(poly)}, in site metres); "
                             "expected a simple closed outline")
    if Polygon(xy).area < 1e-6:
        raise OutlineProblem(f"{label}: expected an outline enclosing a non-zero area")


def _pick(rings: list[GeoRing], feature: str | None, path: Path) -> GeoRing:
    if feature is not None:
        named = [r for r in rings if r.name == feature]
        if not named:
            raise OutlineProblem(f"no outline named {feature!r} in {path.name} "
                                 f"(found: {', '.join(r.name for r in rings) or 'none'})")
        return named[0]
    if not rings:
        raise OutlineProblem(f"{path.name} holds no outline (expected a Polygon, LinearRing or closed LineString)")
    if len(rings) > 1:
        raise OutlineProblem(f"{path.name} holds {len(rings)} outlines ({', '.join(r.name for r in rings)}); "
                             "choose one with coarse_model.feature")
    return rings[0]


def _fmt(p: np.ndarray) -> str:
    return f"{p[0]:.7f},{p[1]:.7f}"


def as_input_error(problem: OutlineProblem, source: str, key: str) -> InputError:
    return InputError(source, key, str(problem))


def _named(path: Path, problem: OutlineProblem) -> OutlineProblem:
    """The problem with the outline file's name in front (the site names only its key)."""
    text = str(problem)
    return problem if path.name in text else OutlineProblem(f"{path.name}: {text}")
