"""What passes between the plan executor and a rover driver (simulated or real).

The executor walks a scored plan and hands the driver one `Leg` at a time, then one `View`
per planned image; the driver answers with an `Arrival` and a `Capture`, or raises
`RoverFault`. All times are mission seconds (from the mission start), all coordinates site
ENU metres, all poses in COLMAP camera axes (x right, y down, z forward).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from pvt_app.rover.camera import PinholeCamera

Vec3 = tuple[float, float, float]
Mat3 = tuple[Vec3, Vec3, Vec3]
FaultKind = Literal["drive", "image"]


def vec3(v: Any) -> Vec3:
    a = np.asarray(v, float).reshape(3)
    return float(a[0]), float(a[1]), float(a[2])


def mat3(m: Any) -> Mat3:
    a = np.asarray(m, float).reshape(3, 3)
    return vec3(a[0]), vec3(a[1]), vec3(a[2])


@dataclass(frozen=True)
class Leg:
    """Drive from `from_position` to `to_position` (indices into the site's positions) on
    the way to plan stop `stop`; `metres` is the planned path length (0 for a stop at the
    same position), `depart_s` when the rover sets off, `goal` the target ground point."""

    stop: int
    from_position: int
    to_position: int
    metres: float
    depart_s: float
    planned_arrival_s: float
    goal: Vec3

    def __post_init__(self) -> None:
        if self.metres < 0 or not np.isfinite(self.metres):
            raise ValueError(f"Leg to stop {self.stop}: expected a finite length ≥ 0, got {self.metres}")


@dataclass(frozen=True)
class Arrival:
    """Where and when the rover stopped: `t_s` mission seconds, `ground` its ground point."""

    stop: int
    position: int
    t_s: float
    ground: Vec3


@dataclass(frozen=True)
class View:
    """One planned picture: at stop `stop` (position `position`) image face `face`, no
    earlier than `not_before_s`; the camera sits at `camera_center` and points at
    `target` (the face centre), whose outward normal is `face_normal`."""

    stop: int
    position: int
    face: int
    not_before_s: float
    camera_center: Vec3
    target: Vec3
    face_normal: Vec3


@dataclass(frozen=True, eq=False)
class Capture:
    """A picture and the pose it was taken from. `pixels`: uint8 [H, W] (grey) or [H, W, 3];
    `center` the camera centre and `r_cam_to_world` its rotation (columns are the camera's
    x, y, z axes in the site frame); `sun` the unit sun vector at `t_s` when the driver
    knows it (None for a real rover without an ephemeris). `center` and `r_cam_to_world`
    are the pose the rover *recorded*; a simulated rover with localisation error also gives
    the true pose the picture was rendered from (`true_center`, `true_r_cam_to_world`)."""

    stop: int
    position: int
    face: int
    t_s: float
    center: Vec3
    r_cam_to_world: Mat3
    pixels: np.ndarray = field(repr=False)
    sun: Vec3 | None = None
    true_center: Vec3 | None = None
    true_r_cam_to_world: Mat3 | None = None

    def __post_init__(self) -> None:
        if self.pixels.dtype != np.uint8 or self.pixels.ndim not in (2, 3):
            raise ValueError("Capture.pixels: expected uint8 [H, W] or [H, W, 3]")
        r = np.asarray(self.r_cam_to_world, float)
        if not np.allclose(r.T @ r, np.eye(3), atol=1e-6):
            raise ValueError("Capture.r_cam_to_world: expected a rotation matrix")


@dataclass(frozen=True)
class Fault:
    """Something went wrong at plan stop `stop`. A `drive` fault ends the run there; an
    `image` fault loses that picture and the run goes on."""

    kind: FaultKind
    stop: int
    message: str
    face: int | None = None

    def to_json(self) -> dict[str, Any]:
        out: dict[str, Any] = {"kind": self.kind, "stop": self.stop, "message": self.message}
        if self.face is not None:
            out["face"] = self.face
        return out


class RoverFault(Exception):
    """Raised by a driver's `drive` or `capture`; carries the `Fault`."""

    def __init__(self, fault: Fault) -> None:
        self.fault = fault
        super().__init__(f"{fault.kind} fault at stop {fault.stop}: {fault.message}")


@dataclass(frozen=True)
class DriverStatus:
    """`state`: 'ready', 'driving', 'imaging', 'faulted' or 'closed'; `clock_s` the rover's
    mission clock; `position` the last position reached (None before the first)."""

    state: str
    clock_s: float
    position: int | None
    images: int
    fault: Fault | None = None


@dataclass(frozen=True, eq=False)
class RoverMission:
    """Everything a driver gets when a run starts.

    `world` and `instance` are the planner's (coarse) world and OPTWIND instance; `score` is
    `score_plan(instance, plan)`, whose per-stop times the executor hands out; `camera` the
    pinhole model pictures must follow; `options` the driver's options (validated against
    its `Option`s); `run_dir` where the run is written (a driver may keep extra files in
    `run_dir / driver.name`)."""

    world: Any  # pvt_app.world.World
    instance: Any  # pvt_app.optwind.instance.Instance
    plan: Any  # pvt_app.optwind.plan.Plan
    score: Any  # pvt_app.optwind.value.PlanScore
    camera: PinholeCamera
    seed: int
    options: dict[str, Any]
    run_dir: Any  # pathlib.Path
