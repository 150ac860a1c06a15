"""A listener that stands where a robot should and keeps every byte it is sent, answering none.

What an impersonator of the robot on the lab's network would see: on plain TCP the bytes as
sent, on TLS (a throwaway self-signed certificate, as an impersonator's) the bytes once
decrypted. qi's first message on a connection is its capabilities (``ClientServerSocket``
among them), which carry the client authenticator's user and token when one is set.
"""

from __future__ import annotations

import hashlib
import socket
import ssl
import threading
from pathlib import Path

QI_HELLO = b"ClientServerSocket"
"""A capability every qi client names in its first message."""


def certificate_sha256(cert: Path) -> bytes:
    """The SHA-256 of the DER form of the PEM certificate ``cert``."""
    return hashlib.sha256(ssl.PEM_cert_to_DER_cert(cert.read_text())).digest()


class Capture:
    """Accepts on a free loopback port (with TLS when given a certificate and its key) and
    keeps what every connection sends until it closes."""

    def __init__(self, tls: tuple[Path, Path] | None = None) -> None:
        self._context: ssl.SSLContext | None = None
        if tls is not None:
            self._context = ssl.SSLContext(ssl.PROTOCOL_TLS_SERVER)
            self._context.load_cert_chain(*tls)
        self._listener = socket.create_server(("127.0.0.1", 0))
        self._listener.settimeout(0.05)
        self.port: int = self._listener.getsockname()[1]
        self.scheme = "tcp" if tls is None else "tcps"
        self.received = bytearray()
        self.connections = 0
        self.handshakes = 0  # TLS handshakes completed
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._accept, daemon=True)
        self._thread.start()

    @property
    def url(self) -> str:
        """This listener's address as a robot's."""
        return f"{self.scheme}://127.0.0.1:{self.port}"

    def _accept(self) -> None:
        while not self._stop.is_set():
            try:
                peer, _ = self._listener.accept()
            except TimeoutError:
                continue
            with self._lock:
                self.connections += 1
            threading.Thread(target=self._keep, args=(peer,), daemon=True).start()

    def _keep(self, peer: socket.socket) -> None:
        try:
            peer.settimeout(5)
            if self._context is not None:
                peer = self._context.wrap_socket(peer, server_side=True)
                with self._lock:
                    self.handshakes += 1
            peer.settimeout(0.05)
            while not self._stop.is_set():
                try:
                    data = peer.recv(65536)
                except TimeoutError:
                    continue
                if not data:
                    return
                with self._lock:
                    self.received.extend(data)
        except OSError:
            pass  # a handshake refused, or the peer reset the connection
        finally:
            peer.close()

    def seen(self, data: bytes) -> bool:
        """Whether ``data`` is among the bytes received so far."""
        with self._lock:
            return data in self.received

    def close(self) -> None:
        """Stop accepting and end the connections kept."""
        self._stop.set()
        self._thread.join(5)
        self._listener.close()
