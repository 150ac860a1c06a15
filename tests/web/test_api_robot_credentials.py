"""Where the robot's password goes: only to the robot addresses the lab configured, only over
``tcps``, and only to a certificate pinned by ``DEMOSHAPE_ROBOT_CERT_SHA256`` when one is.

An experimenter points ``PUT /api/station/robot`` at a listener of their own on loopback
(:class:`robot.capture.Capture`: plain TCP, or TLS with a throwaway self-signed certificate) in
a server whose settings hold the robot's user and password, and the listener must never see
the password, whatever the attach answers. Each test waits until qi's first message reached
the listener (or the station gave up on it), so the absence of the password is no absence of
a connection; the last test is the control: the configured, pinned robot does get it.
"""

from __future__ import annotations

import hashlib
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from functools import partial
from pathlib import Path
from typing import Any

import pytest
from fastapi.testclient import TestClient
from pydantic import SecretStr

from demoshape.client import ApiClient
from demoshape.web.app import create_app
from support.api import AUTH, settings_for
from support.qi_capture import QI_HELLO, Capture, certificate_sha256
from support.simulated_robot import wait_for
from support.tls_relay import self_signed

SECRET = b"s3cret-robot-pw"
SQLITE_ONLY = pytest.mark.parametrize("database_backend", ["sqlite"], indirect=True)
pytestmark = SQLITE_ONLY
ELSEWHERE = "tcps://127.0.0.1:1"
"""A configured robot that is switched off."""


@contextmanager
def station(tmp_path: Path, url: str, **robot: Any) -> Iterator[ApiClient]:
    """The API of a server holding the robot's account, ``robot`` its other robot settings."""
    settings = settings_for(tmp_path, url).model_copy(
        update={"robot_user": "nao", "robot_password": SecretStr(SECRET.decode()), **robot}
    )
    with TestClient(create_app(settings), headers=AUTH) as client:
        api = ApiClient(client)
        try:
            yield api
        finally:
            api.detach_robot()


@pytest.fixture
def plain() -> Iterator[Capture]:
    listener = Capture()
    yield listener
    listener.close()


@pytest.fixture
def impersonator(tmp_path: Path) -> Iterator[tuple[Capture, Path]]:
    """A TLS listener with a self-signed certificate of its own, and that certificate."""
    folder = tmp_path / "impersonator"
    folder.mkdir()
    cert, key = self_signed(folder)
    listener = Capture((cert, key))
    yield listener, cert
    listener.close()


def _until(condition: Callable[[], bool]) -> None:
    wait_for(condition, timeout_s=20)


def test_over_tcp_the_password_is_never_sent_even_to_the_configured_robot(
    tmp_path: Path, empty_database_url: str, plain: Capture
) -> None:
    with station(tmp_path, empty_database_url, robot_url=plain.url) as api:
        _until(lambda: plain.seen(QI_HELLO))  # attached at start-up
        assert api.station_robot()["url"] == plain.url
    assert not plain.seen(SECRET) and not plain.seen(b"nao")


def test_an_address_given_by_the_api_gets_no_password_over_tcp_or_tcps(
    tmp_path: Path,
    empty_database_url: str,
    plain: Capture,
    impersonator: tuple[Capture, Path],
) -> None:
    tls, _ = impersonator
    with station(tmp_path, empty_database_url, robot_url=ELSEWHERE) as api:
        for listener in (plain, tls):
            attached = api.raw.attach_robot(listener.url)
            assert attached.status_code == 200, attached.text  # attached without the account
            _until(partial(listener.seen, QI_HELLO))
    assert not plain.seen(SECRET) and not tls.seen(SECRET)


def test_with_the_list_set_an_address_outside_it_is_422_and_never_reached(
    tmp_path: Path,
    empty_database_url: str,
    plain: Capture,
    impersonator: tuple[Capture, Path],
) -> None:
    tls, _ = impersonator
    allowed = f"{ELSEWHERE}, tcps://localhost:2"
    with station(tmp_path, empty_database_url, robot_allowed=allowed) as api:
        for listener in (plain, tls):
            refused = api.raw.attach_robot(listener.url)
            assert refused.status_code == 422, refused.text
            assert [e["field"] for e in refused.json()["errors"]] == ["url"]
        assert api.station_robot() == {"url": None, "state": None}
        # Listed, whatever its spelling: attached (and nothing answers there).
        assert api.raw.attach_robot("TCPS://LocalHost:2/").status_code == 200
    assert plain.connections == 0 and tls.connections == 0


def test_a_listed_robot_showing_another_certificate_than_the_pinned_gets_no_password(
    tmp_path: Path, empty_database_url: str, impersonator: tuple[Capture, Path]
) -> None:
    tls, _ = impersonator
    pinned = hashlib.sha256(b"the real robot's certificate").hexdigest()
    with station(
        tmp_path, empty_database_url, robot_allowed=tls.url, robot_cert_sha256=pinned
    ) as api:
        assert api.raw.attach_robot(tls.url).status_code == 200
        _until(lambda: tls.handshakes >= 2)  # the station checked, failed, and checked again
        assert api.station_robot()["state"] in ("unavailable", "connecting")
    assert not tls.seen(QI_HELLO)  # qi never connected
    assert not tls.seen(SECRET)


def test_the_configured_and_pinned_robot_gets_the_password(
    tmp_path: Path, empty_database_url: str, impersonator: tuple[Capture, Path]
) -> None:
    """The control: the listener would have seen the password had it been sent."""
    tls, cert = impersonator
    pin = certificate_sha256(cert).hex(":")
    with station(tmp_path, empty_database_url, robot_url=tls.url, robot_cert_sha256=pin):
        _until(lambda: tls.seen(SECRET))
