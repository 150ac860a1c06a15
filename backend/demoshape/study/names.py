"""Study names: what a name may be, and the default a study made without one gets.

An all-digit value is a study's id wherever a study is named (the command line's ``--study``),
so a name may not be all digits. Names are unique; a study made without a name takes its
protocol's name, numbered (``"paper-ballthrow (2)"``) when that is taken.
"""

from __future__ import annotations

from collections.abc import Collection

from demoshape.study.errors import InvalidInputError

MAX_LENGTH = 200


def is_id(value: str) -> bool:
    """Whether ``value`` names a study by its id (all ASCII digits)."""
    return value.isascii() and value.isdigit()


def checked_name(value: str, field: str = "name") -> str:
    """``value`` without surrounding spaces; InvalidInputError (on ``field``) when it is empty,
    all digits or too long."""
    name = value.strip()
    if not name:
        raise InvalidInputError(field, "a study's name may not be empty")
    if is_id(name):
        raise InvalidInputError(
            field, f"a study's name may not be all digits ({name!r} would read as an id)"
        )
    if len(name) > MAX_LENGTH:
        raise InvalidInputError(field, f"a study's name has at most {MAX_LENGTH} characters")
    return name


def default_name(base: str, taken: Collection[str]) -> str:
    """``base``, or ``"base (n)"`` with the smallest n >= 2 that no study has (``base``
    shortened when the number would take the name over the length limit)."""
    if base not in taken:
        return base
    number = 2
    while _numbered(base, number) in taken:
        number += 1
    return _numbered(base, number)


def _numbered(base: str, number: int) -> str:
    suffix = f" ({number})"
    return base[: MAX_LENGTH - len(suffix)].rstrip() + suffix
