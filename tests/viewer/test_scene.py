"""The meshcat scene: what it draws, read back from the server, and where it listens."""

from __future__ import annotations

import asyncio
import os
import shutil
import subprocess
import urllib.request
from pathlib import Path

import numpy as np
import pytest

from pvt_app.optwind.value import check_view
from pvt_app.viewer import SceneViewer, face_colouring
from pvt_app.viewer.colours import LIT_RGB, UNLIT_RGB, ramp
from pvt_app.world.paths import segments_clear


@pytest.fixture(scope="module")
def viewer(simple_pit_planned):
    world, inst, _, _ = simple_pit_planned
    with SceneViewer(world, inst) as v:
        yield v
    v.close()  # a second close is harmless
    assert not v.running and not Path(f"/proc/{v.pid}").exists()  # the server process is gone


def objects(v: SceneViewer) -> dict:
    """path → {'object': …, 'matrix': 4×4} from the server's buffered scene."""
    out: dict = {}
    for c in v.scene_commands():
        node = out.setdefault(c["path"], {})
        if c["type"] == "set_object":
            node["object"] = c["object"]
        elif c["type"] == "set_transform":
            node["matrix"] = np.array(c["matrix"]).reshape(4, 4).T
    return out


def geometry(node: dict) -> dict:
    return node["object"]["geometries"][0]["data"]["attributes"]


def test_base_scene_has_terrain_faces_positions_in_site_metres(viewer, simple_pit_planned):
    world = simple_pit_planned[0]
    scene = objects(viewer)
    root = scene["/pvt"]["matrix"]
    assert np.allclose(np.diag(root)[:3], 1.0 / viewer.metres_per_unit)
    assert "/pvt/terrain" in scene
    faces = geometry(scene["/pvt/faces"])["position"].reshape(-1, 4, 3)
    assert np.allclose(faces, world.faces.corners, atol=0.002 * viewer.radius_m + 1e-3)
    pos = geometry(scene["/pvt/positions"])["position"]
    assert np.allclose(pos, world.positions, atol=1e-3)


def test_lit_colouring_follows_the_lit_table(viewer, simple_pit_planned):
    world = simple_pit_planned[0]
    for division in (0, world.n_divisions - 1):
        viewer.show_faces("lit", division)
        rgb = geometry(objects(viewer)["/pvt/faces"])["color"][::4]
        want = np.where(world.lit[division][:, None].astype(bool), LIT_RGB, UNLIT_RGB)
        assert np.allclose(rgb, want, atol=1e-6)
    assert not world.lit[:, 3].any()  # the pole-facing wall stays dark in every division


def test_views_colouring_counts_valid_views(viewer, simple_pit_planned):
    world, inst, _, _ = simple_pit_planned
    division = 2
    counts = np.array([
        sum(check_view(inst, inst.node_index(division, l), f).reason == "" for l in range(inst.n_positions))
        for f in range(inst.n_faces)
    ])
    colouring = viewer.show_faces("views", division)
    assert np.array_equal(colouring.values, counts)
    assert counts.max() > 0 and counts[3] == 0
    rgb = geometry(objects(viewer)["/pvt/faces"])["color"][::4]
    assert np.allclose(rgb, ramp(counts / counts.max()), atol=1e-6)


def test_value_colouring_uses_face_scores(viewer, simple_pit_planned):
    _, inst, _, score = simple_pit_planned
    colouring = viewer.show_faces("value", 0, score.face_scores)
    assert np.array_equal(colouring.values, score.face_scores)
    rgb = geometry(objects(viewer)["/pvt/faces"])["color"][::4]
    assert np.allclose(rgb, ramp(score.face_scores / inst.cap), atol=1e-6)
    with pytest.raises(ValueError, match="face_values"):
        viewer.show_faces("value", 0)
    with pytest.raises(ValueError, match="expected one of"):
        face_colouring(simple_pit_planned[0], "shade", 0)


def test_path_legs_bend_around_the_pit(viewer, simple_pit_planned):
    world = simple_pit_planned[0]
    segs = viewer.show_path([0, 3, 4])  # 0 → 3 is across the pit
    drawn = geometry(objects(viewer)["/pvt/path"])["position"].reshape(-1, 2, 3)
    assert len(drawn) == len(segs) and len(segs) > 2
    assert np.allclose(segs[0, 0], world.positions[0]) and np.allclose(segs[-1, 1], world.positions[4])
    length = np.linalg.norm(segs[:, 1, :2] - segs[:, 0, :2], axis=1).sum()
    assert length == pytest.approx(world.dist[0, 3] + world.dist[3, 4], rel=1e-6)
    edge = world.model.footprint  # the pit's rim polygon: the straight leg crosses it, the drawn ones do not
    straight = world.positions[[0], :2], world.positions[[3], :2]
    assert not segments_clear(*straight, edge).any()
    assert segments_clear(segs[:, 0, :2], segs[:, 1, :2], edge).all()


def test_step_draws_rover_camera_rays_and_sun(viewer, simple_pit_planned):
    world, inst, _, _ = simple_pit_planned
    position, faces, division = 3, [0, 1, 3], 1
    viewer.show_faces("lit", 0)
    viewer.show_step(position, faces, division)  # keeps the 'lit' mode, for division 1
    scene = objects(viewer)
    body = scene["/pvt/step/rover/body"]["matrix"]
    assert np.allclose(body[:2, 3], world.positions[position, :2])
    cone = scene["/pvt/step/camera"]["matrix"]
    axis = cone[:3, 1] / np.linalg.norm(cone[:3, 1])  # meshcat cylinders run along +y
    look = world.faces.center[0] - world.cameras[position]
    assert np.allclose(axis, look / np.linalg.norm(look), atol=1e-6)
    rays = [scene[f"/pvt/step/rays/{k}"] for k in range(len(faces))]
    for k, face in enumerate(faces):
        pts = geometry(rays[k])["position"]
        assert np.allclose(pts, [world.cameras[position], world.faces.center[face]], atol=1e-3)
        ok = check_view(inst, inst.node_index(division, position), face).reason == ""
        colour = rays[k]["object"]["materials"][0]["color"]
        assert colour == (0x33DD55 if ok else 0xFF8800)
    shaft = scene["/pvt/step/sun/shaft"]["matrix"]
    assert np.allclose(shaft[:3, 1], world.sun[division], atol=1e-6)
    lit = geometry(scene["/pvt/faces"])["color"][::4]
    assert np.allclose(lit, np.where(world.lit[division][:, None].astype(bool), LIT_RGB, UNLIT_RGB))


def test_show_plan_and_show_stop(viewer, simple_pit_planned):
    world, inst, plan, score = simple_pit_planned
    got = viewer.show_plan(plan)
    assert got.value_pct == score.value_pct
    scene = objects(viewer)
    drawn = geometry(scene["/pvt/path"])["position"].reshape(-1, 2, 3)
    assert np.allclose(drawn[0, 0, :2], world.positions[inst.spec.positions.start, :2])
    assert np.allclose(drawn[-1, 1, :2], world.positions[score.stops[-1].position, :2])
    assert np.allclose(geometry(scene["/pvt/faces"])["color"][::4], ramp(score.face_scores / inst.cap))
    viewer.show_stop(plan, 1)
    rays = [p for p in objects(viewer) if p.startswith("/pvt/step/rays/")]
    assert len(rays) == len(plan.stops[1].faces)
    with pytest.raises(ValueError, match="stop 99"):
        viewer.show_stop(plan, 99)


def test_a_browser_gets_the_page_and_the_buffered_scene(viewer):
    page = urllib.request.urlopen(viewer.url, timeout=10).read().decode()
    assert "main.min.js" in page
    n_commands = len(viewer.scene_commands())

    async def read_scene() -> int:
        from tornado.websocket import websocket_connect

        ws_url = viewer.url.replace("http://", "ws://").replace("/static/", "/")
        conn = await websocket_connect(ws_url)
        count = 0
        while True:
            try:
                msg = await asyncio.wait_for(conn.read_message(), timeout=1.0)
            except TimeoutError:
                break
            assert msg is not None
            count += 1
        conn.close()
        return count

    assert asyncio.run(read_scene()) == n_commands


def _listening(pid: int) -> list[tuple[str, int]]:
    """(address, port) of every TCP socket in LISTEN state that process `pid` holds."""
    inodes = set()
    for fd in Path(f"/proc/{pid}/fd").iterdir():
        target = os.readlink(fd)
        if target.startswith("socket:["):
            inodes.add(target[8:-1])
    found = []
    for table, width in (("/proc/net/tcp", 8), ("/proc/net/tcp6", 32)):
        for line in Path(table).read_text().splitlines()[1:]:
            cols = line.split()
            if cols[3] == "0A" and cols[9] in inodes:  # 0A = LISTEN
                addr, port = cols[1].split(":")
                found.append((_hex_address(addr, width), int(port, 16)))
    return found


def _hex_address(addr: str, width: int) -> str:
    raw = bytes.fromhex(addr)
    if width == 8:
        return ".".join(str(b) for b in raw[::-1])
    words = [raw[i:i + 4][::-1] for i in range(0, 16, 4)]
    return ":".join(b.hex() for b in words)


@pytest.mark.skipif(not Path("/proc/net/tcp").exists(), reason="needs Linux /proc/net/tcp")
def test_server_listens_on_loopback_only(viewer):
    sockets = _listening(viewer.pid)
    ports = {p for _, p in sockets}
    assert int(viewer.url.split(":")[2].split("/")[0]) in ports
    assert int(viewer.zmq_url.rsplit(":", 1)[1]) in ports
    assert sockets and all(addr == "127.0.0.1" for addr, _ in sockets), sockets


CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")


@pytest.mark.skipif(CHROMIUM is None, reason="headless Chromium is not installed")
def test_screenshot_shows_the_scene(viewer, tmp_path):
    from PIL import Image

    viewer.show_faces("lit", 1)
    html = viewer.save_html(str(tmp_path / "scene.html"))
    png = tmp_path / "shot.png"
    subprocess.run([CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--use-angle=swiftshader",
                    "--enable-unsafe-swiftshader", "--window-size=800,600", "--virtual-time-budget=4000",
                    f"--screenshot={png}", f"file://{html}"], capture_output=True, timeout=60)
    image = np.asarray(Image.open(png).convert("RGB"))
    assert image.shape[:2] == (600, 800)
    yellow = np.all(np.abs(image.astype(int) - np.array(LIT_RGB) * 255) < 60, axis=-1)
    assert yellow.sum() > 100, "no lit (yellow) face in the picture"


def test_cli_view_writes_a_standalone_scene(simple_pit_planned, tmp_path, capsys):
    import base64

    import umsgpack

    from pvt_app.cli import main
    from pvt_app.export.formats import write_plan
    from pvt_app.viewer.scene import _BLOB

    world, inst, plan, _ = simple_pit_planned
    write_plan(plan, inst, world, tmp_path / "p.json", "json")
    html = tmp_path / "scene.html"
    argv = ["view", str(tmp_path / "p.json"), "--site", "simple-pit", "--step", "1", "--mode", "value"]
    assert main(argv + ["--html", str(html)]) == 0
    paths = {umsgpack.unpackb(base64.b64decode(b))["path"] for b in _BLOB.findall(html.read_text())}
    assert {"/pvt/faces", "/pvt/path", "/pvt/step/camera", "/pvt/step/sun/shaft"} <= paths
    capsys.readouterr()
    assert main(argv[:4] + ["--step", "99", "--html", str(html)]) == 2
    assert "--step: expected a stop index" in capsys.readouterr().err
