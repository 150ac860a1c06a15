"""Excluding a questionnaire answer on the study page, with the keyboard: the reason typed in
the page's dialog, the analysis shown without the answer, and undone the same way."""

from __future__ import annotations

from pathlib import Path

from playwright.sync_api import Page, expect

from demoshape.client import ApiClient, paths
from support.browser import screenshot, study_with_participant
from support.server import Server
from support.walk import walk


def answered(api: ApiClient, study_id: int, pid: int, seed: int) -> None:
    """Drive the participant through the questionnaire over the API."""
    walk(api, pid, seed, until="questionnaire")
    participant = api.participant(pid)
    token = paths.questionnaire_token(participant["questionnaire_url"])
    api.submit_questionnaire(token, dict.fromkeys(participant["questionnaire_order"], 3))


def test_an_excluded_answer_leaves_the_analysis_shown_and_comes_back(
    page: Page, server: Server, api: ApiClient, shots: Path
) -> None:
    study_id, first = study_with_participant(api)
    second = api.enrol(study_id)
    answered(api, study_id, first["id"], 1)
    answered(api, study_id, second["id"], 2)
    page.goto(f"{server.url}/#/studies/{study_id}")
    counted = page.locator("#answers-counted")
    expect(counted).to_have_text("2 answers analysed, 0 excluded by hand.")
    n_cells = page.locator("#analysis-questionnaire tbody tr td:last-child")
    expect(n_cells.first).to_have_text("2")
    button = page.locator(f"#exclusion-{first['id']}")
    button.focus()
    page.keyboard.press("Enter")
    expect(page.locator("#exclusion-dialog")).to_be_visible()
    expect(page.locator("#confirm-reason")).to_be_focused()
    page.keyboard.press("Enter")
    expect(page.locator("#confirm-error")).to_have_text("Give a reason first")
    page.keyboard.type("answered before the last block")
    expect(page.locator("#confirm-error")).to_have_text("")
    screenshot(page, shots, "study-exclusion-dialog")
    page.keyboard.press("Enter")
    expect(counted).to_have_text("1 answer analysed, 1 excluded by hand.")
    expect(n_cells.first).to_have_text("1")
    expect(page.locator("#questionnaire-excluded")).to_contain_text("1 answer excluded")
    row = page.locator(f'#answers-table tr[data-participant="{first["code"]}"]')
    expect(row).to_contain_text("excluded: answered before the last block")
    expect(page.locator(f"#exclusion-{first['id']}")).to_be_focused()
    screenshot(page, shots, "study-answers", "#answers")
    assert api.exclusion(first["id"])["excluded"] is True
    # Escape cancels and changes nothing; Enter with a reason counts it again.
    page.keyboard.press("Enter")
    expect(page.locator("#exclusion-dialog")).to_be_visible()
    page.keyboard.press("Escape")
    expect(page.locator("#exclusion-dialog")).to_be_hidden()
    assert api.exclusion(first["id"])["excluded"] is True
    page.keyboard.press("Enter")
    expect(page.locator("#confirm-reason")).to_be_focused()  # typed only once it takes it
    page.keyboard.type("the check was wrong")
    page.keyboard.press("Enter")
    expect(counted).to_have_text("2 answers analysed, 0 excluded by hand.")
    reasons = [d["reason"] for d in api.exclusion(first["id"])["decisions"]]
    assert reasons == ["answered before the last block", "the check was wrong"]
