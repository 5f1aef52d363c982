"""Numbers the site files and docs state about real places, recomputed."""

from __future__ import annotations

import math
from datetime import datetime, timedelta
from pathlib import Path

from pvt_app.site import load_site

ROOT = Path(__file__).resolve().parents[2]


def local_mean_solar(utc: datetime, lon_deg: float) -> str:
    return (utc + timedelta(hours=lon_deg / 15.0)).strftime("%H:%M")


def test_kings_bowl_window_in_local_mean_solar_time():
    """13:00–01:00 UTC at 113.22° W is 05:27–17:27 local mean solar time (once said 06:20–18:20)."""
    site = load_site("kings-bowl").site
    start = datetime.fromisoformat(site.mission.start.replace("Z", "+00:00"))
    end = start + timedelta(seconds=site.mission.duration)
    window = f"{local_mean_solar(start, site.location.lon_deg)}–{local_mean_solar(end, site.location.lon_deg)}"
    assert window == "05:27–17:27"
    assert f"{window} local mean solar time" in (ROOT / "sites" / "kings-bowl.yaml").read_text()
    assert f"{window} local mean solar time" in (ROOT / "docs" / "sites.md").read_text()


def test_marius_hills_is_at_the_lroc_era_longitude():
    """DESIGN §10: about 14.09° N, 303.22° E (56.78° W)."""
    loc = load_site("marius-hills").site.location
    assert (loc.lat_deg, loc.lon_deg) == (14.09, 303.22)
    assert "| `marius-hills` | Moon, 14.09° N, 303.22° E (56.78° W) |" in (ROOT / "docs" / "sites.md").read_text()


def test_gales_planetographic_latitude_in_the_sun_docs():
    """tan φg = (a/c)² tan φc on the IAU Mars ellipsoid (3396.19 × 3376.20 km)."""
    phi_c = load_site("gale-pit").site.location.lat_deg
    phi_g = math.degrees(math.atan(math.tan(math.radians(phi_c)) * (3396.19 / 3376.20) ** 2))
    assert round(phi_g, 3) == -4.644
    assert f"−{abs(phi_g):.3f}° for planetocentric −{abs(phi_c):g}°" in (ROOT / "docs" / "sun.md").read_text()
