"""The schema of a site file (`sites/*.yaml`). Unknown keys are errors.

Durations may be numbers of seconds or strings such as `2h`, `30min`, `90s`, `1.5d`.
"""

from __future__ import annotations

import re
from datetime import UTC, date, datetime
from typing import Annotated, Any, Literal

from pydantic import BaseModel, BeforeValidator, ConfigDict, Field, model_validator

from pvt_app.files.limits import Limits
from pvt_app.optwind.instance import ScoreValue
from pvt_app.optwind.thresholds import PRESETS, ComponentThresholds, VectorThresholds

# No bare "m": everywhere else in a site file `_m` means metres.
_UNITS = {"s": 1.0, "sec": 1.0, "min": 60.0, "h": 3600.0, "hr": 3600.0, "d": 86400.0}
_DURATION = re.compile(r"^\s*([0-9]*\.?[0-9]+(?:e[+-]?\d+)?)\s*([a-z]+)?\s*$", re.IGNORECASE)


def parse_duration(value: Any) -> Any:
    """'2h' → 7200.0; numbers pass through (seconds); anything else is left to fail."""
    if isinstance(value, str):
        m = _DURATION.match(value)
        if not m or (m.group(2) and m.group(2).lower() not in _UNITS):
            raise ValueError(f"expected a duration such as 90s, 30min, 2h or 1.5d, got {value!r}")
        return float(m.group(1)) * _UNITS[(m.group(2) or "s").lower()]
    return value


Seconds = Annotated[float, BeforeValidator(parse_duration), Field(ge=0.0)]
PositiveSeconds = Annotated[float, BeforeValidator(parse_duration), Field(gt=0.0)]
Positive = Annotated[float, Field(gt=0.0)]
NonNeg = Annotated[float, Field(ge=0.0)]
Index = Annotated[int, Field(ge=0)]

#: Sunrise-to-sunrise solar day per body, seconds (DESIGN §3).
SOLAR_DAY_S = {"moon": 708.7 * 3600.0, "mars": 88775.0, "earth": 86400.0}


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


class Location(_Strict):
    lat_deg: Annotated[float, Field(ge=-90.0, le=90.0)]
    lon_deg: Annotated[float, Field(ge=-360.0, le=360.0)] = 0.0
    elevation_m: float = 0.0


def _iso_text(value: Any) -> Any:
    """YAML reads an unquoted 2027-01-13T12:00:00Z as a datetime: keep it as ISO text (UTC)."""
    if isinstance(value, datetime):
        if value.tzinfo is not None:
            value = value.astimezone(UTC).replace(tzinfo=None)
        return value.isoformat() + "Z"
    if isinstance(value, date):
        return value.isoformat() + "T00:00:00Z"
    if isinstance(value, str):
        try:
            datetime.fromisoformat(value.replace("Z", "+00:00"))
        except ValueError:
            raise ValueError(f"expected an ISO-8601 UTC date-time, got {value[:40]!r}") from None
    return value


def _a_name(value: Any) -> Any:
    """A site name becomes file names (`pvt demo --out`): no separators, no `..`."""
    if isinstance(value, str) and (not value.strip() or value.startswith(".") or any(c in value for c in "/\\\0:")):
        raise ValueError(f"expected a plain name (letters, digits, - _ .; no path separators), got {value[:40]!r}")
    return value


class Mission(_Strict):
    start: Annotated[str | None, BeforeValidator(_iso_text)] = Field(None, description="ISO-8601 UTC start (for the SPICE sun)")
    start_after_sunrise: Seconds = Field(0.0, description="t0 of the analytic sun")
    duration: PositiveSeconds
    divisions: Annotated[int, Field(ge=1)]


class PluginChoice(BaseModel):
    """`{type: NAME, …}`: the rest is checked by the plugin's own schema."""

    model_config = ConfigDict(extra="allow", frozen=True)
    type: str


class SunChoice(BaseModel):
    model_config = ConfigDict(extra="allow", frozen=True)
    model: str = "analytic"


class FaceGrid(_Strict):
    angular: Annotated[int, Field(ge=3)] = 12
    vertical: Annotated[int, Field(ge=1)] = 1


class SynthesizedPositions(_Strict):
    mode: Literal["synthesize"]
    per_column: Annotated[int, Field(ge=1)] | None = Field(
        None, description="positions across each column (default: one per face row)"
    )
    margin: Annotated[float, Field(gt=0.0, le=1.0)] = 0.95


class RingPositions(_Strict):
    mode: Literal["ring"]
    count: Annotated[int, Field(ge=1)]
    distance_from_edge_m: NonNeg


class GridPositions(_Strict):
    mode: Literal["grid"]
    spacing_m: Positive
    extent_m: Positive


class ListPositions(_Strict):
    mode: Literal["list"]
    points: Annotated[list[Annotated[list[float], Field(min_length=2, max_length=3)]], Field(min_length=1)]
    camera_heights_m: list[NonNeg] | None = Field(
        None, description="per point: camera height above that ground point (an arm's reach); "
        "replaces camera.height_m for the listed positions"
    )

    @model_validator(mode="after")
    def _one_height_per_point(self) -> ListPositions:
        if self.camera_heights_m is not None and len(self.camera_heights_m) != len(self.points):
            raise ValueError(f"expected camera_heights_m to have one height per point "
                             f"({len(self.points)}), got {len(self.camera_heights_m)}")
        return self


Positions = Annotated[
    SynthesizedPositions | RingPositions | GridPositions | ListPositions,
    Field(discriminator="mode"),
]


class PoseNoise(_Strict):
    """The rover's localisation error: how far the pose it records for a picture is from the
    true one. Drawn once per stop (the rover does not move between its pictures there)."""

    position_m: NonNeg = Field(0.0, description="σ of the recorded camera position, per axis (m)")
    heading_deg: NonNeg = Field(0.0, description="σ of the recorded heading, about the vertical (degrees)")

    @property
    def zero(self) -> bool:
        return self.position_m == 0.0 and self.heading_deg == 0.0


class Rover(_Strict):
    speed_mps: Positive
    division_distance_m: Positive | None = None
    total_distance_m: Positive | None = None
    min_approach_m: NonNeg = 0.0
    start: Index = 0
    end: Index | None = None
    time_budget: PositiveSeconds | None = None
    service_time: Seconds = 0.0
    path_edges: list[tuple[Index, Index, NonNeg]] | None = Field(
        None, description="hand-measured edges (position, position, metres); replaces straight legs"
    )
    max_slope_deg: Annotated[float, Field(gt=0.0, lt=90.0)] | None = Field(
        None, description="steepest ground the rover drives on (paths over a DEM terrain)"
    )
    keep_out: list[Annotated[list[tuple[float, float]], Field(min_length=3)]] | None = Field(
        None, description="polygons [[x, y], ...] in site metres that paths must not enter"
    )
    pose_noise: PoseNoise = Field(
        PoseNoise(position_m=0.0, heading_deg=0.0), description="localisation error of the poses the rover records (default none)"
    )


class Camera(_Strict):
    fov_deg: tuple[Annotated[float, Field(gt=0.0, lt=180.0)], Annotated[float, Field(gt=0.0, lt=180.0)]] = (60.0, 45.0)
    pixels: tuple[Annotated[int, Field(ge=1)], Annotated[int, Field(ge=1)]] = (1024, 768)
    height_m: NonNeg = 1.5
    target_resolution_m: Positive | None = None
    p_ratio: Positive = 3.0


class Scores(_Strict):
    step: ScoreValue = 0.5
    cap: ScoreValue = 1.0


class Failure(_Strict):
    lambda_t_per_h: NonNeg = 0.0
    lambda_d_per_m: NonNeg = 0.0


class ViewOverlapOption(_Strict):
    """Whether and how the world writes the view-overlap graph into the instance."""

    write: bool = True
    min_overlap: Annotated[float, Field(gt=0.0, le=1.0)] = Field(
        0.5, description="shared footprint area / the smaller footprint for two views to link")


def _thresholds(value: Any) -> Any:
    if isinstance(value, str):
        if value not in PRESETS:
            raise ValueError(f"expected one of {', '.join(PRESETS)} or a mapping, got {value!r}")
        return PRESETS[value]
    if isinstance(value, dict) and "angle_mode" not in value:
        return {**value, "angle_mode": "vector"}
    return value


SiteThresholds = Annotated[
    Annotated[VectorThresholds | ComponentThresholds, Field(discriminator="angle_mode")],
    BeforeValidator(_thresholds),
]


class Site(_Strict):
    name: Annotated[str, BeforeValidator(_a_name)]
    description: str = ""
    body: Literal["moon", "mars", "earth", "other"]
    location: Location
    mission: Mission
    sun: SunChoice = SunChoice()
    coarse_model: PluginChoice
    faces: FaceGrid = FaceGrid()
    positions: Positions
    rover: Rover
    camera: Camera = Camera()
    thresholds: SiteThresholds = VectorThresholds()
    scores: Scores = Scores()
    failure: Failure = Failure()
    limits: Limits = Limits()
    view_overlap: ViewOverlapOption | None = Field(
        None, description="write the view-overlap graph into the instance (docs/optwind.md); "
        "off when absent, so existing instances keep their hash")

    @model_validator(mode="after")
    def _other_body_needs_a_day(self) -> Site:
        if self.body == "other" and self.sun.model == "analytic" and "solar_day" not in (self.sun.model_extra or {}):
            raise ValueError("body 'other': expected sun.solar_day (sunrise to next sunrise)")
        return self

    @property
    def division_s(self) -> float:
        return self.mission.duration / self.mission.divisions
