"""The meshcat server, bound to the loopback interface only.

meshcat-python's own server (`python -m meshcat.servers.zmqserver`) binds its ZeroMQ socket
to 127.0.0.1 but starts its web server with `app.listen(port)`, which tornado binds to every
interface; it can also open a public ngrok tunnel. This module runs the same bridge (scene
tree, websocket handler, static viewer files) with both sockets on 127.0.0.1 and ports the
kernel chooses, so two sessions never race for port 7000.

Run as `python -m pvt_app.viewer.server [--parent PID]`; it prints `zmq_url=…` and `web_url=…` lines and
serves until killed.
"""

from __future__ import annotations

import contextlib
import sys

HOST = "127.0.0.1"


def _skip_meshcat_init() -> None:
    """Make `meshcat` a bare package in this process, so importing its server does not run
    meshcat/__init__.py (which imports IPython: two thirds of the start-up time)."""
    import importlib.util
    import types

    spec = importlib.util.find_spec("meshcat")
    if spec is None or spec.submodule_search_locations is None or "meshcat" in sys.modules:
        return
    package = types.ModuleType("meshcat")
    package.__path__ = list(spec.submodule_search_locations)
    sys.modules["meshcat"] = package


def _loopback_bridge():  # type: ignore[no-untyped-def]
    _skip_meshcat_init()
    import tornado.httpserver
    import tornado.ioloop
    import tornado.netutil
    import tornado.websocket
    import zmq
    from meshcat.servers.tree import SceneTree
    from meshcat.servers.zmqserver import ZMQWebSocketBridge

    from pvt_app.viewer.guard import LoopbackOnly

    class LoopbackBridge(ZMQWebSocketBridge):
        """meshcat's bridge with its sockets bound to HOST and kernel-chosen ports."""

        def __init__(self) -> None:  # deliberately not calling the parent: it binds 0.0.0.0
            self.host = HOST
            self.websocket_pool: set[tornado.websocket.WebSocketHandler] = set()
            self.app = self.make_app()
            self.ioloop = tornado.ioloop.IOLoop.current()
            self.zmq_socket, self.zmq_stream, _ = self.setup_zmq(f"tcp://{HOST}:*")
            self.zmq_url = self.zmq_socket.getsockopt(zmq.LAST_ENDPOINT).decode()
            sockets = tornado.netutil.bind_sockets(0, address=HOST)
            self.http_server = tornado.httpserver.HTTPServer(LoopbackOnly(self.app))
            self.http_server.add_sockets(sockets)
            self.fileserver_port = sockets[0].getsockname()[1]
            self.web_url = f"http://{HOST}:{self.fileserver_port}/static/"
            self.tree = SceneTree()

    return LoopbackBridge()


def main(argv: list[str] | None = None) -> int:
    """`--parent PID`: serve only while that process lives (the viewer passes its own pid)."""
    args = sys.argv[1:] if argv is None else argv
    bridge = _loopback_bridge()
    if "--parent" in args:
        from pvt_app.viewer.guard import watch_parent

        watch_parent(int(args[args.index("--parent") + 1]), bridge.ioloop)
    print(f"zmq_url={bridge.zmq_url}", flush=True)
    print(f"web_url={bridge.web_url}", flush=True)
    with contextlib.suppress(KeyboardInterrupt):
        bridge.run()
    return 0


if __name__ == "__main__":
    sys.exit(main())
