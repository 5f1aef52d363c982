"""`dem`: a DEM trimmed around the feature, meshed, and cut into faces (thesis §6.1–6.2)."""

from __future__ import annotations

import numpy as np
import pytest
import tifffile
from pvt_coarse_geo.synthetic import pit_with_ramp

from pvt_app.errors import InputError
from pvt_app.site import load_site
from pvt_app.world import build_world
from pvt_app.world.instance import world_instance
from pvt_app.world.summary import world_json, world_text
from tests.geo.helpers import write_site

RADIUS, DEPTH = 14.0, 12.0


def dem_site(tmp_path, grid=None, name="pit.npy", **model):
    if grid is not None:
        np.save(tmp_path / name, grid)
    coarse = {"type": "dem", "path": name, "spacing_m": 1.0, "trim_radius_m": 26, "face_m": 3, **model}
    return write_site(tmp_path, coarse, positions={"mode": "ring", "count": 8, "distance_from_edge_m": 4})


@pytest.fixture(scope="module")
def worlds(tmp_path_factory):
    """The synthetic ramp pit, cut by both face methods."""
    out = {}
    for method in ("voxel", "point-picking"):
        folder = tmp_path_factory.mktemp(method)
        out[method] = build_world(load_site(dem_site(folder, pit_with_ramp(), face_method=method)))
    return out


@pytest.mark.parametrize("method", ["voxel", "point-picking"])
def test_dem_pit_faces_point_out_of_the_rock(worlds, method):
    faces = worlds[method].faces
    r = np.hypot(faces.center[:, 0], faces.center[:, 1])
    walls = (np.abs(faces.normal[:, 2]) < 0.5) & (r < RADIUS + 1) & (faces.center[:, 0] < 0)  # away from the ramp
    assert walls.sum() >= 10
    towards_axis = np.einsum("pk,pk->p", faces.normal[walls, :2], -faces.center[walls, :2]) / r[walls]
    assert (towards_axis > 0.8).all()  # into the pit, the free space
    floor = (r < RADIUS - 4) & (faces.center[:, 0] < -3)  # the ramp meets the floor at x = -1.6 m
    assert floor.sum() >= 3 and (faces.normal[floor, 2] > 0.9).all()  # the floor faces up
    assert faces.center[floor, 2] == pytest.approx(-DEPTH, abs=0.7)  # origin at rim level


@pytest.mark.parametrize("method", ["voxel", "point-picking"])
def test_both_face_methods_give_planar_faces_and_report_planarity(worlds, method):
    world = worlds[method]
    planarity = world.faces.planarity
    assert np.isfinite(planarity).all() and np.median(planarity) < 0.05
    inst = world_instance(world)
    reported = [f["planarity"] for f in world_json(world, inst)["faces"]]
    assert reported == pytest.approx(planarity.tolist())
    text = world_text(world, inst)
    assert "planarity" in text and f"dem {method}" in text


def test_the_two_methods_tile_the_same_surface(worlds):
    voxel, picked = worlds["voxel"].faces, worlds["point-picking"].faces
    area_v = float(np.sum(voxel.width * voxel.height))
    area_p = float(np.sum(picked.width * picked.height))
    assert 0.5 < area_p / area_v < 2.5  # picking overlaps its faces, voxels do not


def test_the_footprint_follows_the_pit_and_its_ramp(worlds):
    footprint = worlds["voxel"].model.footprint
    west, east = footprint[:, 0].min(), footprint[:, 0].max()
    assert west == pytest.approx(-RADIUS, abs=2.0)
    assert east > RADIUS + 5  # the ramp's trench runs out east beyond the rim


def test_positions_stand_on_the_terrain(worlds):
    world = worlds["voxel"]
    z = world.model.terrain.height_at(world.positions[:, :2])
    np.testing.assert_allclose(world.positions[:, 2], z)
    assert np.allclose(world.cameras[:, 2] - world.positions[:, 2], 1.5)


def test_a_dem_with_no_feature_in_the_trim_region_is_an_error(tmp_path):
    flat = np.full((41, 41), 100.0) + 0.1 * np.random.default_rng(0).standard_normal((41, 41))
    site = dem_site(tmp_path, flat, trim_radius_m=15)
    with pytest.raises(InputError) as info:
        build_world(load_site(site))
    assert info.value.key == "coarse_model.min_relief_m" and "expected a feature inside the trim region" in info.value.expected


def test_dem_file_problems_are_errors(tmp_path):
    with pytest.raises(InputError, match="coarse_model.path: no such file"):
        build_world(load_site(dem_site(tmp_path, name="none.npy")))
    (tmp_path / "junk.npy").write_text("not an array")
    with pytest.raises(InputError, match="cannot read junk.npy as a numpy array"):
        build_world(load_site(dem_site(tmp_path, name="junk.npy")))
    np.save(tmp_path / "line.npy", np.zeros(10))
    with pytest.raises(InputError, match="expected a 2-D grid"):
        build_world(load_site(dem_site(tmp_path, name="line.npy")))
    np.save(tmp_path / "pit.npy", pit_with_ramp())
    site = write_site(tmp_path, {"type": "dem", "path": "pit.npy", "face_m": 3})
    with pytest.raises(InputError, match="carries no spacing; give coarse_model.spacing_m"):
        build_world(load_site(site))
    (tmp_path / "bad.tif").write_bytes(b"II*\x00garbage")
    with pytest.raises(InputError, match="cannot read bad.tif as a raster"):
        build_world(load_site(dem_site(tmp_path, name="bad.tif")))


def test_a_geotiff_gives_its_own_pixel_scale(tmp_path):
    grid = pit_with_ramp(size=41, spacing_m=2.0)  # the same pit at 2 m per sample
    tags = [(33550, 12, 3, (2.0, 2.0, 0.0), True), (33922, 12, 6, (0, 0, 0, 5e5, 4.7e6, 0), True)]
    tifffile.imwrite(tmp_path / "pit.tif", grid, extratags=tags)
    coarse = {"type": "dem", "path": "pit.tif", "trim_radius_m": 30, "face_m": 4}
    world = build_world(load_site(write_site(tmp_path, coarse, positions={"mode": "ring", "count": 8,
                                                                         "distance_from_edge_m": 4})))
    assert world.model.footprint[:, 0].min() == pytest.approx(-RADIUS, abs=3.0)
    tifffile.imwrite(tmp_path / "plain.tif", grid)
    with pytest.raises(InputError, match="is not georeferenced .*; give coarse_model.spacing_m"):
        build_world(load_site(write_site(tmp_path, {**coarse, "path": "plain.tif"})))


def test_a_geographic_geotiff_is_centred_on_the_site_location(tmp_path):
    """Pixel steps in degrees on the Moon's sphere: PROJ takes them to metres; the location
    picks the centre."""
    import rasterio
    from pvt_coarse_geo.frames import metres_per_degree
    from rasterio.transform import from_origin

    grid = pit_with_ramp(size=61, spacing_m=1.0)
    east, north = metres_per_degree(44.96, "moon")
    dlat, dlon = 1.0 / north, 1.0 / east
    # the pit centre (sample 30, 30) sits at 44.96 N, 25.61 E
    transform = from_origin(25.61 - 30.5 * dlon, 44.96 + 30.5 * dlat, dlon, dlat)
    with rasterio.open(tmp_path / "geo.tif", "w", driver="GTiff", width=61, height=61, count=1, dtype="float64",
                       crs="IAU_2015:30100", transform=transform) as dst:
        dst.write(grid, 1)
    coarse = {"type": "dem", "path": "geo.tif", "trim_radius_m": 24, "face_m": 3}
    site = write_site(tmp_path, coarse, positions={"mode": "ring", "count": 8, "distance_from_edge_m": 3})
    world = build_world(load_site(site))
    footprint = world.model.footprint
    assert footprint[:, 0].min() == pytest.approx(-RADIUS, abs=1.5)
    assert footprint[:, 1].min() == pytest.approx(-RADIUS, abs=1.5)
    assert footprint[:, 1].max() == pytest.approx(RADIUS, abs=1.5)


def test_a_geographic_tiff_naming_no_datum_is_refused_on_the_moon(tmp_path):
    """GDAL reads a geographic TIFF without a datum as WGS84 (Earth): not silently used."""
    keys = (1, 1, 0, 2, 1024, 0, 1, 2, 1025, 0, 1, 1)
    tags = [(33550, 12, 3, (1e-5, 1e-5, 0.0), True), (33922, 12, 6, (0, 0, 0, 25.6097, 44.9603, 0), True),
            (34735, 3, len(keys), keys, True)]
    tifffile.imwrite(tmp_path / "geo.tif", pit_with_ramp(size=61, spacing_m=1.0), extratags=tags)
    site = write_site(tmp_path, {"type": "dem", "path": "geo.tif", "trim_radius_m": 24, "face_m": 3})
    with pytest.raises(InputError, match="radius of 6378.14 km, on earth; expected a datum on moon"):
        build_world(load_site(site))


def test_a_position_off_the_dem_is_an_error(tmp_path):
    np.save(tmp_path / "pit.npy", pit_with_ramp())
    coarse = {"type": "dem", "path": "pit.npy", "spacing_m": 1.0, "trim_radius_m": 26, "face_m": 3}
    site = write_site(tmp_path, coarse, positions={"mode": "ring", "count": 8, "distance_from_edge_m": 40})
    with pytest.raises(InputError, match=r"positions \(position 0\): .* is off the DEM"):
        build_world(load_site(site))


def test_an_edge_deeper_than_the_feature_is_an_error(tmp_path):
    site = dem_site(tmp_path, pit_with_ramp(), edge_m=50)
    with pytest.raises(InputError, match="coarse_model.edge_m: expected edge_m below the feature's relief"):
        build_world(load_site(site))


def test_no_data_samples_are_holes_in_the_mesh_and_the_terrain(tmp_path):
    grid = pit_with_ramp()
    grid[12:17, 36:45] = -9999.0  # a patch without data north of the pit, inside the trim disc
    tags = [(33550, 12, 3, (1.0, 1.0, 0.0), True), (42113, 2, 0, "-9999", True)]
    tifffile.imwrite(tmp_path / "holes.tif", grid, extratags=tags)
    tifffile.imwrite(tmp_path / "whole.tif", pit_with_ramp(), extratags=tags)
    ring = {"mode": "ring", "count": 8, "distance_from_edge_m": 4}
    coarse = {"type": "dem", "trim_radius_m": 26, "face_m": 3}
    holed = build_world(load_site(write_site(tmp_path, {**coarse, "path": "holes.tif"}, positions=ring)))
    whole = build_world(load_site(write_site(tmp_path, {**coarse, "path": "whole.tif"}, positions=ring)))
    heights = holed.model.terrain.heights
    assert np.isnan(heights[12:17, 36:45]).all() and np.isfinite(heights).sum() == heights.size - 45
    v = np.asarray(holed.model.mesh.vertices)
    in_patch = (np.abs(v[:, 0]) <= 4) & (v[:, 1] >= 24) & (v[:, 1] <= 28)  # columns 36–44, rows 12–16
    assert not in_patch.any() and v[:, 2].min() > -20
    assert len(holed.model.mesh.faces) < len(whole.model.mesh.faces)
    assert np.isfinite(holed.dist).all()  # the rover drives round the hole
