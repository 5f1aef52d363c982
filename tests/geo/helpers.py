"""Helpers for the geographic coarse-model tests: sites written into a temporary folder."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import yaml

#: A small lunar pit site around which the tests vary the coarse model.
BASE_SITE: dict[str, Any] = {
    "name": "geo-test",
    "body": "moon",
    "location": {"lat_deg": 44.96, "lon_deg": 25.61},
    "mission": {"start_after_sunrise": "24h", "duration": "300h", "divisions": 6},
    "faces": {"angular": 8, "vertical": 2},
    "positions": {"mode": "ring", "count": 8, "distance_from_edge_m": 5},
    "rover": {"speed_mps": 0.05, "min_approach_m": 2},
}


def write_site(folder: Path, coarse_model: dict[str, Any], **changes: Any) -> Path:
    data = {**BASE_SITE, "coarse_model": coarse_model, **changes}
    path = folder / "site.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def square_ring(lat0: float, lon0: float, half_deg: float) -> list[tuple[float, float]]:
    """Corners (lat, lon) of a lat/lon square, counterclockwise from the north-east."""
    return [(lat0 + half_deg, lon0 + half_deg), (lat0 + half_deg, lon0 - half_deg),
            (lat0 - half_deg, lon0 - half_deg), (lat0 - half_deg, lon0 + half_deg)]


def kml_text(lat_lon: list[tuple[float, float]], close: bool = True, tag: str = "LinearRing") -> str:
    pts = [*lat_lon, lat_lon[0]] if close else list(lat_lon)
    coords = " ".join(f"{lon:.9f},{lat:.9f},0" for lat, lon in pts)
    ring = f"<{tag}><coordinates>{coords}</coordinates></{tag}>"
    if tag == "LinearRing":
        ring = f"<Polygon><outerBoundaryIs>{ring}</outerBoundaryIs></Polygon>"
    return ('<?xml version="1.0" encoding="UTF-8"?>\n<kml xmlns="http://www.opengis.net/kml/2.2">'
            f"<Document><Placemark><name>pit</name>{ring}</Placemark></Document></kml>\n")


def geojson_text(lat_lon: list[tuple[float, float]], close: bool = True) -> str:
    pts = [*lat_lon, lat_lon[0]] if close else list(lat_lon)
    geometry = {"type": "Polygon", "coordinates": [[[lon, lat] for lat, lon in pts]]}
    return json.dumps({"type": "Feature", "properties": {"name": "pit"}, "geometry": geometry})


def wobbly_ring(lat0: float, lon0: float, radius_deg: float, n: int = 11) -> list[tuple[float, float]]:
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    r = radius_deg * (1 + 0.15 * np.sin(3 * t))
    return [(lat0 + float(a), lon0 + float(b)) for a, b in zip(r * np.cos(t), r * np.sin(t) * 1.4)]
