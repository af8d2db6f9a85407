"""Loopback servers for the tests of what mobman does with a scheduler that is not one."""

from __future__ import annotations

import contextlib
import socket
import threading
import time
from collections.abc import Iterator


@contextlib.contextmanager
def loopback_server(reply: bytes, hold: float = 0.0) -> Iterator[str]:
    """A server on 127.0.0.1 that sends ``reply`` to every connection and keeps it open ``hold`` [s]; its address."""
    server = socket.create_server(("127.0.0.1", 0))
    server.settimeout(0.1)
    stop = threading.Event()

    def serve() -> None:
        while not stop.is_set():
            try:
                conn, _ = server.accept()
            except TimeoutError:
                continue
            with conn:
                with contextlib.suppress(OSError):
                    conn.sendall(reply)
                    time.sleep(hold)

    thread = threading.Thread(target=serve, daemon=True)
    thread.start()
    try:
        yield f"tcp://127.0.0.1:{server.getsockname()[1]}"
    finally:
        stop.set()
        thread.join()
        server.close()
