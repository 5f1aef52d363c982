"""The outline of a feature given as a mask of DEM samples.

Each sample stands for the square cell around it. The cells' common boundary is traced on
the integer pixel lattice (rasterio's `features.shapes`), where neighbouring cells share
their edges exactly, so no cell can fall out of the outline; only then is it carried to
metres and simplified. Merging one floating-point box per cell instead left hairline gaps,
and a feature that fell apart lost all but its largest piece.
"""

from __future__ import annotations

import numpy as np

#: How far the outline's area may stray from the mask's (holes filled) before it is an error.
AREA_TOLERANCE = 0.03


class OutlineLost(ValueError):
    """The traced outline does not cover the mask: a bug, never a property of the DEM."""


def mask_outline(mask: np.ndarray, spacing_m: float, x0: float, y0: float) -> np.ndarray:
    """Counterclockwise exterior [K, 2] (metres) of a 4-connected mask [R, C] of samples on
    the grid x = x0 + c · spacing_m, y = y0 − r · spacing_m, simplified by half a sample.
    Holes inside the region are part of the feature's footprint."""
    import shapely
    from rasterio.features import shapes
    from rasterio.transform import Affine
    from shapely.geometry import Polygon, shape

    h = spacing_m / 2
    corner = Affine(spacing_m, 0.0, x0 - h, 0.0, -spacing_m, y0 + h)  # pixel corner → site metres
    pieces = [shape(geom) for geom, _ in shapes(mask.astype(np.uint8), mask=mask, connectivity=4,
                                                 transform=corner)]
    if len(pieces) != 1:
        raise OutlineLost(f"expected one connected region in the feature mask, got {len(pieces)}")
    exterior = Polygon(pieces[0].exterior)
    want = float(_filled(mask).sum()) * spacing_m**2
    outline = exterior.simplify(h, preserve_topology=True)
    if exterior.symmetric_difference(outline).area > AREA_TOLERANCE * want / 2:  # a small feature keeps its steps
        outline = exterior
    if abs(outline.area - want) > AREA_TOLERANCE * want:
        raise OutlineLost(f"the feature outline covers {outline.area:.1f} m² but its DEM samples "
                          f"{want:.1f} m²; expected them within {AREA_TOLERANCE:.0%}")
    ring = shapely.geometry.polygon.orient(outline, 1.0).exterior
    return np.asarray(ring.coords)[:-1, :2]


def _filled(mask: np.ndarray) -> np.ndarray:
    from scipy import ndimage

    return ndimage.binary_fill_holes(mask)
