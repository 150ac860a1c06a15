"""The base of every request body: a field the API does not declare is refused, not ignored.

A misspelt or stale field (``lateral_ofset_m``) is then a 422 naming it rather than a value
silently lost; the price is that a client may send only what this server's document declares.
"""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict


class RequestBody(BaseModel):
    """A request body (or a part of one): unknown fields are refused."""

    model_config = ConfigDict(extra="forbid")
