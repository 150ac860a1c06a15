"""A station whose view is stale cannot store over another station's action (If-Match)."""

from __future__ import annotations

from playwright.sync_api import Page, Route, expect

from demoshape.client import ApiClient
from support.browser import study_with_participant
from support.server import Server


def stored(api: ApiClient, pid: int) -> list[float | None]:
    response = api.raw.demonstrations(pid)
    assert response.status_code == 200, response.text
    return [d["landing_distance_m"] for d in response.json() if d["voided_at"] is None]


def test_an_entry_made_on_a_stale_view_is_refused_and_said(
    page: Page, server: Server, api: ApiClient
) -> None:
    _, participant = study_with_participant(api)
    pid = participant["id"]
    page.goto(f"{server.url}/#/participants/{pid}")
    expect(page.locator("#session-state")).to_have_text("familiarisation")
    page.locator("#distance").fill("0.9")
    page.locator("#distance").press("Enter")
    expect(page.locator("#entries-table tbody tr")).to_have_count(1)

    # This page keeps seeing the session as it was, and meanwhile another station enters a throw.
    stale = api.raw.session(pid).text

    def stale_session(route: Route) -> None:
        route.fulfill(status=200, content_type="application/json", body=stale)

    page.route("**/api/participants/*/session", stale_session)
    other = api.raw.submit_demonstration(pid, {"landing_distance_m": 1.0})
    assert other.status_code == 201, other.text

    page.locator("#distance").fill("1.1")
    page.locator("#distance").press("Enter")
    expect(page.locator("#feedback")).to_contain_text("Not stored: 1.1")
    expect(page.locator("#feedback")).to_contain_text("another station or tab")
    assert stored(api, pid) == [0.9, 1.0]

    # Once it reads the session as it is, the next entry is stored.
    page.unroute("**/api/participants/*/session")
    expect(page.locator("#familiarisation")).to_contain_text("Throws so far: 2")
    page.locator("#distance").fill("1.2")
    page.locator("#distance").press("Enter")
    expect(page.locator("#entries-table tbody tr")).to_have_count(3)
    assert stored(api, pid) == [0.9, 1.0, 1.2]
