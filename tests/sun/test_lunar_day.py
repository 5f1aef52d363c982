"""Moon: the lunar day at Lacus Mortis in January 2027 from the SPICE sun."""

from __future__ import annotations

import numpy as np
import pytest

from pvt_app.site import load_site
from pvt_app.world.sunclock import directions, mission_clock, sun_events, utc_to_mission


@pytest.fixture(scope="module")
def lacus_mortis():
    loaded = load_site("lacus-mortis")
    start = mission_clock(loaded)
    t_from = utc_to_mission(start, "2027-01-01T00:00:00Z", "--from")
    t_to = utc_to_mission(start, "2027-03-01T00:00:00Z", "--to")
    return loaded, sun_events(loaded, t_from, t_to)


def test_lunar_day_is_29_5_days(lacus_mortis):
    _, events = lacus_mortis
    rises = [e.t_s for e in events if e.kind == "sunrise"]
    sets = [e.t_s for e in events if e.kind == "sunset"]
    assert len(rises) == 2 and len(sets) >= 1
    assert (rises[1] - rises[0]) / 86400.0 == pytest.approx(29.5, abs=0.3)
    daylight_h = (min(s for s in sets if s > rises[0]) - rises[0]) / 3600.0
    assert 330.0 < daylight_h < 380.0  # about half of it, depending on the season


def test_sunrise_is_where_the_elevation_changes_sign(lacus_mortis):
    loaded, events = lacus_mortis
    for event in events:
        up = directions(loaded, np.array([event.t_s - 60.0, event.t_s + 60.0]))[:, 2]
        if event.kind == "sunrise":
            assert up[0] < 0.0 < up[1]
        else:
            assert up[0] > 0.0 > up[1]


def test_the_mission_starts_after_sunrise_and_ends_before_sunset(lacus_mortis):
    loaded, events = lacus_mortis
    rise = next(e.t_s for e in events if e.kind == "sunrise")
    sunset = next(e.t_s for e in events if e.kind == "sunset" and e.t_s > rise)
    assert rise < 0.0 < loaded.site.mission.duration < sunset
