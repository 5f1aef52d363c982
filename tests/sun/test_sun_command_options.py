"""`pvt sun`: the window's dates and steps as a user types them, and what the analytic
comparison says it compared."""

from __future__ import annotations

import json

import pytest

from pvt_app.cli import main


def test_an_out_of_coverage_window_is_quoted_as_given(capsys):
    """The message once said …00:00:28Z for 00:00Z: the leap seconds of 2026 applied in 1899."""
    assert main(["sun", "kings-bowl", "--from", "1899-01-01T00:00Z", "--to", "1899-01-02T00:00Z"]) == 2
    err = capsys.readouterr().err
    assert "the times 1899-01-01T00:00:00Z to 1899-01-02T00:00:00Z are outside the kernels' coverage" in err


@pytest.mark.parametrize("step", ["30m", "30min", "0.5h", "1800"])
def test_thirty_minutes_however_written(capsys, step):
    assert main(["sun", "kings-bowl", "--from", "2026-07-15T19:00Z", "--to", "2026-07-15T21:00Z",
                 "--step", step, "--json"]) == 0
    utc = [s["utc"] for s in json.loads(capsys.readouterr().out)["samples"]]
    assert utc == ["2026-07-15T19:00:00Z", "2026-07-15T19:30:00Z", "2026-07-15T20:00:00Z",
                   "2026-07-15T20:30:00Z", "2026-07-15T21:00:00Z"]


def test_a_bad_step_is_one_line(capsys):
    assert main(["sun", "kings-bowl", "--step", "30 parsecs"]) == 2
    err = capsys.readouterr().err.strip()
    assert "--step: expected a duration such as 30m, 10min or 1h" in err and len(err.splitlines()) == 1


def test_the_analytic_comparison_says_it_puts_the_sun_on_the_equator(capsys):
    """King's Bowl in July: the analytic sun (δ = 0) is 30° off, and the line says why."""
    assert main(["sun", "kings-bowl", "--from", "2026-07-15T06:00Z", "--to", "2026-07-16T12:00Z",
                 "--step", "30m", "--compare-analytic", "--json"]) == 0
    c = json.loads(capsys.readouterr().out)["analytic_comparison"]
    assert c["declination_deg"] == 0.0
    assert c["sun_declination_deg"] == pytest.approx(21.5, abs=0.3)  # mid-July
    assert c["max_deg"] == pytest.approx(30.0, abs=1.0)
    assert main(["sun", "kings-bowl", "--from", "2026-07-15T06:00Z", "--to", "2026-07-16T12:00Z",
                 "--step", "1h", "--compare-analytic"]) == 0
    line = capsys.readouterr().out.strip().splitlines()[-1]
    assert "δ = 0°: the sun on the equator, where this sun's declination at midday is 21." in line
