"""Optimistic concurrency over HTTP: a session's version as its ``ETag``, checked by ``If-Match``.

Every write to a participant advances the session's version, and so does a step that a time
limit ends with nobody writing (see :mod:`demoshape.study.snapshot`). A station that sends the
``ETag`` of the session it shows as ``If-Match`` gets 412 when another station or tab acted
on the participant meanwhile, or the time moved it to another step, so two experimenters
acting on what they saw can never both succeed, nor a throw typed during familiarisation land
in the block. Without ``If-Match`` (or with ``*``) the write is not conditional. A step or a
correction the session's state refuses anyway (404, 409) is answered so, whatever ``If-Match``
says: a precondition is ignored when the request would fail without it (RFC 9110, 13.2.1).
The quotes of the tag may be left out (``If-Match: 12``), as a hand-typed request often does:
the version is the same.

A throw sent from a station's queue also names the throw queued before it
(``Queue-Predecessor``: its ``Idempotency-Key``, or ``none``), and is refused (409) unless
that one was stored (:mod:`demoshape.study.queue`). Without the header a throw is not
placed in any queue, as a script sends it.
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
