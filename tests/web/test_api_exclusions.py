"""Questionnaire exclusions over the API: with a reason, undone with a reason, every decision
kept; the analysis leaves the answer out and counts it; the JSON export keeps the answer."""

from __future__ import annotations

import csv
import io
from typing import Any

from demoshape.client import ApiClient, paths
from support.walk import walk


def _answered(api: ApiClient, study_id: int, seed: int) -> int:
    pid = int(api.enrol(study_id)["id"])
    walk(api, pid, seed, until="questionnaire")
    participant = api.participant(pid)
    token = paths.questionnaire_token(participant["questionnaire_url"])
    answers = {
        item: 1 + (seed + i) % 5 for i, item in enumerate(participant["questionnaire_order"])
    }
    assert api.raw.submit_questionnaire(token, answers).status_code == 201
    return pid


def _counts(api: ApiClient, study_id: int) -> tuple[dict[str, int], list[int]]:
    analysis: dict[str, Any] = api.analysis(study_id)
    ns = [sum(s["n"] for s in item["summaries"].values()) for item in analysis["questionnaire"]]
    return analysis["questionnaire_answers"], ns


def test_an_excluded_answer_leaves_the_analysis_and_stays_in_the_export(
    api: ApiClient, study_id: int
) -> None:
    pids = [_answered(api, study_id, seed) for seed in (1, 2, 3)]
    assert _counts(api, study_id) == ({"analysed": 3, "excluded": 0}, [3, 3, 3])
    version = api.session(pids[0])["version"]
    excluded = api.raw.exclude_answer(pids[0], "answered before the session ended")
    assert excluded.status_code == 201, excluded.text
    assert excluded.json()["excluded"] is True
    assert _counts(api, study_id) == ({"analysed": 2, "excluded": 1}, [2, 2, 2])
    assert api.session(pids[0])["version"] == version
    again = api.raw.exclude_answer(pids[0], "twice")
    assert again.status_code == 409
    exported = {p["id"]: p for p in api.export(study_id, "json")["participants"]}
    kept = exported[pids[0]]["questionnaire"]
    assert kept["excluded"] is True and len(kept["answers"]) == 3
    assert [d["reason"] for d in kept["exclusions"]] == ["answered before the session ended"]
    assert exported[pids[1]]["questionnaire"]["excluded"] is False
    rows = list(csv.DictReader(io.StringIO(api.export(study_id, "questionnaire"))))
    assert len(rows) == 9
    codes = {p["id"]: p["code"] for p in exported.values()}
    first = [r for r in rows if r["participant_code"] == codes[pids[0]]]
    assert {(r["excluded"], r["decision_reason"]) for r in first} == {
        ("1", "answered before the session ended")
    }
    assert {r["excluded"] for r in rows if r not in first} == {"0"}
    assert all(r["score"] in {"1", "2", "3", "4", "5"} for r in rows)


def test_undoing_an_exclusion_is_recorded_beside_it(api: ApiClient, study_id: int) -> None:
    pid = _answered(api, study_id, 4)
    assert api.raw.include_answer(pid, "never excluded").status_code == 409
    api.exclude_answer(pid, "=HYPERLINK(1)")
    included = api.raw.include_answer(pid, "the check was wrong")
    assert included.status_code == 200, included.text
    state = api.exclusion(pid)
    assert state["excluded"] is False
    assert [(d["excluded"], d["reason"]) for d in state["decisions"]] == [
        (True, "=HYPERLINK(1)"),
        (False, "the check was wrong"),
    ]
    assert all(d["decided_by"] for d in state["decisions"])
    assert _counts(api, study_id)[0] == {"analysed": 1, "excluded": 0}
    rows = list(csv.DictReader(io.StringIO(api.export(study_id, "questionnaire"))))
    # The newest decision's reason, neutralised for a spreadsheet like every free-text cell.
    assert {(r["excluded"], r["decision_reason"]) for r in rows} == {("0", "the check was wrong")}
    api.exclude_answer(pid, "=HYPERLINK(2)")
    rows = list(csv.DictReader(io.StringIO(api.export(study_id, "questionnaire"))))
    assert {(r["excluded"], r["decision_reason"]) for r in rows} == {("1", "'=HYPERLINK(2)")}


def test_an_exclusion_needs_an_answer_and_a_reason(api: ApiClient, study_id: int) -> None:
    pid = int(api.enrol(study_id)["id"])
    assert api.raw.exclude_answer(pid, "no answer yet").status_code == 409
    answered = _answered(api, study_id, 5)
    for reason in ("", "   ", "a\x00b", "x" * 1001):
        response = api.raw.exclude_answer(answered, reason)
        assert response.status_code == 422, (reason, response.text)
    response = api.raw.request("POST", paths.exclusion(answered), json={})
    assert response.status_code == 422
    assert api.raw.exclude_answer(999_999, "nobody").status_code == 404
    assert api.exclusion(answered)["decisions"] == []


def test_erasure_removes_the_exclusions(api: ApiClient, study_id: int) -> None:
    pid = _answered(api, study_id, 6)
    other = _answered(api, study_id, 7)
    api.exclude_answer(pid, "answered at random")
    api.exclude_answer(other, "left early")
    api.erase(pid, "the participant asked")
    assert api.raw.exclusion(pid).status_code == 404
    assert _counts(api, study_id)[0] == {"analysed": 0, "excluded": 1}
