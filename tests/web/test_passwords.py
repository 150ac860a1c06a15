"""Password hashes: Argon2id at OWASP's parameters by default, an older hash (the scrypt form,
or Argon2id with other parameters) upgraded at the next successful login, and a
DEMOSHAPE_ADMIN_PASSWORD that no longer matches reported at start-up."""

from __future__ import annotations

import hashlib
import secrets
from collections.abc import Callable
from pathlib import Path

import argon2
import pytest
from fastapi import FastAPI
from fastapi.testclient import TestClient

from demoshape.client import ApiClient
from demoshape.services import users
from demoshape.store import accounts
from demoshape.store.passwords import PasswordHashing
from demoshape.web.app import create_app
from support.api import settings_for

PASSWORD = "a long enough password"


def _old_scrypt_form(password: str) -> str:
    salt = secrets.token_bytes(16)
    digest = hashlib.scrypt(password.encode(), salt=salt, n=2**14, r=8, p=1)
    return f"scrypt${salt.hex()}${digest.hex()}"


def _stored_hash(app: FastAPI, username: str) -> str:
    with app.state.context.database.reading() as session:
        credentials = accounts.credentials_of(session, username)
    assert credentials is not None
    return credentials.password_hash


def test_the_default_cost_is_owasps_argon2id() -> None:
    stored = PasswordHashing().hash(PASSWORD)
    parameters = argon2.extract_parameters(stored)
    assert stored.startswith("$argon2id$")
    assert (parameters.memory_cost, parameters.time_cost, parameters.parallelism) == (
        19 * 1024,
        2,
        1,
    )
    assert PasswordHashing().matches(PASSWORD, stored)
    assert not PasswordHashing().matches(PASSWORD + "!", stored)
    assert not PasswordHashing().matches(PASSWORD, None)
    assert PasswordHashing("minimal").needs_rehash(stored)


@pytest.mark.parametrize(
    "older",
    [_old_scrypt_form, argon2.PasswordHasher(time_cost=1, memory_cost=64).hash],
    ids=["scrypt-form", "older-argon2-parameters"],
)
def test_an_older_hash_is_upgraded_at_the_next_login(
    client: TestClient, older: Callable[[str], str]
) -> None:
    app: FastAPI = client.app
    context = app.state.context
    users.add(context, "ella", PASSWORD, "experimenter")
    with context.database.writing() as session:
        user_id = accounts.find_user(session, "ella").id
        accounts.replace_hash(session, user_id, None, older(PASSWORD))
    before = _stored_hash(app, "ella")
    api = ApiClient(client)
    assert api.raw.login("ella", "a wrong password!").status_code == 401
    assert _stored_hash(app, "ella") == before  # a wrong password changes nothing
    assert api.raw.login("ella", PASSWORD).status_code == 201
    upgraded = _stored_hash(app, "ella")
    assert upgraded != before
    assert not context.passwords.needs_rehash(upgraded)
    assert api.raw.login("ella", PASSWORD).status_code == 201
    assert _stored_hash(app, "ella") == upgraded  # hashed once, not at every login


def test_a_changed_admin_password_is_reported_at_start(
    tmp_path: Path, empty_database_url: str, capsys: pytest.CaptureFixture[str]
) -> None:
    settings = settings_for(tmp_path, empty_database_url)
    with TestClient(create_app(settings)):
        pass
    with TestClient(create_app(settings)):
        pass
    assert "warning" not in capsys.readouterr().out
    changed = settings.model_copy(update={"admin_password": "another long password"})
    with TestClient(create_app(changed)) as client:
        assert ApiClient(client).raw.login("admin", "another long password").status_code == 401
    warnings = [line for line in capsys.readouterr().out.splitlines() if "warning" in line]
    assert warnings == [
        "demoshape: warning: DEMOSHAPE_ADMIN_PASSWORD is not the password of 'admin' (it is "
        "read only on the first run): to change it, run 'demoshape user passwd admin'"
    ]
