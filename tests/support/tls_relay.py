"""A TLS-terminating relay in front of the simulated robot's tcp endpoint.

libqi's Python binding cannot give a listening session a certificate, so the simulated robot
cannot serve ``tcps`` itself; this relay stands in for NAOqi 2.9's TLS port. It keeps what
the client sent once decrypted, so a test can see the credentials reach the robot's side.
"""

from __future__ import annotations

import contextlib
import shutil
import socket
import ssl
import subprocess
import threading
from pathlib import Path


def self_signed(directory: Path) -> tuple[Path, Path]:
    """A certificate for 127.0.0.1 valid for a day and its unencrypted key, as a robot's own."""
    openssl = shutil.which("openssl")
    assert openssl is not None, "openssl is missing (apt-get install openssl)"
    cert, key = directory / "cert.pem", directory / "key.pem"
    command = [openssl, "req", "-x509", "-newkey", "ec", "-pkeyopt", "ec_paramgen_curve:prime256v1"]
    command += ["-nodes", "-days", "1", "-subj", "/CN=127.0.0.1", "-keyout", str(key)]
    subprocess.run([*command, "-out", str(cert)], check=True, capture_output=True)
    return cert, key


class TlsRelay:
    """Accepts TLS on a free loopback port and relays plain bytes to ``upstream_port``."""

    def __init__(self, upstream_port: int, cert: Path, key: Path) -> None:
        self._upstream = upstream_port
        self._context = ssl.SSLContext(ssl.PROTOCOL_TLS_SERVER)
        self._context.load_cert_chain(cert, key)
        self._listener = socket.create_server(("127.0.0.1", 0))
        self._listener.settimeout(0.05)
        self.port: int = self._listener.getsockname()[1]
        self.received = bytearray()
        self.handshake_failures = 0
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._accept, daemon=True)
        self._thread.start()

    def _accept(self) -> None:
        while not self._stop.is_set():
            try:
                client, _ = self._listener.accept()
            except TimeoutError:
                continue
            client.settimeout(5)
            try:
                secure = self._context.wrap_socket(client, server_side=True)
            except (ssl.SSLError, OSError):
                self.handshake_failures += 1
                client.close()
                continue
            secure.settimeout(None)
            upstream = socket.create_connection(("127.0.0.1", self._upstream))
            for source, sink, kept in ((secure, upstream, True), (upstream, secure, False)):
                threading.Thread(target=self._pump, args=(source, sink, kept), daemon=True).start()

    def _pump(self, source: socket.socket, sink: socket.socket, kept: bool) -> None:
        with contextlib.suppress(OSError):
            while data := source.recv(65536):
                if kept:
                    self.received.extend(data)
                sink.sendall(data)
        with contextlib.suppress(OSError):
            sink.shutdown(socket.SHUT_WR)

    def close(self) -> None:
        """Stop accepting (relayed connections end with their peers)."""
        self._stop.set()
        self._thread.join(5)
        self._listener.close()
