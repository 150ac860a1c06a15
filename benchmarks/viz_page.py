"""A client that behaves like an open 3D page: viser's WebSocket through the server's ``/viz/``.

It connects as the browser does (viser's subprotocol, the server's own ``Origin``; the bearer
token stands in for the sign-in's cookie, and the server checks both alike) and reads every
frame as it arrives, in a thread of its own with its own event loop, until it is closed. The
page follows the newest participant, so the throws of a benchmark's stations make it draw.
"""

from __future__ import annotations

import asyncio
import threading
from types import TracebackType

import viser
import websockets

from support.api import TOKEN

CONNECT_TIMEOUT_S = 60.0


class OpenPage:
    """``with OpenPage(port) as page:`` keeps the page connected; ``frames`` and ``bytes`` count."""

    def __init__(self, port: int) -> None:
        self.url = f"ws://127.0.0.1:{port}/viz"
        self.origin = f"http://127.0.0.1:{port}"
        self.frames = 0
        self.bytes = 0
        self._connected = threading.Event()
        self._stop = threading.Event()
        self._error: BaseException | None = None
        self._thread = threading.Thread(target=self._run, name="viz-page", daemon=True)

    def __enter__(self) -> OpenPage:
        self._thread.start()
        if not self._connected.wait(CONNECT_TIMEOUT_S) or self._error is not None:
            self._stop.set()
            raise SystemExit(f"the 3D page did not connect through /viz/: {self._error!r}")
        return self

    def __exit__(
        self,
        kind: type[BaseException] | None,
        error: BaseException | None,
        trace: TracebackType | None,
    ) -> None:
        self._stop.set()
        self._thread.join(timeout=10.0)
        if self._error is not None and kind is None:
            raise SystemExit(f"the 3D page's connection failed: {self._error!r}")

    def _run(self) -> None:
        try:
            asyncio.run(self._read())
        except BaseException as error:  # reported by __enter__ or __exit__
            self._error = error
            self._connected.set()

    async def _read(self) -> None:
        async with websockets.connect(
            self.url,
            subprotocols=[websockets.Subprotocol(f"viser-v{viser.__version__}")],
            origin=websockets.Origin(self.origin),
            additional_headers={"Authorization": f"Bearer {TOKEN}"},
            max_size=None,
            compression=None,
        ) as connection:
            while not self._stop.is_set():
                try:
                    frame = await asyncio.wait_for(connection.recv(), 0.25)
                except TimeoutError:
                    continue
                self.frames += 1
                self.bytes += len(frame)
                self._connected.set()
