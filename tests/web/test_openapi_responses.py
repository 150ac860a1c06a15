"""Every operation documents every refusal it can send, as a problem, by one set of rules."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

import pytest
from fastapi import APIRouter, Body, FastAPI
from fastapi.routing import APIRoute, iter_route_contexts

from demoshape.client import paths
from demoshape.web.app import create_app
from demoshape.web.deps import ContextDep, Experimenter
from demoshape.web.preconditions import ExpectedVersion
from demoshape.web.problems import MEDIA_TYPE
from demoshape.web.routes.ids import ParticipantId
from demoshape.web.routing import PROBLEM_REF, ApiRoute
from support.api import settings_for

METHODS = {"get", "post", "put", "patch", "delete"}


@pytest.fixture(scope="module")
def app(tmp_path_factory: pytest.TempPathFactory) -> FastAPI:
    """The app, never started."""
    return create_app(settings_for(tmp_path_factory.mktemp("openapi")))


@pytest.fixture(scope="module")
def document(app: FastAPI) -> dict[str, Any]:
    """The app's OpenAPI document."""
    return app.openapi()


def _operations(document: dict[str, Any]) -> list[tuple[str, str, dict[str, Any]]]:
    return [
        (method, path, operation)
        for path, item in document["paths"].items()
        for method, operation in item.items()
        if method in METHODS
    ]


def test_every_api_route_is_an_api_route(app: FastAPI) -> None:
    every = [context.original_route for context in iter_route_contexts(app.routes)]
    routes = [r for r in every if isinstance(r, APIRoute) and r.include_in_schema]
    assert routes
    assert all(isinstance(route, ApiRoute) for route in routes), [
        route.path for route in routes if not isinstance(route, ApiRoute)
    ]


def test_every_refusal_is_a_problem_and_nothing_is_left_to_default(
    document: dict[str, Any],
) -> None:
    for method, path, operation in _operations(document):
        for status, response in operation["responses"].items():
            assert status != "default", (method, path)
            health = path in ("/api/health", "/api/health/details") and status == "503"
            if int(status) >= 400 and not health:
                assert response["content"] == {MEDIA_TYPE: {"schema": {"$ref": PROBLEM_REF}}}
    schemas = document["components"]["schemas"]
    assert "HTTPValidationError" not in schemas
    assert "ValidationError" not in schemas
    assert set(schemas["Problem"]["required"]) == {"type", "title", "status", "detail", "instance"}
    assert schemas["Problem"]["properties"]["errors"]["anyOf"][0]["items"] == {
        "$ref": "#/components/schemas/FieldError"
    }


def test_only_the_health_status_is_open_and_its_details_need_a_token(
    document: dict[str, Any],
) -> None:
    paths = document["paths"]
    assert "security" not in paths["/api/health"]["get"]
    assert paths["/api/health/details"]["get"]["security"]
    open_health = paths["/api/health"]["get"]["responses"]["200"]["content"]["application/json"]
    schema = document["components"]["schemas"][open_health["schema"]["$ref"].rsplit("/", 1)[1]]
    assert set(schema["properties"]) == {"status", "failed"}


@pytest.mark.parametrize(
    ("method", "path", "statuses"),
    [
        ("get", "/api/health", {"503"}),
        ("get", "/api/health/details", {"401", "503"}),
        ("get", "/api/studies", {"401", "422", "503"}),
        ("post", "/api/auth/login", {"400", "401", "413", "415", "422", "429", "503"}),
        ("get", "/api/questionnaire/{token}", {"404", "422", "503"}),
        (
            "post",
            "/api/participants/{participant_id}/pause",
            {"400", "401", "404", "409", "412", "413", "415", "422", "503"},
        ),
    ],
)
def test_the_statuses_follow_from_what_a_route_takes(
    document: dict[str, Any], method: str, path: str, statuses: set[str]
) -> None:
    responses = document["paths"][path][method]["responses"]
    assert {s for s in responses if int(s) >= 400} == statuses


def test_a_route_added_later_gets_its_refusals_by_the_same_rules(tmp_path: Path) -> None:
    router = APIRouter(
        prefix="/api/participants", dependencies=[Experimenter], route_class=ApiRoute
    )

    slow_down = {
        "description": "Slow down",
        "headers": {"Retry-After": {"schema": {"type": "integer"}}},
        "content": {MEDIA_TYPE: {"schema": {"type": "object"}}},
    }

    @router.post("/{participant_id}/refusals", responses={429: slow_down})
    async def refuse(
        participant_id: ParticipantId,
        context: ContextDep,
        expected: ExpectedVersion,
        note: Annotated[str, Body(embed=True)],
    ) -> None:
        """A route as another module would add it."""

    app = create_app(settings_for(tmp_path))
    app.include_router(router)
    responses = app.openapi()["paths"]["/api/participants/{participant_id}/refusals"]["post"][
        "responses"
    ]
    assert set(responses) == {"200", "400", "401", "404", "409", "412", "413", "415", "422"} | {
        "429",
        "503",
    }
    assert responses["429"]["description"] == "Slow down"
    assert responses["429"]["headers"] == slow_down["headers"]
    assert responses["429"]["content"] == {MEDIA_TYPE: {"schema": {"$ref": PROBLEM_REF}}}


def test_every_link_names_an_operation_of_the_document(document: dict[str, Any]) -> None:
    seen = 0
    for _, _, operation in _operations(document):
        for response in operation["responses"].values():
            for link in response.get("links", {}).values():
                path, method = link["operationRef"].removeprefix("#/paths/").rsplit("/", 1)
                target = document["paths"][path.replace("~1", "/").replace("~0", "~")][method]
                # A parameter is named alone (a path parameter) or with its place: header.If-Match.
                parameters = {p["name"] for p in target.get("parameters", []) if p["in"] == "path"}
                parameters |= {f"{p['in']}.{p['name']}" for p in target.get("parameters", [])}
                assert set(link["parameters"]) <= parameters
                seen += 1
    assert seen >= 15


def test_only_health_sign_in_and_the_questionnaire_go_without_a_token(
    document: dict[str, Any],
) -> None:
    """What the README's security section promises: every other operation needs a token."""
    open_operations = {
        (method.upper(), path)
        for path, operations in document["paths"].items()
        for method, operation in operations.items()
        if not operation.get("security")
    }
    assert open_operations == {
        ("GET", paths.HEALTH),
        ("POST", paths.LOGIN),
        ("GET", paths.QUESTIONNAIRE),
        ("POST", paths.QUESTIONNAIRE),
    }
