"""How many failed logins a client may make: a sliding window per (client address, username).

The rule: at most ``MAX_FAILURES`` (5) counted attempts per key in any ``WINDOW_S`` (30 s).
The next attempt is refused, without looking at its password, until the oldest counted one
leaves the window; ``retry_after_s`` says when, in whole seconds rounded up (1 to 30). An
attempt counts when it starts, so concurrent attempts cannot all slip in while the first ones
are being hashed. A success forgets the key's failures, and an attempt that ended in an error
(the database down, say) is given back: only wrong credentials count. Input refused before
the check (422) never reaches the limiter.

Two implementations keep the same three methods. On SQLite, whose server is one process,
:class:`LoginLimiter` keeps the attempts in memory: a restart forgets them, and at most
``MAX_KEYS`` keys are held (past that the least recently tried are forgotten, so a spray of
over 10,000 names can reset a key's count; each of those attempts still costs a hash, one at a
time: see :mod:`demoshape.services.accounts`). On PostgreSQL, where several server processes
may serve, :class:`DatabaseLoginLimiter` keeps them in the database
(:mod:`demoshape.store.login_attempts`), so every process counts the same 5 and a restart
forgets nothing; its price is a write transaction per counted attempt (about a millisecond,
beside a hash of 60 ms) and a clock that is the wall clock, so a clock set back by hand
lengthens the window by as much. The address is the one the server sees: behind a reverse
proxy every client shares the proxy's, and a flood on a username then refuses that name to
everyone for up to 30 s, rather than trusting a forwarded header a client can forge.
"""

from __future__ import annotations

import math
import threading
import time
from collections import OrderedDict, deque
from collections.abc import Callable
from dataclasses import dataclass
from datetime import datetime, timedelta
from typing import Protocol

from demoshape.store import login_attempts
from demoshape.store.database import Database

MAX_FAILURES = 5
WINDOW_S = 30.0
MAX_KEYS = 10_000

Key = tuple[str, str]


@dataclass(frozen=True)
class Attempt:
    """A counted attempt: its key and when it started (the limiter's clock), and its row when
    the database holds it."""

    key: Key
    started: float
    row: int | None = None


@dataclass(frozen=True)
class TooManyAttempts:
    """A refused attempt: how many whole seconds until the key may try again."""

    retry_after_s: int


def _retry_after(oldest: float, window_s: float, now: float) -> TooManyAttempts:
    wait = math.ceil(oldest + window_s - now)
    return TooManyAttempts(min(max(wait, 1), math.ceil(window_s)))


class Limiter(Protocol):
    """What a login asks of a rate limit (see the module's docstring)."""

    def begin(self, address: str, username: str) -> Attempt | TooManyAttempts:
        """Count an attempt of ``username`` from ``address``, or refuse it."""

    def succeeded(self, attempt: Attempt) -> None:
        """The credentials were right: forget the key's failures."""

    def give_back(self, attempt: Attempt) -> None:
        """The attempt ended in an error, not in wrong credentials: it does not count."""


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
                return _retry_after(started[0], self.window_s, now)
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


class DatabaseLoginLimiter:
    """:class:`LoginLimiter`'s rule with the attempts in the database, shared by every
    process on it; ``clock`` is the service context's (aware UTC datetimes)."""

    def __init__(
        self,
        database: Database,
        clock: Callable[[], datetime],
        max_failures: int = MAX_FAILURES,
        window_s: float = WINDOW_S,
    ) -> None:
        self.max_failures = max_failures
        self.window_s = window_s
        self._database = database
        self._clock = clock

    def begin(self, address: str, username: str) -> Attempt | TooManyAttempts:
        """Count an attempt of ``username`` from ``address``, or refuse it."""
        now = self._clock()
        since = now - timedelta(seconds=self.window_s)
        with self._database.writing() as session:
            counted = login_attempts.count_attempt(
                session, address, username, now, since, self.max_failures
            )
        if isinstance(counted, login_attempts.Refused):
            return _retry_after(counted.oldest.timestamp(), self.window_s, now.timestamp())
        return Attempt((address, username), now.timestamp(), counted.row)

    def succeeded(self, attempt: Attempt) -> None:
        """The credentials were right: forget the key's failures."""
        with self._database.writing() as session:
            login_attempts.forget_attempts(session, *attempt.key)

    def give_back(self, attempt: Attempt) -> None:
        """The attempt ended in an error, not in wrong credentials: it does not count."""
        if attempt.row is None:
            return
        with self._database.writing() as session:
            login_attempts.give_back(session, attempt.row)
