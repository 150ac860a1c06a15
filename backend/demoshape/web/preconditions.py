"""Optimistic concurrency over HTTP: a session's version as its ``ETag``, checked by ``If-Match``.

The design and its trade-offs: ``docs/design/web-preconditions.md``.
"""

from __future__ import annotations

from typing import Annotated

from fastapi import Depends, Header, Response

from demoshape.study.queue import QueuedAfter
from demoshape.web.problems import PREDECESSOR_NOT_STORED

IF_MATCH_PATTERN = r'^(\*|"\d{1,9}"|\d{1,9})$'
NO_PREDECESSOR = "none"

IfMatchHeader = Annotated[
    str | None,
    Header(
        alias="If-Match",
        pattern=IF_MATCH_PATTERN,
        description='The session\'s ETag as shown (e.g. "12", or 12 without its quotes), or '
        "* for any version.",
    ),
]


def etag(version: int) -> str:
    """The strong entity tag of a session at ``version``."""
    return f'"{version}"'


async def expected_version(if_match: IfMatchHeader = None) -> int | None:
    """The version ``If-Match`` names, or ``None`` when the write is unconditional.

    ``async`` only so that FastAPI runs it on the event loop: a plain function dependency
    costs a hop to a worker thread and back on every write.
    """
    if if_match is None or if_match == "*":
        return None
    return int(if_match.strip('"'))


ExpectedVersion = Annotated[int | None, Depends(expected_version)]

QueuePredecessorHeader = Annotated[
    str | None,
    Header(
        alias="Queue-Predecessor",
        min_length=1,
        max_length=200,
        pattern=r"^[\x21-\x7e]+$",
        description="Sent by a station's queue: the Idempotency-Key of the throw queued before "
        "this one for the same participant, or none when none was. The throw is stored only "
        f"when that one was (else 409, type {PREDECESSOR_NOT_STORED}). Independent of "
        "Idempotency-Key and If-Match, which a station sends with every queued throw (so that "
        "none is stored twice or after a write it did not see). An empty value names "
        "nothing: 422.",
    ),
]


async def queued_after(queue_predecessor: QueuePredecessorHeader = None) -> QueuedAfter | None:
    """Where ``Queue-Predecessor`` places the throw in its station's queue; ``None`` when the
    throw was not sent from a queue (``async`` for the reason :func:`expected_version` is)."""
    if queue_predecessor is None:
        return None
    return QueuedAfter(None if queue_predecessor == NO_PREDECESSOR else queue_predecessor)


QueuePlace = Annotated[QueuedAfter | None, Depends(queued_after)]


def tag(response: Response, version: int) -> None:
    """Send the session's ``version`` as the response's ``ETag``."""
    response.headers["ETag"] = etag(version)
