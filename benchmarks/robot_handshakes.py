"""The price of the two handshakes that guard the robot: a worker's new link to its parent's
desk, and the certificate check before the robot's password is sent.

A worker opens a link connection only when its pool has none idle (a burst of concurrent
requests), and the station checks the robot's certificate once per connection to the robot
(each reconnection), so neither is on a session read's path once connected. Timed here: a
:class:`~demoshape.station.link.RemoteDesk`'s new connection (socket, and the key's
handshake bounded by a timer thread) beside the standard library's ``Client`` to the same
host (the same handshake, unbounded); and :func:`peer_certificate_sha256` against a loopback
TLS server with a self-signed P-256 certificate (``openssl``), a TLS handshake of its own.

    PYTHONPATH=backend:benchmarks:tests .venv/bin/python benchmarks/robot_handshakes.py \
        [--connections 300] [--checks 100] [--json]
"""

from __future__ import annotations

import argparse
import json
import shutil
import socket
import ssl
import statistics
import subprocess
import tempfile
import threading
import time
from collections.abc import Callable
from multiprocessing.connection import Client
from pathlib import Path

from demoshape.robot.certificate_pin import peer_certificate_sha256
from demoshape.station.desk import LocalDesk
from demoshape.station.link import DeskHost, RemoteDesk


def _times_ms(make: Callable[[], object], count: int) -> list[float]:
    """Milliseconds each of ``count`` calls of ``make`` took."""
    times = []
    for _ in range(count):
        started = time.perf_counter()
        made = make()
        times.append((time.perf_counter() - started) * 1000)
        close = getattr(made, "close", None)
        if close is not None:
            close()
    return times


def _row(what: str, times: list[float]) -> dict[str, object]:
    ordered = sorted(times)
    return {
        "what": what,
        "count": len(times),
        "p50_ms": round(statistics.median(ordered), 3),
        "p99_ms": round(ordered[int(0.99 * (len(ordered) - 1))], 3),
        "max_ms": round(ordered[-1], 3),
    }


def _link_rows(connections: int) -> list[dict[str, object]]:
    host = DeskHost(LocalDesk(None))
    host.start()
    try:
        remote = RemoteDesk(host.address)
        address = host.address
        bounded = _times_ms(remote._connection, connections)
        unbounded = _times_ms(lambda: Client(address.path, "AF_UNIX", address.authkey), connections)
    finally:
        host.stop()
    return [
        _row("link connection, bounded handshake (RemoteDesk)", bounded),
        _row("link connection, multiprocessing Client", unbounded),
    ]


def _tls_server(folder: Path) -> tuple[socket.socket, threading.Event]:
    """A loopback TLS server answering handshakes until the event is set."""
    openssl = shutil.which("openssl")
    assert openssl is not None, "openssl is missing"
    cert, key = folder / "cert.pem", folder / "key.pem"
    command = [openssl, "req", "-x509", "-newkey", "ec", "-pkeyopt", "ec_paramgen_curve:prime256v1"]
    command += ["-nodes", "-days", "1", "-subj", "/CN=127.0.0.1", "-keyout", str(key)]
    subprocess.run([*command, "-out", str(cert)], check=True, capture_output=True)
    context = ssl.SSLContext(ssl.PROTOCOL_TLS_SERVER)
    context.load_cert_chain(cert, key)
    listener = socket.create_server(("127.0.0.1", 0))
    listener.settimeout(0.1)
    stop = threading.Event()

    def serve() -> None:
        while not stop.is_set():
            try:
                peer, _ = listener.accept()
            except TimeoutError:
                continue
            try:
                with context.wrap_socket(peer, server_side=True) as tls:
                    tls.recv(1)  # the client closes after the handshake
            except OSError:
                peer.close()

    threading.Thread(target=serve, daemon=True).start()
    return listener, stop


def _pin_rows(checks: int) -> list[dict[str, object]]:
    with tempfile.TemporaryDirectory() as folder:
        listener, stop = _tls_server(Path(folder))
        port = listener.getsockname()[1]
        try:
            times = _times_ms(lambda: peer_certificate_sha256("127.0.0.1", port, 10.0), checks)
        finally:
            stop.set()
            listener.close()
    return [_row("certificate check (TLS handshake, SHA-256)", times)]


def main() -> None:
    """Time both handshakes and print a table (or JSON)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--connections", type=int, default=300)
    parser.add_argument("--checks", type=int, default=100)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    rows = _link_rows(args.connections) + _pin_rows(args.checks)
    if args.json:
        print(json.dumps(rows, indent=2))
        return
    print("| what | count | p50 | p99 | max |\n|---|---|---|---|---|")
    for row in rows:
        print(
            f"| {row['what']} | {row['count']} | {row['p50_ms']} ms | {row['p99_ms']} ms "
            f"| {row['max_ms']} ms |"
        )


if __name__ == "__main__":
    main()
