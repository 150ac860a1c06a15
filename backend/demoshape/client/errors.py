"""The client's view of an answer: its body decoded, and a refusal as :class:`ApiError`."""

from __future__ import annotations

from typing import Any

import httpx


def decoded(response: httpx.Response) -> Any:
    """The body by its media type: JSON parsed, text as ``str``, anything else as ``bytes``."""
    media = response.headers.get("content-type", "").split(";")[0].strip()
    if media == "application/json" or media.endswith("+json"):
        return response.json()
    if media.startswith("text/"):
        return response.text
    return response.content


class ApiError(Exception):
    """An answer with another status than the endpoint's success, with its problem+json.

    ``status``, ``title``, ``detail`` and ``errors`` (the offending fields of a 422) come from
    the RFC 9457 body when there is one; ``response`` is the answer itself. The message is one
    line: method, path, status, title, detail and the field errors.
    """

    def __init__(self, response: httpx.Response, expected: int) -> None:
        self.response = response
        self.status = response.status_code
        self.expected = expected
        body = decoded(response) if response.content else None
        self.problem: dict[str, Any] = body if isinstance(body, dict) else {}
        self.title = str(self.problem.get("title") or response.reason_phrase)
        detail = self.problem.get("detail")
        self.detail = None if detail is None else str(detail)
        errors = self.problem.get("errors")
        self.errors: list[dict[str, Any]] = list(errors) if isinstance(errors, list) else []
        super().__init__(self._message())

    def _message(self) -> str:
        request = self.response.request
        text = f"{request.method} {request.url.path} answered {self.status} {self.title}"
        if self.detail is not None:
            text += f": {self.detail}"
        for error in self.errors:
            text += f"; {error.get('field')}: {error.get('message')}"
        if self.detail is None and not self.errors:
            text += f": {self.response.text[:300]}"
        return " ".join(text.split())
