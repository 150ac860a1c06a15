"""The REST client against the server: every endpoint is a route, errors carry the problem+json."""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import httpx
import pytest

from demoshape.client import ApiClient, ApiError, paths
from demoshape.client import api as client_api
from demoshape.client.api import Call, Endpoints
from demoshape.web.app import create_app
from support.api import settings_for

# One call of every endpoint, with arguments of the right kinds.
CALLS: dict[str, tuple[Any, ...]] = {
    "health": (),
    "health_details": (),
    "login": ("admin", "secret"),
    "logout": (),
    "create_token": ("script",),
    "tokens": (),
    "revoke_token": (1,),
    "create_study": ("paper-ballthrow",),
    "studies": (),
    "study": (1,),
    "update_study": (1,),
    "replace_protocol": (1, {}),
    "enrol": (1,),
    "participants": (1,),
    "export": (1, "csv"),
    "analysis": (1,),
    "participant": (2,),
    "erase": (2, "the participant asked"),
    "scrub_erasures": (),
    "session": (2,),
    "submit_demonstration": (2, {"landing_distance_m": 1.0}),
    "demonstrations": (2,),
    "correct_demonstration": (2, 3, "typo"),
    "end_familiarisation": (2,),
    "pause": (2,),
    "resume": (2,),
    "withdraw": (2,),
    "refused_entries": (2,),
    "record_refused_entry": (2, {"key": "k"}),
    "dismiss_refused_entry": (2, 4, "typed on the wrong participant"),
    "briefings": (2,),
    "record_briefing": (2, 5),
    "exclusion": (2,),
    "exclude_answer": (2, "answered at random"),
    "include_answer": (2, "the check was wrong"),
    "questionnaire": ("abcdefgh12",),
    "submit_questionnaire": ("abcdefgh12", {"q": 3}),
    "recording": (1, True),
    "station_robot": (),
    "attach_robot": ("tcp://127.0.0.1:9559",),
    "detach_robot": (),
}


class Recorder(Endpoints[Call]):
    """The endpoints answering with the call they would send."""

    def _send(self, call: Call) -> Call:
        return call


def _template_of(path: str) -> str:
    for template in paths.TEMPLATES:
        if re.fullmatch(re.sub(r"\{\w+\}", "[^/]+", template), path):
            return template
    raise AssertionError(f"{path} matches no template")


def test_every_endpoint_is_a_route_of_the_server_with_its_success_status(
    tmp_path: Path,
) -> None:
    public = {name for name in vars(Endpoints) if not name.startswith("_")} - {"request"}
    assert set(CALLS) == public
    openapi = create_app(settings_for(tmp_path)).openapi()["paths"]
    recorder = Recorder(httpx.Client())
    used = set()
    for name, arguments in CALLS.items():
        call = getattr(recorder, name)(*arguments)
        template = _template_of(call.path)
        used.add(template)
        operation = openapi[template][call.method.lower()]
        assert str(call.status) in operation["responses"], (name, call.status)
    assert used == set(paths.TEMPLATES)
    # And the other way round: every route of the server has its path in the client.
    assert set(openapi) == set(paths.TEMPLATES)


def test_paths_keep_every_value_in_its_segment() -> None:
    assert paths.session("../7") == "/api/participants/..%2F7/session"
    assert paths.correction(1, "a b") == "/api/participants/1/demonstrations/a%20b/correction"
    assert paths.questionnaire_token("http://lab/questionnaire/abc-DEF_12") == "abc-DEF_12"


def test_a_refusal_carries_the_problem(api: ApiClient, study_id: int) -> None:
    with pytest.raises(ApiError) as missing:
        api.study(999)
    assert (missing.value.status, missing.value.expected) == (404, 200)
    assert missing.value.title == "Not found"
    assert missing.value.detail == "there is no study 999"
    assert (
        str(missing.value) == "GET /api/studies/999 answered 404 Not found: there is no study 999"
    )

    with pytest.raises(ApiError) as invalid:
        api.submit_demonstration(1, {"landing_distance_m": 1.0}, if_match="yesterday")
    assert invalid.value.status == 422
    assert [e["field"] for e in invalid.value.errors] == ["header.If-Match"]
    assert "header.If-Match" in str(invalid.value)
    assert "\n" not in str(invalid.value)


def test_the_raw_face_and_the_decoded_bodies(api: ApiClient, study_id: int) -> None:
    participant = api.enrol(study_id)
    answer = api.raw.submit_demonstration(
        participant["id"], {"landing_distance_m": 0.9}, idempotency_key="k1"
    )
    again = api.raw.submit_demonstration(
        participant["id"], {"landing_distance_m": 0.9}, idempotency_key="k1"
    )
    assert (answer.status_code, again.headers["Idempotent-Replayed"]) == (201, "true")
    assert answer.headers["ETag"] == f'"{api.session(participant["id"])["version"]}"'
    assert isinstance(api.export(study_id), dict)
    assert api.export(study_id, "csv").startswith("study")
    assert api.export(study_id, "paper")[:2] == b"PK"


def test_transport_errors_are_retried_as_asked(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(client_api.time, "sleep", lambda _seconds: None)
    failures = iter([True, True, False])

    def answer(request: httpx.Request) -> httpx.Response:
        if next(failures):
            raise httpx.ConnectError("refused", request=request)
        return httpx.Response(200, json={"status": "ok"})

    http = httpx.Client(transport=httpx.MockTransport(answer), base_url="http://server")
    assert ApiClient(http, retries=2).health() == {"status": "ok"}
    failures = iter([True])
    with pytest.raises(httpx.ConnectError):
        ApiClient(http).health()
    with pytest.raises(ValueError, match="retries"):
        ApiClient(http, retries=-1)
