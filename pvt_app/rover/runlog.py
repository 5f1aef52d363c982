"""The run directory: what a rover run leaves on disk (format `pvt-run/1`).

```
run.json          the run's description and outcome (rewritten atomically)
capture.jsonl     one JSON event per line, appended and flushed as things happen; a
                  capture's `center` / `R_cam_to_world` are the pose the rover recorded, and
                  `true_center` / `true_R_cam_to_world` the true one when they differ
images/*.png      the pictures (8-bit, written atomically)
truth.ply         the truth mesh, site metres (simulated runs)
poses/cameras.txt, poses/images.txt, poses/points3D.txt
                  the true poses in COLMAP's text format (rewritten atomically per image)
```

Everything captured before a fault stays: every image on disk has its log line and its
pose, because the image is written first, then its log line, then the pose files.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from pvt_app.errors import InputError
from pvt_app.files.atomic import write_bytes_atomic, write_json_atomic, write_text_atomic
from pvt_app.rover.camera import PinholeCamera, quaternion_to_rotation, rotation_to_quaternion
from pvt_app.rover.types import Capture, Fault

RUN_FORMAT = "pvt-run/1"
RUN_FILES = ("run.json", "capture.jsonl", "images", "poses", "truth.ply")


def image_name(stop: int, face: int, repeat: int = 0) -> str:
    """File name (relative to images/) of the picture of `face` at plan stop `stop`."""
    return f"s{stop:03d}_f{face:03d}" + (f"_{repeat}" if repeat else "") + ".png"


def png_bytes(pixels: np.ndarray) -> bytes:
    from io import BytesIO

    from PIL import Image

    buffer = BytesIO()
    Image.fromarray(pixels).save(buffer, format="PNG")
    return buffer.getvalue()


def true_pose(cap: Capture) -> tuple[Any, Any]:
    """The pose a picture was taken from: the true one when the driver gives it, else the
    recorded one (a rover without localisation error, or a real one)."""
    if cap.true_center is None or cap.true_r_cam_to_world is None:
        return cap.center, cap.r_cam_to_world
    return cap.true_center, cap.true_r_cam_to_world


def _true_pose(cap: Capture) -> dict[str, Any]:
    """The log line's `true_center` / `true_R_cam_to_world`, when the driver gives them."""
    if cap.true_center is None or cap.true_r_cam_to_world is None:
        return {}
    return {"true_center": list(cap.true_center), "true_R_cam_to_world": [list(r) for r in cap.true_r_cam_to_world]}


def colmap_pose(center: Any, r_cam_to_world: Any) -> tuple[tuple[float, float, float, float], np.ndarray]:
    """(qw, qx, qy, qz) of the world-to-camera rotation and t = −R_w2c·C [3]."""
    r_w2c = np.asarray(r_cam_to_world, float).T
    return rotation_to_quaternion(r_w2c), -r_w2c @ np.asarray(center, float)


def pose_from_colmap(q: Any, t: Any) -> tuple[np.ndarray, np.ndarray]:
    """Inverse of `colmap_pose`: camera centre [3] and R_cam_to_world [3, 3]."""
    r_w2c = quaternion_to_rotation(q)
    return -r_w2c.T @ np.asarray(t, float), r_w2c.T


class RunLogWriter:
    """Writes one run directory as the run goes."""

    def __init__(self, run_dir: str | Path, overwrite: bool = False, resume: dict[str, Any] | None = None) -> None:
        """Check the folder (new, empty, or a previous run with `overwrite`, which moves it
        aside into previous/N/); nothing is written until `begin`. `resume` (the new run's
        site/plan/seed/driver fields) goes on with the interrupted run there instead."""
        self.dir = Path(run_dir)
        self.meta: dict[str, Any] = {}
        self.poses: list[tuple[str, tuple[float, float, float, float], np.ndarray]] = []
        self.names: set[str] = set()
        self.camera: PinholeCamera | None = None
        self._log: Any = None
        self._done: dict[tuple[int, int], int] = {}
        if resume is not None:
            self._resume(resume)
            return
        if self.dir.exists() and not self.dir.is_dir():
            raise InputError(self.dir, None, "expected a folder for the run, not a file")
        if self.dir.exists() and any(self.dir.iterdir()):
            if not all(p.name in (*RUN_FILES, PREVIOUS) for p in self.dir.iterdir()):
                raise InputError(self.dir, None, "expected an empty folder (or a previous run to replace with --overwrite)")
            if any(p.name in RUN_FILES for p in self.dir.iterdir()):
                if not overwrite:
                    raise InputError(self.dir, None, "already holds a run; choose another folder, "
                                     "--resume it, or pass --overwrite (the old run is moved to previous/)")
                _move_aside(self.dir)

    def _resume(self, fields: dict[str, Any]) -> None:
        from pvt_app.rover.runstate import resumable

        record = read_run(self.dir)
        resumable(record.meta, fields, self.dir / "run.json")
        self.meta = record.meta
        # A kill can cut the last log line: keep the whole lines only, then append after them.
        write_text_atomic(self.dir / "capture.jsonl", "".join(json.dumps(e) + "\n" for e in record.events))
        for cap in record.captures:
            name = str(cap["image"]).removeprefix("images/")
            if not (self.dir / "images" / name).is_file():
                continue  # logged but its file is gone: take it again
            self.names.add(name)
            self.poses.append((name, *colmap_pose(cap.get("true_center", cap["center"]),
                                                  cap.get("true_R_cam_to_world", cap["R_cam_to_world"]))))
            key = (int(cap["stop"]), int(cap["face"]))
            self._done[key] = self._done.get(key, 0) + 1

    def captured(self) -> dict[tuple[int, int], int]:
        """(stop, face) → how many of its pictures a resumed run already has."""
        return dict(self._done)

    def begin(self, meta: dict[str, Any], camera: PinholeCamera) -> None:
        """Create the folders, an empty log, run.json (status 'running') and empty pose files
        (a resumed run keeps its log and appends)."""
        from pvt_app.rover.runstate import owner

        (self.dir / "images").mkdir(parents=True, exist_ok=True)
        (self.dir / "poses").mkdir(parents=True, exist_ok=True)
        resumed = bool(self.meta)
        self._log = open(self.dir / "capture.jsonl", "a" if resumed else "w")  # noqa: SIM115 — kept open for the run
        self.camera = camera
        if resumed:
            self.meta.update(status="running", images=len(self.poses), resumed=self.meta.get("resumed", 0) + 1, **owner())
        else:
            self.meta = {"format": RUN_FORMAT, **meta, "camera": camera.to_json(), "status": "running", **owner(),
                         "fault": None, "faults": [], "images": 0}
        write_json_atomic(self.dir / "run.json", self.meta)
        self._write_poses()

    def event(self, record: dict[str, Any]) -> None:
        """Append one event line and push it to disk."""
        self._log.write(json.dumps(record) + "\n")
        self._log.flush()
        os.fsync(self._log.fileno())

    def capture(self, cap: Capture, utc: str | None) -> str:
        """Write the picture, its log line and the updated pose files; return the image
        path relative to the run directory."""
        name = self._unique_name(cap.stop, cap.face)
        write_bytes_atomic(self.dir / "images" / name, png_bytes(cap.pixels))
        self.event({
            "event": "capture", "stop": cap.stop, "position": cap.position, "face": cap.face,
            "image": f"images/{name}", "t_s": cap.t_s, "utc": utc,
            "sun": None if cap.sun is None else list(cap.sun), "center": list(cap.center),
            "R_cam_to_world": [list(row) for row in cap.r_cam_to_world], **_true_pose(cap),
        })
        q, t = colmap_pose(*true_pose(cap))
        self.poses.append((name, q, t))
        self._write_poses()
        self.meta["images"] = len(self.poses)
        write_json_atomic(self.dir / "run.json", self.meta)
        return f"images/{name}"

    def fault(self, fault: Fault) -> None:
        self.event({"event": "fault", **fault.to_json()})
        self.meta["faults"].append(fault.to_json())
        if self.meta["fault"] is None:
            self.meta["fault"] = fault.to_json()
        write_json_atomic(self.dir / "run.json", self.meta)

    def finish(self, status: str, **extra: Any) -> None:
        """Record the outcome: 'complete', 'fault', or 'error' / 'interrupted' when the
        program itself failed or was stopped."""
        self.meta.update(status=status, **extra)
        write_json_atomic(self.dir / "run.json", self.meta)
        if self._log is not None:
            self._log.close()
            self._log = None

    def _unique_name(self, stop: int, face: int) -> str:
        repeat = 0
        while image_name(stop, face, repeat) in self.names:
            repeat += 1
        name = image_name(stop, face, repeat)
        self.names.add(name)
        return name

    def _write_poses(self) -> None:
        assert self.camera is not None
        write_text_atomic(self.dir / "poses" / "cameras.txt", cameras_txt(self.camera))
        write_text_atomic(self.dir / "poses" / "images.txt", images_txt(self.poses))
        write_text_atomic(self.dir / "poses" / "points3D.txt", POINTS3D_TXT)


PREVIOUS = "previous"


def _move_aside(run_dir: Path) -> Path:
    """Move a previous run's files into previous/N/ (nothing captured is deleted)."""
    root = run_dir / PREVIOUS
    n = 1
    while (root / str(n)).exists():
        n += 1
    target = root / str(n)
    target.mkdir(parents=True)
    for name in RUN_FILES:
        if (run_dir / name).exists():
            (run_dir / name).rename(target / name)
    return target


# ---------------------------------------------------------------------------------------
# COLMAP text format


POINTS3D_TXT = (
    "# 3D point list with one line of data per point:\n"
    "#   POINT3D_ID, X, Y, Z, R, G, B, ERROR, TRACK[] as (IMAGE_ID, POINT2D_IDX)\n"
    "# Number of points: 0, mean track length: 0\n"
)


def cameras_txt(camera: PinholeCamera) -> str:
    return (
        "# Camera list with one line of data per camera:\n"
        "#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n"
        "# Number of cameras: 1\n"
        f"1 PINHOLE {camera.width} {camera.height} {camera.fx!r} {camera.fy!r} {camera.cx!r} {camera.cy!r}\n"
    )


def images_txt(poses: list[tuple[str, tuple[float, float, float, float], np.ndarray]]) -> str:
    lines = [
        "# Image list with two lines of data per image:",
        "#   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME",
        "#   POINTS2D[] as (X, Y, POINT3D_ID)",
        f"# Number of images: {len(poses)}, mean observations per image: 0",
    ]
    for i, (name, q, t) in enumerate(poses, start=1):
        lines.append(" ".join([str(i), *(repr(float(x)) for x in q), *(repr(float(x)) for x in t), "1", name]))
        lines.append("")
    return "\n".join(lines) + "\n"


def read_colmap_images(path: str | Path) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """images.txt → name → (q [4] as qw qx qy qz, t [3])."""
    out: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    rows = [r for r in Path(path).read_text().splitlines() if not r.startswith("#")]
    for k in range(0, len(rows), 2):
        parts = rows[k].split()
        if len(parts) < 10:
            continue
        out[parts[9]] = (np.array(parts[1:5], float), np.array(parts[5:8], float))
    return out


def read_colmap_camera(path: str | Path) -> PinholeCamera:
    for row in Path(path).read_text().splitlines():
        if row.startswith("#") or not row.strip():
            continue
        parts = row.split()
        if parts[1] != "PINHOLE":
            raise InputError(path, "MODEL", f"expected PINHOLE, got {parts[1]}")
        w, h = int(parts[2]), int(parts[3])
        fx, fy, cx, cy = (float(x) for x in parts[4:8])
        return PinholeCamera(w, h, fx, fy, cx, cy)
    raise InputError(path, None, "expected one camera line")


# ---------------------------------------------------------------------------------------
# Reading a run


@dataclass(frozen=True)
class RunRecord:
    """A run read back: `meta` is run.json; `events` every log line in order; `captures`
    the capture events (image paths relative to `dir`)."""

    dir: Path
    meta: dict[str, Any]
    events: tuple[dict[str, Any], ...]

    @property
    def captures(self) -> tuple[dict[str, Any], ...]:
        return tuple(e for e in self.events if e.get("event") == "capture")

    @property
    def faults(self) -> tuple[dict[str, Any], ...]:
        return tuple(e for e in self.events if e.get("event") == "fault")

    @property
    def camera(self) -> PinholeCamera:
        c = self.meta["camera"]
        return PinholeCamera(int(c["width"]), int(c["height"]), c["fx"], c["fy"], c["cx"], c["cy"])


def read_run(run_dir: str | Path) -> RunRecord:
    """Read a run directory; a last log line cut off by a crash is ignored."""
    from pvt_app.boundary import read_text
    from pvt_app.files.jsonload import loads_strict
    from pvt_app.rover.runstate import effective_status, inside

    d = Path(run_dir)
    meta_path = d / "run.json"
    if not meta_path.exists():
        raise InputError(d, None, "not a run directory: no run.json (make one with `pvt simulate`)")
    meta = loads_strict(read_text(meta_path), meta_path)
    if not isinstance(meta, dict) or meta.get("format") != RUN_FORMAT:
        got = meta.get("format") if isinstance(meta, dict) else type(meta).__name__
        raise InputError(meta_path, "format", f"expected {RUN_FORMAT!r}, got {got!r}")
    meta["status"] = effective_status(meta)
    inside(d, str(meta.get("truth", "truth.ply")), meta_path, "truth")
    events = []
    log = d / "capture.jsonl"
    if log.exists():
        for n, line in enumerate(read_text(log).splitlines(), 1):
            try:
                event = json.loads(line)
            except json.JSONDecodeError:
                break
            if not isinstance(event, dict):
                raise InputError(log, f"line {n}", "expected a JSON object per line")
            if event.get("event") == "capture":
                inside(d, event.get("image"), log, f"line {n}: image")
            events.append(event)
    return RunRecord(d, meta, tuple(events))
