"""A coroutine run to its end on a thread of its own, whatever loop the calling thread runs.

Playwright's sync API keeps an event loop running on the main thread while a browser test's
fixtures live, so ``asyncio.run`` there fails in a test worker that ran one before. The price:
the coroutine cannot share objects bound to the caller's loop (none of these tests does).
"""

from __future__ import annotations

import asyncio
from collections.abc import Coroutine
from concurrent.futures import ThreadPoolExecutor
from typing import Any, TypeVar

T = TypeVar("T")


def run_apart(coroutine: Coroutine[Any, Any, T]) -> T:
    """``asyncio.run(coroutine)`` on a new thread; its result, or its exception raised here."""
    with ThreadPoolExecutor(max_workers=1, thread_name_prefix="test-loop") as pool:
        return pool.submit(asyncio.run, coroutine).result()
