"""A station's queue of throws as the server sees it: each queued throw names the one before it.

A station that cannot reach the server keeps the throws typed meanwhile and sends them later,
in the order typed, each expecting the session's version it was typed against plus one per
throw queued ahead of it. Versions alone cannot tell the k-th throw of a queue from any k
writes of another station, so a refused throw could let a later one be stored after writes it
never saw. Each queued throw therefore also names its predecessor (the Idempotency-Key of the
throw queued before it, or none for the first), and is stored only when that predecessor was:
once one throw of a queue is refused, every later one is refused too. The price: a refusal
ends the queue, so the experimenter re-enters or dismisses each throw after it by hand.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

from demoshape.study.errors import InvalidInputError, PredecessorNotStoredError
from demoshape.study.shapes import DemonstrationRecord


@dataclass(frozen=True)
class QueuedAfter:
    """A throw sent from a station's queue: the Idempotency-Key of the throw queued before it
    for the same participant, or ``None`` when none was queued before it."""

    predecessor: str | None


def check_queued(
    queued: QueuedAfter,
    key: str | None,
    expected_version: int | None,
    stored: Iterable[DemonstrationRecord],
) -> None:
    """Refuse a queued throw that cannot be placed, or whose predecessor is not ``stored``.

    A queued throw carries its own ``key`` (which the throw after it names) and the session's
    version it expects (``If-Match``), so that none is stored after a write it did not see.
    """
    if key is None:
        raise InvalidInputError(
            "Idempotency-Key", "a queued throw carries its own key, which the next one names"
        )
    if expected_version is None:
        raise InvalidInputError(
            "If-Match", "a queued throw carries the session's version it was typed against"
        )
    predecessor = queued.predecessor
    if predecessor is not None and all(d.idempotency_key != predecessor for d in stored):
        raise PredecessorNotStoredError(predecessor)
