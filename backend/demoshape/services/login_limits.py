"""How many failed logins a client may make: a sliding window per (client address, username).

The rule: at most ``MAX_FAILURES`` (5) counted attempts per key in any ``WINDOW_S`` (30 s).
The next attempt is refused, without looking at its password, until the oldest counted one
leaves the window; ``retry_after_s`` says when, in whole seconds rounded up (1 to 30). An
attempt counts when it starts, so concurrent attempts cannot all slip in while the first ones
are being hashed. A success forgets the key's failures, and an attempt that ended in an error
(the database down, say) is given back: only wrong credentials count. Input refused before
the check (422) never reaches the limiter.

The price: the state is this process's memory, so a restart forgets it and each of several
server processes would allow its own 5 (:class:`LoginLimiter`'s three methods are what a
database-backed version would keep). The address is the one the server sees: behind a reverse
proxy every client shares the proxy's, and a flood on a username then refuses that name to
everyone for up to 30 s, rather than trusting a forwarded header a client can forge. At most
``MAX_KEYS`` keys are held; past that the least recently tried are forgotten, so a spray of
over 10,000 names can reset a key's count (each of those attempts still costs a hash, one at
a time: see :mod:`demoshape.services.accounts`).
"""

from __future__ import annotations

import math
import threading
import time
from collections import OrderedDict, deque
from collections.abc import Callable
from dataclasses import dataclass

MAX_FAILURES = 5
WINDOW_S = 30.0
MAX_KEYS = 10_000

Key = tuple[str, str]


@dataclass(frozen=True)
class Attempt:
    """A counted attempt: its key and when it started (the limiter's clock)."""

    key: Key
    started: float


@dataclass(frozen=True)
class TooManyAttempts:
    """A refused attempt: how many whole seconds until the key may try again."""

    retry_after_s: int


class LoginLimiter:
    """Counted login attempts per (client address, username) in a sliding window.

    ``clock`` gives seconds on a clock that never goes back (``time.monotonic``; tests move
    one by hand).
    """

    def __init__(
        self,
        max_failures: int = MAX_FAILURES,
        window_s: float = WINDOW_S,
        clock: Callable[[], float] = time.monotonic,
        max_keys: int = MAX_KEYS,
    ) -> None:
        self.max_failures = max_failures
        self.window_s = window_s
        self.max_keys = max_keys
        self._clock = clock
        self._lock = threading.Lock()
        self._attempts: OrderedDict[Key, deque[float]] = OrderedDict()

    def begin(self, address: str, username: str) -> Attempt | TooManyAttempts:
        """Count an attempt of ``username`` from ``address``, or refuse it."""
        key = (address, username)
        with self._lock:
            now = self._clock()
            started = self._attempts.setdefault(key, deque())
            while started and started[0] <= now - self.window_s:
                started.popleft()
            self._attempts.move_to_end(key)
            if len(started) >= self.max_failures:
                wait = math.ceil(started[0] + self.window_s - now)
                return TooManyAttempts(min(max(wait, 1), math.ceil(self.window_s)))
            started.append(now)
            while len(self._attempts) > self.max_keys:
                self._attempts.popitem(last=False)
            return Attempt(key, now)

    def succeeded(self, attempt: Attempt) -> None:
        """The credentials were right: forget the key's failures."""
        with self._lock:
            self._attempts.pop(attempt.key, None)

    def give_back(self, attempt: Attempt) -> None:
        """The attempt ended in an error, not in wrong credentials: it does not count."""
        with self._lock:
            started = self._attempts.get(attempt.key)
            if started is not None and attempt.started in started:
                started.remove(attempt.started)
