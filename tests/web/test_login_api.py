"""``POST /api/auth/login`` under the rate limit, and what a password check costs.

The limiter's clock is moved by hand; the hash work of the two failure paths is compared by
counting the Argon2 checks and inspecting the parameters of the hashes checked, not by timing
them.
"""

from __future__ import annotations

import asyncio
import threading
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import argon2
import httpx
import pytest
from fastapi import FastAPI
from fastapi.testclient import TestClient

from demoshape.client import paths
from demoshape.services import accounts
from demoshape.services.login_limits import LoginLimiter
from demoshape.web.app import create_app
from support.api import settings_for
from support.clocks import Seconds
from support.event_loops import run_apart

PASSWORD = "correct horse battery"


@pytest.fixture
def clock() -> Seconds:
    """The rate limit's clock."""
    return Seconds()


@pytest.fixture
def app(tmp_path: Path, empty_database_url: str, clock: Seconds) -> Iterator[FastAPI]:
    """A started app on each backend whose rate limit runs on ``clock``."""
    application = create_app(settings_for(tmp_path, empty_database_url))
    application.state.context.login_limiter = LoginLimiter(clock=clock)
    with TestClient(application):
        yield application


def _login(app: FastAPI, username: str, password: Any, address: str = "10.0.0.1") -> httpx.Response:
    client = TestClient(app, client=(address, 50000))
    response: httpx.Response = client.post(
        paths.LOGIN, json={"username": username, "password": password}
    )
    return response


def _fail(app: FastAPI, times: int, username: str = "admin") -> None:
    for _ in range(times):
        response = _login(app, username, "wrong")
        assert response.status_code == 401, response.text


class HashChecks:
    """Every password check's hash parameters, and whether the hashing lock was held."""

    def __init__(self) -> None:
        self.calls: list[argon2.Parameters] = []
        self.locked: list[bool] = []
        self.threads: list[str] = []
        self.active = self.peak = 0
        self._lock = threading.Lock()
        self._real = argon2.PasswordHasher.verify

    def verify(self, hasher: argon2.PasswordHasher, stored: str, password: str) -> bool:
        """The real check, watched."""
        with self._lock:
            self.calls.append(argon2.extract_parameters(stored))
            self.locked.append(accounts.PASSWORD_HASHING.locked())
            self.threads.append(threading.current_thread().name)
            self.active += 1
            self.peak = max(self.peak, self.active)
        try:
            return self._real(hasher, stored, password)
        finally:
            with self._lock:
                self.active -= 1


@pytest.fixture
def checks(monkeypatch: pytest.MonkeyPatch, app: FastAPI) -> HashChecks:
    """The real checks, watched (installed after start-up hashed the admin's password)."""
    watched = HashChecks()
    monkeypatch.setattr(
        argon2.PasswordHasher,
        "verify",
        lambda hasher, stored, password: watched.verify(hasher, stored, password),
    )
    return watched


def test_five_wrong_logins_then_429_until_the_window_frees(app: FastAPI, clock: Seconds) -> None:
    _fail(app, 5)
    refused = _login(app, "admin", "wrong")
    assert refused.status_code == 429
    assert refused.headers["content-type"] == "application/problem+json"
    assert refused.headers["Retry-After"] == "30"
    assert refused.headers["X-Request-ID"]
    body = refused.json()
    assert (body["status"], body["title"], body["instance"]) == (
        429,
        "Too many requests",
        paths.LOGIN,
    )
    assert _login(app, "admin", PASSWORD).status_code == 429  # the password is not looked at
    clock.now += 12
    assert _login(app, "admin", "wrong").headers["Retry-After"] == "18"
    clock.now += 18
    signed_in = _login(app, "admin", PASSWORD)
    assert signed_in.status_code == 201, signed_in.text
    assert signed_in.json()["token"]


def test_invalid_input_does_not_count(app: FastAPI) -> None:
    for password in ("", None, "x" * 201):
        for _ in range(3):
            assert _login(app, "admin", password).status_code == 422
    _fail(app, 5)
    assert _login(app, "admin", "wrong").status_code == 429


def test_a_success_answers_201_and_forgets_the_failures(app: FastAPI) -> None:
    _fail(app, 4)
    assert _login(app, "admin", PASSWORD).status_code == 201
    _fail(app, 5)
    assert _login(app, "admin", "wrong").status_code == 429


def test_the_limit_is_per_address_and_username(app: FastAPI) -> None:
    _fail(app, 5)
    assert _login(app, "admin", "wrong").status_code == 429
    assert _login(app, "nobody", "wrong").status_code == 401
    assert _login(app, "admin", PASSWORD, address="10.0.0.2").status_code == 201


def test_an_unknown_user_costs_the_same_hash_as_a_wrong_password(
    app: FastAPI, checks: HashChecks
) -> None:
    known = _login(app, "admin", "wrong")
    known_calls = list(checks.calls)
    unknown = _login(app, "nobody", "wrong")
    unknown_calls = checks.calls[len(known_calls) :]
    assert (known.status_code, unknown.status_code) == (401, 401)
    assert known.json()["detail"] == unknown.json()["detail"]
    assert len(known_calls) == 1
    assert unknown_calls == known_calls
    assert checks.locked == [True, True]


def test_password_hashes_take_turns_on_their_own_thread(app: FastAPI, checks: HashChecks) -> None:
    context = app.state.context
    logins = 4

    async def attempts() -> list[object]:
        return list(
            await asyncio.gather(
                *(
                    accounts.login(context, "10.0.0.9", f"user-{i}", "wrong", 60)
                    for i in range(logins)
                )
            )
        )

    assert run_apart(attempts()) == [None] * logins
    assert len(checks.calls) == logins
    assert checks.peak == 1
    assert all(checks.locked)
    assert set(checks.threads) == {"password-check_0"}


def test_the_openapi_document_describes_401_and_429(app: FastAPI) -> None:
    responses = (
        TestClient(app).get("/openapi.json").json()["paths"][paths.LOGIN]["post"]["responses"]
    )
    assert {"201", "401", "422", "429", "503"} <= set(responses)
    for refused in ("429", "503"):
        assert "Retry-After" in responses[refused]["headers"]
        assert "application/problem+json" in responses[refused]["content"]
