"""qi sessions made quietly, and the client authenticator NAOqi 2.9 asks for.

libqi logs to stdout, and its first session warns there that no qi application exists; that
would corrupt a command's ``--json`` output, so the log is silenced before the first session
(the price: libqi's own diagnostics are lost; the adapter reports failures itself).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, TypeVar

import qi

qi.logging.setLevel(qi.logging.SILENT)

F = TypeVar("F", bound=Callable[..., Any])


def qi_method(name: str, returns: Any, params: tuple[Any, ...]) -> Callable[[F], F]:
    """``qi.bind``: expose the method as ``name`` with qi's types, keeping its Python type."""
    binder: Callable[[F], F] = qi.bind(returns, params, methodName=name)
    return binder


@dataclass(frozen=True)
class Credentials:
    """A robot account (NAOqi 2.9: the robot's user and password); the password is not shown."""

    user: str
    password: str = field(repr=False)


class _Authenticator:
    """What libqi asks at each connection: the user, and the password as its token."""

    def __init__(self, credentials: Credentials) -> None:
        self._credentials = credentials

    @qi_method("initialAuthData", qi.Dynamic, ())
    def initial_auth_data(self) -> dict[str, str]:
        return {"user": self._credentials.user, "token": self._credentials.password}


class _AuthenticatorFactory:
    def __init__(self, credentials: Credentials) -> None:
        self._credentials = credentials

    @qi_method("newAuthenticator", qi.Object, ())
    def new_authenticator(self) -> _Authenticator:
        return _Authenticator(self._credentials)


def new_session(credentials: Credentials | None = None) -> Any:
    """A qi session (libqi's log silenced) that authenticates with ``credentials`` if given."""
    session = qi.Session()
    if credentials is not None:
        session.setClientAuthenticatorFactory(_AuthenticatorFactory(credentials))
    return session
