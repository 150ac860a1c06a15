"""The login rate limit's rules, on a clock moved by hand: the (address, username) rule alone,
then every rule together, in memory and in each database."""

from __future__ import annotations

from collections.abc import Callable, Iterator
from pathlib import Path

import pytest

from demoshape.services.login_limits import (
    RULES,
    Attempt,
    DatabaseLoginLimiter,
    Limiter,
    LoginLimiter,
    Rule,
    TooManyAttempts,
)
from demoshape.store.database import Database
from demoshape.store.migrate import upgrade
from support.clocks import Clock, Seconds
from support.databases import BACKENDS, fresh_database

PAIR = Rule("address and username", 5, 30.0)


def _limiter(clock: Seconds, **options: int) -> LoginLimiter:
    return LoginLimiter(rules=(PAIR,), clock=clock, **options)


def _fail(limiter: LoginLimiter, times: int, address: str = "a", user: str = "u") -> None:
    for _ in range(times):
        assert isinstance(limiter.begin(address, user), Attempt)


def test_five_attempts_then_refused_for_the_window() -> None:
    clock = Seconds()
    limiter = _limiter(clock)
    _fail(limiter, 5)
    assert limiter.begin("a", "u") == TooManyAttempts(30)
    clock.now += 10
    assert limiter.begin("a", "u") == TooManyAttempts(20)
    clock.now += 19.5
    assert limiter.begin("a", "u") == TooManyAttempts(1)
    clock.now += 0.5
    assert isinstance(limiter.begin("a", "u"), Attempt)


def test_the_window_slides_one_slot_at_a_time() -> None:
    clock = Seconds()
    limiter = _limiter(clock)
    for _ in range(5):
        _fail(limiter, 1)
        clock.now += 5
    # Attempts at 0, 5, 10, 15 and 20 s; now 25 s.
    assert limiter.begin("a", "u") == TooManyAttempts(5)
    clock.now += 5
    _fail(limiter, 1)  # the one at 0 s left the window
    assert limiter.begin("a", "u") == TooManyAttempts(5)


def test_refused_attempts_do_not_extend_the_block() -> None:
    clock = Seconds()
    limiter = _limiter(clock)
    _fail(limiter, 5)
    for _ in range(29):
        clock.now += 1
        assert isinstance(limiter.begin("a", "u"), TooManyAttempts)
    clock.now += 1
    _fail(limiter, 5)


def test_an_attempt_counts_when_it_starts() -> None:
    limiter = _limiter(Seconds())
    begun = [limiter.begin("a", "u") for _ in range(5)]  # none has finished
    assert all(isinstance(attempt, Attempt) for attempt in begun)
    assert isinstance(limiter.begin("a", "u"), TooManyAttempts)


def test_a_success_forgets_the_failures() -> None:
    limiter = _limiter(Seconds())
    _fail(limiter, 4)
    attempt = limiter.begin("a", "u")
    assert isinstance(attempt, Attempt)
    limiter.succeeded(attempt)
    _fail(limiter, 5)
    assert isinstance(limiter.begin("a", "u"), TooManyAttempts)


def test_an_attempt_given_back_does_not_count() -> None:
    limiter = _limiter(Seconds())
    _fail(limiter, 4)
    attempt = limiter.begin("a", "u")
    assert isinstance(attempt, Attempt)
    limiter.give_back(attempt)
    _fail(limiter, 1)
    assert isinstance(limiter.begin("a", "u"), TooManyAttempts)


def test_keys_are_address_and_username() -> None:
    limiter = _limiter(Seconds())
    _fail(limiter, 5)
    _fail(limiter, 5, address="b")
    _fail(limiter, 5, user="v")
    assert isinstance(limiter.begin("a", "u"), TooManyAttempts)
    assert isinstance(limiter.begin("b", "u"), TooManyAttempts)


def test_past_max_keys_the_least_recently_tried_are_forgotten() -> None:
    limiter = _limiter(Seconds(), max_keys=2)
    _fail(limiter, 5, user="first")
    _fail(limiter, 5, user="second")
    assert isinstance(limiter.begin("a", "first"), TooManyAttempts)  # now the most recent
    _fail(limiter, 1, user="third")  # evicts "second"
    _fail(limiter, 5, user="second")
    assert isinstance(limiter.begin("a", "third"), Attempt)


class Moved:
    """A limiter of every rule and the hand of its clock (seconds)."""

    def __init__(self, limiter: Limiter, advance: Callable[[float], None]) -> None:
        self.limiter = limiter
        self.advance = advance

    def begin(self, address: str, username: str) -> Attempt | TooManyAttempts:
        """The limiter's ``begin``."""
        return self.limiter.begin(address, username)

    def move(self, seconds: float) -> None:
        """Move the limiter's clock."""
        self.advance(seconds)


@pytest.fixture(params=["memory", *BACKENDS])
def every_rule(request: pytest.FixtureRequest, tmp_path: Path) -> Iterator[Moved]:
    """``RULES`` in memory, or in a migrated database of each backend (moved by hand)."""
    if request.param == "memory":
        seconds = Seconds()
        yield Moved(LoginLimiter(clock=seconds), lambda s: setattr(seconds, "now", seconds.now + s))
        return
    with fresh_database(request.param, tmp_path, request) as url:
        upgrade(url)
        database = Database(url)
        clock = Clock()
        try:
            yield Moved(DatabaseLoginLimiter(database, clock), clock.advance)
        finally:
            database.dispose()


def _counted(limiter: Moved, address: str, username: str) -> Attempt:
    attempt = limiter.begin(address, username)
    assert isinstance(attempt, Attempt), attempt
    return attempt


def test_the_rules_are_the_documented_numbers() -> None:
    assert [(rule.scope, rule.max_attempts, rule.window_s) for rule in RULES] == [
        ("address and username", 5, 30.0),
        ("username", 20, 60.0),
        ("address", 30, 60.0),
    ]


def test_one_username_from_many_addresses_is_refused_after_20(every_rule: Moved) -> None:
    for index in range(20):
        _counted(every_rule, f"10.0.1.{index}", "admin")
        every_rule.move(1)
    refused = every_rule.begin("10.0.2.1", "admin")
    assert refused == TooManyAttempts(40, "username")  # the first, at 0 s, leaves at 60 s
    assert isinstance(every_rule.begin("10.0.2.1", "someone-else"), Attempt)
    every_rule.move(40)
    _counted(every_rule, "10.0.2.1", "admin")


def test_one_address_trying_many_usernames_is_refused_after_30(every_rule: Moved) -> None:
    for index in range(30):
        _counted(every_rule, "10.0.3.1", f"name-{index}")
    refused = every_rule.begin("10.0.3.1", "admin")
    assert refused == TooManyAttempts(60, "address")
    assert isinstance(every_rule.begin("10.0.3.2", "admin"), Attempt)
    every_rule.move(59.5)
    assert every_rule.begin("10.0.3.1", "admin") == TooManyAttempts(1, "address")
    every_rule.move(0.5)
    _counted(every_rule, "10.0.3.1", "admin")


def test_the_longest_wait_of_the_full_rules_is_given(every_rule: Moved) -> None:
    for _ in range(5):
        _counted(every_rule, "10.0.4.1", "admin")
    for index in range(15):
        every_rule.move(1)
        _counted(every_rule, f"10.0.4.{index + 2}", "admin")
    # The pair's window frees at 30 s, the username's at 60 s: now 15 s.
    assert every_rule.begin("10.0.4.1", "admin") == TooManyAttempts(45, "username")


def test_a_success_forgets_its_pairs_failures_in_every_rule(every_rule: Moved) -> None:
    for _ in range(4):
        _counted(every_rule, "10.0.5.1", "admin")
    for index in range(15):
        _counted(every_rule, f"10.0.5.{index + 2}", "admin")
    right = _counted(every_rule, "10.0.5.1", "admin")
    every_rule.limiter.succeeded(right)
    for index in range(5):  # 15 of the username's 20 are left
        _counted(every_rule, f"10.0.6.{index}", "admin")
    assert isinstance(every_rule.begin("10.0.6.9", "admin"), TooManyAttempts)


def test_an_attempt_given_back_counts_in_no_rule(every_rule: Moved) -> None:
    for index in range(29):
        _counted(every_rule, "10.0.7.1", f"name-{index}")
    every_rule.limiter.give_back(_counted(every_rule, "10.0.7.1", "admin"))
    _counted(every_rule, "10.0.7.1", "admin")
    assert every_rule.begin("10.0.7.1", "another") == TooManyAttempts(60, "address")
