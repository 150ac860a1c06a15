"""Revocations' signal: the 3D page's open sockets re-check their credential when one happens.

A token revoked in this process (sign-out, ``DELETE /api/tokens/{id}``, a password change, an
account's removal) wakes every subscriber at once; a revocation by another process (the
command line on the same database, another worker) or an expiry reaches them only by their
own periodic re-check, which this signal does not replace. The price of waking everyone: each
open socket reads its token's row once per revocation anywhere in the process, a few reads a
day in a study.
"""

from __future__ import annotations

import asyncio
import contextlib
import threading
from collections.abc import Iterator


class Revocations:
    """Subscribers' events, set (from any thread) whenever a token is revoked."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._subscribers: set[tuple[asyncio.AbstractEventLoop, asyncio.Event]] = set()

    def notify(self) -> None:
        """Wake every subscriber: some token was revoked (call after the revocation commits)."""
        with self._lock:
            subscribers = list(self._subscribers)
        for loop, event in subscribers:
            with contextlib.suppress(RuntimeError):  # its loop has closed
                loop.call_soon_threadsafe(event.set)

    @contextlib.contextmanager
    def subscription(self) -> Iterator[asyncio.Event]:
        """An event of the running loop, set at each revocation while the block runs."""
        subscriber = (asyncio.get_running_loop(), asyncio.Event())
        with self._lock:
            self._subscribers.add(subscriber)
        try:
            yield subscriber[1]
        finally:
            with self._lock:
                self._subscribers.discard(subscriber)
