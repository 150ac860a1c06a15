"""The experimenter's station driven with the keyboard: step changes announced, keys never
lost, the entry field focused whenever the session takes a throw, final actions confirmed."""

from __future__ import annotations

import re
from typing import Any

from playwright.sync_api import Page, expect

from demoshape.client import ApiClient
from support.browser import study_with_participant
from support.server import Server


def stored(api: ApiClient, pid: int) -> list[tuple[float | None, int]]:
    """The participant's live demonstrations: (distance, step index)."""
    return [
        (d["landing_distance_m"], d["step_index"])
        for d in api.demonstrations(pid)
        if d["voided_at"] is None
    ]


def open_session(page: Page, server: Server, api: ApiClient) -> dict[str, Any]:
    _, participant = study_with_participant(api)
    page.goto(f"{server.url}/#/participants/{participant['id']}")
    expect(page.locator("#session-state")).to_have_text("familiarisation")
    expect(page.locator("#distance")).to_be_focused()
    return participant


def type_throw(page: Page, value: str) -> None:
    """Type a distance where the focus is, and Enter."""
    page.keyboard.type(value)
    page.keyboard.press("Enter")


def test_a_step_change_is_announced_and_keys_typed_meanwhile_are_kept(
    page: Page, server: Server, api: ApiClient
) -> None:
    pid = open_session(page, server, api)["id"]
    for value in ("0.9", "1.0", "1.1"):
        type_throw(page, value)
        expect(page.locator("#feedback")).to_contain_text(f"Recorded {float(value):.3f}")
    announcement = page.locator("#step-announcement")
    expect(announcement).to_be_visible()
    expect(page.locator("#announce-title")).to_contain_text("Finished: Familiarisation")
    expect(page.locator("#announce-tell")).to_contain_text("The robot")
    # Digits typed while it shows go to the entry field; Enter only acknowledges.
    type_throw(page, "0,75")
    expect(announcement).to_be_hidden()
    expect(page.locator("#distance")).to_be_focused()
    expect(page.locator("#distance")).to_have_value("0,75")
    assert len(stored(api, pid)) == 3
    # The step's old message is gone; the next Enter stores the kept value in the new step.
    expect(page.locator("#feedback")).to_have_text("")
    page.keyboard.press("Enter")
    expect(page.locator("#feedback")).to_contain_text("Recorded 0.750")
    block = api.session(pid)["current_step"]["index"]
    assert stored(api, pid)[-1] == (0.75, block)


def test_focus_returns_to_the_entry_field_after_a_void_and_a_resume(
    page: Page, server: Server, api: ApiClient
) -> None:
    pid = open_session(page, server, api)["id"]
    type_throw(page, "1.9")
    expect(page.locator("#feedback")).to_contain_text("Recorded 1.900")
    page.get_by_role("button", name="Void / re-enter entry").first.click()
    page.keyboard.type("typed the wrong value")
    page.keyboard.press("Enter")
    expect(page.locator("#void-dialog")).to_be_hidden()
    type_throw(page, "0.9")
    expect(page.locator("#feedback")).to_contain_text("Recorded 0.900")
    page.locator("#pause").click()
    expect(page.locator("#session-state")).to_have_text("paused")
    page.locator("#resume").click()
    expect(page.locator("#session-state")).to_have_text("familiarisation")
    expect(page.locator("#distance")).to_be_focused()
    type_throw(page, "1.0")
    expect(page.locator("#feedback")).to_contain_text("Recorded 1.000")
    assert [d for d, _ in stored(api, pid)] == [0.9, 1.0]


def test_ending_familiarisation_and_withdrawing_ask_first(
    page: Page, server: Server, api: ApiClient
) -> None:
    pid = open_session(page, server, api)["id"]
    page.locator("#end-familiarisation").click()
    expect(page.locator("#confirm-text")).to_contain_text("cannot be undone")
    page.keyboard.press("Escape")
    expect(page.locator("#void-dialog")).to_be_hidden()
    expect(page.locator("#distance")).to_be_focused()
    assert api.session(pid)["state"] == "familiarisation"
    page.locator("#end-familiarisation").click()
    page.locator("#confirm-yes").click()
    expect(page.locator("#step-announcement")).to_be_visible()
    assert api.session(pid)["state"] == "block"
    page.keyboard.press("Enter")
    page.locator("#withdraw").click()
    page.locator("#confirm-yes").click()
    expect(page.locator("#confirm-error")).to_have_text("Give a reason first")
    page.locator("#confirm-reason").fill("felt unwell")
    page.locator("#confirm-yes").click()
    expect(page.locator("#session-state")).to_have_text("withdrawn")
    assert api.session(pid)["state"] == "withdrawn"


def drive_to_questionnaire(api: ApiClient, pid: int) -> None:
    """Over the API: practice skipped, every block of the first condition filled."""
    for _ in range(100):
        state = api.session(pid)["state"]
        if state == "questionnaire":
            return
        if state == "familiarisation":
            api.end_familiarisation(pid, "driven by the test")
        else:
            api.submit_demonstration(pid, {"landing_distance_m": 0.8})
    raise AssertionError("the questionnaire never came")


def test_the_applied_range_and_the_tolerance_band_are_said_at_entry(
    page: Page, server: Server, api: ApiClient
) -> None:
    pid = open_session(page, server, api)["id"]
    help_line = page.locator("#distance-help")
    expect(help_line).to_contain_text("valid 0.275–1.525 m (0.30–1.50 m and its 0.025 m")
    page.keyboard.type("1.52")
    expect(help_line).to_contain_text("Within the 0.025 m tolerance")
    page.keyboard.press("Enter")
    expect(page.locator("#feedback")).to_contain_text("Recorded 1.520 m.")
    page.keyboard.type("1.54")
    expect(help_line).to_contain_text("Outside the valid area (0.275–1.525 m)")
    page.keyboard.press("Enter")
    expect(page.locator("#feedback")).to_contain_text("Recorded 1.540 m (invalid).")
    row = page.locator("#entries-table tbody tr")
    # Intervals are named by their range on the page (0-based in the API and the exports).
    expect(row.nth(1)).to_contain_text("1.30–1.50 m")
    assert [(d["valid"], d["interval"]) for d in api.demonstrations(pid)] == [
        (True, 5),
        (False, None),
    ]


def test_the_robot_and_the_participant_get_separate_lines(
    page: Page, server: Server, api: ApiClient
) -> None:
    study_id, _ = study_with_participant(api)
    enrolled = api.raw.enrol(
        study_id,
        condition_order=["active", "natural"],
        task_order=["backward", "forward"],
        override_reason="active first",
    )
    pid = enrolled.json()["id"]
    api.end_familiarisation(pid, "skip")
    page.goto(f"{server.url}/#/participants/{pid}")
    nxt = api.session(pid)["next"]
    way = "toward" if nxt["toward_target_area"] else "away from"
    expect(page.locator("#headline")).to_have_text(
        f"Move the robot {abs(nxt['base_offset_m']):.2f} m {way} the target area"
    )
    # In the backward task the target area is behind the robot: a backward move nears it.
    assert nxt["toward_target_area"] == (nxt["move"] == "backward")
    expect(page.locator("#tell")).to_have_text(
        "Tell the participant: Throw the ball at the target landing area."
    )
    expect(page.locator("#target-interval")).to_contain_text("For you, not the participant")


def test_a_questionnaire_link_to_this_computer_is_flagged(
    page: Page, server: Server, api: ApiClient
) -> None:
    _, participant = study_with_participant(api)
    drive_to_questionnaire(api, participant["id"])
    page.goto(f"{server.url}/#/participants/{participant['id']}")
    expect(page.locator("#questionnaire-link")).to_have_attribute("href", re.compile("127.0.0.1"))
    expect(page.locator("#questionnaire-loopback")).to_contain_text("DEMOSHAPE_PUBLIC_URL")
