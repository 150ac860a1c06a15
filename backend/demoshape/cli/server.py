"""The server: ``serve``, ``backup`` and ``restore``.

Each works on the database ``DATABASE_URL`` names; a backup or restore that cannot go ahead
is a usage error (one line on stderr, exit code 2).
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Annotated

import typer

from demoshape.cli.shared import JsonOption, UsageError, emit, usage_errors

MIN_API_TOKEN_LENGTH = 32


def _check_secrets() -> None:
    # Read from the environment itself: nothing (settings, database) is loaded before this.
    # Empty means unset, as for the settings.
    from demoshape.settings import MIN_PASSWORD_LENGTH

    token = os.environ.get("DEMOSHAPE_API_TOKEN")
    if token and len(token) < MIN_API_TOKEN_LENGTH:
        raise UsageError(
            f"DEMOSHAPE_API_TOKEN has {len(token)} characters: it needs at least "
            f"{MIN_API_TOKEN_LENGTH}, e.g. python3 -c 'import secrets;print(secrets.token_hex(32))'"
        )
    password = os.environ.get("DEMOSHAPE_ADMIN_PASSWORD")
    if password and len(password) < MIN_PASSWORD_LENGTH:
        raise UsageError(
            f"DEMOSHAPE_ADMIN_PASSWORD has {len(password)} characters: a password needs at "
            f"least {MIN_PASSWORD_LENGTH}"
        )


def serve(
    host: Annotated[str, typer.Option("--host", help="Interface to listen on.")] = "127.0.0.1",
    port: Annotated[int, typer.Option("--port", help="TCP port.")] = 8000,
    ssl_certfile: Annotated[
        Path | None, typer.Option("--ssl-certfile", help="TLS certificate (PEM): serve HTTPS.")
    ] = None,
    ssl_keyfile: Annotated[
        Path | None, typer.Option("--ssl-keyfile", help="The certificate's private key (PEM).")
    ] = None,
    workers: Annotated[
        int,
        typer.Option("--workers", help="Server processes (above 1: PostgreSQL only)."),
    ] = 1,
) -> None:
    """Run the study server (API, pages) on ``DATABASE_URL``, migrating it first.

    With ``--ssl-certfile`` and ``--ssl-keyfile`` (both or neither) it serves HTTPS. With
    ``--workers K`` (PostgreSQL) the start-up runs once and K processes serve. A
    ``DEMOSHAPE_API_TOKEN`` shorter than 32 characters, or ``DEMOSHAPE_ADMIN_PASSWORD`` shorter
    than 12, is refused before anything else runs.
    """
    with usage_errors():
        _check_secrets()
    from demoshape.web.server import serve as run_server

    with usage_errors():
        if not 0 < port < 65536:
            raise UsageError("--port must be between 1 and 65535")
        if (ssl_certfile is None) != (ssl_keyfile is None):
            raise UsageError("--ssl-certfile and --ssl-keyfile go together: give both or neither")
        for option, file in (("--ssl-certfile", ssl_certfile), ("--ssl-keyfile", ssl_keyfile)):
            if file is not None and not file.is_file():
                raise UsageError(f"{option}: {file} is not a file")
        _check_workers(workers)
        _check_robot_url()
        _check_schema()
    run_server(host, port, ssl_certfile, ssl_keyfile, workers)


def _check_robot_url() -> None:
    """Refuse a ``DEMOSHAPE_ROBOT_URL`` or a ``DEMOSHAPE_ROBOT_ALLOWED`` address that is no
    robot's address before anything starts."""
    from demoshape.settings import Settings
    from demoshape.station.attachment import checked_settings
    from demoshape.study.errors import InvalidInputError

    try:
        checked_settings(Settings())
    except InvalidInputError as exc:
        raise UsageError(exc.message) from None


def _check_schema() -> None:
    """Refuse, writing nothing, a database that a newer release has migrated."""
    from demoshape.services.backups import refuse_newer_schema
    from demoshape.settings import Settings

    refuse_newer_schema(Settings())  # a SchemaTooNewError is a ValueError: one line, exit 2


def _check_workers(workers: int) -> None:
    from demoshape.services.startup import workers_refusal
    from demoshape.settings import Settings

    refusal = workers_refusal(Settings(), workers)
    if refusal is not None:
        raise UsageError(refusal)


@contextmanager
def _backup_errors() -> Iterator[None]:
    """A backup or restore that cannot go ahead as a usage error (exit code 2)."""
    from demoshape.services.backups import BackupError

    try:
        yield
    except BackupError as exc:
        raise UsageError(str(exc)) from None


def _studies(count: int) -> str:
    return f"{count} {'study' if count == 1 else 'studies'}"


def backup(
    to: Annotated[Path, typer.Option("--to", help="The backup file (replaced atomically).")],
    as_json: JsonOption = False,
) -> None:
    """Back up ``DATABASE_URL``: SQLite's online backup, or pg_dump's custom format.

    Safe while the server runs.
    """
    from demoshape.services.backups import back_up
    from demoshape.settings import Settings

    with usage_errors(), _backup_errors():
        result = back_up(Settings(), to)
    emit(
        result.as_dict(),
        as_json,
        lambda r: f"backed up {_studies(r['studies'])} ({r['database']}) to {r['file']}",
    )


def restore(
    file: Annotated[Path, typer.Argument(help="A file written by 'demoshape backup'.")],
    force: Annotated[
        bool, typer.Option("--force", help="Replace a database that already holds studies.")
    ] = False,
    as_json: JsonOption = False,
) -> None:
    """Replace ``DATABASE_URL`` with a backup (checked first), then migrate it to head.

    Stop the server first.
    """
    from demoshape.services.backups import restore as run_restore
    from demoshape.settings import Settings

    with usage_errors(), _backup_errors():
        result = run_restore(Settings(), file, force=force)
    emit(
        result.as_dict(),
        as_json,
        lambda r: (
            f"restored {_studies(r['studies'])} ({r['database']}) from {r['file']}"
            + (f", replacing {r['replaced_studies']}" if r.get("replaced_studies") else "")
            + (
                f"; the unreadable database is kept at {r['moved_aside']}"
                if "moved_aside" in r
                else ""
            )
        ),
    )
