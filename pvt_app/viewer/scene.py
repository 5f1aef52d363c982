"""SceneViewer: the site, the plan and the rover's day in a meshcat browser scene.

Everything is drawn in site ENU metres (z up) under the scene path `/pvt`, whose one
transform scales metres to display units (`metres_per_unit`: meshcat's grid cells are that
many metres). The server runs in a child process bound to 127.0.0.1 (see `server.py`).

Scene paths: `/pvt/terrain` (coarse model mesh), `/pvt/faces` (the view targets, coloured),
`/pvt/positions`, `/pvt/path`, `/pvt/step/{rover,camera,rays,sun}`, and
`/pvt/labels/{positions,faces}` (position numbers as in the tables; face numbers, hidden
until ticked in the viewer's scene tree) and `/pvt/north` (an arrow and N).
"""

from __future__ import annotations

import base64
import os
import re
import select
import subprocess
import sys
import tempfile
import threading
import time
import weakref
import webbrowser
from typing import Any

import numpy as np

from pvt_app.optwind.instance import Instance
from pvt_app.optwind.plan import Plan
from pvt_app.optwind.value import PlanScore
from pvt_app.viewer.colours import FaceColouring, face_colouring
from pvt_app.viewer.shapes import (
    face_quads,
    metres_per_unit,
    rotation_y_to,
    scene_radius,
    text_segments,
    transform,
    yaw_towards,
)
from pvt_app.world.build import World
from pvt_app.world.routes import path_segments

START_TIMEOUT_S = 30.0
REPLY_TIMEOUT_S = 20.0
ROOT = "pvt"
_BLOB = re.compile(r"data:application/octet-binary;base64,([A-Za-z0-9+/=]+)")


class ViewerError(RuntimeError):
    """The meshcat server could not be started or stopped answering."""


def _rgb_int(rgb: tuple[float, float, float] | np.ndarray) -> int:
    r, g, b = (int(round(255 * float(c))) for c in rgb)
    return (r << 16) | (g << 8) | b


class _Server:
    """The child process running `pvt_app.viewer.server`, and a ZeroMQ REQ socket to it."""

    def __init__(self) -> None:
        import zmq

        self._log = tempfile.TemporaryFile()  # noqa: SIM115 (lives as long as the server)
        self.proc = subprocess.Popen(
            [sys.executable, "-u", "-m", "pvt_app.viewer.server", "--parent", str(os.getpid())],
            stdout=subprocess.PIPE, stderr=self._log, stdin=subprocess.DEVNULL, start_new_session=True,
        )
        lines = self._read_announcement()
        self.zmq_url, self.web_url = lines["zmq_url"], lines["web_url"]
        self._zmq = zmq
        self._context: zmq.Context[zmq.Socket[bytes]] = zmq.Context.instance()
        self._lock = threading.Lock()
        self._connect()

    def _read_announcement(self) -> dict[str, str]:
        """The server's `zmq_url=…` and `web_url=…` lines (unbuffered reads, with a deadline)."""
        assert self.proc.stdout is not None
        fd, text = self.proc.stdout.fileno(), b""
        deadline = time.monotonic() + START_TIMEOUT_S
        while time.monotonic() < deadline and text.count(b"\n") < 2:
            ready, _, _ = select.select([fd], [], [], 0.2)
            chunk = os.read(fd, 4096) if ready else b""
            if ready and not chunk:
                break  # the server exited
            text += chunk
        found = dict(line.split("=", 1) for line in text.decode().splitlines() if "=" in line)
        if {"zmq_url", "web_url"} <= found.keys():
            return found
        self._log.seek(0)
        why = self._log.read().decode(errors="replace")[-800:]
        self.stop()
        raise ViewerError(f"the meshcat server did not start: {why or 'no answer in time'}")

    def _connect(self) -> None:
        zmq = self._zmq
        self.socket = self._context.socket(zmq.REQ)
        self.socket.setsockopt(zmq.LINGER, 0)
        self.socket.setsockopt(zmq.RCVTIMEO, int(REPLY_TIMEOUT_S * 1000))
        self.socket.connect(self.zmq_url)

    def request(self, frames: list[bytes]) -> bytes:
        with self._lock:
            try:
                self.socket.send_multipart(frames)
                return self.socket.recv()
            except self._zmq.Again:
                self.socket.close()
                self._connect()  # a REQ socket that missed a reply cannot be reused
                raise ViewerError("the meshcat server did not answer") from None

    def stop(self) -> None:
        sock = getattr(self, "socket", None)
        if sock is not None:
            sock.close()
        _stop_process(self.proc)
        self._log.close()


def _stop_process(proc: subprocess.Popen) -> None:  # type: ignore[type-arg]
    if proc.poll() is None:
        proc.terminate()
        try:
            proc.wait(timeout=5)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
    if proc.stdout is not None:
        proc.stdout.close()


class SceneViewer:
    """A meshcat scene of `world` (and, for 'views' colouring and ray checks, its instance).

    Starts the server at once and draws the terrain, the faces (lit in division 0) and the
    rover positions. Close it with `close()` or use it as a context manager.
    """

    def __init__(self, world: World, instance: Instance | None = None) -> None:
        self.world = world
        self._instance = instance
        self.radius_m = scene_radius(world)
        self.metres_per_unit = metres_per_unit(self.radius_m)
        self.colouring: FaceColouring | None = None
        self._face_values: np.ndarray | None = None
        self._server = _Server()
        self._finalizer = weakref.finalize(self, self._server.stop)
        try:
            self._draw_base()
        except BaseException:
            self.close()
            raise

    # -- life cycle ------------------------------------------------------------------------

    @property
    def url(self) -> str:
        """The web page of the scene (http://127.0.0.1:PORT/static/)."""
        return self._server.web_url

    @property
    def zmq_url(self) -> str:
        return self._server.zmq_url

    @property
    def pid(self) -> int:
        """Process id of the server (tests check it listens on loopback only)."""
        return self._server.proc.pid

    @property
    def running(self) -> bool:
        return self._server.proc.poll() is None

    def open_browser(self) -> bool:
        """Open the scene in the user's web browser; False if no browser could be started."""
        return webbrowser.open(self.url, new=2)

    def close(self) -> None:
        """Stop the server (idempotent)."""
        self._finalizer()

    def __enter__(self) -> SceneViewer:
        return self

    def __exit__(self, *_: Any) -> None:
        self.close()

    @property
    def instance(self) -> Instance:
        if self._instance is None:
            from pvt_app.world.instance import world_instance

            self._instance = world_instance(self.world)
        return self._instance

    # -- what the scene shows --------------------------------------------------------------

    def show_faces(self, mode: str, division: int, face_values: np.ndarray | None = None) -> FaceColouring:
        """Colour the faces: 'lit' (in `division`), 'views' (valid views per face in
        `division`), or 'value' (`face_values` [P], e.g. PlanScore.face_scores, against each
        face's cap). Returns the colouring, whose `legend` says how to read it."""
        inst = self.instance if mode in ("views", "value") else None
        colouring = face_colouring(self.world, mode, division, instance=inst, face_values=face_values)
        self.colouring, self._face_values = colouring, face_values
        g, m = self._meshcat()
        vertices, tris = face_quads(self.world, lift_m=0.002 * self.radius_m)
        colours = np.repeat(colouring.rgb, 4, axis=0)
        self._set_object("faces", g.TriangularMeshGeometry(vertices, tris, color=colours),
                         g.MeshLambertMaterial(vertexColors=True))
        return colouring

    def show_positions(self) -> None:
        """Draw every rover position (start green, end red, others white) at ground level."""
        g, _ = self._meshcat()
        pos = self.world.positions
        colours = np.ones((len(pos), 3))
        site = self.world.site
        if site.rover.end is not None:
            colours[site.rover.end] = (0.9, 0.2, 0.2)
        colours[site.rover.start] = (0.2, 0.9, 0.3)
        size = 0.012 * self.radius_m
        self._set_object("positions", g.Points(g.PointsGeometry(pos.T.astype(np.float32), colours.T.astype(np.float32)),
                                               g.PointsMaterial(size=size)))

    def show_path(self, stops: list[int]) -> np.ndarray:
        """Draw the rover's route through position indices `stops`, in order, each leg along
        the path graph (bending around the feature's keep-out). Returns the segments [S, 2, 3]."""
        for p in stops:
            self._check_position(p)
        g, _ = self._meshcat()
        segs = path_segments(self.world, list(stops))
        if len(segs) == 0:
            self._delete("path")
            return segs
        lifted = segs + np.array([0.0, 0.0, 0.05 * self.world.site.camera.height_m + 0.02])
        self._set_object("path", g.LineSegments(g.PointsGeometry(lifted.reshape(-1, 3).T.astype(np.float32)),
                                                g.LineBasicMaterial(color=0xFF8C1A, linewidth=3)))
        return segs

    def show_step(self, position: int, faces: list[int], division: int) -> None:
        """The rover at `position` in `division`: body and mast, the camera at camera height
        pointing at the first face, view rays to each face (green: a valid view, orange:
        not), the sun direction arrow, and the faces re-coloured for `division`."""
        self._check_position(position)
        for f in faces:
            if not 0 <= f < len(self.world.faces):
                raise ValueError(f"face {f} out of range 0..{len(self.world.faces) - 1}")
        mode = self.colouring.mode if self.colouring is not None else "lit"
        self.show_faces(mode, division, self._face_values if mode == "value" else None)
        self._draw_rover(position, faces)
        self._draw_rays(position, faces, division)
        self._draw_sun(division)

    def show_plan(self, plan: Plan, colour_faces: bool = True) -> PlanScore:
        """Draw `plan`'s route from the instance's start through its stops (and to the end
        position, if any); with `colour_faces`, colour the faces by the value it earns.
        Returns the plan's score."""
        from pvt_app.optwind.value import score_plan

        score = score_plan(self.instance, plan)
        order = [self.instance.spec.positions.start] + [s.position for s in score.stops]
        if self.instance.spec.positions.end is not None:
            order.append(self.instance.spec.positions.end)
        self.show_path(order)
        if colour_faces:
            self.show_faces("value", 0, score.face_scores)
        return score

    def show_stop(self, plan: Plan, index: int) -> None:
        """`show_step` for stop `index` of `plan` (its position, faces and division)."""
        if not 0 <= index < len(plan.stops):
            raise ValueError(f"stop {index} out of range 0..{len(plan.stops) - 1}")
        stop = plan.stops[index]
        division, position = divmod(stop.node, self.instance.n_positions)
        self.show_step(position, list(stop.faces), division)

    def clear_step(self) -> None:
        self._delete("step")

    # -- reading the scene back --------------------------------------------------------------

    def static_html(self) -> str:
        """The whole scene as one standalone HTML page (viewer code and scene inline)."""
        return self._server.request([b"get_scene"]).decode()

    def save_html(self, path: str) -> str:
        """Write `static_html()` atomically to `path`; return the path."""
        from pvt_app.files.atomic import write_text_atomic

        return str(write_text_atomic(path, self.static_html()))

    def scene_commands(self) -> list[dict[str, Any]]:
        """The server's buffered scene, decoded: one dict per meshcat command (set_object,
        set_transform, …) with numpy arrays for buffers."""
        import umsgpack

        blobs = _BLOB.findall(self.static_html())
        return [_decode(umsgpack.unpackb(base64.b64decode(b))) for b in blobs]

    # -- drawing helpers -----------------------------------------------------------------------

    def _draw_base(self) -> None:
        g, _ = self._meshcat()
        self._send("set_transform", ROOT, {"matrix": _column_major(transform(scale=1.0 / self.metres_per_unit))})
        mesh = self.world.model.mesh
        vertices = np.asarray(getattr(mesh, "vertices", np.zeros((0, 3))), float)
        tris = np.asarray(getattr(mesh, "faces", np.zeros((0, 3))), np.uint32)
        if len(tris):
            self._set_object("terrain", g.TriangularMeshGeometry(vertices, tris),
                             g.MeshLambertMaterial(color=0x9A8F84, opacity=0.55))
        self.show_faces("lit", 0)
        self.show_positions()
        self.show_labels()
        self.look_from(azimuth_deg=150.0, elevation_deg=40.0)

    def show_labels(self) -> None:
        """Number the positions (as the tables and the app's map do) and the faces, and draw
        north: strokes lying flat, readable from above, north up."""
        g, _ = self._meshcat()
        h = 0.035 * self.radius_m
        lift = np.array([0.0, 0.0, 0.02 * self.radius_m])
        pos = [text_segments(str(p), xyz + lift + [0.6 * h, -1.4 * h, 0.0], h) for p, xyz in enumerate(self.world.positions)]
        self._set_object("labels/positions", g.LineSegments(_points(np.concatenate(pos)),
                                                             g.LineBasicMaterial(color=0xFFFFFF)))
        faces = self.world.faces
        out = faces.center + 0.04 * self.radius_m * faces.normal + lift
        segs = [text_segments(f"f{p}", xyz, 0.7 * h) for p, xyz in enumerate(out)]
        self._set_object("labels/faces", g.LineSegments(_points(np.concatenate(segs)),
                                                         g.LineBasicMaterial(color=0xFFE08A)))
        self._send("set_property", f"{ROOT}/labels/faces", {"property": "visible", "value": False})
        self._draw_north(h)

    def _draw_north(self, h: float) -> None:
        g, _ = self._meshcat()
        r = self.radius_m
        base = np.array([0.85 * r, 0.85 * r, 0.0])
        shaft = np.array([base, base + [0.0, 3 * h, 0.0]])
        head = np.array([[base + [0.0, 3 * h, 0.0], base + [-0.6 * h, 2.2 * h, 0.0]],
                         [base + [0.0, 3 * h, 0.0], base + [0.6 * h, 2.2 * h, 0.0]]])
        letter = text_segments("N", base + [-0.3 * h, 3.4 * h, 0.0], 1.2 * h)
        segs = np.concatenate([shaft[None], head, letter])
        self._set_object("north", g.LineSegments(_points(segs), g.LineBasicMaterial(color=0xFF4040, linewidth=2)))

    def look_from(self, azimuth_deg: float, elevation_deg: float, distance_m: float | None = None) -> None:
        """Put the browser's camera at `azimuth_deg` (clockwise from north) and elevation,
        `distance_m` from the site origin (default 1.8 scene radii), looking at the origin."""
        d = (distance_m or 1.8 * self.radius_m) / self.metres_per_unit
        az, el = np.radians(azimuth_deg), np.radians(elevation_deg)
        east, north, up = d * np.cos(el) * np.sin(az), d * np.cos(el) * np.cos(az), d * np.sin(el)
        # meshcat's camera sits under a node turning three.js's y-up into z-up: (x, y, z) = (e, u, -n)
        self._send("set_property", "Cameras/default/rotated/<object>",
                   {"property": "position", "value": [float(east), float(up), float(-north)]})

    def _draw_rover(self, position: int, faces: list[int]) -> None:
        g, _ = self._meshcat()
        w = self.world
        ground, camera = w.positions[position], w.cameras[position]
        target = w.faces.center[faces[0]] if faces else np.array([0.0, 0.0, camera[2]])
        size = 0.04 * self.radius_m  # drawn to the scene's scale so it shows at a pit and beside a rock
        heading = yaw_towards(ground, target)
        body_centre = ground + np.array([0.0, 0.0, 0.25 * size])
        self._set_object("step/rover/body", g.Box([size, 0.7 * size, 0.5 * size]),
                         g.MeshLambertMaterial(color=0xD9D9D9), transform(heading, body_centre))
        mast_h = max(float(camera[2] - ground[2]), 1e-3)
        self._set_object("step/rover/mast", g.Cylinder(mast_h, 0.05 * size), g.MeshLambertMaterial(color=0x606060),
                         transform(rotation_y_to(np.array([0.0, 0.0, 1.0])), ground + [0.0, 0.0, mast_h / 2]))
        look = target - camera
        look = look / max(np.linalg.norm(look), 1e-9)
        cone = 1.5 * size  # the camera drawn as a view cone opening toward the first face
        self._set_object("step/camera", g.Cylinder(cone, radiusTop=0.5 * cone, radiusBottom=0.0),
                         g.MeshLambertMaterial(color=0x33A0FF, opacity=0.8),
                         transform(rotation_y_to(look), camera + look * cone / 2))

    def _draw_rays(self, position: int, faces: list[int], division: int) -> None:
        g, _ = self._meshcat()
        self._delete("step/rays")
        camera = self.world.cameras[position]
        node = self.instance.node_index(division, position)
        from pvt_app.optwind.value import check_view

        for k, f in enumerate(faces):
            ok = check_view(self.instance, node, f).reason == ""
            pts = np.array([camera, self.world.faces.center[f]], np.float32).T
            self._set_object(f"step/rays/{k}", g.Line(g.PointsGeometry(pts),
                                                      g.LineBasicMaterial(color=0x33DD55 if ok else 0xFF8800)))

    def _draw_sun(self, division: int) -> None:
        g, _ = self._meshcat()
        sun = self.world.sun[division]
        length = 0.6 * self.radius_m
        colour = 0xFFD21F if sun[2] > 0 else 0x808080  # grey: the sun is below the horizon
        up = rotation_y_to(sun)
        shaft = 0.85 * length
        mat = g.MeshLambertMaterial(color=colour)
        self._set_object("step/sun/shaft", g.Cylinder(shaft, 0.01 * length), mat, transform(up, sun * shaft / 2))
        self._set_object("step/sun/head", g.Cylinder(0.15 * length, radiusTop=0.0, radiusBottom=0.04 * length),
                         mat, transform(up, sun * (shaft + 0.075 * length)))
        self._set_object("step/sun/disc", g.Sphere(0.05 * length), g.MeshBasicMaterial(color=colour),
                         transform(None, sun * (length + 0.05 * length)))

    def _check_position(self, p: int) -> None:
        if not 0 <= int(p) < len(self.world.positions):
            raise ValueError(f"position {p} out of range 0..{len(self.world.positions) - 1}")

    # -- meshcat plumbing ----------------------------------------------------------------------

    @staticmethod
    def _meshcat():  # type: ignore[no-untyped-def]
        """meshcat's geometry module, imported here so `pvt_app.viewer` imports without it."""
        import meshcat.geometry as g
        import meshcat.path as m

        return g, m

    def _set_object(self, path: str, geometry: Any, material: Any = None, matrix: np.ndarray | None = None) -> None:
        from meshcat.commands import SetObject
        from meshcat.path import Path

        full = Path((ROOT, *path.split("/")))
        self._send_command(SetObject(geometry, material, full).lower())
        self._send("set_transform", f"{ROOT}/{path}", {"matrix": _column_major(transform() if matrix is None else matrix)})

    def _delete(self, path: str) -> None:
        self._send("delete", f"{ROOT}/{path}", {})

    def _send(self, kind: str, path: str, fields: dict[str, Any]) -> None:
        self._send_command({"type": kind, "path": "/" + path, **fields})

    def _send_command(self, command: dict[str, Any]) -> None:
        import umsgpack

        reply = self._server.request([command["type"].encode(), command["path"].encode(), umsgpack.packb(command)])
        if reply != b"ok":
            raise ViewerError(f"the meshcat server refused {command['type']} {command['path']}: {reply!r}")


def _points(segments: np.ndarray) -> Any:
    """meshcat points [3, 2S] from segments [S, 2, 3]."""
    import meshcat.geometry as g

    return g.PointsGeometry(segments.reshape(-1, 3).T.astype(np.float32))


def _column_major(m: np.ndarray) -> list[float]:
    return [float(x) for x in np.asarray(m, float).T.ravel()]


_TYPES: dict[str, type[np.generic]] = {"Float32Array": np.float32, "Uint32Array": np.uint32, "Uint8Array": np.uint8,
          "Uint16Array": np.uint16, "Int32Array": np.int32}


def _decode(obj: Any) -> Any:
    """umsgpack output with meshcat's typed buffers turned into numpy arrays [N, itemSize]."""
    if isinstance(obj, dict):
        if "itemSize" in obj and "array" in obj and obj.get("type") in _TYPES:
            array = obj["array"]  # a umsgpack Ext (its bytes in .data), or bytes
            data: bytes = array.data if hasattr(array, "data") else array
            return np.frombuffer(data, _TYPES[obj["type"]]).reshape(-1, obj["itemSize"])
        return {k: _decode(v) for k, v in obj.items()}
    if isinstance(obj, list):
        return [_decode(v) for v in obj]
    return obj
