"""The outline of a DEM feature mask keeps the whole feature, at any spacing and shape.

The old outline merged one floating-point box per cell: at spacing 0.7 m a disc of radius
9.45 m came back as a 4.55 m box. These tests compare the outline with the union of the
mask's cells built independently on the integer lattice (where boxes meet exactly)."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from pvt_coarse_geo.mask_outline import OutlineLost, mask_outline
from scipy import ndimage
from scipy.spatial import cKDTree
from shapely.geometry import Polygon

from pvt_app.site import load_site
from pvt_app.world import build_world

SHAPES = ("disc", "ellipse", "L", "two lobes")


def feature_mask(kind: str, size_m: float, angle: float, shift: tuple[float, float],
                 spacing: float) -> tuple[np.ndarray, float, float]:
    """Mask [R, C] of samples inside the shape, and the grid's (x0, y0)."""
    n = int(math.ceil(1.6 * size_m / spacing)) + 3
    x0, y0 = -n * spacing + shift[0], n * spacing + shift[1]
    x = x0 + np.arange(2 * n + 1) * spacing
    y = y0 - np.arange(2 * n + 1) * spacing
    xx, yy = np.meshgrid(x, y)
    u = xx * math.cos(angle) + yy * math.sin(angle)  # the shape's own axes
    v = -xx * math.sin(angle) + yy * math.cos(angle)
    r = size_m
    if kind == "disc":
        mask = np.hypot(u, v) <= r
    elif kind == "ellipse":
        mask = (u / r) ** 2 + (v / (0.45 * r)) ** 2 <= 1
    elif kind == "L":
        arm = 0.4 * r
        mask = ((np.abs(u) <= r) & (v >= -r) & (v <= -r + arm)) | ((u >= -r) & (u <= -r + arm) & (np.abs(v) <= r))
    else:
        mask = (np.hypot(u - 0.55 * r, v) <= 0.7 * r) | (np.hypot(u + 0.55 * r, v) <= 0.6 * r)
    return mask, float(x0), float(y0)


def cell_union(mask: np.ndarray, spacing: float, x0: float, y0: float) -> Polygon:
    """The mask's cells as one polygon: boxes on the integer lattice, then scaled."""
    rows, cols = np.nonzero(mask)
    union = shapely.union_all(shapely.box(cols - 0.5, -rows - 0.5, cols + 0.5, -rows + 0.5))
    return shapely.affinity.affine_transform(union, [spacing, 0, 0, spacing, x0, y0])


@settings(max_examples=80, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(kind=st.sampled_from(SHAPES), spacing=st.floats(0.1, 2.0), size_factor=st.floats(4.0, 40.0),
       angle=st.floats(0.0, math.pi), shift=st.tuples(st.floats(-0.5, 0.5), st.floats(-0.5, 0.5)))
def test_the_outline_keeps_the_masks_area(kind, spacing, size_factor, angle, shift):
    size = size_factor * spacing if size_factor * spacing <= 25 else 25.0  # at least 4 samples across
    mask, x0, y0 = feature_mask(kind, size, angle, (shift[0] * spacing, shift[1] * spacing), spacing)
    labels, count = ndimage.label(mask)
    if count > 1:  # a coarse grid may cut a thin arm off; the DEM model keeps the centre's piece
        mask = labels == np.argmax(np.bincount(labels.ravel())[1:]) + 1
    outline = Polygon(mask_outline(mask, spacing, x0, y0))
    cells = cell_union(mask, spacing, x0, y0)
    assert outline.is_valid and shapely.is_ccw(outline.exterior)
    assert outline.intersection(cells).area >= 0.97 * cells.area
    assert outline.area <= 1.03 * cells.area


@pytest.mark.parametrize("spacing", [0.1, 0.3, 0.7, 1.0, 2.0])
def test_a_disc_of_radius_9_45_m_keeps_its_radius(spacing):
    """The case from the issue: at 0.7 m this disc came back as a box at ±4.55 m."""
    mask, x0, y0 = feature_mask("disc", 9.45, 0.0, (0.0, 0.0), spacing)
    outline = mask_outline(mask, spacing, x0, y0)
    radius = np.hypot(outline[:, 0], outline[:, 1])
    assert radius.max() == pytest.approx(9.45, abs=spacing)
    assert Polygon(outline).area == pytest.approx(math.pi * 9.45**2, rel=0.03 + 2 * spacing / 9.45)


def test_a_hole_in_the_feature_is_part_of_its_footprint():
    mask, x0, y0 = feature_mask("disc", 10.0, 0.0, (0.0, 0.0), 0.5)
    x = x0 + np.arange(mask.shape[1]) * 0.5
    y = y0 - np.arange(mask.shape[0]) * 0.5
    ring = mask & (np.hypot(*np.meshgrid(x, y)) > 4.0)  # a ridge inside the pit, above the edge
    assert Polygon(mask_outline(ring, 0.5, x0, y0)).area == pytest.approx(math.pi * 100, rel=0.03)


def test_a_mask_in_two_pieces_is_refused():
    mask = np.zeros((9, 9), bool)
    mask[1:3, 1:3] = mask[5:8, 5:8] = True
    with pytest.raises(OutlineLost, match="expected one connected region"):
        mask_outline(mask, 1.0, 0.0, 0.0)


def scaled_dem_world(folder, k):
    """sites/dem-pit.npy with every length (heights too) scaled by k."""
    from pvt_sites import __file__ as sites_init

    grid = np.load(f"{sites_init.rsplit('/', 1)[0]}/dem-pit.npy")
    np.save(folder / "pit.npy", grid * k)
    site = {"name": "scaled", "body": "moon", "location": {"lat_deg": 44.96, "lon_deg": 25.61},
            "mission": {"start_after_sunrise": "24h", "duration": "300h", "divisions": 6},
            "coarse_model": {"type": "dem", "path": "pit.npy", "spacing_m": k, "trim_radius_m": 26 * k,
                             "face_m": 3 * k, "edge_m": k, "min_relief_m": 2 * k},
            "positions": {"mode": "ring", "count": 8, "distance_from_edge_m": 5 * k},
            "rover": {"speed_mps": 0.05, "min_approach_m": 2 * k}}
    (folder / "site.yaml").write_text(yaml.safe_dump(site))
    return build_world(load_site(folder / "site.yaml"))


def test_the_dem_pit_at_0_7_m_has_the_faces_it_has_at_1_m(tmp_path):
    """The issue's end-to-end case: 30 faces at 0.7 m against 208 at 1 m."""
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    one, small = scaled_dem_world(tmp_path / "a", 1.0), scaled_dem_world(tmp_path / "b", 0.7)
    assert len(small.faces) == len(one.faces) > 150
    assert Polygon(small.model.footprint / 0.7).area == pytest.approx(Polygon(one.model.footprint).area, rel=0.01)
    gap, _ = cKDTree(one.faces.center).query(small.faces.center / 0.7)
    # a few faces may bin differently where the mesh lies on a voxel boundary (float rounding)
    assert (gap < 0.01).mean() >= 0.97
