"""Roles: the admin-only routes (derived from the app's routes) refuse an experimenter's token
with 403 and admit an admin's; tokens are listed and revoked by their owner or the admin."""

from __future__ import annotations

import re

import pytest
from fastapi import FastAPI
from fastapi.routing import iter_route_contexts
from fastapi.testclient import TestClient

from demoshape.client import ApiClient, bearer, paths
from demoshape.services import users
from demoshape.web.routing import ApiRoute, admin_only

PASSWORD = "a long enough password"


def _user(client: TestClient, username: str, role: str) -> ApiClient:
    """A new account of ``role``, signed in: a client sending its login token."""
    app: FastAPI = client.app
    users.add(app.state.context, username, PASSWORD, role)
    token = ApiClient(client).login(username, PASSWORD)["token"]
    return ApiClient(client, headers=bearer(token))


def _admin_only_routes(app: FastAPI) -> list[tuple[str, str]]:
    found = []
    for context in iter_route_contexts(app.routes):
        route = context.original_route
        if isinstance(route, ApiRoute) and admin_only(route.dependant):
            found += [(method, context.path) for method in sorted(context.methods or ())]
    return found


def _filled(path: str) -> str:
    return re.sub(r"\{\w+\}", "1", path)


def test_the_admin_only_routes_are_the_protocol_and_erasure_ones(client: TestClient) -> None:
    assert set(_admin_only_routes(client.app)) == {
        ("POST", paths.STUDIES),
        ("PUT", paths.PROTOCOL),
        ("DELETE", paths.PARTICIPANT),
        ("POST", paths.ERASURE_SCRUB),
    }


def test_every_admin_only_route_refuses_an_experimenter_and_admits_an_admin(
    client: TestClient, study_id: int
) -> None:
    experimenter = _user(client, "ella", "experimenter")
    admin = _user(client, "ada", "admin")
    environment = ApiClient(client)  # DEMOSHAPE_API_TOKEN acts as the admin
    routes = _admin_only_routes(client.app)
    assert routes
    for method, path in routes:
        refused = experimenter.raw.request(method, _filled(path), json={})
        assert refused.status_code == 403, (method, path, refused.text)
        assert refused.headers["content-type"] == "application/problem+json"
        assert refused.json()["title"] == "Forbidden"
        for caller in (admin, environment):
            answer = caller.raw.request(method, _filled(path), json={})
            assert answer.status_code not in (401, 403), (method, path, answer.text)
    # An experimenter still runs sessions: enrols, reads, exports.
    enrolled = experimenter.raw.enrol(study_id)
    assert enrolled.status_code == 201, enrolled.text
    assert experimenter.raw.export(study_id).status_code == 200


def test_the_openapi_document_lists_403_on_the_admin_only_routes(client: TestClient) -> None:
    document = client.get("/openapi.json").json()["paths"]
    for method, path in _admin_only_routes(client.app):
        response = document[path][method.lower()]["responses"]["403"]
        assert response["content"]["application/problem+json"]["schema"]["$ref"].endswith(
            "/Problem"
        )
    assert "403" not in document[paths.SESSION]["get"]["responses"]


def test_a_token_is_minted_for_its_own_user(client: TestClient) -> None:
    experimenter = _user(client, "ella", "experimenter")
    minted = experimenter.create_token("ella's script")
    assert set(minted) == {"id", "token", "name", "expires_at"}
    script = ApiClient(client, headers=bearer(minted["token"]))
    assert script.raw.create_study("paper-ballthrow").status_code == 403
    listed = {t["id"]: t for t in ApiClient(client).tokens()}
    assert listed[minted["id"]]["user"] == "ella"
    environment_minted = ApiClient(client).create_token("admin's script")
    assert listed.keys() < {t["id"] for t in ApiClient(client).tokens()}
    assert {t["id"]: t for t in ApiClient(client).tokens()}[environment_minted["id"]][
        "user"
    ] == "admin"


def test_an_experimenter_lists_and_revokes_only_their_own_tokens(client: TestClient) -> None:
    ella = _user(client, "ella", "experimenter")
    bob = _user(client, "bob", "experimenter")
    ellas = ella.create_token("ella's script")
    bobs = bob.create_token("bob's script")
    assert {t["user"] for t in ella.tokens()} == {"ella"}
    assert all("token" not in t and "token_sha256" not in t for t in ella.tokens())
    assert len(ApiClient(client).tokens()) == 4  # the admin sees all: 2 logins, 2 scripts
    assert ella.raw.revoke_token(bobs["id"]).status_code == 404
    assert ApiClient(client, headers=bearer(bobs["token"])).raw.tokens().status_code == 200
    assert ella.raw.revoke_token(ellas["id"]).status_code == 204
    assert ApiClient(client, headers=bearer(ellas["token"])).raw.tokens().status_code == 401
    assert ApiClient(client).raw.revoke_token(bobs["id"]).status_code == 204
    assert ApiClient(client, headers=bearer(bobs["token"])).raw.tokens().status_code == 401
    assert ApiClient(client).raw.revoke_token(bobs["id"]).status_code == 404


@pytest.mark.parametrize("body", [{"name": "x", "expires_in_s": 0}, {"name": "x", "id": 3}])
def test_a_bad_token_request_is_refused(client: TestClient, body: dict[str, object]) -> None:
    assert ApiClient(client).raw.request("POST", paths.TOKENS, json=body).status_code == 422
