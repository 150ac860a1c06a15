"""Optimistic concurrency over HTTP: a session's version as its ``ETag``, checked by ``If-Match``.

Every write to a participant advances the session's version. A station that sends the
``ETag`` of the session it shows as ``If-Match`` gets 412 when another station or tab acted
on the participant meanwhile, so two experimenters acting on what they saw can never both
succeed. Without ``If-Match`` (or with ``*``) the write is not conditional. A step or a
correction the session's state refuses anyway (404, 409) is answered so, whatever ``If-Match``
says: a precondition is ignored when the request would fail without it (RFC 9110, 13.2.1).
The quotes of the tag may be left out (``If-Match: 12``), as a hand-typed request often does:
the version is the same.
"""

from __future__ import annotations

from typing import Annotated

from fastapi import Depends, Header, Response

IF_MATCH_PATTERN = r'^(\*|"\d{1,9}"|\d{1,9})$'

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


def tag(response: Response, version: int) -> None:
    """Send the session's ``version`` as the response's ``ETag``."""
    response.headers["ETag"] = etag(version)
