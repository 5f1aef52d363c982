"""Plan exports: CSV image events, GeoJSON/KML maps in latitude/longitude, JSON, PDDL."""

from __future__ import annotations

import csv
import dataclasses
import json
import math
from xml.etree import ElementTree as ET

import numpy as np
import pytest

from pvt_app.cli import main
from pvt_app.errors import InputError
from pvt_app.export.formats import BODY_RADIUS_M, format_for, geodetic_to_enu, write_plan
from pvt_app.optwind.plan import load_plan


def with_site(world, **changes):
    """The same world with some site keys changed (no rebuild: exports read only the site)."""
    site = world.site.model_copy(update=changes)
    return dataclasses.replace(world, loaded=dataclasses.replace(world.loaded, site=site))


def test_csv_rows_are_the_scorers_views(simple_pit_planned, tmp_path):
    world, inst, plan, score = simple_pit_planned
    [path] = write_plan(plan, inst, world, tmp_path / "plan.csv", "csv")
    rows = list(csv.DictReader(path.open()))
    views = [(i, s, v) for i, s in enumerate(score.stops) for v in s.views]
    assert len(rows) == len(views) == plan.n_views > 0
    for row, (i, stop, view) in zip(rows, views):
        assert int(row["stop"]) == i and int(row["position"]) == stop.position
        assert int(row["face"]) == view.face and row["reason"] == view.reason
        assert float(row["earned"]) == view.earned  # steps of 0.5: exact
        assert float(row["expected"]) == pytest.approx(view.expected, rel=1e-5)
        assert float(row["start_s"]) == pytest.approx(view.start_s, abs=5e-4)
        assert float(row["arrival_s"]) == pytest.approx(stop.arrival_s, abs=5e-4)
        xyz = [float(row[k]) for k in ("x_m", "y_m", "z_m")]
        assert xyz == pytest.approx(world.positions[stop.position].tolist(), abs=5e-5)
        assert row["utc"] == ""  # simple-pit gives no mission.start
    assert sum(float(r["earned"]) for r in rows) == pytest.approx(score.J)


def test_csv_gives_utc_when_the_site_has_a_start(simple_pit_planned, tmp_path):
    world, inst, plan, score = simple_pit_planned
    mission = world.site.mission.model_copy(update={"start": "2026-03-01T06:00:00Z"})
    [path] = write_plan(plan, inst, with_site(world, mission=mission), tmp_path / "plan.csv", "csv")
    first = next(csv.DictReader(path.open()))
    seconds = score.stops[0].views[0].start_s
    want = np.datetime64("2026-03-01T06:00:00") + np.timedelta64(int(round(seconds * 1e6)), "us")
    assert np.datetime64(first["utc"].removesuffix("Z")) == want
    assert first["utc"].endswith("Z")


def test_geojson_waypoints_round_trip_to_site_metres(simple_pit_planned, tmp_path):
    world, inst, plan, score = simple_pit_planned
    [path] = write_plan(plan, inst, world, tmp_path / "plan.geojson", "geojson")
    doc = json.loads(path.read_text())
    points = [f for f in doc["features"] if f["geometry"]["type"] == "Point"]
    assert len(points) == len(score.stops) and doc["pvt_body"] == "moon"
    llh = np.array([[c[1], c[0], c[2]] for c in (f["geometry"]["coordinates"] for f in points)])
    back = geodetic_to_enu(world, llh)
    assert np.abs(back - world.positions[[s.position for s in score.stops]]).max() < 0.01
    # on the Moon's sphere a metre north is 1/R radians of latitude (to 3 mm: the tangent plane curves away)
    north = world.positions[score.stops[0].position, 1]
    assert llh[0, 0] - 45.0 == pytest.approx(math.degrees(north / BODY_RADIUS_M["moon"]), abs=1e-7)
    [route] = [f for f in doc["features"] if f["geometry"]["type"] == "LineString"]
    assert len(route["geometry"]["coordinates"]) >= len(score.stops) + 1
    assert route["properties"]["path_length_m"] == pytest.approx(score.path_length_m)


def test_earth_site_uses_wgs84(simple_pit_planned, tmp_path):
    world, inst, plan, score = simple_pit_planned
    earth = with_site(world, body="earth")
    [path] = write_plan(plan, inst, earth, tmp_path / "plan.geojson", "geojson")
    stop = next(f for f in json.loads(path.read_text())["features"] if f["geometry"]["type"] == "Point")
    lon, lat, _ = stop["geometry"]["coordinates"]
    east, north, _ = stop["properties"]["enu_m"]
    assert (lat - 45.0) * 111_132.954 == pytest.approx(north, abs=0.05)  # WGS84 metres per degree at 45°
    assert lon * 78_846.8 == pytest.approx(east, abs=0.05)


def test_kml_parses_with_a_placemark_per_stop_and_the_route(simple_pit_planned, tmp_path):
    world, inst, plan, score = simple_pit_planned
    [path] = write_plan(plan, inst, world, tmp_path / "plan.kml", "kml")
    root = ET.parse(path).getroot()
    ns = {"k": "http://www.opengis.net/kml/2.2"}
    assert root.get("hint") == "target=moon"
    marks = root.findall(".//k:Placemark", ns)
    assert len(marks) == len(score.stops) + 1
    coords = marks[1].find(".//k:Point/k:coordinates", ns).text.split(",")
    assert float(coords[1]) == pytest.approx(45.0, abs=0.01)


def test_other_body_refuses_maps_with_a_clear_message(simple_pit_planned, tmp_path):
    world, inst, plan, _ = simple_pit_planned
    other = with_site(world, body="other")
    for fmt in ("geojson", "kml"):
        with pytest.raises(InputError, match=r"body: expected earth, moon or mars .* body 'other'"):
            write_plan(plan, inst, other, tmp_path / f"plan.{fmt}", fmt)
    assert not list(tmp_path.iterdir())  # nothing half-written
    [path] = write_plan(plan, inst, other, tmp_path / "plan.csv", "csv")  # csv needs no map
    assert path.exists()


def test_json_round_trips_and_pddl_writes_the_problem(simple_pit_planned, tmp_path):
    world, inst, plan, _ = simple_pit_planned
    [path] = write_plan(plan, inst, world, tmp_path / "plan.json", "json")
    assert load_plan(path, inst).stops == plan.stops
    files = write_plan(plan, inst, world, tmp_path / "pddl", "pddl")
    assert sorted(p.name for p in files) == ["domain.pddl", "problem.pddl"]
    assert "(define (problem" in (tmp_path / "pddl" / "problem.pddl").read_text()


def test_format_from_suffix():
    assert format_for("x.GeoJSON", None) == "geojson" and format_for("x.txt", "csv") == "csv"
    with pytest.raises(InputError, match="--format"):
        format_for("x.txt", None)


def test_cli_export_and_its_errors(simple_pit_planned, tmp_path, capsys):
    world, inst, plan, _ = simple_pit_planned
    plan_file = tmp_path / "p.json"
    write_plan(plan, inst, world, plan_file, "json")
    assert main(["export", str(plan_file), "--site", "simple-pit", "-o", str(tmp_path / "p.csv")]) == 0
    assert len((tmp_path / "p.csv").read_text().splitlines()) == plan.n_views + 1
    site = tmp_path / "other.yaml"
    text = (world.loaded.path).read_text().replace("body: moon", "body: other")
    site.write_text(text.replace("sun: {model: analytic}", "sun: {model: analytic, solar_day: 24h}"))
    capsys.readouterr()
    assert main(["export", str(plan_file), "--site", str(site), "-o", str(tmp_path / "p.kml")]) == 2
    err = capsys.readouterr().err
    assert "other.yaml: body: expected earth, moon or mars" in err and "Traceback" not in err


def test_cli_export_of_a_plan_from_another_start(simple_pit_planned, tmp_path, capsys):
    from pvt_app.planning.run import run_planner

    world, inst, _, _ = simple_pit_planned
    result = run_planner("greedy", inst, start=3, time_limit_s=30)
    write_plan(result.plan, result.instance, world, tmp_path / "p3.json", "json")
    out = str(tmp_path / "p3.geojson")
    assert main(["export", str(tmp_path / "p3.json"), "--site", "simple-pit", "-o", out]) == 2
    assert "instance_hash" in capsys.readouterr().err
    assert main(["export", str(tmp_path / "p3.json"), "--site", "simple-pit", "--start", "3", "-o", out]) == 0
    route = json.loads((tmp_path / "p3.geojson").read_text())["features"][0]["geometry"]["coordinates"]
    start_llh = [[route[0][1], route[0][0], route[0][2]]]
    assert np.allclose(geodetic_to_enu(world, start_llh)[0], world.positions[3], atol=0.01)
