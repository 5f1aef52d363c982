"""Reading a rover run directory (format `pvt-run/1`, written by `pvt simulate`).

Layout: `run.json` (site, plan, camera intrinsics, truth mesh, status), `capture.jsonl`
(one event a line: `capture`, `drive`, `fault`), `images/*.png`, `truth.ply` (site metres)
and `poses/` (COLMAP text, true poses). A run that ended in a fault is still a run: its
captures up to the fault are read as usual.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from pvt_app.errors import InputError


@dataclass(frozen=True)
class Capture:
    """One picture: image path relative to the run, stop index, face aimed at, camera
    centre [3] (site m) and camera-to-world rotation [3, 3] (camera x right, y down, z
    forward, as COLMAP), mission time (s), and the unit vector toward the sun [3] when the
    log records it. `center` and `rotation` are the pose the rover recorded; a simulated
    rover with localisation error also logs the true one (`true_center`, `true_rotation`;
    else they are the recorded pose)."""

    image: str
    stop: int
    face: int
    center: np.ndarray
    rotation: np.ndarray
    t_s: float
    sun: np.ndarray | None = None
    true_center: np.ndarray | None = None
    true_rotation: np.ndarray | None = None

    @property
    def truth(self) -> tuple[np.ndarray, np.ndarray]:
        """The true pose (centre, rotation): the logged one, else the recorded one."""
        if self.true_center is None or self.true_rotation is None:
            return self.center, self.rotation
        return self.true_center, self.true_rotation


@dataclass(frozen=True)
class Run:
    root: Path
    site: str | None
    plan: str | None
    camera: dict[str, Any]
    truth: Path
    status: str
    captures: tuple[Capture, ...]
    meta: dict[str, Any]

    @property
    def image_dir(self) -> Path:
        return self.root

    def intrinsics(self) -> tuple[int, int, float, float, float, float]:
        c = self.camera
        return int(c["width"]), int(c["height"]), float(c["fx"]), float(c["fy"]), float(c["cx"]), float(c["cy"])


def _need(data: dict[str, Any], key: str, source: Path, what: str) -> Any:
    if key not in data:
        raise InputError(str(source), key, f"missing; expected {what}")
    return data[key]


def load_run(path: str | Path) -> Run:
    """Read a run directory (`pvt_app.rover.runlog.read_run`: a last log line cut off by a
    crash is ignored) and check what a reconstruction needs; raise InputError naming the
    file and key for anything wrong. Captures whose image file is missing are left out (a
    fault may cut a run short)."""
    from pvt_app.boundary import reading
    from pvt_app.rover.runlog import read_run

    record = read_run(path)
    with reading(record.dir / "run.json"):  # a field of the wrong shape: bad input naming the file
        return _checked(record)


def _checked(record: Any) -> Run:
    root, meta = record.dir, record.meta
    meta_path = root / "run.json"
    camera = _need(meta, "camera", meta_path, "the camera intrinsics")
    for key in ("width", "height", "fx", "fy", "cx", "cy"):
        value = _need(camera, key, meta_path, f"camera.{key} (a number)")
        if isinstance(value, bool) or not isinstance(value, int | float) or not value > 0:
            raise InputError(str(meta_path), f"camera.{key}", f"expected a positive number, got {str(value)[:40]!r}")
    if not (root / "capture.jsonl").is_file():
        raise InputError(str(root / "capture.jsonl"), None, "missing; expected the capture log of the run")
    truth = root / str(meta.get("truth", "truth.ply"))
    captures = tuple(_capture(root, event) for event in record.captures)
    site = _need(meta, "site", meta_path, "the site file (or null)")
    return Run(root, None if site is None else str(site), meta.get("plan"), camera, truth,
               str(meta.get("status", "complete")), tuple(c for c in captures if (root / c.image).is_file()), meta)


def _capture(root: Path, event: dict[str, Any]) -> Capture:
    try:
        return Capture(str(event["image"]), int(event.get("stop", -1)), int(event.get("face", -1)),
                       np.asarray(event["center"], float).reshape(3),
                       np.asarray(event["R_cam_to_world"], float).reshape(3, 3), float(event.get("t_s", 0.0)),
                       None if event.get("sun") is None else np.asarray(event["sun"], float).reshape(3),
                       *_true_pose(event))
    except (KeyError, ValueError, TypeError) as exc:
        raise InputError(str(root / "capture.jsonl"), f"stop {event.get('stop')}", "a capture needs image, "
                         f"center [3] and R_cam_to_world [3×3] ({exc!r})") from None


def _true_pose(event: dict[str, Any]) -> tuple[np.ndarray | None, np.ndarray | None]:
    if event.get("true_center") is None or event.get("true_R_cam_to_world") is None:
        return None, None
    return (np.asarray(event["true_center"], float).reshape(3),
            np.asarray(event["true_R_cam_to_world"], float).reshape(3, 3))
