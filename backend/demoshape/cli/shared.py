"""What every command area shares: usage errors, ``--json``, ``--study``, help texts.

What every command area shares: one-line usage errors, the ``--json`` output, ``--study``,
and help texts made from docstrings without their reST markup.

A bad argument raises :class:`UsageError` (or ``ValueError``) inside :func:`usage_errors`, which
prints ``error: <message>`` on stderr and exits with code 2; anything else is a bug and keeps its
traceback.
"""

from __future__ import annotations

import json
import re
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Annotated, Any

import typer


class UsageError(Exception):
    """A bad argument: reported on one line, exit code 2."""


@contextmanager
def usage_errors() -> Iterator[None]:
    """Report a :class:`UsageError` or ``ValueError`` on one stderr line and exit with code 2."""
    try:
        yield
    except (UsageError, ValueError) as exc:
        typer.echo(f"error: {exc}", err=True)
        raise typer.Exit(code=2) from None


@contextmanager
def study_errors() -> Iterator[None]:
    """The study domain's errors as usage errors (one line on stderr, exit code 2)."""
    from demoshape.study.errors import StudyError

    try:
        yield
    except StudyError as exc:
        raise UsageError(str(exc)) from None


def emit(result: dict[str, Any], as_json: bool, render: Callable[[dict[str, Any]], str]) -> None:
    """Print ``result`` as indented JSON with ``--json``, else as ``render`` writes it."""
    typer.echo(json.dumps(result, indent=2) if as_json else render(result))


JsonOption = Annotated[bool, typer.Option("--json", help="Print JSON on stdout.")]
StudyOption = Annotated[
    str, typer.Option("--study", help="The study's id or name (all digits: an id).")
]

# ``literal`` -> literal; :func:`name` -> name, :class:`~a.B` -> B.
_LITERAL = re.compile(r"``(.+?)``")
_ROLE = re.compile(r":[a-z]+:`(~?)([^`]+)`")


def _role(match: re.Match[str]) -> str:
    target = match.group(2)
    return target.rsplit(".", 1)[-1] if match.group(1) else target


def plain_help(docstring: str | None) -> str:
    """A docstring as ``--help`` shows it: literals and roles as their bare text."""
    return _ROLE.sub(_role, _LITERAL.sub(r"\1", docstring or ""))
