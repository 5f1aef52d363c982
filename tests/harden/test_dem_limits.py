"""`limits.dem_cells` is enforced by the DEM reader (pvt_coarse_geo.rasters), for every kind
of file it reads, from the file's header, before the elevations are read."""

from __future__ import annotations

import numpy as np
import pytest
import tifffile
from pvt_coarse_geo.synthetic import pit_with_ramp

from pvt_app.cli import main
from tests.geo.helpers import write_site

RING = {"mode": "ring", "count": 8, "distance_from_edge_m": 4}


def _npy(folder):
    np.save(folder / "pit.npy", pit_with_ramp())  # 81 × 81 samples
    return {"type": "dem", "path": "pit.npy", "spacing_m": 1.0, "trim_radius_m": 26, "face_m": 3}


def _plain_tif(folder):
    tags = [(33550, 12, 3, (1.0, 1.0, 0.0), True)]  # a metric grid, 1 m pixels, no CRS
    tifffile.imwrite(folder / "pit.tif", pit_with_ramp(), extratags=tags)
    return {"type": "dem", "path": "pit.tif", "trim_radius_m": 26, "face_m": 3}


def _geographic_tif(folder, size=61):
    import rasterio
    from pvt_coarse_geo.frames import metres_per_degree
    from rasterio.transform import from_origin

    east, north = metres_per_degree(44.96, "moon")
    dlat, dlon = 1.0 / north, 1.0 / east
    half = size / 2  # the pit's centre sample sits at 44.96 N, 25.61 E
    transform = from_origin(25.61 - half * dlon, 44.96 + half * dlat, dlon, dlat)
    with rasterio.open(folder / "geo.tif", "w", driver="GTiff", width=size, height=size, count=1, dtype="float64",
                       crs="IAU_2015:30100", transform=transform) as dst:
        dst.write(pit_with_ramp(size=size, spacing_m=1.0), 1)
    return {"type": "dem", "path": "geo.tif", "trim_radius_m": 24, "face_m": 3}


@pytest.mark.parametrize(("make", "name", "what"), [
    (_npy, "pit.npy", "the DEM samples read from the file would be 6.56e+03"),  # 81 × 81: all of it
    (_plain_tif, "pit.tif", "the DEM samples read from the file would be 6.56e+03"),
    (_geographic_tif, "geo.tif", "the site grid's samples would be"),
])
def test_a_dem_over_the_cell_limit_is_refused_in_one_line(tmp_path, capsys, make, name, what):
    coarse = make(tmp_path)
    site = write_site(tmp_path, coarse, positions=RING, limits={"dem_cells": 1000})
    assert main(["world", str(site)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert err.startswith(f"pvt: error: {site}: coarse_model.path: {name}: {what}")
    assert "over the limit of 1000 (raise it with `limits: {dem_cells: N}`" in err
    # the same file under the default limit builds: it was the limit that refused it
    site = write_site(tmp_path, coarse, positions=RING)
    assert main(["world", str(site)]) == 0


def test_the_window_read_about_the_site_is_what_counts(tmp_path, capsys):
    """A raster with a CRS: the window about the site is counted, not the whole file. A 24 m
    trim reads a 30 m half-width: a 63 × 63 site grid (3969) from a window of the file's
    201 × 201 samples (40401) a few samples wider than the grid."""
    import re

    coarse = _geographic_tif(tmp_path, size=201)
    site = write_site(tmp_path, coarse, positions=RING, limits={"dem_cells": 4000})  # the grid fits
    assert main(["world", str(site)]) == 2
    err = capsys.readouterr().err
    found = re.search(r"geo.tif: the DEM samples read from the file would be ([0-9.e+]+), over", err)
    assert found and err.count("\n") == 1
    window = round(float(found.group(1)), -1)
    assert 4000 < window < 90 * 90  # the window, far from all 40401 samples of the file
    site = write_site(tmp_path, coarse, positions=RING, limits={"dem_cells": 90 * 90})
    assert main(["world", str(site)]) == 0


def test_the_limit_is_checked_from_the_header_before_the_samples_are_read(tmp_path, capsys):
    """A TIFF cut after its header: over the limit, the limit is the message, not a read error."""
    coarse = _plain_tif(tmp_path)
    data = (tmp_path / "pit.tif").read_bytes()
    (tmp_path / "pit.tif").write_bytes(data[: len(data) // 2])
    site = write_site(tmp_path, coarse, positions=RING, limits={"dem_cells": 1000})
    assert main(["world", str(site)]) == 2
    assert "pit.tif: the DEM samples read from the file would be 6.56e+03" in capsys.readouterr().err
    site = write_site(tmp_path, coarse, positions=RING)
    assert main(["world", str(site)]) == 2
    assert "cannot read the elevations in pit.tif" in capsys.readouterr().err
