"""DEMs in planetary CRSs land where an independent transform puts them.

Each test writes a small DEM of a pit in a mission CRS — Moon 2000 equirectangular, Moon
south polar stereographic, Mars 2000 equirectangular; as GeoTIFF and ISIS3 (written with
rasterio) and PDS3 (a label this file writes itself: GDAL reads PDS3 but does not write
it). The pit is defined in the site's ENU frame; the file's elevations are found by an
independent chain: pyproj from the CRS to latitude/longitude, then pymap3d (not PROJ) from
latitude/longitude/height to ENU. The site built from the file must put its terrain, its
deepest point, its faces and its positions within 0.1 m of that truth.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pymap3d
import pyproj
import pytest
import rasterio
from rasterio.transform import Affine

from pvt_app.errors import InputError
from pvt_app.site import load_site
from pvt_app.world import build_world
from tests.geo.helpers import write_site

#: The pit in ENU: a smooth elliptical bowl, centred off the site origin, turned 30°.
CENTRE_EN = (2.3, -1.7)
AXES_M, TURN, DEPTH = (20.0, 14.0), math.radians(30.0), 8.0
#: Elevation of the flat ground around it, below the datum (as on Mars and most of the Moon).
GROUND = -2150.0
PIXEL_M = 0.5
HALF_M = 60.0  # the file covers this far around the site
HOLE_EN = (-45.0, 45.0)  # a patch of no-data samples, away from the pit


def pit_up(e: np.ndarray, n: np.ndarray) -> np.ndarray:
    """ENU up (metres) of the true surface."""
    de, dn = e - CENTRE_EN[0], n - CENTRE_EN[1]
    a = (de * math.cos(TURN) + dn * math.sin(TURN)) / AXES_M[0]
    b = (-de * math.sin(TURN) + dn * math.cos(TURN)) / AXES_M[1]
    q = np.clip(1.0 - (a * a + b * b), 0.0, None)
    return GROUND - DEPTH * q * q


@dataclass(frozen=True)
class Case:
    file: str
    driver: str  # GTiff, ISIS3 or PDS3
    crs: str  # what the file is written in
    proj: str  # the same CRS, as the test's own PROJ string for the independent transform
    body: str
    lat: float
    lon: float
    radius_m: float


MOON, MARS = 1_737_400.0, 3_396_190.0
CASES = [
    Case("moon-eqc.tif", "GTiff", "IAU_2015:30110", "+proj=eqc +lat_ts=0 +lon_0=0 +R=1737400", "moon",
         44.96, 25.61, MOON),
    Case("moon-eqc.img", "PDS3", "", "+proj=eqc +lat_ts=45 +lon_0=25 +R=1737400", "moon", 44.96, 25.61, MOON),
    Case("moon-sps.tif", "GTiff", "IAU_2015:30135", "+proj=stere +lat_0=-90 +lat_ts=-90 +lon_0=0 +R=1737400",
         "moon", -85.3, 31.2, MOON),
    Case("moon-sps.cub", "ISIS3", "IAU_2015:30135", "+proj=stere +lat_0=-90 +lat_ts=-90 +lon_0=0 +R=1737400",
         "moon", -85.3, 31.2, MOON),
    Case("mars-eqc.tif", "GTiff", "IAU_2015:49910", "+proj=eqc +lat_ts=0 +lon_0=0 +R=3396190", "mars",
         -4.644, 137.402, MARS),
    Case("mars-eqc.cub", "ISIS3", "IAU_2015:49910", "+proj=eqc +lat_ts=0 +lon_0=0 +R=3396190", "mars",
         -4.644, 137.402, MARS),
    Case("mars-eqc.img", "PDS3", "", "+proj=eqc +lat_ts=-4.6 +lon_0=137.4 +R=3396190", "mars",
         -4.644, 137.402, MARS),
]


def truth_enu(case: Case, x: np.ndarray, y: np.ndarray, h: np.ndarray) -> tuple[np.ndarray, ...]:
    """The independent transform: CRS → lat/lon (pyproj), lat/lon/h → ENU (pymap3d)."""
    lon, lat = pyproj.Transformer.from_crs(pyproj.CRS(case.proj), pyproj.CRS(case.proj).geodetic_crs,
                                           always_xy=True).transform(x, y)
    sphere = pymap3d.Ellipsoid(case.radius_m, case.radius_m, name=case.body, model=case.body)
    return pymap3d.geodetic2enu(lat, lon, h, case.lat, case.lon, 0.0, ell=sphere)


def truth_elevations(case: Case, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Elevation h at CRS points such that (x, y, h) lies on the true surface: h moves the
    point along the body's radius, which leans from up, so iterate."""
    h = np.full(x.shape, GROUND)
    for _ in range(4):
        e, n, u = truth_enu(case, x, y, h)
        h = h + pit_up(e, n) - u
    return h


def raster_grid(case: Case, pixel: float = PIXEL_M, half: float = HALF_M) -> tuple[Affine, int, int]:
    """A north-up pixel grid in the CRS covering `half` metres around the site."""
    forward = pyproj.Transformer.from_crs(pyproj.CRS(case.proj).geodetic_crs, pyproj.CRS(case.proj), always_xy=True)
    t = np.linspace(0, 2 * math.pi, 73)
    sphere = pymap3d.Ellipsoid(case.radius_m, case.radius_m, name=case.body, model=case.body)
    lat, lon, _ = pymap3d.enu2geodetic(1.5 * half * np.cos(t), 1.5 * half * np.sin(t), 0 * t, case.lat, case.lon,
                                       0.0, ell=sphere)
    x, y = forward.transform(lon, lat)
    west, north = math.floor(x.min() / pixel) * pixel, math.ceil(y.max() / pixel) * pixel
    cols, rows = int((x.max() - west) / pixel) + 1, int((north - y.min()) / pixel) + 1
    return Affine(pixel, 0.0, west, 0.0, -pixel, north), rows, cols


def write_dem(case: Case, folder, pixel: float = PIXEL_M, half: float = HALF_M) -> None:
    transform, rows, cols = raster_grid(case, pixel, half)
    c, r = np.meshgrid(np.arange(cols) + 0.5, np.arange(rows) + 0.5)
    x, y = transform.c + c * transform.a, transform.f + r * transform.e
    h = truth_elevations(case, x, y)
    e, n, _ = truth_enu(case, x, y, h)
    hole = (np.abs(e - HOLE_EN[0]) < 3) & (np.abs(n - HOLE_EN[1]) < 3)
    if case.driver == "PDS3":
        write_pds3(folder / case.file, case, transform, h, hole)
        return
    scale, offset, nodata = 0.25, 1000.0, -32768.0  # stored = (h − offset) / scale
    stored = np.where(hole, nodata, (h - offset) / scale).astype(np.float32)
    profile = {"driver": case.driver, "width": cols, "height": rows, "count": 1, "dtype": "float32",
               "crs": case.crs, "transform": transform, "nodata": nodata}
    with rasterio.open(folder / case.file, "w", **profile) as dst:
        dst.write(stored, 1)
        dst.scales, dst.offsets = (scale,), (offset,)
    with rasterio.open(folder / case.file) as src:  # ISIS3 keeps no scale for float samples
        if src.scales[0] != scale:
            with rasterio.open(folder / case.file, "r+") as dst:
                dst.write(np.where(hole, nodata, h).astype(np.float32), 1)


def write_pds3(path, case: Case, transform: Affine, h: np.ndarray, hole: np.ndarray) -> None:
    """An attached-label PDS3 image of 16-bit integers with a scale, an offset and a missing
    constant, in the equirectangular projection of `case.proj`. SAMPLE_PROJECTION_OFFSET
    and LINE_PROJECTION_OFFSET are the projection origin's position in pixels from the
    centre of the first pixel (PDS3: x = (sample − SAMPLE_PROJECTION_OFFSET − 1) · MAP_SCALE
    for 1-based samples; GDAL's PDS driver reads it so)."""
    params = dict(item.lstrip("+").split("=") for item in case.proj.split() if "=" in item)
    rows, cols = h.shape
    scale, offset, missing = 0.01, -2100.0, -32768
    stored = np.where(hole, missing, np.round((h - offset) / scale)).astype("<i2")
    label_bytes = 4096
    sample_offset = -transform.c / PIXEL_M - 0.5
    line_offset = transform.f / PIXEL_M - 0.5
    label = "\n".join([
        "PDS_VERSION_ID = PDS3", "RECORD_TYPE = FIXED_LENGTH", f"RECORD_BYTES = {cols * 2}",
        f"^IMAGE = {label_bytes + 1} <BYTES>",
        "OBJECT = IMAGE", f"  LINES = {rows}", f"  LINE_SAMPLES = {cols}", "  SAMPLE_TYPE = LSB_INTEGER",
        "  SAMPLE_BITS = 16", "  BANDS = 1", f"  SCALING_FACTOR = {scale}", f"  OFFSET = {offset}",
        f"  MISSING_CONSTANT = {missing}", "  UNIT = METER", "END_OBJECT = IMAGE",
        "OBJECT = IMAGE_MAP_PROJECTION", '  MAP_PROJECTION_TYPE = "EQUIRECTANGULAR"',
        f"  A_AXIS_RADIUS = {float(params['R']) / 1000} <KM>", f"  B_AXIS_RADIUS = {float(params['R']) / 1000} <KM>",
        f"  C_AXIS_RADIUS = {float(params['R']) / 1000} <KM>", "  COORDINATE_SYSTEM_NAME = PLANETOCENTRIC",
        "  POSITIVE_LONGITUDE_DIRECTION = EAST", f"  CENTER_LATITUDE = {params['lat_ts']} <DEG>",
        f"  CENTER_LONGITUDE = {params['lon_0']} <DEG>", f"  MAP_SCALE = {PIXEL_M} <METERS/PIXEL>",
        f"  LINE_PROJECTION_OFFSET = {line_offset!r} <PIXEL>", f"  SAMPLE_PROJECTION_OFFSET = {sample_offset!r} <PIXEL>",
        "  MAP_PROJECTION_ROTATION = 0.0 <DEG>", "END_OBJECT = IMAGE_MAP_PROJECTION", "END", ""])
    path.write_bytes(label.encode().ljust(label_bytes, b" ") + stored.tobytes())


@pytest.fixture(scope="module", params=CASES, ids=[c.file for c in CASES])
def built(request, tmp_path_factory):
    case = request.param
    folder = tmp_path_factory.mktemp(case.file.replace(".", "-"))
    write_dem(case, folder)
    coarse = {"type": "dem", "path": case.file, "trim_radius_m": 30, "face_m": 3, "spacing_m": 0.5}
    site = write_site(folder, coarse, body=case.body, location={"lat_deg": case.lat, "lon_deg": case.lon},
                      positions={"mode": "ring", "count": 8, "distance_from_edge_m": 4})
    return case, build_world(load_site(site))


def test_the_terrain_is_the_true_surface(built):
    case, world = built
    terrain = world.model.terrain
    e, n = terrain.sample_xy()
    have = np.isfinite(terrain.heights)
    rim = float(np.median(terrain.heights[have] - pit_up(e, n)[have]))  # the site's rim level, seen from truth
    assert abs(rim + GROUND) < 0.01  # the flat ground is rim level
    error = np.abs(terrain.heights - (pit_up(e, n) - GROUND))[have]
    assert error.max() < 0.05
    assert have.mean() > 0.9


def test_the_deepest_point_is_where_the_truth_puts_it(built):
    """A paraboloid fitted round the deepest samples finds the pit's centre to millimetres."""
    _, world = built
    terrain = world.model.terrain
    e, n = terrain.sample_xy()
    near = np.hypot(e - CENTRE_EN[0], n - CENTRE_EN[1]) < 3.0
    z = terrain.heights[near]
    a = np.column_stack([e[near] ** 2, e[near] * n[near], n[near] ** 2, e[near], n[near], np.ones(z.size)])
    k = np.linalg.lstsq(a, z, rcond=None)[0]
    centre = np.linalg.solve([[2 * k[0], k[1]], [k[1], 2 * k[2]]], [-k[3], -k[4]])
    assert np.hypot(*(centre - CENTRE_EN)) < 0.05
    assert terrain.height_at(centre[None, :])[0] == pytest.approx(-DEPTH, abs=0.05)


def test_faces_and_positions_lie_on_the_true_surface(built):
    _, world = built
    faces = world.faces
    assert len(faces) > 30
    truth = pit_up(faces.center[:, 0], faces.center[:, 1]) - GROUND
    assert np.abs(faces.center[:, 2] - truth).max() < 0.1
    p = world.positions
    assert np.abs(p[:, 2] - (pit_up(p[:, 0], p[:, 1]) - GROUND)).max() < 0.1
    deep = faces.center[:, 2] < -DEPTH + 0.5  # the floor faces sit round the true centre
    assert np.hypot(*(faces.center[deep, :2].mean(axis=0) - CENTRE_EN)) < 1.0


def test_the_no_data_patch_is_a_hole_where_the_truth_puts_it(built):
    _, world = built
    terrain = world.model.terrain
    inside = terrain.height_at(np.array([HOLE_EN, [HOLE_EN[0] + 8, HOLE_EN[1] - 8]]))
    assert np.isnan(inside[0]) and np.isfinite(inside[1])


def test_a_site_outside_the_dem_is_an_error(tmp_path):
    case = CASES[0]
    write_dem(case, tmp_path)
    coarse = {"type": "dem", "path": case.file, "trim_radius_m": 30, "face_m": 3}
    site = write_site(tmp_path, coarse, location={"lat_deg": case.lat + 1.0, "lon_deg": case.lon})
    with pytest.raises(InputError, match=r"coarse_model.path: moon-eqc.tif: the site location \(45.96°, 25.61°\) "
                                         "falls outside the DEM"):
        build_world(load_site(site))


def test_a_mars_dem_for_a_moon_site_is_an_error(tmp_path):
    case = CASES[4]
    write_dem(case, tmp_path)
    coarse = {"type": "dem", "path": case.file, "trim_radius_m": 30, "face_m": 3}
    site = write_site(tmp_path, coarse, location={"lat_deg": case.lat, "lon_deg": case.lon})  # body: moon
    with pytest.raises(InputError, match="radius of 3396.19 km, on mars; expected a datum on moon"):
        build_world(load_site(site))


def test_the_pds3_label_is_read_as_written(tmp_path):
    """The driver took the label's projection, scale, offset and missing constant."""
    case = CASES[1]
    write_dem(case, tmp_path)
    with rasterio.open(tmp_path / case.file) as src:
        assert src.driver == "PDS" and src.scales == (0.01,) and src.offsets == (-2100.0,)
        assert src.nodata == -32768
        crs = pyproj.CRS.from_wkt(src.crs.to_wkt())
    assert crs.ellipsoid.semi_major_metre == MOON
    assert pyproj.CRS(case.proj).equals(crs, ignore_axis_order=True) or "Equirectangular" in crs.to_wkt()


def test_site_new_reads_a_window_of_a_large_product(tmp_path, capsys):
    """`pvt site new --dem` on a half-million-sample product: the face size comes from the
    product's pixel at the site (1 m of a clon = 0 equirectangular grid is 0.71 m east at
    45° N), and the site's terrain is the window around the feature, not the product."""
    import yaml

    from pvt_app.cli import main

    case = CASES[0]
    write_dem(case, tmp_path, pixel=1.0, half=300.0)
    out = tmp_path / "lacus.yaml"
    code = main(["site", "new", "--body", "moon", "--lat", str(case.lat), "--lon", str(case.lon),
                 "--dem", str(tmp_path / case.file), "--trim-radius", "30", "-o", str(out)])
    assert code == 0, capsys.readouterr().err
    data = yaml.safe_load(out.read_text())
    spacing = math.cos(math.radians(case.lat))
    assert data["coarse_model"]["face_m"] == pytest.approx(3 * spacing, abs=0.01)
    world = build_world(load_site(out))
    terrain = world.model.terrain
    assert terrain.spacing_m == pytest.approx(spacing, abs=0.005)
    assert terrain.shape[0] == terrain.shape[1] == 2 * math.ceil(1.25 * 30 / terrain.spacing_m) + 1
    truth = pit_up(world.faces.center[:, 0], world.faces.center[:, 1]) - GROUND
    assert np.abs(world.faces.center[:, 2] - truth).max() < 0.1
