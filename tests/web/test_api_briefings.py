"""Briefings over the API: recorded once per block, never advancing the session's version nor
gating throws, listed, exported, and erased with the participant."""

from __future__ import annotations

import random
from collections.abc import Callable
from typing import Any

from fastapi.testclient import TestClient
from sqlalchemy import func, select

from demoshape.client import ApiClient
from demoshape.services.context import ServiceContext
from demoshape.store.models import BriefingShown
from demoshape.study.protocol import PAPER_ACTIVE_BRIEFING, paper_ballthrow
from support.walk import submit, throw_for, walk


def _steps(api: ApiClient, pid: int, kind: str, condition: str | None = None) -> list[int]:
    steps = api.session(pid)["steps"]
    return [
        s["index"]
        for s in steps
        if s["kind"] == kind and (condition is None or s["condition"] == condition)
    ]


def _rows(client: TestClient) -> int:
    context: ServiceContext = client.app.state.context  # type: ignore[attr-defined]
    with context.database.reading() as session:
        return int(session.scalar(select(func.count()).select_from(BriefingShown)) or 0)


def test_a_briefing_is_recorded_once_and_leaves_the_version_alone(
    api: ApiClient, client: TestClient, study_id: int
) -> None:
    pid = int(api.enrol(study_id)["id"])
    step = _steps(api, pid, "block", "active")[0]
    before = api.raw.session(pid)
    first = api.raw.record_briefing(pid, step)
    assert first.status_code == 201, first.text
    shown = first.json()
    assert (shown["step_index"], shown["condition"]) == (step, "active")
    assert shown["text"] == PAPER_ACTIVE_BRIEFING
    again = api.raw.record_briefing(pid, step)
    assert again.status_code == 201
    assert again.headers["Idempotent-Replayed"] == "true"
    assert again.json()["shown_at"] == shown["shown_at"]
    assert api.briefings(pid) == [shown]
    assert _rows(client) == 1
    after = api.raw.session(pid)
    assert after.headers["ETag"] == before.headers["ETag"]
    assert after.json() == before.json()


def test_only_a_block_with_a_briefing_can_be_recorded(api: ApiClient, study_id: int) -> None:
    pid = int(api.enrol(study_id)["id"])
    natural = _steps(api, pid, "block", "natural")[0]
    practice = _steps(api, pid, "familiarisation")[0]
    # A well-formed step that is no briefed block of this session conflicts with the session.
    for step in (natural, practice, 99):
        response = api.raw.record_briefing(pid, step)
        assert response.status_code == 409, response.text
        assert (
            f"step {step}" in response.json()["detail"]
            or "no briefing" in (response.json()["detail"])
        )
    for bad in (-1, "1", None, 1.5):
        response = api.raw.request(
            "POST", f"/api/participants/{pid}/briefings", json={"step_index": bad}
        )
        assert response.status_code == 422
    assert api.raw.record_briefing(999_999, natural).status_code == 404
    assert api.briefings(pid) == []


def _throw_until(
    api: ApiClient, pid: int, done: Callable[[dict[str, Any]], bool], name: str
) -> None:
    """Throw (answering the questionnaire) until ``done(session)``."""
    rng = random.Random(pid)
    for throw in range(200):
        session = api.session(pid)
        if done(session):
            return
        if session["state"] == "questionnaire":
            walk(api, pid, throw, until="block")
        else:
            submit(api, pid, throw_for(session["next"], rng), f"{name}-{throw}")
    raise AssertionError("the session never got there")


def test_a_whole_active_block_is_posted_without_any_briefing(api: ApiClient, study_id: int) -> None:
    pid = int(api.enrol(study_id)["id"])
    step = _steps(api, pid, "block", "active")[0]
    _throw_until(api, pid, lambda s: s["current_step"]["index"] == step, "before")
    _throw_until(api, pid, lambda s: s["current_step"]["index"] != step, "block")
    finished = next(s for s in api.session(pid)["steps"] if s["index"] == step)
    assert finished["valid"] == 12
    assert api.briefings(pid) == []


def test_the_export_lists_the_briefings_and_erasure_removes_them(
    api: ApiClient, client: TestClient, study_id: int
) -> None:
    pid = int(api.enrol(study_id)["id"])
    other = int(api.enrol(study_id)["id"])
    for who in (pid, other):
        api.record_briefing(who, _steps(api, who, "block", "active")[0])
    exported: dict[str, Any] = api.export(study_id, "json")
    shown = {p["id"]: p["briefings_shown"] for p in exported["participants"]}
    assert [b["condition"] for b in shown[pid]] == ["active"]
    assert shown[pid][0]["step_index"] == _steps(api, pid, "block", "active")[0]
    api.erase(pid, "the participant asked")
    assert _rows(client) == 1
    assert [b["condition"] for b in api.briefings(other)] == ["active"]


def test_the_preset_gives_the_paper_briefing_for_the_active_condition_only() -> None:
    protocol = paper_ballthrow()
    assert protocol.briefing("active") == PAPER_ACTIVE_BRIEFING
    assert protocol.briefing("natural") is None
