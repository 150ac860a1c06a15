"""The landing-distance input validates as the experimenter types; nothing invalid is sent."""

from __future__ import annotations

from playwright.sync_api import Page, expect

from demoshape.client import ApiClient
from support.browser import study_with_participant
from support.server import Server


def stored(api: ApiClient, pid: int) -> list[float | None]:
    response = api.raw.demonstrations(pid)
    assert response.status_code == 200, response.text
    return [d["landing_distance_m"] for d in response.json()]


def test_distance_validation(page: Page, server: Server, api: ApiClient) -> None:
    _, participant = study_with_participant(api)
    pid = participant["id"]
    page.goto(f"{server.url}/#/participants/{pid}")
    distance = page.locator("#distance")
    help_text = page.locator("#distance-help")
    record = page.locator("#record")
    expect(distance).to_be_focused()

    for text, message in (
        ("abc", "Not a number"),
        ("0.8.5", "Not a number"),
        ("-0.5", "cannot be negative"),
        ("50", "not a plausible throw"),
        ("1e400", "Not a number"),
    ):
        distance.fill(text)
        expect(help_text).to_contain_text(message)
        expect(distance).to_have_attribute("aria-invalid", "true")
        expect(record).to_be_disabled()
        distance.press("Enter")
        expect(help_text).to_contain_text(message)

    distance.fill("1.8")
    expect(help_text).to_contain_text("Outside the valid area")
    expect(distance).to_have_attribute("aria-invalid", "false")
    expect(record).to_be_enabled()
    assert stored(api, pid) == []

    distance.fill("0,85")  # a decimal comma is accepted
    distance.press("Enter")
    expect(page.locator("#entries-table tbody tr")).to_have_count(1)
    expect(distance).to_have_value("")
    assert stored(api, pid) == [0.85]
    expect(page.locator("#fam-consecutive")).to_have_text("1 of 3")
    expect(page.locator("#fam-timer")).to_contain_text("of 5:00")
