"""The offline queue keeps the typed order: once an entry is refused, every later one is too.

Station A types throws offline while station B acts on the same participant; when A comes
back, no entry of A's is stored after a write it did not see: the first is refused (412) and
every later one with it ("an earlier entry was refused"), all listed under Not stored, in the
order typed, on both stations. In an active block a second throw typed before the server
answered the first goes under Not stored at once and survives a reload; a refused entry
re-entered in another step than it was typed under asks first, with Cancel the default. Every
throw is typed on the keyboard into the focused field. "Offline" is Playwright's offline mode
while typing; for a reload the page must load, so only the writes are cut (aborted POSTs).
"""

from __future__ import annotations

import json
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

from playwright.sync_api import BrowserContext, Page, Route, expect

from demoshape.client import ApiClient
from e2e.two_stations import (
    enrolled,
    in_first_block,
    open_refusals,
    open_session,
    opened_on_both,
    stored,
)
from support.browser import acknowledge_step
from support.server import Server

EARLIER_REFUSED = "an earlier entry was refused"
POSITION_UNKNOWN = "typed before the server answered the throw before it"
WRITES = "**/api/participants/*/*"


def type_throw(page: Page, value: str) -> None:
    """Type ``value`` into the focused distance field and press Enter; the field clears."""
    expect(page.locator("#distance")).to_be_focused()
    page.keyboard.type(value)
    page.keyboard.press("Enter")
    expect(page.locator("#distance")).to_have_value("")


def queued(page: Page) -> list[dict[str, Any]]:
    value: list[dict[str, Any]] = json.loads(
        page.evaluate("() => localStorage.getItem('demoshape.pending') || '[]'")
    )
    return value


@contextmanager
def writes_cut(page: Page) -> Iterator[None]:
    """The station reaches the server for reading only: every write is aborted."""

    def abort_writes(route: Route) -> None:
        if route.request.method == "POST":
            route.abort("internetdisconnected")
        else:
            route.continue_()

    page.route(WRITES, abort_writes)
    try:
        yield
    finally:
        page.unroute(WRITES)


def not_stored(page: Page) -> list[str]:
    """The Not stored list as the station shows it, in its order."""
    return page.locator("#not-stored .not-stored-entry").all_inner_texts()


def expect_not_stored(page: Page, entries: list[tuple[str, int, str]]) -> None:
    """Not stored lists exactly ``entries`` (value, status, reason), in this order."""
    expect(page.locator("#not-stored h2")).to_have_text(f"Not stored ({len(entries)})")
    items = page.locator("#not-stored .not-stored-entry")
    expect(items).to_have_count(len(entries))
    for k, (value, status, reason) in enumerate(entries):
        expect(items.nth(k).locator(".not-stored-value")).to_have_text(value)
        expect(items.nth(k)).to_contain_text(f"refused ({status})")
        expect(items.nth(k).locator(".not-stored-reason")).to_contain_text(reason)


def press(page: Page, selector: str) -> None:
    """Activate a button from the keyboard."""
    page.locator(selector).focus()
    page.keyboard.press("Enter")


def test_a_throw_queued_after_a_refused_one_is_refused_too_and_both_are_kept_in_order(
    stations: tuple[BrowserContext, BrowserContext], server: Server, api: ApiClient
) -> None:
    """Offline, 0.81 then 0.82 (familiarisation queues both, the field clears); another
    station stores 2.4; A reloads with its writes still cut; back online, 0.81 is refused
    (412) and 0.82 as well, both under Not stored in the order typed, on both stations."""
    pid = enrolled(api, "natural")
    station_a = stations[0]
    a, b = opened_on_both(stations, server, pid, "familiarisation")
    station_a.set_offline(True)
    type_throw(a, "0.81")
    type_throw(a, "0.82")
    expect(a.locator("#pending-notice")).to_contain_text("2 entries not yet sent")
    expect(a.locator("#entry-wait")).to_be_hidden()
    type_throw(b, "2.4")
    expect(b.locator("#entries-table tbody tr")).to_have_count(1)

    with writes_cut(a):
        station_a.set_offline(False)
        a.reload()
        expect(a.locator("#session-state")).to_have_text("familiarisation")
        expect(a.locator("#pending-notice")).to_contain_text("2 entries not yet sent")
        assert [e["landing_distance_m"] for e in queued(a)] == [0.81, 0.82]
        assert [d["landing_distance_m"] for d in stored(api, pid)] == [2.4]

    refused = [("0.810 m", 412, "another station or tab"), ("0.820 m", 409, EARLIER_REFUSED)]
    expect_not_stored(a, refused)
    expect(a.locator("#pending-notice")).to_be_hidden()
    assert queued(a) == []
    assert [d["landing_distance_m"] for d in stored(api, pid)] == [2.4]
    assert [(r["landing_distance_m"], r["status"]) for r in open_refusals(api, pid)] == [
        (0.81, 412),
        (0.82, 409),
    ]
    b.reload()
    expect_not_stored(b, refused)


def test_four_queued_throws_after_a_pause_and_resume_elsewhere_are_all_kept_unstored(
    stations: tuple[BrowserContext, BrowserContext], server: Server, api: ApiClient
) -> None:
    pid = enrolled(api, "natural")
    station_a = stations[0]
    a, b = opened_on_both(stations, server, pid, "familiarisation")
    station_a.set_offline(True)
    typed = ["0.9", "1.0", "2.5", "1.1"]
    for value in typed:
        type_throw(a, value)
    expect(a.locator("#pending-notice")).to_contain_text("4 entries not yet sent")
    press(b, "#pause")
    expect(b.locator("#session-state")).to_have_text("paused")
    press(b, "#resume")
    expect(b.locator("#session-state")).to_have_text("familiarisation")

    station_a.set_offline(False)
    first = [(f"{float(typed[0]):.3f} m", 412, "another station or tab")]
    later = [(f"{float(v):.3f} m", 409, EARLIER_REFUSED) for v in typed[1:]]
    expect_not_stored(a, first + later)
    expect(a.locator("#pending-notice")).to_be_hidden()
    assert stored(api, pid) == []
    session = api.session(pid)
    assert (session["state"], session["current_step"]["attempts"]) == ("familiarisation", 0)
    assert [r["status"] for r in open_refusals(api, pid)] == [412, 409, 409, 409]
    b.reload()
    expect_not_stored(b, first + later)


def test_a_second_active_throw_typed_before_the_answer_is_kept_and_survives_a_reload(
    stations: tuple[BrowserContext, BrowserContext], server: Server, api: ApiClient
) -> None:
    pid = in_first_block(api)
    station_a = stations[0]
    a, b = opened_on_both(stations, server, pid, "block")
    station_a.set_offline(True)
    type_throw(a, "0.7")
    expect(a.locator("#entry-wait")).to_contain_text("the robot's next position is unknown")
    type_throw(a, "0.8")  # typed before the server answered 0.7: kept, not sent
    local = [("0.800 m", 409, POSITION_UNKNOWN)]
    expect_not_stored(a, local)
    expect(a.locator("#feedback")).to_contain_text("Not stored: 0.800 m")
    expect(a.locator("#pending-notice")).to_contain_text("1 entry not yet sent")

    with writes_cut(a):
        station_a.set_offline(False)
        a.reload()
        expect(a.locator("#session-state")).to_have_text("block")
        expect_not_stored(a, local)
        expect(a.locator("#pending-notice")).to_contain_text("1 entry not yet sent")
        assert stored(api, pid) == []
        assert open_refusals(api, pid) == []

    expect(a.locator("#pending-notice")).to_be_hidden()
    expect(a.locator("#entries-table tbody tr")).to_have_count(1)
    expect_not_stored(a, local)
    assert [d["landing_distance_m"] for d in stored(api, pid)] == [0.7]
    (refusal,) = open_refusals(api, pid)
    assert (refusal["landing_distance_m"], refusal["status"]) == (0.8, 409)
    assert refusal["instruction"]["demonstration_number"] == 1
    assert queued(a) == []
    b.reload()
    expect_not_stored(b, local)
    expect(b.locator("#not-stored")).to_contain_text(refusal["station"])


def test_re_entering_in_another_step_asks_first_and_enter_cancels(
    stations: tuple[BrowserContext, BrowserContext], server: Server, api: ApiClient
) -> None:
    pid = enrolled(api, "natural")
    station_a = stations[0]
    a, b = opened_on_both(stations, server, pid, "familiarisation")
    station_a.set_offline(True)
    type_throw(a, "0.95")
    for value in ("1.0", "1.1", "1.2"):  # B's three valid throws end the familiarisation
        type_throw(b, value)
    expect(b.locator("#session-state")).to_have_text("block")
    station_a.set_offline(False)
    expect_not_stored(a, [("0.950 m", 412, "another station or tab")])
    expect(a.locator("#session-state")).to_have_text("block")
    acknowledge_step(a)

    def ask() -> None:
        press(a, "#not-stored button:has-text('Re-enter')")
        expect(a.locator("#reenter-distance")).to_be_focused()
        a.keyboard.press("Enter")  # "Store this throw": the steps differ, so it asks
        text = a.locator("#reenter-step-text")
        expect(text).to_contain_text("typed under step 1, practice · forward")
        expect(text).to_contain_text("now in step 2, natural · forward")
        expect(a.locator("#reenter-step-cancel")).to_be_focused()

    ask()
    a.keyboard.press("Enter")  # Cancel is the default: nothing is stored
    expect(a.locator("#void-dialog")).to_be_hidden()
    expect(a.locator("#feedback")).to_contain_text("Not re-entered")
    assert [d["landing_distance_m"] for d in stored(api, pid)] == [1.0, 1.1, 1.2]
    assert len(open_refusals(api, pid)) == 1

    ask()
    a.keyboard.press("Shift+Tab")
    expect(a.locator("#reenter-step-confirm")).to_be_focused()
    a.keyboard.press("Enter")
    expect(a.locator("#not-stored")).to_be_hidden()
    expect(a.locator("#entries-table")).to_contain_text("re-entered from step 1, practice")
    demo = stored(api, pid)[-1]
    assert (demo["landing_distance_m"], demo["phase"]) == (0.95, "block")
    assert demo["re_entered_from_step_index"] == 0
    (exported,) = api.export(api.participant(pid)["study_id"])["participants"]
    assert exported["demonstrations"][-1]["re_entered_from_step_index"] == 0
    assert open_refusals(api, pid) == []


def test_an_entry_queued_by_an_older_page_names_nothing_and_is_kept_unstored(
    context: BrowserContext, page: Page, server: Server, api: ApiClient
) -> None:
    """An entry of the page before entries named their predecessor: its place is unknown."""
    pid = enrolled(api, "natural")
    version = api.session(pid)["version"]
    older = {
        "key": "queued-by-an-older-page",
        "participantId": pid,
        "landing_distance_m": 0.9,
        "expectedVersion": version,
        "typedUnder": {"state": "familiarisation", "step_index": 0, "task": "forward"},
        "robotPosition": 0.0,
        "valid": True,
        "createdAt": "2026-12-20T10:00:00.000Z",
        "lastError": "no answer from the server",
    }
    context.add_init_script(
        f"if (!localStorage.getItem('demoshape.pending')) "
        f"localStorage.setItem('demoshape.pending', {json.dumps(json.dumps([older]))});"
    )
    open_session(page, server, pid, "familiarisation")
    expect_not_stored(page, [("0.900 m", 409, "queued by an older version of this page")])
    assert stored(api, pid) == []
    (refusal,) = open_refusals(api, pid)
    assert (refusal["key"], refusal["status"]) == ("queued-by-an-older-page", 409)
