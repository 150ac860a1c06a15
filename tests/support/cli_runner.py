"""The ``demoshape`` command run in-process for the tests: exit code, stdout and stderr apart."""

from __future__ import annotations

from typer.testing import CliRunner

from demoshape.cli import app

_runner = CliRunner()


def run(*args: str, stdin: str | None = None) -> tuple[int, str, str]:
    """Run ``demoshape ARGS`` (with ``stdin`` as its input); its exit code, stdout, stderr."""
    result = _runner.invoke(app, list(args), input=stdin)
    return result.exit_code, result.stdout, result.stderr
