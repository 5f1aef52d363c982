"""`pvt sun SITE`: the az/el table, sunrise/sunset, JSON, and mission seconds without a date."""

from __future__ import annotations

import json

import numpy as np
import pytest

from pvt_app.cli import main


def run_json(capsys, argv) -> dict:
    assert main([*argv, "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_sun_json_over_a_day_at_kings_bowl(capsys):
    data = run_json(capsys, ["sun", "kings-bowl", "--from", "2026-07-15T00:00:00Z", "--to",
                             "2026-07-16T00:00:00Z", "--step", "1h"])
    samples = data["samples"]
    assert len(samples) == 25 and samples[0]["utc"] == "2026-07-15T00:00:00Z"
    for s in samples:
        v = np.array(s["sun"])
        assert np.linalg.norm(v) == pytest.approx(1.0)
        assert np.degrees(np.arcsin(v[2])) == pytest.approx(s["elevation_deg"])
        assert np.degrees(np.arctan2(v[0], v[1])) % 360 == pytest.approx(s["azimuth_deg"])
    kinds = [e["kind"] for e in data["events"]]
    assert kinds == ["sunset", "sunrise"]  # the evening of the 14th (local), then the morning
    rise = data["events"][1]["utc"]
    assert "2026-07-15T12:1" in rise  # about 06:13 MDT
    noon = max(samples, key=lambda s: s["elevation_deg"])
    assert 170 < noon["azimuth_deg"] < 230 and noon["elevation_deg"] > 60  # south, high, in July


def test_sun_defaults_to_the_mission_window(capsys):
    data = run_json(capsys, ["sun", "gale-pit", "--step", "1h"])
    assert data["mission_start"] == "2027-03-01T05:00:00Z"
    assert data["samples"][0]["utc"] == "2027-03-01T05:00:00Z"
    assert data["samples"][-1]["utc"] == "2027-03-01T16:00:00Z"


def test_sun_text_lists_sunrise_and_sunset(capsys):
    assert main(["sun", "gale-pit", "--from", "2027-03-01T00:00Z", "--to", "2027-03-01T20:00Z"]) == 0
    out = capsys.readouterr().out
    assert "sunrise  2027-03-01T04:2" in out and "sunset   2027-03-01T16:2" in out
    assert out.splitlines()[1].startswith("utc")


def test_sun_of_an_analytic_site_reports_mission_seconds(capsys):
    data = run_json(capsys, ["sun", "simple-pit", "--step", "10h", "--to", "40h"])
    assert data["mission_start"] is None and "utc" not in data["samples"][0]
    assert [s["t_s"] for s in data["samples"]] == [0.0, 36000.0, 72000.0, 108000.0, 144000.0]
    assert main(["sun", "simple-pit", "--step", "100h"]) == 0
    assert "mission seconds" in capsys.readouterr().out


def test_analytic_events_are_found_and_refined(capsys):
    # simple-pit: analytic sun at δ = 0, starting 20 h after sunrise of a 708.7 h day, so
    # the sunset is at 354.35 h − 20 h of mission time.
    data = run_json(capsys, ["sun", "simple-pit", "--to", "400h", "--step", "50h"])
    (event,) = data["events"]
    assert event["kind"] == "sunset" and event["t_s"] == pytest.approx((354.35 - 20.0) * 3600.0, abs=1.0)


def test_an_unquoted_yaml_start_with_an_offset_is_read_as_utc(tmp_path, capsys):
    from tests.sun.test_bad_input_spice import site_with

    path = site_with(tmp_path, "kings-bowl", lambda d: None)
    text = path.read_text().replace("start: '2026-07-15T13:00:00Z'", "start: 2026-07-15 07:00:00-06:00")
    assert "start: 2026-07-15 07:00:00-06:00" in text
    path.write_text(text)
    data = run_json(capsys, ["sun", str(path), "--step", "12h"])
    assert data["mission_start"] == "2026-07-15T13:00:00Z"
