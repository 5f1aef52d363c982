"""Mars: the SPICE sun against the Mars24 algorithm (Allison & McEwen 2000, `marstime`) over
a sol at Gale.

Conventions that matter here:
- Our "up" at a Mars site is the IAU ellipsoid's normal, i.e. the planetographic vertical; so
  Mars24's spherical formulas are fed the site's planetographic latitude (from the
  planetocentric −4.59°).
- Mars24's "planetographic solar declination" adds 0.25°·sin Ls to arcsin(0.42565 sin Ls).
  That sum is the planetographic latitude of the point under the sun on the centre-to-sun
  line, not the declination of the sun's direction (a direction has one declination; the
  sub-solar point where the *normal* meets the sun has planetographic latitude equal to it).
  Used as the declination, it puts the sun up to 0.25° off (0.16° at this Ls). The sun's
  declination is arcsin(0.42565 sin Ls), which is what we compare against.
- marstime's own `solar_azimuth` passes degrees to cos/sin, so azimuth and elevation are
  computed here from its hour angle and Ls.
Mars24 ignores aberration, so both LT+S and geometric SPICE suns are checked.
"""

from __future__ import annotations

from datetime import UTC, datetime

import marstime
import numpy as np
import pytest
from pvt_sun_spice import SpiceSunConfig
from pvt_sun_spice.topocentric import MARS_RADII_KM

from pvt_app.site import load_site
from pvt_app.world.summary import sun_az_el

TT_MINUS_UTC_S = 69.184
J2000_TT = datetime(2000, 1, 1, 12, 0, 0, tzinfo=UTC)
SOL_S = 88775.0
TOLERANCE_DEG = 0.1


def mars24_enu(start: datetime, t: np.ndarray, lat_c_deg: float, lon_e_deg: float, *, graphic_dec: bool) -> np.ndarray:
    a, _b, c = MARS_RADII_KM
    phi = np.arctan(np.tan(np.radians(lat_c_deg)) * (a / c) ** 2)  # planetographic latitude
    days = ((start - J2000_TT).total_seconds() + TT_MINUS_UTC_S + t) / 86400.0
    lon_w = (360.0 - lon_e_deg) % 360.0  # Mars24 works in west longitude
    ha = np.array([marstime.hourangle(lon_w, d) for d in days])
    ls = np.radians([marstime.Mars_Ls(d) for d in days])
    dec = np.arcsin(0.42565 * np.sin(ls)) + (np.radians(0.25) * np.sin(ls) if graphic_dec else 0.0)
    el = np.arcsin(np.sin(dec) * np.sin(phi) + np.cos(dec) * np.cos(phi) * np.cos(ha))
    az = np.arctan2(np.sin(ha), np.cos(phi) * np.tan(dec) - np.sin(phi) * np.cos(ha))
    return np.column_stack([np.cos(el) * np.sin(az), np.cos(el) * np.cos(az), np.sin(el)])


def angle_deg(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    return np.degrees(np.arccos(np.clip(np.sum(u * v, axis=1), -1.0, 1.0)))


@pytest.fixture(scope="module")
def gale():
    loaded = load_site("gale-pit")
    site = loaded.site
    start = datetime.fromisoformat(site.mission.start)
    t = np.arange(0.0, SOL_S, 600.0)
    ref = mars24_enu(start, t, site.location.lat_deg, site.location.lon_deg, graphic_dec=False)
    return loaded, t, ref, start


@pytest.mark.parametrize("aberration", ["LT+S", "NONE"])
def test_spice_sun_matches_mars24_within_a_tenth_of_a_degree(gale, aberration):
    loaded, t, ref, _ = gale
    config = SpiceSunConfig(aberration=aberration)
    sun = loaded.sun_plugin.directions(config, loaded.site, t)
    az, el = sun_az_el(sun)
    ref_az, ref_el = sun_az_el(ref)
    assert angle_deg(sun, ref).max() < TOLERANCE_DEG
    assert np.abs(el - ref_el).max() < TOLERANCE_DEG
    # Azimuth is ill-conditioned near the zenith: compare it as an arc along the horizon.
    d_az = (az - ref_az + 180.0) % 360.0 - 180.0
    assert (np.abs(d_az) * np.cos(np.radians(el))).max() < TOLERANCE_DEG
    assert (el > 0).any() and (el < 0).any()


def test_mars24_planetographic_declination_is_what_puts_it_off(gale):
    """The 0.16° gap with Mars24's own declination is its +0.25° sin Ls term, nothing else."""
    loaded, t, ref, start = gale
    sun = loaded.sun_plugin.directions(loaded.sun_config, loaded.site, t)
    graphic = mars24_enu(start, t, loaded.site.location.lat_deg, loaded.site.location.lon_deg, graphic_dec=True)
    offset = angle_deg(graphic, ref)
    assert angle_deg(sun, graphic).max() > 0.1
    assert np.abs(angle_deg(sun, graphic) - offset).max() < 0.03
