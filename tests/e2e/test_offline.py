"""Entries that cannot be sent are kept, shown as not yet sent, and stored exactly once."""

from __future__ import annotations

import json
from collections.abc import Iterator
from pathlib import Path

import pytest
from playwright.sync_api import BrowserContext, Page, Route, expect

from demoshape.client import ApiClient, connect
from support.api import TOKEN
from support.browser import acknowledge_step, study_with_participant
from support.server import Server


def stored(api: ApiClient, pid: int) -> list[float | None]:
    response = api.raw.demonstrations(pid)
    assert response.status_code == 200, response.text
    return [d["landing_distance_m"] for d in response.json()]


def queued(page: Page) -> list[dict[str, object]]:
    value: list[dict[str, object]] = json.loads(
        page.evaluate("() => localStorage.getItem('demoshape.pending') || '[]'")
    )
    return value


def open_session(page: Page, server: Server, pid: int) -> None:
    page.goto(f"{server.url}/#/participants/{pid}")
    expect(page.locator("#session-state")).to_have_text("familiarisation")
    expect(page.locator("#distance")).to_be_focused()


def test_offline_entry_is_retried_once(
    context: BrowserContext, page: Page, server: Server, api: ApiClient
) -> None:
    _, participant = study_with_participant(api)
    pid = participant["id"]
    open_session(page, server, pid)
    context.set_offline(True)
    page.locator("#distance").fill("0.9")
    page.locator("#distance").press("Enter")
    notice = page.locator("#pending-notice")
    expect(notice).to_contain_text("1 entry not yet sent")
    expect(page.locator("#unsent")).to_be_visible()
    (entry,) = queued(page)
    assert entry["landing_distance_m"] == 0.9
    assert stored(api, pid) == []
    context.set_offline(False)
    expect(notice).to_be_hidden()
    expect(page.locator("#entries-table tbody tr")).to_have_count(1)
    assert stored(api, pid) == [0.9]
    assert queued(page) == []


def test_lost_response_is_not_stored_twice(page: Page, server: Server, api: ApiClient) -> None:
    """The server stores the throw but the answer never arrives: the retry is replayed."""
    _, participant = study_with_participant(api)
    pid = participant["id"]
    open_session(page, server, pid)
    keys: list[str | None] = []

    def lose_first_answer(route: Route) -> None:
        if route.request.method != "POST":
            route.continue_()
            return
        keys.append(route.request.headers.get("idempotency-key"))
        if len(keys) == 1:
            response = route.fetch()
            assert response.status == 201
            route.abort("connectionreset")
        else:
            route.continue_()

    page.route("**/api/participants/*/demonstrations", lose_first_answer)
    page.locator("#distance").fill("0.75")
    page.locator("#distance").press("Enter")
    expect(page.locator("#pending-notice")).to_contain_text("not yet sent")
    expect(page.locator("#pending-notice")).to_be_hidden()
    expect(page.locator("#entries-table tbody tr")).to_have_count(1)
    assert len(keys) >= 2
    assert len(set(keys)) == 1
    assert stored(api, pid) == [0.75]


@pytest.fixture
def own_server(tmp_path: Path) -> Iterator[Server]:
    """A server this test may stop and restart."""
    running = Server(tmp_path)
    running.start()
    yield running
    running.stop()


def test_server_restart_and_second_tab(context: BrowserContext, own_server: Server) -> None:
    with connect(own_server.url, TOKEN, timeout_s=30.0) as api:
        _, participant = study_with_participant(api)
    pid = participant["id"]
    page = context.new_page()
    open_session(page, own_server, pid)
    for value in ("0.9", "1.0", "1.1"):  # familiarisation done: the first block begins
        page.locator("#distance").fill(value)
        page.locator("#distance").press("Enter")
    expect(page.locator("#session-state")).to_have_text("block")
    assert str(acknowledge_step(page)).startswith("Finished: Familiarisation")
    expect(page.locator("#k-of-n")).to_have_text("Demonstration 1 of 12")

    own_server.stop()
    page.locator("#distance").fill("0.65")
    page.locator("#distance").press("Enter")
    expect(page.locator("#pending-notice")).to_contain_text("1 entry not yet sent")
    own_server.start()
    expect(page.locator("#pending-notice")).to_be_hidden()
    expect(page.locator("#k-of-n")).to_have_text("Demonstration 2 of 12")
    with connect(own_server.url, TOKEN, timeout_s=30.0) as api:
        assert stored(api, pid) == [0.9, 1.0, 1.1, 0.65]
        # A throw entered elsewhere (another tab, a script) shows up here too.
        response = api.raw.submit_demonstration(
            pid, {"landing_distance_m": 0.7}, idempotency_key="from-elsewhere"
        )
        assert response.status_code == 201, response.text

    second = context.new_page()
    open_second = f"{own_server.url}/#/participants/{pid}"
    second.goto(open_second)
    expect(second.locator("#k-of-n")).to_have_text("Demonstration 3 of 12")
    page.reload()
    expect(page.locator("#k-of-n")).to_have_text("Demonstration 3 of 12")


def test_unsent_entry_survives_a_reload(page: Page, server: Server, api: ApiClient) -> None:
    """The queue lives in localStorage: a reload still shows it, and sends it once possible."""
    _, participant = study_with_participant(api)
    pid = participant["id"]
    open_session(page, server, pid)
    pattern = "**/api/participants/*/demonstrations"

    def refuse_posts(route: Route) -> None:
        if route.request.method == "POST":
            route.abort("connectionrefused")
        else:
            route.continue_()

    page.route(pattern, refuse_posts)
    page.locator("#distance").fill("1.2")
    page.locator("#distance").press("Enter")
    expect(page.locator("#pending-notice")).to_contain_text("1 entry not yet sent")
    page.reload()
    expect(page.locator("#session-state")).to_have_text("familiarisation")
    expect(page.locator("#pending-notice")).to_contain_text("1 entry not yet sent")
    expect(page.locator("#unsent")).to_contain_text("1 entry of this participant not yet sent")
    assert stored(api, pid) == []
    page.unroute(pattern)
    expect(page.locator("#pending-notice")).to_be_hidden()
    expect(page.locator("#entries-table tbody tr")).to_have_count(1)
    assert stored(api, pid) == [1.2]
