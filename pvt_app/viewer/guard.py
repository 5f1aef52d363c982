"""Two guards for the viewer's server process.

- Loopback names only: binding to 127.0.0.1 keeps other machines out, but a web page the
  user visits can still reach the port through a DNS name that resolves to 127.0.0.1 (DNS
  rebinding). Every HTTP request and websocket upgrade must therefore name a loopback
  `Host`, and an `Origin` when it sends one; anything else is answered 403.
- The server dies with its parent: it watches the pid it was started by and stops when that
  process is gone (however it ended), so no orphan keeps listening.
"""

from __future__ import annotations

import os
from typing import Any
from urllib.parse import urlsplit

from tornado import httputil

LOOPBACK_NAMES = {"127.0.0.1", "localhost", "::1"}


def _hostname(text: str) -> str | None:
    try:
        return urlsplit(text if "//" in text else f"//{text}").hostname
    except ValueError:
        return None


def loopback_request(headers: httputil.HTTPHeaders) -> bool:
    if _hostname(headers.get("Host", "")) not in LOOPBACK_NAMES:
        return False
    origin = headers.get("Origin")
    return origin is None or _hostname(origin) in LOOPBACK_NAMES


class _Checked(httputil.HTTPMessageDelegate):
    def __init__(self, inner: httputil.HTTPMessageDelegate, conn: httputil.HTTPConnection) -> None:
        self.inner, self.conn, self.refused = inner, conn, False

    def headers_received(self, start_line: Any, headers: httputil.HTTPHeaders) -> Any:
        if loopback_request(headers):
            return self.inner.headers_received(start_line, headers)
        self.refused = True
        body = b"pvt viewer: only loopback Host and Origin are served\n"
        self.conn.write_headers(httputil.ResponseStartLine("HTTP/1.1", 403, "Forbidden"),
                                httputil.HTTPHeaders({"Content-Length": str(len(body)), "Connection": "close",
                                                      "Content-Type": "text/plain"}), body)
        self.conn.finish()
        return None

    def data_received(self, chunk: bytes) -> Any:
        return None if self.refused else self.inner.data_received(chunk)

    def finish(self) -> None:
        if not self.refused:
            self.inner.finish()

    def on_connection_close(self) -> None:
        if not self.refused:
            self.inner.on_connection_close()


class LoopbackOnly(httputil.HTTPServerConnectionDelegate):
    """Wraps a tornado Application: requests naming another host are refused first."""

    def __init__(self, app: Any) -> None:
        self.app = app

    def start_request(self, server_conn: object, request_conn: httputil.HTTPConnection) -> httputil.HTTPMessageDelegate:
        return _Checked(self.app.start_request(server_conn, request_conn), request_conn)

    def on_close(self, server_conn: object) -> None:
        self.app.on_close(server_conn)


def watch_parent(parent_pid: int, ioloop: Any, every_ms: int = 500) -> Any:
    """Stop `ioloop` once the parent is gone (we were re-parented, or it never was ours)."""
    from tornado.ioloop import PeriodicCallback

    def check() -> None:
        if os.getppid() != parent_pid:
            ioloop.stop()

    callback = PeriodicCallback(check, every_ms)
    callback.start()
    check()
    return callback
