"""Constraints shared by every free-text input."""

from __future__ import annotations

from pydantic import AfterValidator


def _without_nul(value: str) -> str:
    # PostgreSQL's text cannot hold U+0000; refusing it everywhere keeps both databases alike.
    if "\x00" in value:
        raise ValueError("must not contain the NUL character (U+0000)")
    return value


NoNul = AfterValidator(_without_nul)
"""Refuse text holding U+0000: a field error rather than a database error."""
