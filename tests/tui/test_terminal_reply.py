"""Defect 1 of issue 17, in a real pty: the image library asks the terminal what it can draw
(`ESC [ c`); the terminal's reply (`ESC [ ? 62 ; 4 ; 22 c`) must not reach the app as key
presses (`?` opened the help, `2`/`4` switched screens, the next key was lost). This test
plays the terminal: it answers the queries the app writes, steps the rehearsal onto a
picture and checks that the help never opens and that each key moves one step."""

from __future__ import annotations

import fcntl
import json
import os
import select
import struct
import subprocess
import sys
import termios
import time

import pytest

DA1_QUERY, DA1_REPLY = b"\x1b[c", b"\x1b[?62;4;22c"  # a VT340-like terminal with sixels
ROWS, COLS = 50, 180


@pytest.fixture
def session_with_picture(tmp_path):
    """A saved session on simple-pit: a greedy plan selected, the rehearsal one step before
    its first image, and a run directory holding that image's picture."""
    from PIL import Image

    from pvt_app.planning.run import run_planner
    from pvt_app.report.timeline import build_timeline
    from pvt_app.site import load_site
    from pvt_app.state.session import SavedPlan, Session, save_session
    from pvt_app.world import build_world
    from pvt_app.world.instance import world_instance

    loaded = load_site("simple-pit")
    world = build_world(loaded)
    inst = world_instance(world)
    result = run_planner("greedy", inst)
    tl = build_timeline(world, inst, result.plan, result.score)
    k, first = next((i, e) for i, e in enumerate(tl.events) if e.kind == "image" and i > 0)
    run = tmp_path / "run"
    (run / "images").mkdir(parents=True)
    Image.new("RGB", (64, 48), (200, 120, 40)).save(run / "images" / "a.png")
    (run / "capture.jsonl").write_text(json.dumps(
        {"event": "capture", "stop": first.stop, "face": first.face, "image": "images/a.png"}) + "\n")
    path = tmp_path / "day.pvt-session.json"
    save_session(path, Session(str(loaded.path), (SavedPlan("greedy", result.plan),), 0, k - 1, str(run)), inst)
    return path, k, len(tl)


class Terminal:
    """The master side of a pty running `pvt tui`: collects the screen output, answers the
    device-attributes query as a sixel terminal would, and types keys."""

    def __init__(self, args: list[str], env: dict[str, str]) -> None:
        self.master, slave = os.openpty()
        # Pixel sizes too, so the image library takes the cell size from the ioctl.
        fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", ROWS, COLS, COLS * 10, ROWS * 20))
        self.proc = subprocess.Popen(args, stdin=slave, stdout=slave, stderr=slave, env=env,
                                     start_new_session=True, close_fds=True)
        os.close(slave)
        self.output = b""
        self.answered = 0

    def pump(self, seconds: float) -> None:
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            ready, _, _ = select.select([self.master], [], [], 0.01)
            if not ready:
                continue
            try:
                chunk = os.read(self.master, 65536)
            except OSError:  # the app has exited
                return
            self.output += chunk
            for _ in range(chunk.count(DA1_QUERY)):
                os.write(self.master, DA1_REPLY)
                self.answered += 1

    def wait_for(self, text: str, timeout: float = 90.0) -> bool:
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            if text.encode() in self.output:
                return True
            if self.proc.poll() is not None:
                return False
            self.pump(0.1)
        return False

    def type(self, key: str) -> None:
        os.write(self.master, key.encode())

    def close(self) -> None:
        if self.proc.poll() is None:
            self.type("\x11")  # ctrl+q
            try:
                self.proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        os.close(self.master)


@pytest.mark.skipif(sys.platform == "win32", reason="needs a pty")
def test_the_terminals_reply_to_the_image_probe_is_no_key_press(session_with_picture, tmp_path):
    path, k, n_events = session_with_picture
    env = {**os.environ, "TERM": "xterm-256color", "COLUMNS": str(COLS), "LINES": str(ROWS),
           "XDG_CONFIG_HOME": str(tmp_path / "config"), "XDG_DATA_HOME": str(tmp_path / "data"),
           "PVT_NO_AUTOSAVE": "1"}
    env.pop("TEXTUAL", None)
    term = Terminal([sys.executable, "-m", "pvt_app.cli", "tui", "--session", str(path)], env)
    try:
        assert term.wait_for(f"step {k} of {n_events}"), term.output[-2000:]
        term.type("n")  # onto the step with the picture
        assert term.wait_for("picture of face"), term.output[-2000:]
        term.pump(1.5)  # time for any reply to the image probe to arrive and be (mis)read
        term.type("n")  # the next key must still reach the rehearsal: one step on
        assert term.wait_for(f"step {k + 2} of {n_events}"), term.output[-2000:]
        term.pump(0.5)
        assert term.answered >= 1, "the app never asked the terminal about images"
        assert "pvt — keys".encode() not in term.output, "the help opened by itself"
    finally:
        term.close()
