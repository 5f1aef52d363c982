"""The analytic sun of thesis §3.1 (DESIGN §3): the sun circles once per solar day in a
plane tilted by the latitude, at a fixed declination.

With hour angle H = −π/2 + 2π (t + t0) / P, latitude φ and declination δ, the unit vector
toward the sun in East-North-Up is
(−cos δ sin H, cos φ sin δ − sin φ cos δ cos H, sin φ sin δ + cos φ cos δ cos H).
"""

from __future__ import annotations

from typing import Annotated

import numpy as np
from pydantic import BaseModel, BeforeValidator, ConfigDict, Field

from pvt_app.hookspecs import Register, hookimpl
from pvt_app.site.contract import SunModelPlugin
from pvt_app.site.schema import SOLAR_DAY_S, Site, parse_duration


class AnalyticSunConfig(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)
    declination_deg: Annotated[float, Field(ge=-90.0, le=90.0)] = 0.0
    solar_day: Annotated[float, BeforeValidator(parse_duration), Field(gt=0.0)] | None = Field(
        None, description="sunrise to next sunrise; default from the body"
    )


def analytic_sun(lat_deg: float, decl_deg: float, solar_day_s: float, times_s: np.ndarray) -> np.ndarray:
    """Unit vectors toward the sun in ENU, [N, 3], at times after local sunrise [N] seconds."""
    phi, delta = np.radians(lat_deg), np.radians(decl_deg)
    h = -np.pi / 2 + 2 * np.pi * np.asarray(times_s, float) / solar_day_s
    return np.column_stack([
        -np.cos(delta) * np.sin(h),
        np.cos(phi) * np.sin(delta) - np.sin(phi) * np.cos(delta) * np.cos(h),
        np.sin(phi) * np.sin(delta) + np.cos(phi) * np.cos(delta) * np.cos(h),
    ])


class AnalyticSun:
    name = "analytic"
    config = AnalyticSunConfig

    def directions(self, config: AnalyticSunConfig, site: Site, times_s: np.ndarray) -> np.ndarray:
        day = config.solar_day or SOLAR_DAY_S[site.body]
        t = np.asarray(times_s, float) + site.mission.start_after_sunrise
        return analytic_sun(site.location.lat_deg, config.declination_deg, day, t)


@hookimpl
def pvt_register_sun_models(register: Register[SunModelPlugin]) -> None:
    register(AnalyticSun())
