"""Tokens expire and are revoked: login tokens after DEMOSHAPE_LOGIN_TOKEN_TTL_S, tokens minted
through the API with the token that minted them (an admin's as asked, at most
DEMOSHAPE_MAX_TOKEN_TTL_S), logout at once; a dead token answers 401 on every route, with no
cache in the way.

The service context's clock is moved by hand instead of waiting.
"""

from __future__ import annotations

from collections.abc import Iterator
from datetime import datetime, timedelta
from pathlib import Path

import pytest
from fastapi.testclient import TestClient

from demoshape.client import ApiClient, bearer, paths
from demoshape.services import accounts, tokens, users
from demoshape.store.types import utc_now
from demoshape.study.errors import StateConflictError
from demoshape.web.app import create_app
from support.api import AUTH, settings_for
from support.clocks import Clock

PASSWORD = "a long enough password"
TTL_S = 600


@pytest.fixture
def clock() -> Clock:
    """The service context's clock."""
    return Clock(utc_now())


@pytest.fixture
def client(tmp_path: Path, empty_database_url: str, clock: Clock) -> Iterator[TestClient]:
    """An app on each backend with login tokens valid for ``TTL_S`` on ``clock``."""
    settings = settings_for(tmp_path, empty_database_url)
    settings = settings.model_copy(update={"login_token_ttl_s": TTL_S})
    app = create_app(settings)
    app.state.context.clock = clock
    with TestClient(app, headers=AUTH) as test_client:
        users.add(app.state.context, "ella", PASSWORD, "experimenter")
        yield test_client


def _as(client: TestClient, token: str) -> ApiClient:
    return ApiClient(client, headers=bearer(token))


def _refused_everywhere(client: TestClient, token: str, study_id: int) -> None:
    caller = _as(client, token)
    for answer in (
        caller.raw.studies(),
        caller.raw.study(study_id),
        caller.raw.participants(study_id),
        caller.raw.export(study_id),
        caller.raw.tokens(),
        caller.raw.health_details(),
        caller.raw.logout(),
    ):
        assert answer.status_code == 401, answer.request.url
        assert answer.headers["content-type"] == "application/problem+json"


def test_a_login_token_expires_after_the_ttl(
    client: TestClient, clock: Clock, study_id: int
) -> None:
    issued = ApiClient(client).login("ella", PASSWORD)
    expires = datetime.fromisoformat(issued["expires_at"])
    assert expires == clock.now + timedelta(seconds=TTL_S)
    ella = _as(client, issued["token"])
    assert ella.raw.participants(study_id).status_code == 200  # warms every cache it can
    clock.advance(TTL_S - 1)
    assert ella.raw.participants(study_id).status_code == 200
    clock.advance(1)
    _refused_everywhere(client, issued["token"], study_id)


def test_a_token_minted_with_a_sign_in_expires_with_it(
    client: TestClient, clock: Clock, study_id: int
) -> None:
    login = ApiClient(client).login("ella", PASSWORD)
    signed_in = datetime.fromisoformat(login["expires_at"])
    ella = _as(client, login["token"])
    default = ella.create_token("analysis")
    longer = ella.create_token("nightly export", expires_in_s=30 * 24 * 3600)
    short = ella.create_token("one export", expires_in_s=60)
    assert datetime.fromisoformat(default["expires_at"]) == signed_in
    assert datetime.fromisoformat(longer["expires_at"]) == signed_in  # capped
    assert datetime.fromisoformat(short["expires_at"]) == clock.now + timedelta(seconds=60)
    listed = {t["id"]: t["expires_at"] for t in ella.tokens()}
    assert listed[longer["id"]] == longer["expires_at"]
    clock.advance(60)
    _refused_everywhere(client, short["token"], study_id)
    assert _as(client, longer["token"]).raw.studies().status_code == 200
    clock.advance(TTL_S - 60)
    for minted in (default, longer):
        _refused_everywhere(client, minted["token"], study_id)


def test_a_token_minted_with_a_token_that_never_expires_expires_all_the_same(
    client: TestClient, clock: Clock
) -> None:
    # DEMOSHAPE_API_TOKEN never expires: the admin's tokens live at most 90 days by default.
    ceiling = clock.now + timedelta(days=90)
    default = ApiClient(client).create_token("backup")
    asked = ApiClient(client).create_token("archive", expires_in_s=365 * 24 * 3600)
    assert datetime.fromisoformat(default["expires_at"]) == ceiling
    assert datetime.fromisoformat(asked["expires_at"]) == ceiling
    clock.advance(90 * 24 * 3600)
    assert _as(client, default["token"]).raw.studies().status_code == 401


def test_signing_out_revokes_what_the_sign_in_minted(client: TestClient, study_id: int) -> None:
    ella = _as(client, ApiClient(client).login("ella", PASSWORD)["token"])
    minted = ella.create_token("export")
    grandchild = _as(client, minted["token"]).create_token("its own", expires_in_s=60)
    other = _as(client, ApiClient(client).login("ella", PASSWORD)["token"]).create_token("x")
    assert ella.raw.logout().status_code == 204
    for token in (minted["token"], grandchild["token"]):
        _refused_everywhere(client, token, study_id)
    assert _as(client, other["token"]).raw.studies().status_code == 200  # another sign-in's
    # Revoking a minted token by its id revokes what it minted, and only that.
    signed_in = _as(client, ApiClient(client).login("ella", PASSWORD)["token"])
    parent = signed_in.create_token("parent")
    child = _as(client, parent["token"]).create_token("child")
    assert signed_in.raw.revoke_token(parent["id"]).status_code == 204
    _refused_everywhere(client, child["token"], study_id)
    assert signed_in.raw.studies().status_code == 200


def test_an_admin_may_mint_a_token_that_outlives_the_sign_in(
    client: TestClient, clock: Clock
) -> None:
    admin = _as(client, ApiClient(client).login("admin", "correct horse battery")["token"])
    week = admin.create_token("weekly report", expires_in_s=7 * 24 * 3600)
    bound = admin.create_token("this afternoon")
    assert datetime.fromisoformat(week["expires_at"]) == clock.now + timedelta(days=7)
    assert admin.raw.logout().status_code == 204
    assert _as(client, bound["token"]).raw.studies().status_code == 401
    clock.advance(TTL_S)
    assert _as(client, week["token"]).raw.studies().status_code == 200


def test_the_admins_ceiling_is_a_setting(tmp_path: Path, empty_database_url: str) -> None:
    settings = settings_for(tmp_path, empty_database_url).model_copy(
        update={"max_token_ttl_s": 3600}
    )
    app = create_app(settings)
    clock = Clock(utc_now())
    app.state.context.clock = clock
    with TestClient(app, headers=AUTH) as test_client:
        asked = ApiClient(test_client).create_token("archive", expires_in_s=7200)
    assert datetime.fromisoformat(asked["expires_at"]) == clock.now + timedelta(hours=1)


def test_logout_revokes_the_token_it_is_sent_with(client: TestClient, study_id: int) -> None:
    first = ApiClient(client).login("ella", PASSWORD)["token"]
    second = ApiClient(client).login("ella", PASSWORD)["token"]
    assert _as(client, first).raw.export(study_id).status_code == 200
    answer = _as(client, first).raw.logout()
    assert (answer.status_code, answer.content) == (204, b"")
    _refused_everywhere(client, first, study_id)
    assert _as(client, second).raw.studies().status_code == 200


def test_logout_needs_a_valid_token(client: TestClient) -> None:
    anonymous = client.post(paths.LOGOUT, headers={"Authorization": ""})
    assert anonymous.status_code == 401
    assert _as(client, "not a token").raw.logout().status_code == 401
    environment = ApiClient(client).raw.logout()  # DEMOSHAPE_API_TOKEN stays valid
    assert environment.status_code == 409
    assert ApiClient(client).raw.studies().status_code == 200


def test_the_openapi_document_describes_logout_and_the_tokens(client: TestClient) -> None:
    document = client.get("/openapi.json").json()["paths"]
    assert {"204", "401", "409"} <= set(document[paths.LOGOUT]["post"]["responses"])
    assert {"204", "401", "404"} <= set(document[paths.TOKEN]["delete"]["responses"])
    assert "200" in document[paths.TOKENS]["get"]["responses"]


def test_a_token_minted_as_its_sign_in_signs_out_is_refused(client: TestClient) -> None:
    # The request authenticated, then its token was revoked before the minting's write.
    context = client.app.state.context  # type: ignore[attr-defined]
    token = ApiClient(client).login("ella", PASSWORD)["token"]
    principal = accounts.principal_of(context, token)
    assert principal is not None
    assert _as(client, token).raw.logout().status_code == 204
    with pytest.raises(StateConflictError):
        tokens.mint(context, principal, "late", None, 3600)
    assert all(t["name"] != "late" for t in ApiClient(client).tokens())
