"""How many failed logins a client may make: sliding windows per pair, username and address.

The design and its trade-offs: ``docs/design/services-login_limits.md``.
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
from demoshape.store.login_attempts import Scope

MAX_KEYS = 10_000

Key = tuple[str, str]


@dataclass(frozen=True)
class Rule:
    """At most ``max_attempts`` counted attempts of one key of ``scope`` in ``window_s``."""

    scope: Scope
    max_attempts: int
    window_s: float

    def key(self, address: str, username: str) -> Key:
        """The key an attempt of ``username`` from ``address`` counts under in this rule."""
        return (
            "" if self.scope == "username" else address,
            "" if self.scope == "address" else username,
        )


RULES = (
    Rule("address and username", 5, 30.0),
    Rule("username", 20, 60.0),
    Rule("address", 30, 60.0),
)
"""The rules every login is counted under (README: Security and participants' data)."""

LONGEST_WAIT_S = max(math.ceil(rule.window_s) for rule in RULES)


@dataclass(frozen=True)
class Attempt:
    """A counted attempt: its (address, username) and when it started (the limiter's clock),
    and its row when the database holds it."""

    key: Key
    started: float
    row: int | None = None


@dataclass(frozen=True)
class TooManyAttempts:
    """A refused attempt: how many whole seconds until it may be tried again, and the rule's
    scope that refused it (the one to wait longest for)."""

    retry_after_s: int
    scope: Scope = "address and username"


def _refusal(rule: Rule, started: list[float] | deque[float], now: float) -> TooManyAttempts:
    """When the full ``rule`` frees a slot: the oldest attempt it must forget leaves."""
    freeing = started[len(started) - rule.max_attempts]
    wait = math.ceil(freeing + rule.window_s - now)
    return TooManyAttempts(min(max(wait, 1), math.ceil(rule.window_s)), rule.scope)


def _longest(refusals: list[TooManyAttempts]) -> TooManyAttempts:
    """The refusal to wait longest for (of at least one)."""
    return max(refusals, key=lambda refusal: refusal.retry_after_s)


class Limiter(Protocol):
    """What a login asks of a rate limit (see the module's docstring)."""

    def begin(self, address: str, username: str) -> Attempt | TooManyAttempts:
        """Count an attempt of ``username`` from ``address``, or refuse it."""

    def succeeded(self, attempt: Attempt) -> None:
        """The credentials were right: forget the pair's failures."""

    def give_back(self, attempt: Attempt) -> None:
        """The attempt ended in an error, not in wrong credentials: it does not count."""


class LoginLimiter:
    """Counted login attempts under ``rules``, in memory.

    ``clock`` gives seconds on a clock that never goes back (``time.monotonic``; tests move
    one by hand).
    """

    def __init__(
        self,
        rules: tuple[Rule, ...] = RULES,
        clock: Callable[[], float] = time.monotonic,
        max_keys: int = MAX_KEYS,
    ) -> None:
        self.rules = rules
        self.max_keys = max_keys
        self._clock = clock
        self._lock = threading.Lock()
        self._attempts: dict[Rule, OrderedDict[Key, deque[float]]] = {
            rule: OrderedDict() for rule in rules
        }

    def _window(self, rule: Rule, key: Key, now: float) -> deque[float]:
        keys = self._attempts[rule]
        started = keys.setdefault(key, deque())
        while started and started[0] <= now - rule.window_s:
            started.popleft()
        keys.move_to_end(key)
        return started

    def begin(self, address: str, username: str) -> Attempt | TooManyAttempts:
        """Count an attempt of ``username`` from ``address``, or refuse it."""
        with self._lock:
            now = self._clock()
            windows = [
                (rule, self._window(rule, rule.key(address, username), now)) for rule in self.rules
            ]
            refusals = [
                _refusal(rule, started, now)
                for rule, started in windows
                if len(started) >= rule.max_attempts
            ]
            if refusals:
                return _longest(refusals)
            for rule, started in windows:
                started.append(now)
                keys = self._attempts[rule]
                while len(keys) > self.max_keys:
                    keys.popitem(last=False)
            return Attempt((address, username), now)

    def _forget(self, key: Key, started: list[float]) -> None:
        for rule in self.rules:
            window = self._attempts[rule].get(rule.key(*key))
            for moment in started:
                if window is not None and moment in window:
                    window.remove(moment)

    def succeeded(self, attempt: Attempt) -> None:
        """The credentials were right: forget the pair's failures."""
        with self._lock:
            for rule in self.rules:
                if rule.scope == "address and username":
                    self._forget(attempt.key, list(self._attempts[rule].get(attempt.key, ())))

    def give_back(self, attempt: Attempt) -> None:
        """The attempt ended in an error, not in wrong credentials: it does not count."""
        with self._lock:
            self._forget(attempt.key, [attempt.started])


class DatabaseLoginLimiter:
    """:class:`LoginLimiter`'s rules with the attempts in the database, shared by every
    process on it; ``clock`` is the service context's (aware UTC datetimes)."""

    def __init__(
        self,
        database: Database,
        clock: Callable[[], datetime],
        rules: tuple[Rule, ...] = RULES,
    ) -> None:
        self.rules = rules
        self._database = database
        self._clock = clock

    def begin(self, address: str, username: str) -> Attempt | TooManyAttempts:
        """Count an attempt of ``username`` from ``address``, or refuse it."""
        now = self._clock()
        windows = [
            login_attempts.Window(
                rule.scope, now - timedelta(seconds=rule.window_s), rule.max_attempts
            )
            for rule in self.rules
        ]
        with self._database.writing() as session:
            counted = login_attempts.count_attempt(session, address, username, now, windows)
        if isinstance(counted, login_attempts.Refused):
            rules = {rule.scope: rule for rule in self.rules}
            return _longest(
                [
                    _refusal(rules[scope], [at.timestamp() for at in started], now.timestamp())
                    for scope, started in counted.full
                ]
            )
        return Attempt((address, username), now.timestamp(), counted.row)

    def succeeded(self, attempt: Attempt) -> None:
        """The credentials were right: forget the pair's failures."""
        with self._database.writing() as session:
            login_attempts.forget_attempts(session, *attempt.key)

    def give_back(self, attempt: Attempt) -> None:
        """The attempt ended in an error, not in wrong credentials: it does not count."""
        if attempt.row is None:
            return
        with self._database.writing() as session:
            login_attempts.give_back(session, attempt.row)
