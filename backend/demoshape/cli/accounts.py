"""Accounts and API tokens: ``user add|list|passwd|remove`` and ``token create|list|revoke``.

Each works on the database ``DATABASE_URL`` names (migrating it first). A password is asked
for twice on a terminal, or read as the first line of stdin otherwise (scripts, tests); it
needs at least 12 characters. A bad argument, an unknown user or token, a taken name or the
removal of the last admin is a usage error (one line on stderr, exit code 2).
"""

from __future__ import annotations

import getpass
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from datetime import datetime
from typing import TYPE_CHECKING, Annotated

import typer

from demoshape.cli.shared import JsonOption, UsageError, emit, study_errors, usage_errors

if TYPE_CHECKING:
    from demoshape.services.context import ServiceContext

UserArgument = Annotated[str, typer.Argument(help="The account's username.")]


@contextmanager
def _context() -> Iterator[ServiceContext]:
    """The services on ``DATABASE_URL``, its errors as usage errors."""
    from demoshape.services.context import open_context
    from demoshape.settings import Settings

    with usage_errors(), study_errors(), open_context(Settings()) as context:
        yield context


def _read_password() -> str:
    # Its length is checked by the services (at least 12 characters).
    if not sys.stdin.isatty():
        return sys.stdin.readline().rstrip("\r\n")
    password = getpass.getpass("Password: ")
    if getpass.getpass("Password (again): ") != password:
        raise UsageError("the two passwords differ")
    return password


def _when(moment: datetime | None) -> str | None:
    return None if moment is None else moment.isoformat()


def user_add(
    username: UserArgument,
    admin: Annotated[bool, typer.Option("--admin", help="An admin, not an experimenter.")] = False,
) -> None:
    """Add an account (an experimenter unless ``--admin``), asking for its password."""
    from demoshape.services import users
    from demoshape.study.text import hidden_character

    with usage_errors():
        if not username.strip() or len(username.strip()) > 80:
            raise UsageError("a username has 1 to 80 characters")
        hidden = hidden_character(username)
        if hidden is not None:
            raise UsageError(
                f"a username must not contain U+{ord(hidden):04X} "
                "(a bidirectional control or zero-width character)"
            )
        password = _read_password()
    with _context() as context:
        info = users.add(context, username.strip(), password, "admin" if admin else "experimenter")
    typer.echo(f"added the {info.role} {info.username!r}")


def user_list(as_json: JsonOption = False) -> None:
    """Every account with its role (never a password)."""
    from demoshape.services import users

    with _context() as context:
        listed = [
            {"id": u.id, "username": u.username, "role": u.role, "created_at": _when(u.created_at)}
            for u in users.listed(context)
        ]
    emit(
        {"users": listed},
        as_json,
        lambda r: "\n".join(f"{u['username']}\t{u['role']}\t{u['created_at']}" for u in r["users"]),
    )


def user_passwd(username: UserArgument) -> None:
    """Give an account a new password (asked for as by ``user add``) and revoke its tokens."""
    from demoshape.services import users

    with usage_errors():
        password = _read_password()
    with _context() as context:
        revoked = users.change_password(context, username, password)
    typer.echo(f"changed the password of {username!r} and revoked its {revoked} token(s)")


def user_remove(username: UserArgument) -> None:
    """Remove an account and revoke its tokens (never the last admin)."""
    from demoshape.services import users

    with _context() as context:
        revoked = users.remove(context, username)
    typer.echo(f"removed {username!r} and revoked its {revoked} token(s)")


def token_create(
    name: Annotated[str, typer.Argument(help="What the token is for, e.g. 'analysis-script'.")],
    user: Annotated[
        str | None, typer.Option("--user", help="Whose token it is (default: the admin).")
    ] = None,
    expires_in: Annotated[
        int | None, typer.Option("--expires-in", help="Seconds until it expires (default: never).")
    ] = None,
) -> None:
    """Issue a named API token on ``DATABASE_URL`` and print it (shown only once)."""
    from demoshape.services import tokens

    with usage_errors():
        if not name.strip() or len(name.strip()) > 120:
            raise UsageError("a token's name has 1 to 120 characters")
        if expires_in is not None and not 0 < expires_in <= tokens.MAX_EXPIRY_S:
            raise UsageError(f"--expires-in must be between 1 and {tokens.MAX_EXPIRY_S} seconds")
    with _context() as context:
        issued = tokens.mint_for(context, user, name.strip(), expires_in)
    typer.echo(issued.token)


def token_list(as_json: JsonOption = False) -> None:
    """Every API token: id, name, user, created and expires (never its value)."""
    from demoshape.services import tokens

    with _context() as context:
        listed = [
            {
                "id": t.id,
                "name": t.name,
                "user": t.user,
                "created_at": _when(t.created_at),
                "expires_at": _when(t.expires_at),
            }
            for t in tokens.listed(context)
        ]
    emit(
        {"tokens": listed},
        as_json,
        lambda r: "\n".join(
            f"{t['id']}\t{t['name']}\t{t['user']}\t{t['created_at']}\t{t['expires_at'] or 'never'}"
            for t in r["tokens"]
        ),
    )


def token_revoke(token_id: Annotated[int, typer.Argument(help="The token's id.")]) -> None:
    """Revoke an API token at once."""
    from demoshape.services import tokens

    with usage_errors():
        if not 0 < token_id < 2**31:
            raise UsageError(f"there is no token {token_id}")
    with _context() as context:
        tokens.revoke(context, token_id)
    typer.echo(f"revoked token {token_id}")
