"""Earth: the SPICE sun against pvlib's NREL SPA (Reda & Andreas 2004) over a day.

SPA is topocentric and its `elevation` is the true (unrefracted) one. It needs ΔT = TT − UT1:
here TT − UTC = 32.184 s + 37 leap seconds = 69.184 s, and |UT1 − UTC| < 0.1 s (0.0004° of
sun motion), so ΔT = 69.184 s. The SPICE sun adds polar motion and diurnal aberration, which
SPA omits; both are far below 0.01°.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import pvlib
import pytest

from pvt_app.site import load_site
from pvt_app.world.summary import sun_az_el

DELTA_T_S = 69.184
TOLERANCE_DEG = 0.01


def spa_and_spice(site_name: str) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    loaded = load_site(site_name)
    site = loaded.site
    t = np.arange(0.0, 86400.0, 900.0)  # a whole day, night included, every 15 min
    sun = loaded.sun_plugin.directions(loaded.sun_config, site, t)
    az, el = sun_az_el(sun)
    times = pd.Timestamp(site.mission.start) + pd.to_timedelta(t, unit="s")
    spa = pvlib.solarposition.spa_python(times, site.location.lat_deg, site.location.lon_deg,
                                         altitude=site.location.elevation_m, delta_t=DELTA_T_S)
    return az, el, spa["azimuth"].to_numpy(), spa["elevation"].to_numpy()


@pytest.mark.parametrize("site_name", ["kings-bowl", "meteor-crater"])
def test_spice_sun_matches_spa_within_a_hundredth_of_a_degree(site_name):
    az, el, spa_az, spa_el = spa_and_spice(site_name)
    d_az = (az - spa_az + 180.0) % 360.0 - 180.0
    assert np.abs(el - spa_el).max() < TOLERANCE_DEG
    assert np.abs(d_az).max() < TOLERANCE_DEG
    assert (el > 0).any() and (el < 0).any()  # the day really included day and night
