"""The robot's certificate checked against pinned SHA-256 digests before qi sends the password.

libqi (3.1, the ``qi`` package) verifies no server certificate on ``tcps`` and its Python
binding takes no TLS options, so the check is a TLS handshake of its own: connect to the
robot's host and port, take the certificate the peer shows, compare its SHA-256 with
``DEMOSHAPE_ROBOT_CERT_SHA256``'s, and only on a match let qi connect. The price: qi's own
connection is a second TLS handshake, which this check does not see; an attacker able to switch
the listener at that address between the two handshakes (a machine taking over the robot's
address in that fraction of a second) still gets qi's connection. The pin narrows the
impersonation to that race; it does not close it.

The handshake runs on a non-blocking socket waited on in short slices, so an attempt that
the adapter ends (a detach) stops within a slice rather than at the timeout.
"""

from __future__ import annotations

import errno
import hashlib
import selectors
import socket
import ssl
import time
from collections.abc import Callable
from urllib.parse import urlsplit

SLICE_S = 0.1


class PinMismatchError(RuntimeError):
    """The peer's certificate is none of the pinned ones (or no certificate could be read)."""


def _wait(sock: socket.socket, events: int, deadline: float, ended: Callable[[], bool]) -> None:
    """Wait until ``sock`` is ready for ``events``; RuntimeError at the deadline or once
    ``ended()``."""
    with selectors.DefaultSelector() as selector:
        selector.register(sock, events)
        while not selector.select(SLICE_S):
            if ended():
                raise RuntimeError("the attempt was ended")
            if time.monotonic() > deadline:
                raise RuntimeError("no TLS answer in time")


def _connected(host: str, port: int, deadline: float, ended: Callable[[], bool]) -> socket.socket:
    """A non-blocking TCP connection to ``host:port``."""
    family, kind, proto, _, address = socket.getaddrinfo(host, port, type=socket.SOCK_STREAM)[0]
    sock = socket.socket(family, kind, proto)
    try:
        sock.setblocking(False)
        code = sock.connect_ex(address)
        if code not in (0, errno.EINPROGRESS):
            raise OSError(code, errno.errorcode.get(code, str(code)))
        _wait(sock, selectors.EVENT_WRITE, deadline, ended)
        code = sock.getsockopt(socket.SOL_SOCKET, socket.SO_ERROR)
        if code:
            raise OSError(code, errno.errorcode.get(code, str(code)))
    except BaseException:
        sock.close()
        raise
    return sock


def peer_certificate_sha256(
    host: str, port: int, timeout_s: float, ended: Callable[[], bool] = lambda: False
) -> bytes:
    """The SHA-256 of the DER certificate the TLS server at ``host:port`` shows (verifying
    nothing: the digest is what is compared). RuntimeError or OSError when none is read
    within ``timeout_s`` or once ``ended()``."""
    deadline = time.monotonic() + timeout_s
    context = ssl.SSLContext(ssl.PROTOCOL_TLS_CLIENT)
    context.check_hostname = False
    context.verify_mode = ssl.CERT_NONE
    sock = _connected(host, port, deadline, ended)
    try:
        tls = context.wrap_socket(sock, server_hostname=host, do_handshake_on_connect=False)
    except BaseException:
        sock.close()
        raise
    with tls:
        while True:
            try:
                tls.do_handshake()
                break
            except ssl.SSLWantReadError:
                _wait(tls, selectors.EVENT_READ, deadline, ended)
            except ssl.SSLWantWriteError:
                _wait(tls, selectors.EVENT_WRITE, deadline, ended)
        der = tls.getpeercert(binary_form=True)
    if der is None:
        raise PinMismatchError("the robot showed no certificate")
    return hashlib.sha256(der).digest()


def check_pinned(
    url: str, pins: frozenset[bytes], timeout_s: float, ended: Callable[[], bool] = lambda: False
) -> None:
    """Return when the certificate at ``url``'s host and port has one of the ``pins``' SHA-256
    digests; :class:`PinMismatchError` when it has another, RuntimeError or OSError when none
    is read."""
    parts = urlsplit(url)
    if parts.hostname is None or parts.port is None:
        raise ValueError(f"{url!r} has no host and port")
    digest = peer_certificate_sha256(parts.hostname, parts.port, timeout_s, ended)
    if digest not in pins:
        raise PinMismatchError(
            f"the robot's certificate has SHA-256 {digest.hex(':').upper()}, "
            "none of DEMOSHAPE_ROBOT_CERT_SHA256's: the password was not sent"
        )
