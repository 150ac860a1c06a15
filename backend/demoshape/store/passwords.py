"""Password hashes: Argon2id (argon2-cffi) at OWASP's parameters, in the library's encoded form.

Argon2id rather than scrypt at N=2^17, r=8, p=1 (OWASP's other choice): at OWASP's m=19 MiB,
t=2, p=1 a check takes 19 MiB and 60 ms of one core on the lab machine measured, where that
scrypt takes 128 MiB and 490-770 ms (``benchmarks/password_hash.py``, docs/benchmarks.md).
Logins take turns on one lock (:mod:`demoshape.services.accounts`), so the memory is that of
one hash at a time either way, but the time is what a queue of concurrent logins waits: about
ten times shorter, and about what the scrypt at N=2^14 of earlier versions cost. The price is
a dependency with a C extension (wheels for the usual platforms).

The encoded form (``$argon2id$v=19$m=19456,t=2,p=1$<salt>$<hash>``) carries its parameters,
so a hash made with other parameters, or the ``scrypt$<salt>$<hash>`` form of earlier versions
(scrypt at N=2^14), still verifies and :meth:`PasswordHashing.needs_rehash` says it is to be
re-hashed at the next successful login. ``minimal`` is the cheapest Argon2id, for test suites
only (``DEMOSHAPE_PASSWORD_HASH_COST``).
"""

from __future__ import annotations

import hashlib
import hmac
from functools import cached_property
from typing import Literal

from argon2 import PasswordHasher
from argon2.exceptions import InvalidHashError, VerificationError

from demoshape.settings import MIN_PASSWORD_LENGTH

Cost = Literal["owasp", "minimal"]
# (time cost, memory in KiB, parallelism): OWASP's m=19 MiB, t=2, p=1, and the least allowed.
_PARAMETERS: dict[str, tuple[int, int, int]] = {"owasp": (2, 19 * 1024, 1), "minimal": (1, 8, 1)}
_LEGACY_SCRYPT = {"n": 2**14, "r": 8, "p": 1}


def check_new_password(password: str) -> str:
    """``password`` if it is long enough for a new password; ``ValueError`` otherwise."""
    if len(password) < MIN_PASSWORD_LENGTH:
        raise ValueError(f"a password needs at least {MIN_PASSWORD_LENGTH} characters")
    return password


def _legacy_matches(password: str, stored: str) -> bool:
    _scheme, salt, expected = stored.split("$")
    digest = hashlib.scrypt(password.encode(), salt=bytes.fromhex(salt), **_LEGACY_SCRYPT)
    return hmac.compare_digest(digest.hex(), expected)


class PasswordHashing:
    """Hashes and checks passwords at one cost (``owasp`` unless a test suite says otherwise)."""

    def __init__(self, cost: Cost = "owasp") -> None:
        self.cost = cost
        time_cost, memory_cost, parallelism = _PARAMETERS[cost]
        self._hasher = PasswordHasher(time_cost, memory_cost, parallelism)

    def hash(self, password: str) -> str:
        """A salted Argon2id hash of ``password`` in the encoded form (parameters included)."""
        return self._hasher.hash(password)

    @cached_property
    def _dummy(self) -> str:
        # What an unknown username is checked against: the same parameters, so the same work.
        return self._hasher.hash("an account that does not exist")

    def matches(self, password: str, stored: str | None) -> bool:
        """Whether ``password`` is the one ``stored`` hashes (``None``: no such account, and
        the same work is done all the same)."""
        if stored is not None and stored.startswith("scrypt$"):
            return _legacy_matches(password, stored)
        try:
            return self._hasher.verify(self._dummy if stored is None else stored, password) and (
                stored is not None
            )
        except (VerificationError, InvalidHashError):
            return False

    def needs_rehash(self, stored: str) -> bool:
        """Whether ``stored`` was made with other parameters (or the old scrypt form)."""
        if not stored.startswith("$argon2"):
            return True
        try:
            return self._hasher.check_needs_rehash(stored)
        except InvalidHashError:
            return True
