"""The login rate limit's rule, on a clock moved by hand."""

from __future__ import annotations

from clocks import Seconds
from demoshape.services.login_limits import Attempt, LoginLimiter, TooManyAttempts


def _limiter(clock: Seconds, **options: int) -> LoginLimiter:
    return LoginLimiter(max_failures=5, window_s=30.0, clock=clock, **options)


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
