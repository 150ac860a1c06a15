"""The active condition's briefing on the station, driven with the keyboard: shown at the start
of the block, acknowledged with Enter, recorded once, digits typed meanwhile kept."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from playwright.sync_api import Page, expect

from demoshape.client import ApiClient
from demoshape.study.protocol import PAPER_ACTIVE_BRIEFING
from e2e.test_station import stored, type_throw
from support.browser import screenshot
from support.server import Server


def active_first(api: ApiClient) -> dict[str, Any]:
    """A participant of a new paper-preset study who starts with the active condition."""
    study_id = int(api.create_study("paper-ballthrow")["id"])
    participant: dict[str, Any] = api.enrol(
        study_id,
        condition_order=["active", "natural"],
        task_order=["forward", "backward"],
        override_reason="the briefing's test",
    )
    return participant


def test_the_briefing_shows_as_the_active_block_starts_and_enter_records_it_once(
    page: Page, server: Server, api: ApiClient
) -> None:
    pid = active_first(api)["id"]
    for _ in range(2):
        api.submit_demonstration(pid, {"landing_distance_m": 0.9})
    page.goto(f"{server.url}/#/participants/{pid}")
    expect(page.locator("#distance")).to_be_focused()
    type_throw(page, "0.9")
    announcement = page.locator("#step-announcement")
    expect(announcement).to_be_visible()
    expect(page.locator("#briefing-text")).to_have_text(PAPER_ACTIVE_BRIEFING)
    expect(page.locator("#announce-title")).to_contain_text("Finished: Familiarisation")
    type_throw(page, "1,1")
    expect(announcement).to_be_hidden()
    expect(page.locator("#distance")).to_have_value("1,1")
    block = api.session(pid)["current_step"]["index"]
    _recorded(page, api, pid, [block])
    page.keyboard.press("Enter")
    expect(page.locator("#feedback")).to_contain_text("Recorded 1.100")
    assert stored(api, pid)[-1] == (1.1, block)
    assert [b["step_index"] for b in api.briefings(pid)] == [block]


def _recorded(page: Page, api: ApiClient, pid: int, steps: list[int]) -> None:
    """Wait until the server holds the briefings of ``steps`` (the page records in the back)."""
    page.wait_for_function(
        """async ([pid, n]) => {
          const token = localStorage.getItem("demoshape.token");
          const r = await fetch(`/api/participants/${pid}/briefings`,
            { headers: { Authorization: `Bearer ${token}` } });
          return r.ok && (await r.json()).length === n;
        }""",
        arg=[pid, len(steps)],
    )
    assert [b["step_index"] for b in api.briefings(pid)] == steps


def test_a_page_opened_on_a_fresh_active_block_briefs_until_it_is_recorded(
    page: Page, server: Server, api: ApiClient, shots: Path
) -> None:
    pid = active_first(api)["id"]
    api.end_familiarisation(pid)
    block = api.session(pid)["current_step"]["index"]
    page.goto(f"{server.url}/#/participants/{pid}")
    announcement = page.locator("#step-announcement")
    expect(announcement).to_be_visible()
    expect(page.locator("#announce-title")).to_contain_text("Before this block")
    expect(page.locator("#briefing-text")).to_have_text(PAPER_ACTIVE_BRIEFING)
    screenshot(page, shots, "session-briefing")
    page.keyboard.press("Enter")
    expect(announcement).to_be_hidden()
    expect(page.locator("#distance")).to_be_focused()
    _recorded(page, api, pid, [block])
    # Opened again, the page knows it was given: no announcement, the entry field has focus.
    with page.expect_response(lambda r: r.url.endswith(f"/api/participants/{pid}/briefings")):
        page.reload()
    expect(page.locator("#distance")).to_be_focused()
    expect(announcement).to_be_hidden()
    assert len(api.briefings(pid)) == 1
