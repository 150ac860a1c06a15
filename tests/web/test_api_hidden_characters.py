"""Bidirectional controls and zero-width characters: refused in every free-text field (422
naming it, as the OpenAPI document says), shown as ``<U+XXXX>`` where old rows leave the app."""

from __future__ import annotations

import json
import re
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import httpx
import pytest
from fastapi.testclient import TestClient
from pydantic import ValidationError
from sqlalchemy import update

from demoshape.client import ApiClient
from demoshape.services.context import ServiceContext
from demoshape.store.models import Demographics, Demonstration, SessionEvent, Study
from demoshape.study.protocol import Protocol, paper_ballthrow
from demoshape.study.text import STORED
from demoshape.web.app import create_app
from support.api import AUTH, settings_for
from support.cli_runner import run
from support.erased import refusal

HIDDEN = ["\u202a", "\u202e", "\u2066", "\u2069", "\u200b", "\u200f", "\u2060", "\ufeff"]
# Sent, never stored or shown: only U+0000 is refused (a name refused at creation finds no one).
LOOKED_UP = {("LoginIn", "username"), ("LoginIn", "password")}

ANSWERS_ONLY = {"Problem", "FieldError"}

Send = Callable[[ApiClient, int, str], httpx.Response]


def _study_name(api: ApiClient, _pid: int, text: str) -> httpx.Response:
    return api.raw.create_study("paper-ballthrow", name=f"pilot {text}")


def _rename(api: ApiClient, _pid: int, text: str) -> httpx.Response:
    study_id = api.participant(_pid)["study_id"]
    return api.raw.update_study(study_id, name=f"pilot {text}")


def _label(api: ApiClient, _pid: int, text: str) -> httpx.Response:
    body = paper_ballthrow().model_dump(mode="json")
    body["tasks"][0]["label"] = f"Robot {text}moves"
    return api.raw.create_study(protocol=body)


def _pause(api: ApiClient, pid: int, text: str) -> httpx.Response:
    return api.raw.pause(pid, f"fire alarm {text}")


def _override(api: ApiClient, pid: int, text: str) -> httpx.Response:
    participant = api.participant(pid)
    return api.raw.enrol(
        participant["study_id"],
        condition_order=participant["condition_order"],
        task_order=participant["task_order"],
        override_reason=f"asked {text}",
    )


def _demographics(api: ApiClient, pid: int, text: str) -> httpx.Response:
    study_id = api.participant(pid)["study_id"]
    return api.raw.enrol(study_id, demographics={"gender": f"x{text}"})


def _exclusion(api: ApiClient, pid: int, text: str) -> httpx.Response:
    return api.raw.exclude_answer(pid, f"for a friend {text}")


def _refused_station(api: ApiClient, pid: int, text: str) -> httpx.Response:
    return api.raw.record_refused_entry(pid, refusal("k1", False) | {"station": f"s{text}1"})


def _token_name(api: ApiClient, _pid: int, text: str) -> httpx.Response:
    return api.raw.create_token(f"script {text}")


def _erasure(api: ApiClient, pid: int, text: str) -> httpx.Response:
    return api.raw.erase(pid, f"asked {text}")


FIELDS: dict[str, tuple[Send, str]] = {
    "study name": (_study_name, "name"),
    "study rename": (_rename, "name"),
    "task label": (_label, "protocol.tasks.0.label"),
    "pause reason": (_pause, "reason"),
    "override reason": (_override, "override_reason"),
    "demographics": (_demographics, "demographics.gender"),
    "exclusion reason": (_exclusion, "reason"),
    "refused entry's station": (_refused_station, "station"),
    "token name": (_token_name, "name"),
    "erasure reason": (_erasure, "reason"),
}


@pytest.mark.parametrize("where", FIELDS)
def test_a_hidden_character_is_refused_naming_the_field(
    api: ApiClient, study_id: int, where: str
) -> None:
    send, field = FIELDS[where]
    pid = api.enrol(study_id)["id"]
    for character in HIDDEN:
        answer = send(api, pid, character)
        assert answer.status_code == 422, (where, hex(ord(character)), answer.text)
        errors = answer.json()["errors"]
        assert [e["field"] for e in errors] == [field], errors
        assert f"U+{ord(character):04X}" in errors[0]["message"], errors
    assert send(api, pid, "plain").status_code != 422


def _strings_of(schema: dict[str, Any]) -> Iterator[tuple[str, dict[str, Any]]]:
    for field, prop in schema.get("properties", {}).items():
        for option in [prop, *prop.get("anyOf", [])]:
            fixed = {"enum", "const", "format"} & set(option)
            if option.get("type") == "string" and not fixed:
                yield field, option


def test_the_document_states_the_refusal_for_every_text_a_request_sends(
    client: TestClient,
) -> None:
    schemas = client.get("/openapi.json").json()["components"]["schemas"]
    checked = 0
    for name, schema in schemas.items():
        if name.endswith("Out") or name in ANSWERS_ONLY:
            continue
        for field, option in _strings_of(schema):
            pattern = option.get("pattern")
            assert pattern is not None, (name, field)
            if (name, field) in LOOKED_UP:
                continue
            checked += 1
            for character in HIDDEN:
                assert re.search(pattern, f"a{character}b") is None, (name, field, character)
    assert checked >= 20


def test_a_username_with_a_hidden_character_is_refused(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("DATABASE_URL", f"sqlite:///{tmp_path / 'study.db'}")
    monkeypatch.setenv("DEMOSHAPE_DATA_DIR", str(tmp_path / "data"))
    status, _, err = run("user", "add", "ada\u202e", "--admin", stdin="a long password 1\n")
    assert (status, err) == (
        2,
        "error: a username must not contain U+202E "
        "(a bidirectional control or zero-width character)\n",
    )


def test_a_stored_protocol_with_a_hidden_character_loads_neutralised() -> None:
    body = paper_ballthrow().model_dump(mode="json")
    body["tasks"][0]["label"] = "Robot \u202emoves"
    with pytest.raises(ValidationError, match="U\\+202E"):
        Protocol.model_validate(body)
    stored = Protocol.model_validate(body, context=STORED)
    assert stored.tasks[0].label == "Robot <U+202E>moves"


def _plant_old_rows(context: ServiceContext, study_id: int, pid: int) -> None:
    """What rows stored before the refusal could hold."""
    with context.database.writing() as session:
        session.execute(update(Study).where(Study.id == study_id).values(name="old \u202ename"))
        session.execute(
            update(SessionEvent)
            .where(SessionEvent.participant_id == pid, SessionEvent.kind == "pause")
            .values(reason="alarm \u200b\u2066x")
        )
        session.execute(
            update(Demographics).where(Demographics.participant_id == pid).values(gender="g\ufeff")
        )
        session.execute(
            update(Demonstration)
            .where(Demonstration.participant_id == pid)
            .values(voided_at=Demonstration.created_at, void_reason="typo \u202d")
        )


def test_old_rows_with_hidden_characters_still_export_neutralised(tmp_path: Path) -> None:
    settings = settings_for(tmp_path)
    with TestClient(create_app(settings), headers=AUTH) as client:
        api = ApiClient(client)
        study_id = int(api.create_study("paper-ballthrow")["id"])
        pid = api.enrol(study_id, demographics={"gender": "g"})["id"]
        api.pause(pid, "alarm")
        api.resume(pid)
        api.submit_demonstration(pid, {"landing_distance_m": 0.5})
        _plant_old_rows(client.app.state.context, study_id, pid)  # type: ignore[attr-defined]
    with TestClient(create_app(settings), headers=AUTH) as client:
        api = ApiClient(client)
        exported = json.dumps(api.export(study_id), ensure_ascii=False)
        csv = api.export(study_id, "csv")
    for text in (exported, csv):
        assert not re.search("[\u200b-\u200f\u202a-\u202e\u2060\u2066-\u2069\ufeff]", text)
    for shown in ("old <U+202E>name", "alarm <U+200B><U+2066>x", "g<U+FEFF>"):
        assert shown in exported
    assert "typo <U+202D>" in csv
