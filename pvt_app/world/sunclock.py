"""The sun over a site through a time window: azimuth/elevation samples and sunrise/sunset.

Works with any sun model (it only calls `directions`). Times are mission seconds; where the
site gives `mission.start`, they are also shown as UTC. Mission seconds are SI seconds, so
between UTC labels lie the leap seconds: a sun model that keeps a calendar (the SPICE sun,
through its leap-seconds kernel: `mission_seconds` / `mission_utc`) converts them; for one
that does not (the analytic sun has no dates) the labels are elapsed calendar seconds.
Azimuth is from north through east, elevation is geometric (no refraction).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from datetime import UTC, datetime, timedelta

import numpy as np

from pvt_app.errors import InputError
from pvt_app.site.contract import LoadedSite
from pvt_app.site.schema import SOLAR_DAY_S
from pvt_app.world.summary import sun_az_el

#: Event search grid: at least this many samples per solar day (so no sunrise/sunset pair hides
#: between two samples), then bisection to this tolerance, seconds.
EVENT_SAMPLES_PER_DAY = 96
EVENT_TOLERANCE_S = 0.5


@dataclass(frozen=True)
class SunEvent:
    kind: str  # "sunrise" or "sunset"
    t_s: float


@dataclass(frozen=True)
class SunTrack:
    """Samples at mission times `t_s[N]`; `sun[N, 3]` ENU unit vectors; degrees."""

    t_s: np.ndarray
    sun: np.ndarray
    azimuth_deg: np.ndarray
    elevation_deg: np.ndarray
    events: tuple[SunEvent, ...]
    clock: MissionClock | None

    @property
    def start(self) -> datetime | None:
        return self.clock.start if self.clock else None


@dataclass(frozen=True)
class MissionClock:
    """Mission seconds ↔ UTC for a site with `mission.start`."""

    start: datetime
    seconds_of: Callable[[datetime], float]
    utc_of: Callable[[float], str]


def mission_start(loaded: LoadedSite) -> datetime | None:
    """`mission.start` as aware UTC, or None when the site gives no date."""
    text = loaded.site.mission.start
    if not text:
        return None
    try:
        when = datetime.fromisoformat(text.strip())
    except ValueError:
        raise InputError(loaded.path, "mission.start", f"expected an ISO-8601 UTC date-time, got {text!r}") from None
    return when.replace(tzinfo=UTC) if when.tzinfo is None else when.astimezone(UTC)


def mission_clock(loaded: LoadedSite) -> MissionClock | None:
    """The site's clock: through its sun model where that keeps a calendar (leap seconds),
    else elapsed calendar seconds from the start; None without `mission.start`."""
    start = mission_start(loaded)
    if start is None:
        return None
    sun, config, site = loaded.sun_plugin, loaded.sun_config, loaded.site
    if hasattr(sun, "mission_seconds") and hasattr(sun, "mission_utc"):
        return MissionClock(start, lambda when: float(sun.mission_seconds(config, site, when)),
                            lambda t: str(sun.mission_utc(config, site, t)))
    return MissionClock(start, lambda when: (when - start).total_seconds(),
                        lambda t: (start + timedelta(seconds=float(t))).strftime("%Y-%m-%dT%H:%M:%SZ"))


def utc_to_mission(clock: MissionClock, text: str, option: str) -> float:
    """An ISO-8601 UTC string → mission seconds after the start."""
    try:
        when = datetime.fromisoformat(text.strip())
    except ValueError:
        raise InputError(None, option, f"expected an ISO-8601 UTC date-time such as 2027-01-08T12:00Z, got {text!r}") from None
    when = when.replace(tzinfo=UTC) if when.tzinfo is None else when.astimezone(UTC)
    return clock.seconds_of(when)


def mission_to_utc(clock: MissionClock, t_s: float) -> str:
    return clock.utc_of(float(t_s))


def solar_day_s(loaded: LoadedSite) -> float:
    day = getattr(loaded.sun_config, "solar_day", None)
    return float(day or SOLAR_DAY_S.get(loaded.site.body, 86400.0))


def sun_track(loaded: LoadedSite, t_from: float, t_to: float, step_s: float) -> SunTrack:
    """Samples every `step_s` from `t_from` to `t_to` (inclusive where it falls on the grid)."""
    if not t_to > t_from:
        raise InputError(None, "--to", "expected a time after --from")
    if step_s <= 0:
        raise InputError(None, "--step", "expected a positive step")
    n = int(np.floor((t_to - t_from) / step_s + 1e-9)) + 1
    t = t_from + step_s * np.arange(n)
    sun = directions(loaded, t)
    az, el = sun_az_el(sun)
    return SunTrack(t, sun, az, el, sun_events(loaded, t_from, t_to), mission_clock(loaded))


def directions(loaded: LoadedSite, t_s: np.ndarray) -> np.ndarray:
    v = np.asarray(loaded.sun_plugin.directions(loaded.sun_config, loaded.site, np.asarray(t_s, float)), float)
    return v / np.linalg.norm(v, axis=1, keepdims=True)


def sun_events(loaded: LoadedSite, t_from: float, t_to: float) -> tuple[SunEvent, ...]:
    """Sunrises and sunsets (elevation crossing 0°) in [t_from, t_to], bisected to 0.5 s."""
    spacing = solar_day_s(loaded) / EVENT_SAMPLES_PER_DAY
    n = max(2, int(np.ceil((t_to - t_from) / spacing)) + 1)
    grid = np.linspace(t_from, t_to, n)
    up = directions(loaded, grid)[:, 2]
    crossings = np.nonzero(np.signbit(up[:-1]) != np.signbit(up[1:]))[0]
    events = []
    for i in crossings:
        t = _bisect(loaded, grid[i], grid[i + 1], rising=bool(up[i + 1] > up[i]))
        events.append(SunEvent("sunrise" if up[i + 1] > up[i] else "sunset", t))
    return tuple(events)


def _bisect(loaded: LoadedSite, lo: float, hi: float, rising: bool) -> float:
    """The time in [lo, hi] where the sun's up component changes sign."""
    while hi - lo > EVENT_TOLERANCE_S:
        mid = 0.5 * (lo + hi)
        above = directions(loaded, np.array([mid]))[0, 2] > 0
        if above == rising:
            hi = mid
        else:
            lo = mid
    return 0.5 * (lo + hi)


def track_json(track: SunTrack) -> dict:
    """`samples` [{utc|t_s, azimuth_deg, elevation_deg, sun}], `events` [{kind, utc|t_s}]."""
    def when(t: float) -> dict:
        out: dict = {"t_s": float(t)}
        if track.clock is not None:
            out["utc"] = mission_to_utc(track.clock, t)
        return out

    samples = [
        {**when(t), "azimuth_deg": float(a), "elevation_deg": float(e), "sun": [float(x) for x in s]}
        for t, a, e, s in zip(track.t_s, track.azimuth_deg, track.elevation_deg, track.sun)
    ]
    events = [{"kind": ev.kind, **when(ev.t_s)} for ev in track.events]
    return {"mission_start": track.start.strftime("%Y-%m-%dT%H:%M:%SZ") if track.start else None,
            "samples": samples, "events": events}


def track_text(track: SunTrack, title: str) -> str:
    clock = track.clock
    head = "utc                     az (deg)  el (deg)" if clock else "t (s, mission time)     az (deg)  el (deg)"
    lines = [title, head]
    for t, a, e in zip(track.t_s, track.azimuth_deg, track.elevation_deg):
        stamp = mission_to_utc(clock, t) if clock else f"{t:.0f}"
        lines.append(f"{stamp:<22}  {a:8.3f}  {e:8.3f}")
    if clock is None:
        lines.append("(the site gives no mission.start: times are mission seconds from the start)")
    lines.append("events:" if track.events else "events: none in the window (the sun stays "
                 + ("up)" if track.elevation_deg[0] > 0 else "down)"))
    for ev in track.events:
        stamp = mission_to_utc(clock, ev.t_s) if clock else f"t = {ev.t_s:.1f} s"
        lines.append(f"  {ev.kind:<8} {stamp}")
    return "\n".join(lines)


@dataclass(frozen=True)
class AnalyticComparison:
    """The analytic sun (§3.1) against the site's sun model from its first sunrise in the
    window to the following sunset, the analytic sun's sunrise put on the one found (its t0 is
    the mission start's time after that sunrise). `declination_deg` is the analytic sun's
    (0 unless asked: the sun on the equator, as a site's analytic sun has by default);
    `sun_declination_deg` is about the site sun's own at midday, for comparison."""

    sunrise_s: float
    sunset_s: float
    solar_day_s: float
    declination_deg: float
    sun_declination_deg: float
    max_deg: float
    median_deg: float
    samples: int


def compare_analytic(loaded: LoadedSite, t_from: float, t_to: float, step_s: float,
                     declination_deg: float = 0.0) -> AnalyticComparison:
    """Angles between the two suns' unit vectors over one daylight, sampled every `step_s`."""
    from pvt_app.plugins import default_host

    events = sun_events(loaded, t_from, t_to)
    rise = next((e.t_s for e in events if e.kind == "sunrise"), None)
    sunset = next((e.t_s for e in events if e.kind == "sunset" and rise is not None and e.t_s > rise), None)
    if rise is None or sunset is None:
        raise InputError(None, "--from/--to", "expected a window holding a sunrise and the sunset after it")
    analytic = default_host().get("sun_models", "analytic")
    day = solar_day_s(loaded)
    config = analytic.config.model_validate({"declination_deg": declination_deg, "solar_day": day})
    site = loaded.site.model_copy(update={"mission": loaded.site.mission.model_copy(
        update={"start_after_sunrise": 0.0})})
    t = np.arange(rise, sunset, step_s)
    ref = directions(loaded, t)
    ana = np.asarray(analytic.directions(config, site, t - rise), float)  # its t counts from sunrise
    angles = np.degrees(np.arccos(np.clip(np.sum(ref * ana, axis=1), -1.0, 1.0)))
    return AnalyticComparison(rise, sunset, day, declination_deg, midday_declination(loaded, rise, sunset),
                              float(angles.max()), float(np.median(angles)), len(t))


def midday_declination(loaded: LoadedSite, sunrise_s: float, sunset_s: float) -> float:
    """The site sun's declination (degrees) halfway between sunrise and sunset: its angle
    above the body's equatorial plane, whose pole is (0, cos φ, sin φ) in ENU."""
    phi = np.radians(loaded.site.location.lat_deg)
    sun = directions(loaded, np.array([0.5 * (sunrise_s + sunset_s)]))[0]
    return float(np.degrees(np.arcsin(np.clip(sun[1] * np.cos(phi) + sun[2] * np.sin(phi), -1.0, 1.0))))
