"""Request and response bodies of sign-in and the API tokens."""

from __future__ import annotations

from datetime import datetime
from typing import Annotated

from pydantic import BaseModel, ConfigDict, Field

from demoshape.services.tokens import MAX_EXPIRY_S
from demoshape.study.text import NoNul, PlainText
from demoshape.web.json_types import Whole


class LoginIn(BaseModel):
    """Experimenter credentials."""

    model_config = ConfigDict(extra="forbid")

    # Looked up, never stored or shown: a name refused at creation simply finds no account.
    username: Annotated[str, Field(strict=True, min_length=1, max_length=80), NoNul]
    password: Annotated[str, Field(strict=True, min_length=1, max_length=200), NoNul]


class TokenIn(BaseModel):
    """A name for a new API token, and optionally its lifetime in seconds (default: that of
    the token the request is sent with; capped as ``POST /api/tokens`` says)."""

    model_config = ConfigDict(extra="forbid")

    name: Annotated[str, Field(strict=True, min_length=1, max_length=120), PlainText]
    expires_in_s: Annotated[int, Field(strict=True, ge=1, le=MAX_EXPIRY_S), Whole] | None = None


class TokenOut(BaseModel):
    """A new API token; its value is shown only now. ``expires_at`` null: it never expires."""

    id: int
    token: str
    name: str
    expires_at: datetime | None


class TokenInfoOut(BaseModel):
    """An API token as listed: never its value. ``user`` null: issued before there were users
    (it speaks for the first admin)."""

    id: int
    name: str
    user: str | None
    created_at: datetime
    expires_at: datetime | None
