"""Erasure over the API: every row of the participant goes, nothing of anyone else changes."""

from __future__ import annotations

import json
import struct
from pathlib import Path
from typing import Any

from fastapi.testclient import TestClient
from sqlalchemy import func, select

from demoshape.client import ApiClient
from demoshape.services.context import ServiceContext
from demoshape.services.erasure import ENVIRONMENT_TOKEN
from demoshape.store.checkpoint import checkpoint_once
from demoshape.store.database import sqlite_file
from demoshape.store.models import (
    BriefingShown,
    Demographics,
    Demonstration,
    Erasure,
    Participant,
    QuestionnaireExclusion,
    QuestionnaireResponse,
    RefusedEntry,
    SessionEvent,
)
from demoshape.web.app import create_app
from support.api import AUTH, settings_for
from support.erased import (
    DEMOGRAPHICS,
    DISTANCE,
    EXCLUSION_REASON,
    PAUSE_REASON,
    full_participant,
    holds,
)

PER_PARTICIPANT = (
    Demonstration,
    SessionEvent,
    QuestionnaireResponse,
    Demographics,
    RefusedEntry,
    BriefingShown,
    QuestionnaireExclusion,
)


def _context(client: TestClient) -> ServiceContext:
    context: ServiceContext = client.app.state.context  # type: ignore[attr-defined]
    return context


def _rows(client: TestClient, participant_id: int) -> dict[str, int]:
    """Rows per table that belong to the participant (its own row included)."""
    with _context(client).database.reading() as session:
        counts = {
            model.__tablename__: int(
                session.scalar(select(func.count()).where(model.participant_id == participant_id))
                or 0
            )
            for model in PER_PARTICIPANT
        }
        own = select(func.count()).where(Participant.id == participant_id)
        counts["participants"] = int(session.scalar(own) or 0)
    return counts


def _others(export: dict[str, Any], code: str) -> str:
    kept = {key: value for key, value in export.items() if key != "participants"}
    kept["participants"] = [p for p in export["participants"] if p["code"] != code]
    return json.dumps(kept, sort_keys=True)


def _csv_rows_without(csv: str, code: str) -> list[str]:
    return [line for line in csv.splitlines() if code not in line]


def test_an_erasure_deletes_every_row_and_changes_nobody_else(
    api: ApiClient, client: TestClient, study_id: int
) -> None:
    before_one = full_participant(api, study_id, 1, distinctive=False)
    erased = full_participant(api, study_id, 2)
    after_one = full_participant(api, study_id, 3, distinctive=False)
    others = (before_one["id"], after_one["id"])
    counts_before = {pid: _rows(client, pid) for pid in (*others, erased["id"])}
    assert all(n > 0 for n in counts_before[erased["id"]].values()), counts_before
    json_before, csv_before = api.export(study_id), api.export(study_id, "csv")
    assert erased["code"] in csv_before
    typed = DEMOGRAPHICS | {"ball_throwing_experience": None}
    assert api.participant(erased["id"])["demographics"] == typed
    exported = {p["code"]: p["demographics"] for p in json_before["participants"]}
    assert exported[erased["code"]] == typed
    analysis_before = api.analysis(study_id)

    assert api.raw.erase(erased["id"], "the participant asked").status_code == 200

    assert set(_rows(client, erased["id"]).values()) == {0}
    assert {pid: _rows(client, pid) for pid in others} == {p: counts_before[p] for p in others}
    json_after, csv_after = api.export(study_id), api.export(study_id, "csv")
    assert _others(json_after, erased["code"]) == _others(json_before, erased["code"])
    assert DEMOGRAPHICS["gender"] not in json.dumps(json_after)
    assert [p["code"] for p in json_after["participants"]] == [
        before_one["code"],
        after_one["code"],
    ]
    assert _csv_rows_without(csv_after, erased["code"]) == _csv_rows_without(
        csv_before, erased["code"]
    )
    assert erased["code"] not in csv_after
    listed = api.participants(study_id)
    assert [(p["id"], p["code"], p["ordinal"]) for p in listed] == [
        (p["id"], p["code"], p["ordinal"]) for p in (before_one, after_one)
    ]
    assert api.analysis(study_id) != analysis_before
    for answer in (
        api.raw.participant(erased["id"]),
        api.raw.session(erased["id"]),
        api.raw.demonstrations(erased["id"]),
        api.raw.questionnaire(erased["questionnaire_token"]),
        api.raw.submit_demonstration(erased["id"], {"landing_distance_m": 1.0}),
        api.raw.erase(erased["id"], "asked twice"),
    ):
        assert answer.status_code == 404, answer.text
    with _context(client).database.reading() as session:
        audits = session.scalars(select(Erasure)).all()
    assert [(a.study_id, a.erased_by, a.reason) for a in audits] == [
        (study_id, ENVIRONMENT_TOKEN, "the participant asked")
    ]


def test_an_erasure_needs_a_reason(api: ApiClient, client: TestClient, study_id: int) -> None:
    pid = api.enrol(study_id)["id"]
    path = f"/api/participants/{pid}"
    for body in (
        None,
        {},
        {"reason": ""},
        {"reason": 5},
        {"reason": "x" * 1001},
        {"reason": "ok", "x": 1},
    ):
        answer = client.request("DELETE", path, json=body)
        assert answer.status_code == 422, (body, answer.text)
    blank = api.raw.erase(pid, "   ")
    assert blank.status_code == 422
    assert blank.json()["errors"][0]["field"] == "reason"
    assert api.raw.participant(pid).status_code == 200
    assert api.raw.erase(999_999, "no such participant").status_code == 404


def test_an_erased_participant_frees_their_cell_and_keeps_their_id_and_ordinal(
    api: ApiClient, study_id: int
) -> None:
    enrolled = [api.enrol(study_id) for _ in range(4)]
    assert len({(tuple(p["condition_order"]), tuple(p["task_order"])) for p in enrolled}) == 4
    last = enrolled[-1]
    api.erase(last["id"], "the participant asked")
    replacement = api.enrol(study_id)
    assert (replacement["condition_order"], replacement["task_order"]) == (
        last["condition_order"],
        last["task_order"],
    )
    assert replacement["ordinal"] == 5
    # The erased participant had the highest id, which SQLite would give again.
    assert replacement["id"] > last["id"]
    assert replacement["code"] != last["code"]


def test_an_issued_tokens_erasure_names_the_token(
    api: ApiClient, client: TestClient, study_id: int
) -> None:
    token = api.create_token("erasure script")["token"]
    pid = api.enrol(study_id)["id"]
    answer = client.request(
        "DELETE",
        f"/api/participants/{pid}",
        json={"reason": "asked by e-mail"},
        headers={"Authorization": f"Bearer {token}"},
    )
    assert answer.status_code == 200, answer.text
    with _context(client).database.reading() as session:
        audit = session.scalars(select(Erasure)).one()
    # Minted with DEMOSHAPE_API_TOKEN, which speaks for the admin: the token is the admin's.
    assert audit.erased_by == "token 'erasure script' of user 'admin'"


def test_no_byte_of_an_erased_participant_is_left_in_the_sqlite_files(tmp_path: Path) -> None:
    # PostgreSQL's files, where the scrub is asked for: test_api_erasure_files.py.
    with TestClient(create_app(settings_for(tmp_path)), headers=AUTH) as client:
        _search_the_files_after_an_erasure(client)


def _search_the_files_after_an_erasure(client: TestClient) -> None:
    api = ApiClient(client)
    study_id = int(api.create_study("paper-ballthrow")["id"])
    database = sqlite_file(_context(client).database.url)
    assert database is not None
    erased = full_participant(api, study_id, 4)
    full_participant(api, study_id, 5, distinctive=False)
    needles = [
        erased["code"].encode(),
        erased["questionnaire_token"].encode(),
        PAUSE_REASON.encode(),
        EXCLUSION_REASON.encode(),
        DEMOGRAPHICS["gender"].encode(),
        struct.pack(">d", DISTANCE),
    ]
    checkpoint_once(database)
    wal = database.with_name(database.name + "-wal")
    assert holds(database, needles) == needles
    api.erase(erased["id"], "the participant asked")
    checkpoint_once(database)
    assert holds(database, needles) == []
    assert holds(wal, needles) == []
