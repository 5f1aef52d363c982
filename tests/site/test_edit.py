"""Editing a site file: validated by the site schema as you type, saved with its comments."""

from __future__ import annotations

import shutil

import pytest

from pvt_app.errors import InputError
from pvt_app.site import load_site
from pvt_app.site.edit import FORM_FIELDS, SiteDraft


@pytest.fixture
def site_copy(tmp_path, sites_dir):
    path = tmp_path / "pit.yaml"
    shutil.copy(sites_dir / "simple-pit.yaml", path)
    return path


def test_every_form_field_is_a_site_key():
    from pvt_app.site.schema import Site

    for f in FORM_FIELDS:
        model = Site
        for part in f.key[:-1]:
            model = model.model_fields[part].annotation  # type: ignore[assignment]
        assert f.key[-1] in model.model_fields, f.key


def test_errors_name_the_field_and_clear_when_fixed(site_copy):
    draft = SiteDraft(site_copy)
    assert draft.errors == {}
    draft.set_text(("rover", "speed_mps"), "-1")
    assert "greater than 0" in draft.error_for(("rover", "speed_mps"))
    draft.set_text(("mission", "duration"), "2 fortnights")
    assert "duration" in draft.error_for(("mission", "duration"))
    with pytest.raises(InputError, match="not saved"):
        draft.save()
    draft.set_text(("rover", "speed_mps"), "0.1")
    draft.set_text(("mission", "duration"), "300h")
    assert draft.errors == {}


def test_save_keeps_comments_and_loads(site_copy):
    before = site_copy.read_text()
    draft = SiteDraft(site_copy)
    draft.set_text(("mission", "divisions"), "7")
    draft.set_text(("camera", "fov_deg"), "[70, 50]")
    draft.set_text(("rover", "end"), "2")
    draft.set_text(("failure", "lambda_t_per_h"), "")
    draft.save()
    after = site_copy.read_text()
    comments = [line for line in before.splitlines() if line.lstrip().startswith("#")]
    assert comments and all(c in after for c in comments)
    assert "# most of the 354 h lunar daylight" in after
    site = load_site(site_copy).site
    assert site.mission.divisions == 7 and site.camera.fov_deg == (70, 50) and site.rover.end == 2
    assert site.failure.lambda_t_per_h == 0.0
