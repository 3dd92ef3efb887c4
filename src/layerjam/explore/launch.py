"""Serving the explorer: in the foreground for `layerjam explore` (Ctrl-C stops it), or in a background thread
for Jupyter (shown in an IFrame) and for tests. It binds 127.0.0.1 by default and loads nothing off the machine."""

from __future__ import annotations

import html
import socket
import threading
import time

from ..errors import InputError

#: seconds to wait for a background server to answer
STARTUP = 20.0


def bind(host: str, port: int) -> socket.socket:
    """A listening socket on host:port (port 0: a free port); InputError naming --port if that fails."""
    family = socket.AF_INET6 if ":" in host else socket.AF_INET
    sock = socket.socket(family, socket.SOCK_STREAM)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    try:
        sock.bind((host, port))
    except OSError as exc:
        sock.close()
        raise InputError("--port", f"cannot listen on {host}:{port} ({exc.strerror or exc}); give another port, or "
                         "--port 0 for a free one") from None
    sock.listen(64)
    sock.set_inheritable(True)
    return sock


def url_of(sock: socket.socket) -> str:
    host, port = sock.getsockname()[:2]
    return f"http://{f'[{host}]' if ':' in host else host}:{port}/"


class Running:
    """An explorer served in a background thread: `url`, `stop()`; shown in Jupyter as an IFrame."""

    def __init__(self, start=None, host: str = "127.0.0.1", port: int = 0, height: int = 900):
        import uvicorn

        from .server import make_app

        self.sock = bind(host, port)
        self.url, self.height = url_of(self.sock), height
        config = uvicorn.Config(make_app(start), log_level="warning", lifespan="on")
        self.server = uvicorn.Server(config)
        self.thread = threading.Thread(target=self.server.run, kwargs={"sockets": [self.sock]}, daemon=True,
                                       name="layerjam-explore")
        self.thread.start()
        deadline = time.monotonic() + STARTUP
        while not self.server.started and self.thread.is_alive() and time.monotonic() < deadline:
            time.sleep(0.02)
        if not self.server.started:
            self.stop()
            raise RuntimeError(f"layerjam explore did not start within {STARTUP:g} s")

    def stop(self) -> None:
        """Stop the server and its solves."""
        self.server.should_exit = True
        self.thread.join(timeout=10)
        self.sock.close()

    def _repr_html_(self) -> str:
        return (f'<iframe src="{html.escape(self.url)}" width="100%" height="{int(self.height)}" '
                'style="border:1px solid #ccc"></iframe>')

    def __repr__(self) -> str:
        return f"layerjam explore at {self.url} (.stop() to stop it)"


def serve(start=None, host: str = "127.0.0.1", port: int = 0, open_browser: bool = True, echo=print) -> None:
    """Serve the explorer in the foreground until Ctrl-C; open the browser on it unless `open_browser` is False."""
    import uvicorn

    from .server import make_app

    app = make_app(start)  # a bad case file fails here, before anything listens
    sock = bind(host, port)
    url = url_of(sock)
    server = uvicorn.Server(uvicorn.Config(app, log_level="warning", lifespan="on"))

    def announce():
        while not server.started and not server.should_exit:
            time.sleep(0.05)
        if server.started:
            echo(f"layerjam explore: serving {url} (Ctrl-C to stop)")
            if open_browser:
                import webbrowser

                webbrowser.open(url)

    threading.Thread(target=announce, daemon=True).start()
    try:
        server.run(sockets=[sock])
    finally:
        sock.close()
