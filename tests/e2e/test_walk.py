"""A whole participant of the paper's protocol through the dashboard and the participant page."""

from __future__ import annotations

import random
import re
from pathlib import Path
from typing import Any

from playwright.sync_api import Browser, Page, expect

from demoshape.client import ApiClient
from e2e.test_analysis import fixed
from support.browser import PHONE, acknowledge_step, new_context, screenshot
from support.server import Server


def session_of(api: ApiClient, pid: int) -> dict[str, Any]:
    response = api.raw.session(pid)
    assert response.status_code == 200, response.text
    body: dict[str, Any] = response.json()
    return body


def enter(page: Page, value: str | None) -> None:
    """Type a distance and press Enter (``None``: the invalid-throw button); wait for the row."""
    rows = page.locator("#entries-table tbody tr")
    before = rows.first.get_attribute("data-id") if rows.count() else None
    if value is None:
        page.locator("#invalid-throw").click()
    else:
        page.locator("#distance").fill(value)
        page.locator("#distance").press("Enter")
    if before is None:
        expect(rows.first).to_be_visible()
    else:
        expect(rows.first).not_to_have_attribute("data-id", before)
    expect(page.locator("#pending-notice")).to_be_hidden()


def aimed(instruction: dict[str, Any], rng: random.Random) -> str:
    bounds = instruction.get("target_interval_m")
    if bounds is None:
        return f"{rng.uniform(0.35, 1.45):.3f}"
    low, high = bounds
    return f"{rng.uniform(low + 0.01, high - 0.01):.3f}"


def answer_questionnaire(browser: Browser, url: str, shots: Path) -> dict[str, int]:
    """On a phone-sized page, with the keyboard only; returns the answers given by item id."""
    phone = new_context(browser, signed_in=False, viewport=PHONE)
    try:
        page = phone.new_page()
        page.goto(url)
        fieldsets = page.locator("fieldset.likert")
        expect(fieldsets).to_have_count(3)
        screenshot(page, shots, "questionnaire")
        # Submitting with nothing answered is refused, and says so.
        page.locator("#submit").focus()
        page.keyboard.press("Enter")
        expect(page.locator("#form-error")).to_contain_text("Please answer every question")
        expect(page.locator("#thanks")).to_have_count(0)
        # Keyboard only: Tab to each group, Space picks 1, ArrowRight moves up the scale.
        page.locator("#scale-help").click()
        answers: dict[str, int] = {}
        ids = [str(f.get_attribute("id")).removeprefix("item-") for f in fieldsets.all()]
        for index, item in enumerate(ids):
            score = 1 + (index * 2 + 1) % 5
            page.keyboard.press("Tab")
            page.keyboard.press("Space")
            for _ in range(score - 1):
                page.keyboard.press("ArrowRight")
            expect(page.locator(f"#answer-{item}-{score}")).to_be_checked()
            answers[item] = score
        page.keyboard.press("Tab")
        expect(page.locator("#submit")).to_be_focused()
        page.keyboard.press("Enter")
        expect(page.locator("#thanks")).to_be_focused()
        screenshot(page, shots, "questionnaire-thanks")
        # One submission: the link now only thanks.
        page.reload()
        expect(page.locator("#thanks")).to_be_visible()
        expect(page.locator("fieldset")).to_have_count(0)
        return answers
    finally:
        phone.close()


def acknowledged(page: Page, shots: Path, shot_taken: set[str]) -> list[str]:
    """The title of the step announcement showing, once dismissed (the first finished block
    is photographed first); none when there is none."""
    if "announcement" not in shot_taken and page.locator("#announce-deviation").is_visible():
        shot_taken.add("announcement")
        screenshot(page, shots, "session-step-finished")
    title = acknowledge_step(page)
    return [] if title is None else [title]


def test_whole_participant(browser: Browser, server: Server, api: ApiClient, shots: Path) -> None:
    rng = random.Random(4)
    context = new_context(browser, signed_in=False)
    page = context.new_page()

    # Sign in.
    page.goto(server.url + "/")
    expect(page.locator("#login-title")).to_be_visible()
    screenshot(page, shots, "login")
    page.locator("#password").fill("wrong password")
    page.locator("#password").press("Enter")
    expect(page.locator("#login-error")).to_have_text("Wrong username or password")
    page.locator("#password").fill("correct horse battery")
    page.locator("#password").press("Enter")
    expect(page.get_by_role("heading", name="Studies", exact=True)).to_be_visible()

    # Create a study from the preset and enrol.
    page.locator("#create-preset").click()
    expect(page).to_have_url(re.compile(r"#/studies/\d+$"))
    study_id = int(page.url.rsplit("/", 1)[1])
    page.locator("#enrol").click()
    enrolled = page.locator("#enrolled")
    expect(enrolled).to_contain_text("Enrolled P-")
    (participant,) = api.participants(study_id)
    pid = participant["id"]
    conditions = " → ".join(participant["condition_order"])
    expect(enrolled).to_contain_text(f"Conditions: {conditions}")
    expect(enrolled).to_contain_text("Tasks: " + " → ".join(participant["task_order"]))
    page.locator("#run-new").click()
    expect(page.locator("#session-state")).to_have_text("familiarisation")

    voided = invalid = outside = False
    answers: dict[str, int] = {}
    shot_taken: set[str] = set()
    announced: list[str] = []
    for _ in range(200):
        session = session_of(api, pid)
        state, nxt = session["state"], session["next"]
        expect(page.locator("#session-state")).to_have_text(state)
        announced.extend(acknowledged(page, shots, shot_taken))
        if state == "done":
            break
        if state == "familiarisation":
            expect(page.locator("#headline")).to_have_text("Robot stays where it is")
            fam = nxt["familiarisation"]
            expect(page.locator("#fam-consecutive")).to_have_text(
                f"{fam['consecutive_valid']} of {fam['needed']}"
            )
            if not outside:
                enter(page, "1.9")  # outside the valid area: stored, not counted
                outside = True
                expect(page.locator("#fam-consecutive")).to_have_text("0 of 3")
                continue
            if "familiarisation" not in shot_taken:
                shot_taken.add("familiarisation")
                screenshot(page, shots, "session-familiarisation")
            enter(page, "0.900")
            continue
        if state == "questionnaire":
            if "questionnaire" not in shot_taken:
                shot_taken.add("questionnaire")
                expect(page.locator("#qr svg")).to_be_visible()
                screenshot(page, shots, "session-questionnaire")
            url = page.locator("#questionnaire-link").get_attribute("href")
            assert url is not None
            assert url.endswith(participant["questionnaire_url"])
            answers = answer_questionnaire(browser, url, shots)
            # The dashboard notices the submission by itself (it polls the server).
            expect(page.locator("#session-state")).to_have_text("block")
            continue
        assert state == "block", state
        k, needed = nxt["demonstration_number"], nxt["demonstrations_needed"]
        expect(page.locator("#k-of-n")).to_have_text(f"Demonstration {k} of {needed}")
        if nxt["condition"] == "active":
            bounds = nxt["target_interval_m"]
            expect(page.locator("#target-interval")).to_contain_text(
                f"{bounds[0]:.2f}–{bounds[1]:.2f} m"
            )
            offset = nxt["base_offset_m"]
            headline = "Robot stays where it is"
            if abs(offset) >= 0.0005:
                way = "toward" if nxt["toward_target_area"] else "away from"
                headline = f"Move the robot {abs(offset):.2f} m {way} the target area"
            expect(page.locator("#headline")).to_have_text(headline)
            expect(page.locator("#tell")).to_contain_text("at the target landing area")
            if k == 7 and "active" not in shot_taken:
                shot_taken.add("active")
                screenshot(page, shots, "session-active")
        else:
            expect(page.locator("#target-interval")).to_contain_text("Natural")
        if not invalid and k == 2:
            enter(page, None)
            invalid = True
            continue
        if not voided and k == 3:
            enter(page, "1.450")
            row = page.locator("#entries-table tbody tr").first
            demo_id = row.get_attribute("data-id")
            row.get_by_role("button").click()
            page.locator("#void-confirm").click()
            expect(page.locator("#void-error")).to_contain_text("Give a reason")
            page.locator("#void-reason").fill("typed the wrong number")
            page.locator("#void-reenter").fill("0.55")
            page.locator("#void-confirm").click()
            expect(page.locator(f'#entries-table tr[data-id="{demo_id}"]')).to_have_class("voided")
            voided = True
            continue
        enter(page, aimed(nxt, rng))
    else:
        raise AssertionError("the session never finished")
    expect(page.locator("#headline")).to_have_text("Session complete")
    # Every step's end was announced, in order.
    steps = session_of(api, pid)["steps"]
    assert len(announced) == len(steps), announced
    assert all(title.startswith("Finished: ") for title in announced)

    # What the server stored.
    exported = api.export(study_id, "json")
    (record,) = exported["participants"]
    assert record["state"] == "done"
    assert record["questionnaire"]["answers"] == answers
    demos = record["demonstrations"]
    kept = [d for d in demos if d["voided_at"] is None]
    for condition in ("natural", "active"):
        for task in ("forward", "backward"):
            block = [
                d
                for d in kept
                if d["phase"] == "block" and d["condition"] == condition and d["task"] == task
            ]
            assert sum(d["valid"] for d in block) == 12, (condition, task)
    (void,) = [d for d in demos if d["voided_at"] is not None]
    assert void["void_reason"] == "typed the wrong number"
    assert void["landing_distance_m"] == 1.45
    (again,) = [d for d in demos if d["replaces_id"] == void["id"]]
    assert again["landing_distance_m"] == 0.55
    missed = [d for d in demos if d["phase"] == "block" and d["landing_distance_m"] is None]
    assert len(missed) == 1
    assert not missed[0]["valid"]
    assert any(d["phase"] == "familiarisation" and not d["valid"] for d in demos)

    # The overview shows progress and e_dev per condition and task, as the analysis has them.
    deviations = {
        task: body["deviation"]["deviations"]
        for task, body in api.analysis(study_id)["tasks"].items()
    }
    ordinal = str(participant["ordinal"])
    page.goto(f"{server.url}/#/studies/{study_id}")
    row = page.locator(f'#participants tr[data-participant="{participant["code"]}"]')
    expect(row).to_contain_text("48/48")
    expect(row).to_contain_text(fixed(deviations["forward"]["active"][ordinal]))
    expect(row).to_contain_text(fixed(deviations["backward"]["natural"][ordinal]))
    screenshot(page, shots, "study")
    page.goto(f"{server.url}/#/studies")
    expect(page.locator(f'a[href="#/studies/{study_id}"]')).to_have_text(exported["study"]["name"])
    screenshot(page, shots, "studies")
    context.close()
