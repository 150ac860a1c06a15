"""Bad input costs a 4xx problem, never a 5xx: protocol sizes, labels, bodies, authentication."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
from fastapi.testclient import TestClient

from demoshape.client import ApiClient, paths
from demoshape.study.protocol import paper_ballthrow
from demoshape.study.protocol_parts import MAX_INTERVALS
from demoshape.web.app import create_app
from demoshape.web.body_limit import MAX_BODY_BYTES
from demoshape.web.problems import MEDIA_TYPE
from support.api import settings_for


def _protocol(**changes: Any) -> dict[str, Any]:
    """The paper's protocol as JSON with ``changes`` merged into its sections."""
    protocol = paper_ballthrow().model_dump(mode="json")
    for section, values in changes.items():
        protocol[section] = {**protocol[section], **values}
    return protocol


def _fields(response: Any) -> list[str]:
    assert response.headers["content-type"] == MEDIA_TYPE, response.text
    return [error["field"] for error in response.json().get("errors", [])]


@pytest.mark.parametrize("interval", [5e-324, 1e-8, 1.2 / 10**7, 1.2 / (MAX_INTERVALS + 1)])
def test_a_protocol_with_too_many_intervals_is_a_field_error(
    api: ApiClient, interval: float
) -> None:
    protocol = _protocol(feature={"low": 0.3, "high": 1.5, "interval": interval})
    response = api.raw.create_study(protocol=protocol)
    assert response.status_code == 422, response.text
    assert _fields(response) == ["protocol.feature.interval"]
    assert str(MAX_INTERVALS) in response.json()["errors"][0]["message"]


def test_a_protocol_at_the_interval_limit_is_counted_exactly(api: ApiClient) -> None:
    protocol = _protocol(
        feature={"low": 0.0, "high": 1.0, "interval": 1 / MAX_INTERVALS, "tolerance": 0.0},
        target={"kind": "counts", "counts": [1] * 12 + [0] * (MAX_INTERVALS - 12)},
        planner={"kind": "adaptive"},
    )
    response = api.raw.create_study(protocol=protocol)
    assert response.status_code == 201, response.text
    assert response.json()["protocol"]["feature"]["interval"] == 1 / MAX_INTERVALS


def test_target_counts_are_capped_at_the_interval_limit(api: ApiClient) -> None:
    protocol = _protocol(target={"kind": "counts", "counts": [0] * (MAX_INTERVALS + 1)})
    response = api.raw.create_study(protocol=protocol)
    assert response.status_code == 422
    assert _fields(response) == ["protocol.target.counts"]


def test_a_planner_checksum_that_does_not_match_is_the_clients_error(api: ApiClient) -> None:
    protocol = _protocol(planner={"kind": "adaptive", "checksum": "0" * 64})
    response = api.raw.create_study(protocol=protocol)
    assert response.status_code == 422, response.text
    assert _fields(response) == ["protocol.planner.checksum"]


@pytest.mark.parametrize("label", ["low_label", "high_label"])
@pytest.mark.parametrize("text", ["a\x00b", "x" * 201, "x" * 100_000])
def test_questionnaire_labels_are_short_text_without_nul(
    api: ApiClient, label: str, text: str
) -> None:
    response = api.raw.create_study(protocol=_protocol(questionnaire={label: text}))
    assert response.status_code == 422, response.text
    assert _fields(response) == [f"protocol.questionnaire.{label}"]
    assert api.studies() == []


def test_questionnaire_answers_are_capped_at_the_protocols_items(
    api: ApiClient, study_id: int
) -> None:
    token = paths.questionnaire_token(api.enrol(study_id)["questionnaire_url"])
    answers = {f"item{i}": 3 for i in range(51)}
    response = api.raw.submit_questionnaire(token, answers)
    assert response.status_code == 422
    assert _fields(response) == ["answers"]


@pytest.fixture
def anonymous(tmp_path: Path) -> Any:
    """A client of a fresh SQLite app, without a token."""
    with TestClient(create_app(settings_for(tmp_path))) as client:
        yield client


@pytest.mark.parametrize("body", [b"{not json", b'{"preset": 7}', b"[]"])
def test_without_a_token_the_body_is_not_read(anonymous: TestClient, body: bytes) -> None:
    response = anonymous.post(
        paths.STUDIES, content=body, headers={"Content-Type": "application/json"}
    )
    assert response.status_code == 401
    assert response.headers["content-type"] == MEDIA_TYPE
    assert response.headers["WWW-Authenticate"] == "Bearer"


def test_a_body_over_the_cap_is_413_before_any_look_up(anonymous: TestClient) -> None:
    body = b"x" * (2 * MAX_BODY_BYTES)
    for path in (paths.questionnaire("unknown-token-0000"), paths.STUDIES, "/no/such/route"):
        response = anonymous.post(path, content=body, headers={"Content-Type": "text/plain"})
        assert response.status_code == 413, path
        assert response.headers["content-type"] == MEDIA_TYPE
        assert response.json()["instance"] == path


def test_a_body_at_the_cap_is_read(client: TestClient) -> None:
    padding = " " * (MAX_BODY_BYTES - 100)
    response = client.post(
        paths.STUDIES,
        content=f'{{"preset": "paper-ballthrow"{padding}}}'.encode(),
        headers={"Content-Type": "application/json"},
    )
    assert response.status_code == 201, response.text


def test_a_body_that_is_not_json_is_415(client: TestClient) -> None:
    response = client.post(
        paths.STUDIES, content=b"preset=paper-ballthrow", headers={"Content-Type": "text/plain"}
    )
    assert response.status_code == 415
    assert response.headers["content-type"] == MEDIA_TYPE
    problem_json = client.post(
        paths.STUDIES,
        content=b'{"preset": "paper-ballthrow"}',
        headers={"Content-Type": "application/merge-patch+json"},
    )
    assert problem_json.status_code == 201


def test_an_exact_planner_too_slow_to_solve_in_the_request_is_a_field_error(
    api: ApiClient,
) -> None:
    protocol = _protocol(target={"kind": "uniform"})
    protocol["demonstrations_per_block"] = 30  # 6 intervals: 1.9 million count vectors
    response = api.raw.create_study(protocol=protocol)
    assert response.status_code == 422, response.text
    assert _fields(response) == ["protocol.demonstrations_per_block"]


def test_a_ppo_model_outside_the_data_folders_models_is_a_field_error(
    api: ApiClient, tmp_path: Path
) -> None:
    existing = tmp_path / "model.zip"  # a file the server can read, outside data/models
    existing.write_bytes(b"not a model")
    answers = []
    for path in (str(existing), str(tmp_path / "no-such-file")):
        response = api.raw.create_study(
            protocol=_protocol(planner={"kind": "ppo", "model_path": path})
        )
        assert response.status_code == 422, response.text
        assert _fields(response) == ["protocol.planner.model_path"]
        answers.append(response.json()["errors"][0]["message"])
    assert answers[0] == answers[1]
    assert str(tmp_path) not in response.text
