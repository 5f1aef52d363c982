"""Cameras for the Chapter 4 calculator: pixels and either a field of view or a sensor.

A camera is a pinhole with square pixels. Eq. 4.1 and eq. 4.2 need only the field of view
and the pixel counts; the two-camera ambiguity simulation of §4.4.4 also needs the focal
length and pixel pitch, which a field of view alone implies up to scale (the simulation's
result is scale-free, see `ambiguity.py`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from pvt_app.errors import InputError


@dataclass(frozen=True)
class CameraSpec:
    """A pinhole camera.

    `pixels` is (x, y); `fov_deg` the full field of view (x, y) in degrees;
    `focal_mm` and `pitch_um` the focal length and pixel pitch, when known.
    """

    name: str
    pixels: tuple[int, int]
    fov_deg: tuple[float, float]
    focal_mm: float | None = None
    pitch_um: float | None = None

    def __post_init__(self) -> None:
        if min(self.pixels) < 2:
            raise ValueError(f"camera {self.name}: expected at least 2 pixels a side, got {self.pixels}")
        if not all(0.0 < f < 180.0 for f in self.fov_deg):
            raise ValueError(f"camera {self.name}: expected a field of view in (0, 180) deg, got {self.fov_deg}")

    @classmethod
    def from_sensor(cls, name: str, pixels: tuple[int, int], sensor_mm: tuple[float, float],
                    focal_mm: float) -> CameraSpec:
        """A camera from its sensor size (mm, x and y) and focal length (mm)."""
        fov = tuple(math.degrees(2 * math.atan(s / (2 * focal_mm))) for s in sensor_mm)
        pitch = 1000.0 * sensor_mm[0] / pixels[0]
        return cls(name, pixels, (fov[0], fov[1]), focal_mm, pitch)

    @property
    def focal_px(self) -> float:
        """Focal length in pixels (from the x field of view)."""
        return self.pixels[0] / (2 * math.tan(math.radians(self.fov_deg[0]) / 2))

    def surface_resolution_m(self, distance_m: float) -> float:
        """Footprint of the centre pixel on a face seen straight on at `distance_m`, metres."""
        return distance_m / self.focal_px


# Canon EOS Rebel T3 (EOS 1100D) with the lab's EF-S 55-250 mm lens set to 100 mm (thesis
# App. A). 4272 × 2848 px on the published APS-C CMOS sensor of 22.2 × 14.7 mm (the
# camera's specification sheet; ≈ 5.2 µm pixels). That gives 12.7° × 8.4°; the thesis
# rounds to "13° × 8.6°" (Fig. 4.5).
CANON_T3_100MM = CameraSpec.from_sensor("canon-t3-100mm", (4272, 2848), (22.2, 14.7), 100.0)

#: Named cameras; `site` (the site's own camera) is added by `camera_by_name` when a site is given.
CAMERAS: dict[str, CameraSpec] = {CANON_T3_100MM.name: CANON_T3_100MM}


def site_camera(camera: object) -> CameraSpec:
    """The camera of a site (`pvt_app.site.schema.Camera`: `fov_deg`, `pixels`)."""
    fov = tuple(float(f) for f in camera.fov_deg)  # type: ignore[attr-defined]
    px = tuple(int(p) for p in camera.pixels)  # type: ignore[attr-defined]
    return CameraSpec("site", (px[0], px[1]), (fov[0], fov[1]))


def camera_by_name(name: str, site_cam: CameraSpec | None = None) -> CameraSpec:
    """Look a camera up by name; `site` means the site's own camera."""
    table = dict(CAMERAS)
    if site_cam is not None:
        table["site"] = site_cam
    if name not in table:
        known = ", ".join(sorted(table)) + ("" if site_cam is not None else " (and 'site' with --site)")
        raise InputError("--camera", None, f"unknown camera {name!r}; expected one of {known}")
    return table[name]
