"""A login flood against the app: the password checks never hold a route's thread, a full queue
answers 503 at once, and the per-username and per-address limits answer 429 until their wait,
after which the right password works.

Checks are held on an event (the real Argon2 check runs once it is set); the clocks of the
limiter and of the checks' queue are moved by hand; concurrency is real (the app's own thread
pool, its event loop, the checks' thread), and nothing is timed: a wait on a condition that
never comes fails the test at its bound.
"""

from __future__ import annotations

import asyncio
import threading
from collections.abc import Iterator
from pathlib import Path

import argon2
import httpx
import pytest
from fastapi import FastAPI
from fastapi.testclient import TestClient

from demoshape.client import paths
from demoshape.services.login_limits import LoginLimiter
from demoshape.services.password_checks import PasswordChecks
from demoshape.web.app import create_app
from support.api import TOKEN, settings_for
from support.clocks import Seconds
from support.event_loops import run_apart

PASSWORD = "correct horse battery"
BOUND_S = 30.0  # how long a condition may take to come before the test fails
LONGEST_RETRY_AFTER_S = 60


class Held:
    """Password checks held until :meth:`let_go`; the threads they ran on."""

    def __init__(self) -> None:
        self.go = threading.Event()
        self.started = threading.Semaphore(0)
        self.threads: list[str] = []
        self._real = argon2.PasswordHasher.verify

    def verify(self, hasher: argon2.PasswordHasher, stored: str, password: str) -> bool:
        """The real check, once let go."""
        self.threads.append(threading.current_thread().name)
        self.started.release()
        assert self.go.wait(BOUND_S), "the held check was never let go"
        return self._real(hasher, stored, password)

    def let_go(self) -> None:
        """Let every held check (and every later one) run."""
        self.go.set()


@pytest.fixture
def clocks() -> tuple[Seconds, Seconds]:
    """The rate limit's clock and the checks queue's clock."""
    return Seconds(), Seconds()


@pytest.fixture
def app(
    tmp_path: Path, empty_database_url: str, clocks: tuple[Seconds, Seconds]
) -> Iterator[FastAPI]:
    """A started app on each backend, its limiter and its checks' queue on ``clocks``."""
    application = create_app(settings_for(tmp_path, empty_database_url))
    application.state.context.login_limiter = LoginLimiter(clock=clocks[0])
    application.state.context.password_checks = PasswordChecks(clock=clocks[1])
    with TestClient(application):
        yield application


@pytest.fixture
def held(monkeypatch: pytest.MonkeyPatch, app: FastAPI) -> Iterator[Held]:
    """Checks held until let go (installed after start-up hashed the admin's password)."""
    holding = Held()
    monkeypatch.setattr(
        argon2.PasswordHasher,
        "verify",
        lambda hasher, stored, password: holding.verify(hasher, stored, password),
    )
    try:
        yield holding
    finally:
        holding.let_go()


def _client(app: FastAPI, address: str) -> httpx.AsyncClient:
    transport = httpx.ASGITransport(app=app, client=(address, 50000))
    return httpx.AsyncClient(transport=transport, base_url="http://testserver")


async def _login(app: FastAPI, address: str, username: str, password: str) -> httpx.Response:
    async with _client(app, address) as client:
        return await client.post(paths.LOGIN, json={"username": username, "password": password})


async def _first(tasks: list[asyncio.Task[httpx.Response]], count: int) -> list[httpx.Response]:
    """The first ``count`` answers of ``tasks`` to come in (TimeoutError past the bound)."""
    answers = []
    for answer in asyncio.as_completed(tasks, timeout=BOUND_S):
        answers.append(await answer)
        if len(answers) == count:
            break
    return answers


async def _until_held(app: FastAPI, places: int) -> None:
    async def held() -> None:
        while app.state.context.password_checks.held < places:
            await asyncio.sleep(0)

    await asyncio.wait_for(held(), BOUND_S)


def _retry_after(response: httpx.Response) -> int:
    retry_after = int(response.headers["Retry-After"])
    assert 1 <= retry_after <= LONGEST_RETRY_AFTER_S, response.headers
    return retry_after


def test_a_flood_of_held_checks_leaves_the_routes_their_threads(app: FastAPI, held: Held) -> None:
    # More logins than the app's thread pool has threads (40): were a check to hold a route
    # thread, the logins would take them all and neither the 503s nor GET /api/tokens (a route
    # run in that pool) would answer while the checks are held.
    logins = 60
    capacity = app.state.context.password_checks.capacity

    async def flood() -> tuple[list[httpx.Response], list[httpx.Response], httpx.Response]:
        tasks = [
            asyncio.create_task(_login(app, f"10.1.{i // 250}.{i % 250}", f"user-{i}", "wrong"))
            for i in range(logins)
        ]
        try:
            refused = await _first(tasks, logins - capacity)
            async with _client(app, "10.2.0.1") as client:
                bearer = {"Authorization": f"Bearer {TOKEN}"}
                listed = await asyncio.wait_for(client.get(paths.TOKENS, headers=bearer), BOUND_S)
            assert not held.go.is_set()
        finally:
            held.let_go()
        checked = await asyncio.wait_for(asyncio.gather(*tasks), BOUND_S)
        return refused, [r for r in checked if r.status_code != 503], listed

    refused, checked, listed = run_apart(flood())
    assert listed.status_code == 200, listed.text
    assert {r.status_code for r in refused} == {503}
    assert all(_retry_after(r) for r in refused)
    assert refused[0].headers["content-type"] == "application/problem+json"
    assert refused[0].headers["X-Request-ID"]  # refused before routing, inside the request log
    assert refused[0].json()["status"] == 503
    assert [r.status_code for r in checked] == [401] * capacity
    assert set(held.threads) == {"password-check_0"}


def test_a_check_that_cannot_start_in_time_answers_503_and_does_not_count(
    app: FastAPI, held: Held, clocks: tuple[Seconds, Seconds]
) -> None:
    async def late() -> tuple[httpx.Response, httpx.Response]:
        running = asyncio.create_task(_login(app, "10.3.0.1", "admin", "wrong"))
        assert await asyncio.to_thread(held.started.acquire, timeout=BOUND_S)
        waiting = asyncio.create_task(_login(app, "10.3.0.2", "admin", PASSWORD))
        try:
            await _until_held(app, 2)
            clocks[1].now += 5  # longer than a check may wait to start
        finally:
            held.let_go()
        return await asyncio.wait_for(asyncio.gather(running, waiting), BOUND_S)

    wrong, busy = run_apart(late())
    assert wrong.status_code == 401
    assert busy.status_code == 503, busy.text
    assert _retry_after(busy) <= 2
    for _ in range(5):  # the 503 did not count: 5 more attempts for the pair
        assert run_apart(_login(app, "10.3.0.2", "admin", "wrong")).status_code == 401
    assert run_apart(_login(app, "10.3.0.2", "admin", PASSWORD)).status_code == 429


def test_a_username_tried_from_many_addresses_is_refused_then_the_password_works(
    app: FastAPI, clocks: tuple[Seconds, Seconds]
) -> None:
    for index in range(20):
        wrong = run_apart(_login(app, f"10.4.0.{index}", "admin", "wrong"))
        assert wrong.status_code == 401, wrong.text
    refused = run_apart(_login(app, "10.4.1.1", "admin", PASSWORD))
    assert refused.status_code == 429, refused.text
    assert refused.json()["detail"].startswith("too many wrong logins for this username:")
    clocks[0].now += _retry_after(refused)
    signed_in = run_apart(_login(app, "10.4.1.1", "admin", PASSWORD))
    assert signed_in.status_code == 201, signed_in.text


def test_an_address_trying_many_usernames_is_refused_then_the_password_works(
    app: FastAPI, clocks: tuple[Seconds, Seconds]
) -> None:
    for index in range(30):
        wrong = run_apart(_login(app, "10.5.0.1", f"name-{index}", "wrong"))
        assert wrong.status_code == 401, wrong.text
    refused = run_apart(_login(app, "10.5.0.1", "admin", PASSWORD))
    assert refused.status_code == 429, refused.text
    assert refused.json()["detail"].startswith("too many wrong logins from this address:")
    assert run_apart(_login(app, "10.5.0.2", "admin", PASSWORD)).status_code == 201
    clocks[0].now += _retry_after(refused)
    signed_in = run_apart(_login(app, "10.5.0.1", "admin", PASSWORD))
    assert signed_in.status_code == 201, signed_in.text
