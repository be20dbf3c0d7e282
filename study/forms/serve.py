"""Serve the tablet page with uvicorn on a socket bound here (port 0: a free port).

The socket is bound and listening before the address is printed, so a client that
reads the address and connects at once is served. uvicorn runs with its access log
off (a request line would carry the form's token) and without configuring logging;
request bodies are never logged anywhere.
"""
from __future__ import annotations

import ipaddress
import logging
import socket
import threading
from typing import Callable

import uvicorn

from study.forms.app import FormBoard, create_app

logger = logging.getLogger(__name__)

LOCALHOST = "127.0.0.1"


def bind(host: str = LOCALHOST, port: int = 0) -> socket.socket:
    """A listening TCP socket on host:port; OSError names the address when it is taken."""
    if not 0 <= port <= 65535:
        raise ValueError(f"--port: {port} is not a port number (0..65535; 0 picks a free one)")
    family = socket.AF_INET6 if ":" in host else socket.AF_INET
    sock = socket.socket(family, socket.SOCK_STREAM)
    try:
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        # accepted connections inherit it: without it a response written in two parts waits for the
        # client's delayed ACK (about 40 ms per request here, see benchmarks/bench_forms.py)
        sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        sock.bind((host, port))
        sock.listen(64)
    except OSError as exc:
        sock.close()
        raise OSError(f"cannot listen on {host}:{port}: {exc.strerror or exc}") from None
    sock.set_inheritable(True)
    return sock


def base_url(sock: socket.socket, host: str) -> str:
    port = sock.getsockname()[1]
    try:
        shown = f"[{host}]" if ipaddress.ip_address(host).version == 6 else host
    except ValueError:
        shown = host
    return f"http://{shown}:{port}"


def form_url(base: str, token: str) -> str:
    return f"{base}/f/{token}"


def lan_address() -> str | None:
    """This machine's address on the local network (for a tablet's URL with --host 0.0.0.0), or None."""
    try:
        with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
            s.connect(("192.0.2.1", 9))  # no packet is sent: this only picks the outgoing interface
            return s.getsockname()[0]
    except OSError:
        return None


class FormServer:
    """uvicorn serving `board` on `sock`, in the foreground (`run`) or in a thread (`start` / `stop`)."""

    def __init__(self, board: FormBoard, sock: socket.socket, *, after_store: Callable[[], None] | None = None):
        self.board = board
        self.sock = sock
        self.app = create_app(board)
        if after_store is not None:
            self.app.state.after_store = after_store
        config = uvicorn.Config(self.app, log_config=None, access_log=False, log_level="warning", lifespan="off",
                                timeout_graceful_shutdown=3, server_header=False, date_header=False)
        self.server = uvicorn.Server(config)
        self._thread: threading.Thread | None = None

    def run(self) -> None:
        """Serve until `stop()` (from another thread, or a stored form's `after_store`)."""
        self.server.run(sockets=[self.sock])

    def start(self) -> "FormServer":
        self._thread = threading.Thread(target=self.run, name="form-server", daemon=True)
        self._thread.start()
        return self

    def stop(self) -> None:
        self.server.should_exit = True
        if self._thread is not None:
            self._thread.join(timeout=10)
            self._thread = None
        try:
            self.sock.close()
        except OSError:
            pass


def print_qr(url: str, write: Callable[[str], None]) -> None:
    """A QR code of `url` drawn with block characters, for the tablet's camera."""
    import io

    import segno

    buf = io.StringIO()
    segno.make(url, error="m").terminal(out=buf, compact=True, border=2)
    write(buf.getvalue())
