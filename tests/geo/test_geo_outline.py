"""`geo-outline`: lat/lon outlines from KML, GeoJSON or YAML, in the site frame (DESIGN §3)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from pvt_coarse_geo.frames import MOON_RADIUS_M, lat_lon_to_enu

from pvt_app.errors import InputError
from pvt_app.site import load_site
from pvt_app.world import build_world
from tests.geo.helpers import geojson_text, kml_text, square_ring, wobbly_ring, write_site

LAT0, LON0 = 44.96, 25.61


def test_a_thousandth_of_a_degree_of_latitude_is_111_m_on_earth_at_43_n():
    p = lat_lon_to_enu(np.array([43.001, 43.0]), np.array([-113.22, -113.219]), 43.0, -113.22, "earth")
    # WGS84 meridian arc at 43°: 111.09 m per 1/1000°; a parallel: 81.53 m (cos 43° × 111.4)
    assert p[0, 1] == pytest.approx(111.09, abs=0.02) and abs(p[0, 0]) < 1e-6
    assert p[1, 0] == pytest.approx(81.53, abs=0.02) and abs(p[1, 1]) < 0.01


def test_a_1_km_square_on_the_moon_is_1_km_across():
    """Sphere of 1737.4 km: 1 km north is 1000 / R radians of latitude."""
    half = math.degrees(500.0 / MOON_RADIUS_M)
    east = math.degrees(500.0 / (MOON_RADIUS_M * math.cos(math.radians(LAT0))))
    lat = np.array([LAT0 + half, LAT0 - half, LAT0, LAT0])
    lon = np.array([LON0, LON0, LON0 + east, LON0 - east])
    p = lat_lon_to_enu(lat, lon, LAT0, LON0, "moon")
    assert p[0, 1] - p[1, 1] == pytest.approx(1000.0, abs=0.05)
    assert p[2, 0] - p[3, 0] == pytest.approx(1000.0, abs=0.05)
    assert p[0, 2] == pytest.approx(-500.0**2 / (2 * MOON_RADIUS_M), rel=1e-3)  # curvature drop


def test_mars_uses_the_iau_mean_radius():
    p = lat_lon_to_enu(np.array([0.001]), np.array([137.44]), 0.0, 137.44, "mars")
    assert p[0, 1] == pytest.approx(3_389_500 * math.radians(0.001), rel=1e-6)


def faces_from(tmp_path, name, text=None, **model):
    if text is not None:
        (tmp_path / name).write_text(text)
        model["path"] = name
    world = build_world(load_site(write_site(tmp_path, {"type": "geo-outline", "depth_m": 40, **model})))
    return world


def test_kml_geojson_and_yaml_outlines_give_the_same_faces(tmp_path):
    ring = wobbly_ring(LAT0, LON0, 0.002)
    kml = faces_from(tmp_path, "pit.kml", kml_text(ring)).faces
    geo = faces_from(tmp_path, "pit.geojson", geojson_text(ring)).faces
    yml = faces_from(tmp_path, "", points_deg=[list(p) for p in ring]).faces
    assert len(kml) == 16
    for other in (geo, yml):
        np.testing.assert_allclose(other.center, kml.center, atol=1e-4)  # KML text keeps 1e-9°
        np.testing.assert_allclose(other.normal, kml.normal, atol=1e-6)


def test_the_outline_is_extruded_to_the_depth_with_faces_from_north(tmp_path):
    ring = wobbly_ring(LAT0, LON0, 0.002)
    world = faces_from(tmp_path, "", points_deg=[list(p) for p in ring])
    faces = world.faces
    assert faces.corners[:, :, 2].min() == pytest.approx(-40.0) and faces.corners[:, :, 2].max() == 0.0
    assert list(faces.row[:8]) == [0] * 8 and list(faces.column[:8]) == list(range(8))
    # column 0 straddles north of the centroid, and its normal points into the pit (south)
    assert faces.center[0, 1] > 0 and abs(faces.center[0, 0]) < faces.width[0] / 2
    assert faces.normal[0, 1] < -0.5
    # 0.002° of latitude on the Moon is 60.6 m: the outline spans about twice that north-south
    span = np.ptp(world.model.footprint[:, 1])
    assert span == pytest.approx(2 * 0.002 * math.pi / 180 * MOON_RADIUS_M, rel=0.2)


def test_a_raised_outline_has_outward_faces_above_the_ground(tmp_path):
    ring = square_ring(LAT0, LON0, 0.0005)
    site = write_site(tmp_path, {"type": "geo-outline", "points_deg": [list(p) for p in ring], "height_m": 12},
                      positions={"mode": "ring", "count": 8, "distance_from_edge_m": 25})
    world = build_world(load_site(site))
    faces = world.faces
    assert faces.corners[:, :, 2].min() == pytest.approx(0.0) and faces.corners[:, :, 2].max() == pytest.approx(12)
    outward = np.einsum("pk,pk->p", faces.normal[:, :2], faces.center[:, :2])
    assert (outward > 0).all()
    assert faces.center[faces.row == 0, 2].min() > faces.center[faces.row == 1, 2].max()  # top row first
    assert world.visible.any(axis=0).all()  # ring positions around the block see every wall


# ------------------------------------------------------------------------------ bad input


def error_for(tmp_path, name=None, text=None, **model):
    if text is not None:
        (tmp_path / name).write_text(text)
    if name is not None:
        model["path"] = name
    site = write_site(tmp_path, {"type": "geo-outline", "depth_m": 40, **model})
    with pytest.raises(InputError) as info:
        build_world(load_site(site))
    return info.value


def test_an_unclosed_kml_ring_is_an_error(tmp_path):
    err = error_for(tmp_path, "open.kml", kml_text(wobbly_ring(LAT0, LON0, 0.002), close=False))
    assert err.key == "coarse_model.path" and err.source.endswith("site.yaml")
    assert "not closed" in err.expected and "LinearRing" in err.expected


def test_an_open_kml_linestring_is_an_error_and_a_closed_one_is_fine(tmp_path):
    ring = wobbly_ring(LAT0, LON0, 0.002)
    err = error_for(tmp_path, "line.kml", kml_text(ring, close=False, tag="LineString"))
    assert "not closed" in err.expected and "LineString" in err.expected
    closed = faces_from(tmp_path, "line2.kml", kml_text(ring, close=True, tag="LineString"))
    assert len(closed.faces) == 16


def test_an_unclosed_geojson_ring_is_an_error(tmp_path):
    err = error_for(tmp_path, "open.geojson", geojson_text(wobbly_ring(LAT0, LON0, 0.002), close=False))
    assert "not closed" in err.expected and "GeoJSON ring" in err.expected


def test_a_self_intersecting_outline_is_an_error(tmp_path):
    bowtie = [(LAT0 + 0.001, LON0 + 0.001), (LAT0 - 0.001, LON0 - 0.001),
              (LAT0 + 0.001, LON0 - 0.001), (LAT0 - 0.001, LON0 + 0.001)]
    for name, text in (("bow.kml", kml_text(bowtie)), ("bow.geojson", geojson_text(bowtie))):
        err = error_for(tmp_path, name, text)
        assert "crosses itself" in err.expected and err.key == "coarse_model.path"
    err = error_for(tmp_path, points_deg=[list(p) for p in bowtie])
    assert "crosses itself" in err.expected and err.key == "coarse_model.points_deg"


def test_a_latitude_out_of_range_is_an_error(tmp_path):
    ring = [(95.0, 10.0), (44.0, 10.0), (44.0, 11.0)]
    err = error_for(tmp_path, points_deg=[list(p) for p in ring])
    assert "latitude 95" in err.expected and "-90 to 90" in err.expected
    err = error_for(tmp_path, "far.geojson", geojson_text(ring))
    assert "latitude 95" in err.expected and err.key == "coarse_model.path"


def test_a_yaml_list_needs_three_corners(tmp_path):
    err = error_for(tmp_path, points_deg=[[LAT0, LON0], [LAT0 + 0.001, LON0]])
    assert "at least 3 distinct corners" in err.expected


def test_missing_and_unparsable_files_are_errors(tmp_path):
    err = error_for(tmp_path, "nowhere.kml")
    assert "no such file" in err.expected and "nowhere.kml" in err.expected
    err = error_for(tmp_path, "broken.kml", "<kml><Document>")
    assert "cannot parse broken.kml as KML" in err.expected
    err = error_for(tmp_path, "broken.geojson", "{not json")
    assert "cannot parse broken.geojson as GeoJSON" in err.expected
    err = error_for(tmp_path, "pit.shp", "")
    assert "expected a .kml, .geojson or .json file" in err.expected


def test_a_file_and_a_list_at_once_is_an_error(tmp_path):
    (tmp_path / "pit.kml").write_text(kml_text(wobbly_ring(LAT0, LON0, 0.002)))
    site = write_site(tmp_path, {"type": "geo-outline", "path": "pit.kml", "points_deg": [[0, 0]] * 3, "depth_m": 5})
    with pytest.raises(InputError, match="coarse_model: expected exactly one of path"):
        load_site(site)


def test_synthesized_positions_are_refused_for_a_raised_outline(tmp_path):
    ring = square_ring(LAT0, LON0, 0.0005)
    site = write_site(tmp_path, {"type": "geo-outline", "points_deg": [list(p) for p in ring], "height_m": 5},
                      positions={"mode": "synthesize"})
    with pytest.raises(InputError, match="positions.mode"):
        build_world(load_site(site))


def test_the_kings_bowl_geo_site_has_the_published_size():
    world = build_world(load_site("kings-bowl-geo"))
    rim = world.model.footprint
    assert np.ptp(rim[:, 1]) == pytest.approx(76, abs=4) and np.ptp(rim[:, 0]) == pytest.approx(30, abs=3)
    assert world.faces.corners[:, :, 2].min() == pytest.approx(-30.0)
    assert abs(rim.mean(axis=0)).max() < 3  # the location is the pit's centre
    assert world.visible.any(axis=0).sum() > len(world.faces) / 2
