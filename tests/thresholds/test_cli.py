"""`pvt thresholds`: the calculator's output, a filled site that loads, and bad input."""

from __future__ import annotations

import json

import numpy as np
import pytest
import yaml

from pvt_app.cli import main
from pvt_app.site import load_site
from pvt_app.thresholds.detectability import fit_detectability


def run(capsys, *argv):
    code = main(["thresholds", *argv])
    out = capsys.readouterr()
    return code, out.out, out.err


def test_json_report_for_the_lab_camera(capsys):
    code, out, _ = run(capsys, "--resolution", "0.1", "--camera", "canon-t3-100mm", "--detectability", "none",
                       "--json")
    data = json.loads(out)
    assert code == 0
    assert data["max_distance_straight_m"] == pytest.approx(641.4, abs=0.1)
    assert data["min_relative_view_deg"] == 5.0  # Table 4.2 at the default 0.2 px
    assert round(data["ceilings"]["relative_view_max_deg"]) == 15  # §4.4.3 at 5 %
    assert data["illumination"] is None and any("detectability" in w for w in data["warnings"])


@pytest.fixture
def detect_file(tmp_path):
    rng = np.random.default_rng(1)
    v, i = rng.uniform(0, 60, 100), rng.uniform(0, 90, 100)
    fit = fit_detectability(v, i, (1 - ((i - 57.0) / 33.0) ** 2) * (1 - v / 200))
    path = tmp_path / "detect.json"
    path.write_text(json.dumps({"detectability": fit.to_json()}))
    return path


@pytest.mark.parametrize("site", ["simple-pit", "mesh-rock", "fig-3-5-pit"])
def test_filled_site_loads_and_carries_the_numbers(capsys, tmp_path, detect_file, site):
    out = tmp_path / "sub" / "filled.yaml"
    code, text, _ = run(capsys, "--resolution", "0.05", "--site", site, "--localisation-px", "0.3",
                        "--match-pct", "20", "--distance", "10", "--detectability", str(detect_file),
                        "-o", str(out))
    assert code == 0 and f"wrote {out}" in text
    filled = load_site(out).site
    t = filled.thresholds
    assert t.relative_view_deg[0] == 7.0  # Table 4.2 at 0.3 px
    assert filled.camera.target_resolution_m == 0.05
    if t.angle_mode == "vector":
        assert t.illumination_deg[0] < 57.0 < t.illumination_deg[1]
        assert 0 < t.view_max_deg < 90
    raw = yaml.safe_load(out.read_text())
    if "path" in raw["coarse_model"]:  # the mesh still resolves from the copy's folder
        assert (out.parent / raw["coarse_model"]["path"]).resolve().is_file()


def test_bad_input_is_one_line_exit_2(capsys, tmp_path):
    code, _, err = run(capsys, "--resolution", "0.1", "--camera", "nikon-d90")
    assert code == 2 and "canon-t3-100mm" in err and "nikon-d90" in err
    code, _, err = run(capsys, "--resolution", "0")
    assert code == 2 and "--resolution" in err and "> 0" in err
    code, _, err = run(capsys, "--camera", "canon-t3-100mm")
    assert code == 2 and "--resolution" in err
    code, _, err = run(capsys, "--resolution", "0.1", "--camera", "site")
    assert code == 2 and "--site" in err
    code, _, err = run(capsys, "--resolution", "0.1", "-o", str(tmp_path / "x.yaml"))
    assert code == 2 and "--site" in err and not (tmp_path / "x.yaml").exists()
    code, _, err = run(capsys, "--resolution", "0.05", "--site", "simple-pit", "--distance", "40",
                       "-o", str(tmp_path / "x.yaml"))
    assert code == 2 and "--distance" in err and "14.78 m" in err and not (tmp_path / "x.yaml").exists()
    code, _, err = run(capsys, "--resolution", "0.1", "--match-pct", "120")
    assert code == 2 and "(0, 100)" in err
    assert err.count("\n") == 1 and "Traceback" not in err


def test_component_form_site_keeps_its_form_and_comments(capsys, tmp_path, detect_file):
    from pvt_app.site.loader import resolve_site

    text = resolve_site("simple-pit").read_text().replace("thresholds: section-3.3", "thresholds: table-5.1")
    src = tmp_path / "components.yaml"
    src.write_text(text)
    out = tmp_path / "out.yaml"
    code, _, _ = run(capsys, "--resolution", "0.05", "--site", str(src), "--detectability", str(detect_file),
                     "-o", str(out))
    assert code == 0
    t = load_site(out).site.thresholds
    assert t.angle_mode == "components"
    assert t.relative_view_deg[0] == 5.0 and t.relative_view_max_deg[0] == pytest.approx(14.5, abs=0.05)
    assert 30 < t.illumination_min_deg < 57 and t.illumination_max_deg == (63.0, 63.0)  # kept
    assert "# " in out.read_text() and out.read_text().splitlines()[0] == text.splitlines()[0]


def test_default_surface_is_the_shipped_lab_fit(capsys):
    code, out, _ = run(capsys, "--resolution", "0.1", "--json")
    data = json.loads(out)
    assert code == 0 and "in-silico lab" in data["detectability_source"]
    iv = data["illumination"]
    assert 50 < iv["peak_illum_deg"] < 65 and iv["min_deg"] < iv["peak_illum_deg"] < iv["max_deg"] <= 90


def test_measured_k_values_replace_table_4_1(capsys):
    code, out, _ = run(capsys, "--resolution", "0.1", "--k", "0.073", "0.073", "--match-pct", "5",
                       "--detectability", "none", "--json")
    data = json.loads(out)
    assert code == 0 and data["rock"] is None and data["k_view"] == 0.073
    assert data["ceilings"]["relative_view_max_deg"] == pytest.approx(-np.log(0.05) / 0.146)
    code, _, err = run(capsys, "--resolution", "0.1", "--k", "0", "0.1")
    assert code == 2 and "--k" in err and "k_view > 0" in err
