"""The in-silico Appendix A lab on a tiny grid: 6 small renders, SIFT, matching, fits."""

from __future__ import annotations

import numpy as np
import pytest
from pvt_rover_sim.lab import GRIDS, Terrain, run_lab

from pvt_app.cli import main


@pytest.fixture(scope="module")
def tiny():
    return run_lab(GRIDS["tiny"], Terrain(), seed=0)


def _pct(result, rel_view, rel_illum):
    return [p.match_pct for p in result.pairs
            if abs(p.relative_view_deg - rel_view) < 0.01 and abs(p.relative_illum_deg - rel_illum) < 0.01]


def test_features_are_found_on_the_face(tiny):
    assert len(tiny.pictures) == 6
    for pic in tiny.pictures:
        assert pic.n_features > 20 and 0 < pic.mask_px < 128 * 128
        assert np.all(np.abs(pic.points[:, :2]) <= GRIDS["tiny"].face_half_m + 1e-9)


def test_matches_fall_as_the_relative_view_angle_grows(tiny):
    """Under each sun, views 0° and 8° share more matches than 0° and 30°."""
    pics = tiny.pictures
    for illum in (30.0, 60.0):
        by_view = {p.view_deg: k for k, p in enumerate(pics) if p.illum_deg == illum}
        pct = {(tiny.pairs[i].a, tiny.pairs[i].b): tiny.pairs[i].match_pct for i in range(len(tiny.pairs))}
        near, far = pct[by_view[0.0], by_view[8.0]], pct[by_view[0.0], by_view[30.0]]
        assert near > far > 0, (illum, near, far)


def test_matches_fall_when_the_sun_moves(tiny):
    assert np.mean(_pct(tiny, 8.0, 0.0)) > np.mean(_pct(tiny, 8.0, 30.0))
    assert 0 < tiny.decay.k_view < 1 and 0 < tiny.decay.k_illum < 1
    assert tiny.detectability is None  # 6 pictures are too few for the 10-term surface


def test_lab_bad_grid_is_one_line(capsys):
    assert main(["thresholds", "lab", "--grid", "huge"]) == 2
    assert "default, quick, tiny" in capsys.readouterr().err
    assert main(["thresholds", "lab", "--views", "0,x"]) == 2
    assert "comma-separated" in capsys.readouterr().err
    # refused before any rendering: 6 pictures cannot carry the 10-term surface
    assert main(["thresholds", "lab", "--grid", "tiny", "--save-surface", "x.json"]) == 2
    assert "at least 10 pictures" in capsys.readouterr().err
