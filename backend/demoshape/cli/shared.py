"""What every command area shares: one-line usage errors, the ``--json`` output, ``--study``.

A bad argument raises :class:`UsageError` (or ``ValueError``) inside :func:`usage_errors`, which
prints ``error: <message>`` on stderr and exits with code 2; anything else is a bug and keeps its
traceback.
"""

from __future__ import annotations

import json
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
StudyNameOption = Annotated[str, typer.Option("--study", help="The study's name.")]
