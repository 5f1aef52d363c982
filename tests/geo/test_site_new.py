"""`pvt site new`: a commented, valid site file that `pvt world` builds."""

from __future__ import annotations

import numpy as np
import pytest
import yaml
from pvt_coarse_geo.synthetic import pit_with_ramp

from pvt_app.cli import main
from pvt_app.site import load_site
from pvt_app.world import build_world
from tests.geo.helpers import kml_text, wobbly_ring

LAT, LON = 44.96, 25.61


@pytest.fixture
def kml(tmp_path):
    path = tmp_path / "pit.kml"
    path.write_text(kml_text(wobbly_ring(LAT, LON, 0.0008)))
    return path


def new(*args: str) -> int:
    return main(["site", "new", "--body", "moon", "--lat", str(LAT), "--lon", str(LON), *args])


def test_an_outline_site_is_written_commented_and_builds(tmp_path, kml, capsys):
    out = tmp_path / "sites" / "my-pit.yaml"
    assert new("--outline", str(kml), "--depth", "60", "-o", str(out)) == 0
    text = out.read_text()
    assert text.startswith("# Written by `pvt site new`") and text.count("#") > 10
    data = yaml.safe_load(text)
    assert data["coarse_model"] == {"type": "geo-outline", "path": "../pit.kml", "depth_m": 60}
    assert data["location"] == {"lat_deg": LAT, "lon_deg": LON} and data["positions"]["mode"] == "synthesize"
    world = build_world(load_site(out))
    assert len(world.faces) == 48 and world.faces.corners[:, :, 2].min() == pytest.approx(-60)
    assert world.visible.any() and world.lit.any()
    capsys.readouterr()
    assert main(["world", str(out)]) == 0 and "geo-outline pit" in capsys.readouterr().out


def test_a_raised_outline_with_a_start_date(tmp_path, kml):
    out = tmp_path / "mesa.yaml"
    assert new("--outline", str(kml), "--height", "20", "--start", "2026-03-01T06:00:00Z", "-o", str(out)) == 0
    data = yaml.safe_load(out.read_text())
    assert data["mission"]["start"] == "2026-03-01T06:00:00Z" and data["positions"]["mode"] == "ring"
    world = build_world(load_site(out))
    assert world.faces.corners[:, :, 2].max() == pytest.approx(20) and world.visible.any()


def test_a_dem_site_is_written_with_a_slope_limit_and_builds(tmp_path):
    np.save(tmp_path / "pit.npy", pit_with_ramp())
    out = tmp_path / "dem.yaml"
    assert new("--dem", str(tmp_path / "pit.npy"), "--spacing", "1", "--trim-radius", "26", "-o", str(out)) == 0
    data = yaml.safe_load(out.read_text())
    assert data["coarse_model"]["type"] == "dem" and data["coarse_model"]["face_m"] == 3
    assert data["rover"]["max_slope_deg"] == 20
    world = build_world(load_site(out))
    assert len(world.faces) > 50 and np.isfinite(world.dist).all()


def test_an_existing_file_is_kept_unless_forced(tmp_path, kml, capsys):
    out = tmp_path / "my-pit.yaml"
    out.write_text("keep me\n")
    assert new("--outline", str(kml), "--depth", "60", "-o", str(out)) == 2
    assert "the file exists" in capsys.readouterr().err and out.read_text() == "keep me\n"
    assert new("--outline", str(kml), "--depth", "60", "-o", str(out), "--force") == 0
    assert yaml.safe_load(out.read_text())["name"] == "my-pit"


@pytest.mark.parametrize("args, message", [
    (["--lat-override", "95"], "--lat: expected a latitude from -90 to 90 degrees, got 95"),
    (["--start", "yesterday"], "--start: expected an ISO-8601 UTC time"),
    (["--no-depth"], "--depth: with --outline, expected --depth M"),
    (["--outline", "missing.kml"], "--outline: no such file: missing.kml"),
])
def test_bad_options_are_one_line_errors(tmp_path, kml, capsys, args, message):
    out = tmp_path / "x.yaml"
    lat = args[1] if args[0] == "--lat-override" else str(LAT)
    rest = [a for a in args if a not in ("--lat-override", "95", "--no-depth")]
    outline = [] if "--outline" in rest else ["--outline", str(kml)]
    depth = [] if "--no-depth" in args else ["--depth", "30"]
    code = main(["site", "new", "--body", "moon", "--lat", lat, "--lon", str(LON), *outline, *rest, *depth, "-o", str(out)])
    err = capsys.readouterr().err
    assert code == 2 and message in err and len(err.strip().splitlines()) == 1
    assert not out.exists()


def test_a_bad_outline_is_reported_against_the_option_and_nothing_is_written(tmp_path, capsys):
    bad = tmp_path / "open.kml"
    bad.write_text(kml_text(wobbly_ring(LAT, LON, 0.0008), close=False))
    out = tmp_path / "x.yaml"
    assert new("--outline", str(bad), "--depth", "30", "-o", str(out)) == 2
    err = capsys.readouterr().err
    assert "--outline" in err and "not closed" in err
    assert not out.exists() and list(tmp_path.glob(".*")) == []
