"""The viewer's server refuses a foreign Host/Origin (DNS rebinding) and dies with its parent."""

from __future__ import annotations

import http.client
import os
import signal
import subprocess
import sys
import time
from urllib.parse import urlsplit

import pytest


def _start_server(parent: int) -> tuple[subprocess.Popen[str], str]:
    proc = subprocess.Popen([sys.executable, "-u", "-m", "pvt_app.viewer.server", "--parent", str(parent)],
                            stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True, start_new_session=True)
    assert proc.stdout is not None
    lines = dict(proc.stdout.readline().strip().split("=", 1) for _ in range(2))
    return proc, lines["web_url"]


def _status(url: str, headers: dict[str, str], path: str = "/static/") -> int:
    parts = urlsplit(url)
    conn = http.client.HTTPConnection(parts.hostname, parts.port, timeout=10)
    conn.putrequest("GET", path, skip_host=True)
    for key, value in headers.items():
        conn.putheader(key, value)
    conn.endheaders()
    status = conn.getresponse().status
    conn.close()
    return status


@pytest.fixture(scope="module")
def server():
    proc, url = _start_server(os.getpid())
    yield url
    proc.terminate()
    proc.wait(timeout=10)


def test_loopback_host_is_served(server):
    port = urlsplit(server).port
    assert _status(server, {"Host": f"127.0.0.1:{port}"}) == 200
    assert _status(server, {"Host": f"localhost:{port}", "Origin": f"http://localhost:{port}"}) == 200


@pytest.mark.parametrize("headers", [
    {"Host": "evil.example"},
    {"Host": "evil.example:80", "Origin": "http://evil.example"},
    {"Host": "127.0.0.1", "Origin": "http://evil.example"},
    {},
])
def test_a_foreign_host_or_origin_is_refused(server, headers):
    assert _status(server, headers) == 403


def test_a_websocket_upgrade_from_a_foreign_page_is_refused(server):
    upgrade = {"Host": "evil.example", "Origin": "http://evil.example", "Upgrade": "websocket",
               "Connection": "Upgrade", "Sec-WebSocket-Version": "13", "Sec-WebSocket-Key": "dGhlIHNhbXBsZSBub25jZQ=="}
    assert _status(server, upgrade, "/") == 403
    port = urlsplit(server).port
    assert _status(server, {**upgrade, "Host": f"127.0.0.1:{port}", "Origin": f"http://127.0.0.1:{port}"}, "/") == 101


PARENT = """
import subprocess, sys
proc = subprocess.Popen([sys.executable, "-u", "-m", "pvt_app.viewer.server", "--parent", str(__import__("os").getpid())],
                        stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True, start_new_session=True)
for _ in range(2):
    proc.stdout.readline()
print(proc.pid, flush=True)
__import__("time").sleep(600)
"""


def test_the_server_dies_when_its_parent_is_killed():
    parent = subprocess.Popen([sys.executable, "-c", PARENT], stdout=subprocess.PIPE, text=True)
    assert parent.stdout is not None
    child = int(parent.stdout.readline())
    parent.send_signal(signal.SIGKILL)
    parent.wait(timeout=10)
    deadline = time.monotonic() + 20
    while time.monotonic() < deadline:
        try:
            os.kill(child, 0)
        except ProcessLookupError:
            return
        time.sleep(0.1)
    os.kill(child, signal.SIGKILL)
    pytest.fail("the viewer server outlived its parent")
