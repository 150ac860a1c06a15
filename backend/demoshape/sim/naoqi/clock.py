"""The simulated robot's clock: real time (optionally sped up) or stepped by a test.

A stepped clock moves only when :meth:`SimClock.advance` is called (through the simulated
robot's test service), so a test drives a base move of several seconds without waiting for
it; the price is that a stepped robot never finishes a motion on its own.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable


class SimClock:
    """Simulated seconds; :meth:`wait_until` blocks a motion until its end time or a cancel."""

    def __init__(
        self,
        stepped: bool = False,
        speed: float = 1.0,
        monotonic: Callable[[], float] = time.monotonic,
    ) -> None:
        if not speed > 0:
            raise ValueError("the clock's speed factor must be positive")
        self.stepped = stepped
        self._speed = speed
        self._monotonic = monotonic
        self._origin = monotonic()
        self._stepped_now = 0.0
        self._changed = threading.Condition()

    def now(self) -> float:
        """Simulated seconds since the clock started."""
        if self.stepped:
            return self._stepped_now
        return (self._monotonic() - self._origin) * self._speed

    def advance(self, seconds: float) -> float:
        """Move a stepped clock forward by ``seconds``; the new time."""
        if not self.stepped:
            raise ValueError("only a stepped clock can be advanced")
        if not seconds >= 0:
            raise ValueError("a clock moves forward only")
        with self._changed:
            self._stepped_now += seconds
            self._changed.notify_all()
        return self._stepped_now

    def wake(self) -> None:
        """Wake every waiter so it checks its cancel condition again."""
        with self._changed:
            self._changed.notify_all()

    def wait_until(self, deadline: float, cancelled: Callable[[], bool]) -> bool:
        """Block until ``deadline`` (True) or until ``cancelled()`` holds after a wake (False)."""
        with self._changed:
            while True:
                if cancelled():
                    return False
                remaining = deadline - self.now()
                if remaining <= 0:
                    return True
                self._changed.wait(None if self.stepped else remaining / self._speed)
