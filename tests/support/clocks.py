"""Clocks that move only when a test says so: inject them, never sleep."""

from __future__ import annotations

from datetime import UTC, datetime, timedelta


class Clock:
    """A UTC wall clock for the service context (``clock.advance(299)``)."""

    def __init__(self, start: datetime = datetime(2026, 5, 4, 9, 0, tzinfo=UTC)) -> None:
        self.now = start

    def __call__(self) -> datetime:
        return self.now

    def advance(self, seconds: float) -> None:
        """Move the clock by ``seconds`` (negative: a step back, as a wall clock may take)."""
        self.now += timedelta(seconds=seconds)


class Seconds:
    """Monotonic seconds, as the login rate limit reads them; set ``now`` to move them."""

    def __init__(self) -> None:
        self.now = 1000.0

    def __call__(self) -> float:
        return self.now
