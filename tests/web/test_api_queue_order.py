"""A station's queue over the API: each queued throw names the one before it, and once one is
refused every later one is refused too (409, its own problem type), so none is stored after a
write it did not see; a throw re-entered in another step than it was typed under says so."""

from __future__ import annotations

import csv
import io
from typing import Any

import httpx
import pytest
from fastapi import FastAPI

from demoshape.client import ApiClient, paths
from demoshape.web.app import create_app
from demoshape.web.problems import MEDIA_TYPE, PREDECESSOR_NOT_STORED
from support.api import settings_for
from web.test_api_refused_entries import refusal


def queued(
    api: ApiClient,
    pid: int,
    distance: float,
    key: str,
    version: int,
    predecessor: str | None,
) -> httpx.Response:
    """A throw as a station's queue sends it: its key, the version it expects, its place."""
    headers = {
        "Idempotency-Key": key,
        "If-Match": f'"{version}"',
        "Queue-Predecessor": "none" if predecessor is None else predecessor,
    }
    body = {"landing_distance_m": distance}
    return api.raw.request("POST", paths.demonstrations(pid), json=body, headers=headers)


def stored(api: ApiClient, pid: int) -> list[float | None]:
    return [d["landing_distance_m"] for d in api.demonstrations(pid)]


def participant(api: ApiClient, study_id: int) -> tuple[int, int]:
    """A participant in familiarisation, and their session's version."""
    pid = int(api.enrol(study_id)["id"])
    return pid, int(api.session(pid)["version"])


def assert_predecessor_refused(response: httpx.Response, predecessor: str) -> None:
    assert response.status_code == 409, response.text
    assert response.headers["content-type"] == MEDIA_TYPE
    problem = response.json()
    assert problem["type"] == PREDECESSOR_NOT_STORED
    assert problem["detail"].startswith("an earlier entry was refused")
    assert predecessor in problem["detail"]


def test_a_throw_queued_after_a_refused_one_is_refused_even_when_its_version_matches(
    api: ApiClient, study_id: int
) -> None:
    """Offline, 0.81 then 0.82 are queued; another station stores 2.4 meanwhile: 0.81 is
    refused (412) and 0.82, whose version matches by chance, is refused as well."""
    pid, version = participant(api, study_id)
    api.submit_demonstration(pid, {"landing_distance_m": 2.4})
    first = queued(api, pid, 0.81, "k-081", version, None)
    assert first.status_code == 412, first.text
    second = queued(api, pid, 0.82, "k-082", version + 1, "k-081")
    assert_predecessor_refused(second, "k-081")
    assert stored(api, pid) == [2.4]
    assert api.session(pid)["version"] == version + 1


def test_four_queued_throws_after_a_pause_and_resume_elsewhere_are_all_refused(
    api: ApiClient, study_id: int
) -> None:
    pid, version = participant(api, study_id)
    api.pause(pid)
    api.resume(pid)
    keys = ["q1", "q2", "q3", "q4"]
    answers = [
        queued(api, pid, 0.9 + 0.05 * k, key, version + k, None if k == 0 else keys[k - 1])
        for k, key in enumerate(keys)
    ]
    assert answers[0].status_code == 412, answers[0].text
    for answer, predecessor in zip(answers[1:], keys, strict=False):
        assert_predecessor_refused(answer, predecessor)
    assert stored(api, pid) == []


def test_a_queue_is_stored_in_order_and_retried_but_never_after_a_throw_not_stored(
    api: ApiClient, study_id: int
) -> None:
    pid, version = participant(api, study_id)
    assert queued(api, pid, 0.9, "a", version, None).status_code == 201
    assert queued(api, pid, 1.0, "b", version + 1, "a").status_code == 201
    retry = queued(api, pid, 1.0, "b", version + 1, "a")
    assert retry.status_code == 201, retry.text
    assert retry.headers["Idempotent-Replayed"] == "true"
    # A predecessor that was never sent (a refused one, another participant's) is not stored.
    other, other_version = participant(api, study_id)
    assert queued(api, other, 0.8, "x", other_version, None).status_code == 201
    assert_predecessor_refused(queued(api, pid, 1.1, "c", version + 2, "x"), "x")
    assert_predecessor_refused(queued(api, pid, 1.1, "c", version + 2, "never-sent"), "never-sent")
    assert stored(api, pid) == [0.9, 1.0]
    assert queued(api, pid, 1.1, "c", version + 2, "b").status_code == 201
    assert stored(api, pid) == [0.9, 1.0, 1.1]


def test_an_empty_predecessor_names_nothing(api: ApiClient, study_id: int) -> None:
    pid, version = participant(api, study_id)
    headers = {"Idempotency-Key": "k", "If-Match": f'"{version}"', "Queue-Predecessor": ""}
    body = {"landing_distance_m": 0.9}
    refused = api.raw.request("POST", paths.demonstrations(pid), json=body, headers=headers)
    assert refused.status_code == 422, refused.text
    assert [e["field"] for e in refused.json()["errors"]] == ["header.Queue-Predecessor"]
    assert stored(api, pid) == []
    # A script sends no Queue-Predecessor: its throw is stored as before.
    assert api.raw.submit_demonstration(pid, body).status_code == 201
    assert stored(api, pid) == [0.9]


def test_the_order_is_checked_whatever_the_other_headers_say(api: ApiClient, study_id: int) -> None:
    pid, version = participant(api, study_id)
    first = {"Queue-Predecessor": "none"}  # neither a key nor a version: stored, in order
    body = {"landing_distance_m": 0.9}
    sent = api.raw.request("POST", paths.demonstrations(pid), json=body, headers=first)
    assert sent.status_code == 201, sent.text
    # Nothing can name a throw sent without its key: the next one is refused.
    after = {"Queue-Predecessor": "missing", "If-Match": f'"{version + 1}"'}
    refused = api.raw.request("POST", paths.demonstrations(pid), json=body, headers=after)
    assert_predecessor_refused(refused, "missing")
    # A stale If-Match is refused as for any write, its predecessor stored or not.
    stale = {"Queue-Predecessor": "none", "If-Match": f'"{version}"', "Idempotency-Key": "s"}
    late = api.raw.request("POST", paths.demonstrations(pid), json=body, headers=stale)
    assert late.status_code == 412, late.text
    assert stored(api, pid) == [0.9]


def test_a_refused_entry_re_entered_in_another_step_says_so_in_the_answer_and_exports(
    api: ApiClient, study_id: int
) -> None:
    pid, _ = participant(api, study_id)
    practice = api.session(pid)["current_step"]["index"]
    typed = {"state": "familiarisation", "step_index": practice, "task": "forward"}
    in_practice = api.raw.record_refused_entry(pid, refusal("r1", instruction=typed)).json()
    also_in_practice = api.raw.record_refused_entry(pid, refusal("r2", instruction=typed)).json()
    same = {"landing_distance_m": 0.9, "resolves_refused_entry_id": also_in_practice["id"]}
    here = api.submit_demonstration(pid, same)["demonstration"]
    assert here["re_entered_from_step_index"] is None
    api.end_familiarisation(pid)
    block = api.session(pid)["current_step"]["index"]
    assert block != practice
    body = {"landing_distance_m": 0.7, "resolves_refused_entry_id": in_practice["id"]}
    answer = api.submit_demonstration(pid, body)["demonstration"]
    assert (answer["step_index"], answer["re_entered_from_step_index"]) == (block, practice)
    listed = {d["id"]: d["re_entered_from_step_index"] for d in api.demonstrations(pid)}
    assert listed == {here["id"]: None, answer["id"]: practice}
    (exported,) = api.export(study_id)["participants"]
    assert [d["re_entered_from_step_index"] for d in exported["demonstrations"]] == [None, practice]
    rows = list(csv.DictReader(io.StringIO(api.export(study_id, "csv"))))
    assert [r["re_entered_from_step_index"] for r in rows] == ["", str(practice)]
    # Voided and typed again, the same throw keeps where it was re-entered from.
    corrected = api.correct_demonstration(pid, answer["id"], "typo", {"landing_distance_m": 0.75})
    assert corrected["demonstration"]["re_entered_from_step_index"] == practice


@pytest.fixture(scope="module")
def document(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    app: FastAPI = create_app(settings_for(tmp_path_factory.mktemp("queue-openapi")))
    return app.openapi()


def test_the_document_tells_how_a_queue_names_its_predecessor(document: dict[str, Any]) -> None:
    operation = document["paths"]["/api/participants/{participant_id}/demonstrations"]["post"]
    (header,) = [p for p in operation["parameters"] if p["name"] == "Queue-Predecessor"]
    assert (header["in"], header["required"]) == ("header", False)
    assert PREDECESSOR_NOT_STORED in header["description"]
    assert PREDECESSOR_NOT_STORED in operation["responses"]["409"]["description"]
    problem_type = document["components"]["schemas"]["Problem"]["properties"]["type"]
    assert PREDECESSOR_NOT_STORED in problem_type["description"]
    demonstration = document["components"]["schemas"]["DemonstrationOut"]["properties"]
    assert "re_entered_from_step_index" in demonstration
