"""The §7.2 experiment refuses, in one clear line, a plan with no stereo pair to compare."""

from __future__ import annotations

import pytest

from pvt_app.errors import PlanError
from pvt_app.recon.experiment import planned_vs_random


def test_a_plan_without_pairs_is_refused_before_anything_is_rendered(tmp_path):
    # pit-24-tight's 120 m budget leaves TO-INTReP only first views (33.3 %).
    with pytest.raises(PlanError, match="images no face as a valid stereo pair"):
        planned_vs_random("pit-24-tight", trials=1, seed=1, workdir=tmp_path)
    assert not (tmp_path / "planned").exists()
