"""The workers' shared listening socket hands asyncio connections it can tune for latency."""

from __future__ import annotations

import asyncio
import socket
from concurrent.futures import ThreadPoolExecutor

from demoshape.web.workers import listening_socket


async def _accepted_nodelay(sock: socket.socket) -> int:
    """TCP_NODELAY of a connection an asyncio server accepted on ``sock``."""
    loop = asyncio.get_running_loop()
    accepted: asyncio.Future[int] = loop.create_future()

    class Probe(asyncio.Protocol):
        def connection_made(self, transport: asyncio.BaseTransport) -> None:
            raw = transport.get_extra_info("socket")
            accepted.set_result(raw.getsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY))

    server = await loop.create_server(Probe, sock=sock)
    port = sock.getsockname()[1]
    _, writer = await asyncio.open_connection("127.0.0.1", port)
    try:
        return await asyncio.wait_for(accepted, 10)
    finally:
        writer.close()
        server.close()


def test_connections_accepted_on_the_shared_socket_send_without_delay() -> None:
    """Nagle's algorithm off (TCP_NODELAY) on what the workers accept, as on uvicorn's own
    socket: with it on, each two-part response waited for the client's delayed ACK.

    The probe's event loop runs in a thread of its own: a browser test's sync Playwright may
    hold a running loop in this one."""
    sock = listening_socket("127.0.0.1", 0)
    with ThreadPoolExecutor(1) as thread:
        assert thread.submit(asyncio.run, _accepted_nodelay(sock)).result(30) != 0
