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

from demoshape.study.errors import PredecessorNotStoredError
from demoshape.study.shapes import DemonstrationRecord


@dataclass(frozen=True)
class QueuedAfter:
    """A throw sent from a station's queue: the Idempotency-Key of the throw queued before it
    for the same participant, or ``None`` when none was queued before it."""

    predecessor: str | None


def check_queued(queued: QueuedAfter, stored: Iterable[DemonstrationRecord]) -> None:
    """Refuse a queued throw whose predecessor is not among the participant's ``stored`` ones.

    Only the order is checked here: the station also sends each queued throw with its own
    Idempotency-Key (which the throw after it names) and the version it was typed against
    (If-Match, checked as for any write), so that none is stored twice or after a write it did
    not see. A throw sent without a key cannot be named by the next one, which is refused.
    """
    predecessor = queued.predecessor
    if predecessor is not None and all(d.idempotency_key != predecessor for d in stored):
        raise PredecessorNotStoredError(predecessor)
