"""Where logins' password checks run: one thread of their own, with a bounded queue.

A check (Argon2id, about 60 ms of one core: :mod:`demoshape.store.passwords`) runs on the
``password-check`` thread, never on a thread that serves requests: a login reserves a
:class:`Slot` first, and awaits its check without holding any thread. At most ``MAX_WAITING``
checks wait behind the running one; a login that finds the queue full, or whose check could not
start within ``START_WITHIN_S`` of its arrival, is answered at once (503 with ``Retry-After``)
rather than queued. So a flood of logins costs one core at most (the thread runs at a lower
scheduling priority, ``NICE``, where the system allows it, so the stations' requests go first)
and a bounded wait, and the other routes keep their threads. The price: during a flood an
experimenter's right password may be answered 503 and need another try, and each server
process has its own queue (two workers: two checks at once).
"""

from __future__ import annotations

import asyncio
import contextlib
import os
import threading
import time
from collections.abc import Callable
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass, field
from typing import TypeVar

T = TypeVar("T")

MAX_WAITING = 8
START_WITHIN_S = 1.0
BUSY_RETRY_AFTER_S = 2
NICE = 10


class ChecksBusyError(Exception):
    """The check could not start within ``START_WITHIN_S`` of its login's arrival."""


@dataclass(frozen=True)
class ChecksBusy:
    """A login the password checks could not take: try again after ``retry_after_s``."""

    retry_after_s: int = BUSY_RETRY_AFTER_S


def _lower_priority() -> None:
    """Lower the calling thread's scheduling priority (Linux: the nice value is per thread)."""
    with contextlib.suppress(AttributeError, OSError):  # elsewhere: the default priority
        os.setpriority(os.PRIO_PROCESS, threading.get_native_id(), NICE)


@dataclass
class Slot:
    """A place in the queue, reserved at ``reserved_at``: either run once or released."""

    checks: PasswordChecks
    reserved_at: float
    _held: bool = field(default=True)
    _submitted: bool = field(default=False)

    def release(self) -> None:
        """Give the place back unless a check took it (that check gives it back as it ends)."""
        if not self._submitted:
            self.checks._release(self)

    async def run(self, work: Callable[[], T]) -> T:
        """``work()`` on the checks' thread, awaited without holding a thread; the place is
        given back when it ends. :class:`ChecksBusyError` if it could not start in time."""
        self._submitted = True
        return await asyncio.wrap_future(self.checks._submit(self, work))


class PasswordChecks:
    """One thread of checks, at most ``max_waiting`` waiting (see the module's docstring).

    ``clock`` gives seconds that never go back (``time.monotonic``; tests move one by hand).
    """

    def __init__(
        self,
        max_waiting: int = MAX_WAITING,
        start_within_s: float = START_WITHIN_S,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        self.capacity = max_waiting + 1
        self.start_within_s = start_within_s
        self._clock = clock
        self._lock = threading.Lock()
        self._held = 0
        self._executor = ThreadPoolExecutor(
            1, thread_name_prefix="password-check", initializer=_lower_priority
        )

    @property
    def held(self) -> int:
        """How many places are reserved (running, waiting or about to be submitted)."""
        return self._held

    @property
    def full(self) -> bool:
        """Whether a login now would find no place (a hint: :meth:`reserve` decides)."""
        return self._held >= self.capacity

    def reserve(self) -> Slot | None:
        """A place in the queue, or ``None`` when it is full."""
        with self._lock:
            if self._held >= self.capacity:
                return None
            self._held += 1
            return Slot(self, self._clock())

    def _release(self, slot: Slot) -> None:
        with self._lock:
            if slot._held:
                slot._held = False
                self._held -= 1

    def _submit(self, slot: Slot, work: Callable[[], T]) -> Future[T]:
        def job() -> T:
            try:
                if self._clock() - slot.reserved_at > self.start_within_s:
                    raise ChecksBusyError("the password check could not start in time")
                return work()
            finally:
                self._release(slot)

        return self._executor.submit(job)
