"""Earth, far from the mission start: `pvt sun kings-bowl --from 1980-…` against skyfield.

The site's mission starts in 2026; 1980 is 16 leap seconds earlier. Counting UTC by calendar
arithmetic put the sun 249″ off (16 s of the sun's hour angle at 43° N); through the SPICE
leap-seconds kernel it is where skyfield (IAU 2000A, its built-in UT1 and leap-second tables,
the same DE421 file from skyfield-data, no refraction) puts it, within 1″: the remaining
≈ 0.3″ is polar motion, which SPICE's ITRF93 kernel applies and skyfield by default does not.
"""

from __future__ import annotations

import json
from datetime import datetime
from pathlib import Path

import numpy as np
import skyfield_data
from skyfield.api import load, load_file, wgs84

from pvt_app.cli import main
from pvt_app.site import load_site

ARCSEC = 1.0 / 3600.0


def skyfield_sun(utc: list[str], lat: float, lon: float, elevation_m: float) -> np.ndarray:
    """ENU unit vectors [N, 3] toward the apparent (unrefracted) Sun."""
    ts = load.timescale(builtin=True)
    eph = load_file(str(Path(skyfield_data.__file__).parent / "data" / "de421.bsp"))
    observer = eph["earth"] + wgs84.latlon(lat, lon, elevation_m=elevation_m)
    t = ts.from_datetimes([datetime.fromisoformat(u.replace("Z", "+00:00")) for u in utc])
    alt, az, _ = observer.at(t).observe(eph["sun"]).apparent().altaz()
    a, e = np.radians(az.degrees), np.radians(alt.degrees)
    return np.column_stack([np.cos(e) * np.sin(a), np.cos(e) * np.cos(a), np.sin(e)])


def test_kings_bowl_in_1980_is_within_1_arcsecond_of_skyfield(capsys):
    code = main(["sun", "kings-bowl", "--from", "1980-01-01T16:00Z", "--to", "1980-01-01T23:00Z",
                 "--step", "30m", "--json"])
    assert code == 0
    samples = json.loads(capsys.readouterr().out)["samples"]
    assert len(samples) == 15 and samples[0]["utc"] == "1980-01-01T16:00:00Z"
    loc = load_site("kings-bowl").site.location
    ref = skyfield_sun([s["utc"] for s in samples], loc.lat_deg, loc.lon_deg, loc.elevation_m)
    ours = np.array([s["sun"] for s in samples])
    gap = np.degrees(np.arccos(np.clip(np.sum(ref * ours, axis=1), -1.0, 1.0)))
    assert gap.max() < 1.0 * ARCSEC


def test_the_mission_time_of_a_1980_utc_counts_its_leap_seconds():
    """2026-07-15T13:00Z − 1980-01-01T16:00Z: the calendar's seconds plus the 18 leap seconds
    between (TAI − UTC was 19 s in 1980 and is 37 s since 2017)."""
    from pvt_app.world.sunclock import mission_clock, mission_to_utc, utc_to_mission

    clock = mission_clock(load_site("kings-bowl"))
    assert clock is not None
    t = utc_to_mission(clock, "1980-01-01T16:00:00Z", "--from")
    calendar = (datetime.fromisoformat("1980-01-01T16:00:00+00:00") - clock.start).total_seconds()
    assert t - calendar == -18.0
    assert mission_to_utc(clock, t) == "1980-01-01T16:00:00Z"
