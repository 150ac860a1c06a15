"""Two stations, one participant: a queued entry the server refuses is never dropped in silence.

Station A loses the network and types a throw; station B records one meanwhile; when A comes
back the server refuses A's entry (412). It moves to a "Not stored" list that both stations
show, with the reason and what it was typed under, until it is re-entered (from the position
it was thrown from) or dismissed with a reason. The network is cut with Playwright's offline
mode; each station is its own browser context (its own localStorage, its own queue).
"""

from __future__ import annotations

import json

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
from support.server import Server


def throw(page: Page, value: str) -> None:
    page.locator("#distance").fill(value)
    page.locator("#distance").press("Enter")


def test_a_refused_entry_is_listed_on_every_station_and_re_entered_where_it_was_thrown(
    stations: tuple[BrowserContext, BrowserContext], server: Server, api: ApiClient
) -> None:
    # The active block's briefing was given already, so neither station shows it on opening.
    pid = in_first_block(api)
    station_a = stations[0]
    a, b = opened_on_both(stations, server, pid, "block")
    shown_position = api.session(pid)["next"]["base_position_m"]

    station_a.set_offline(True)
    throw(a, "0.7")
    expect(a.locator("#pending-notice")).to_contain_text("1 entry not yet sent")
    # Active: the robot's next position is the server's answer, so no second throw is sent
    # (one typed now is kept under Not stored: tests/e2e/test_queue_order.py).
    wait = a.locator("#entry-wait")
    expect(wait).to_contain_text("waiting for the server: the robot's next position is unknown")
    expect(a.locator("#invalid-throw")).to_be_disabled()

    throw(b, "0.9")
    expect(b.locator("#entries-table tbody tr")).to_have_count(1)

    station_a.set_offline(False)
    not_stored = a.locator("#not-stored")
    expect(not_stored).to_contain_text("Not stored (1)")
    expect(not_stored).to_contain_text("0.700 m")
    expect(not_stored).to_contain_text("another station or tab")
    expect(a.locator("#pending-notice")).to_be_hidden()
    expect(wait).to_be_hidden()
    assert a.evaluate("() => localStorage.getItem('demoshape.pending')") == "[]"
    assert [d["landing_distance_m"] for d in stored(api, pid)] == [0.9]
    (refusal,) = open_refusals(api, pid)
    assert refusal["status"] == 412
    assert refusal["landing_distance_m"] == 0.7
    assert refusal["robot_base_position_m"] == shown_position
    assert refusal["instruction"]["condition"] == "active"
    assert refusal["instruction"]["demonstration_number"] == 1

    b.reload()  # the other station lists it too
    expect(b.locator("#not-stored")).to_contain_text("0.700 m")
    expect(b.locator("#not-stored")).to_contain_text(refusal["station"])

    now_position = api.session(pid)["next"]["base_position_m"]
    a.locator("#not-stored button", has_text="Re-enter").click()
    expect(a.locator("#reenter-typed-under")).to_contain_text(f"robot at {shown_position:.2f} m")
    expect(a.locator("#reenter-now")).to_contain_text(f"robot at {now_position:.2f} m")
    expect(a.locator("#reenter-distance")).to_have_value("0.7")
    expect(a.locator("#reenter-position")).to_have_value(str(shown_position))
    a.locator("#reenter-confirm").click()
    expect(a.locator("#not-stored")).to_be_hidden()
    expect(a.locator("#feedback")).to_contain_text("Re-entered 0.700 m")
    demos = stored(api, pid)
    assert [d["landing_distance_m"] for d in demos] == [0.9, 0.7]
    assert demos[1]["robot_base_position_m"] == shown_position
    assert open_refusals(api, pid) == []
    b.reload()
    expect(b.locator("#entries-table tbody tr")).to_have_count(2)
    expect(b.locator("#not-stored")).to_be_hidden()
    (exported,) = api.export(api.participant(pid)["study_id"])["participants"]
    assert [(e["resolution"], e["demonstration_id"]) for e in exported["refused_entries"]] == [
        ("re-entered", demos[1]["id"])
    ]


def test_a_refused_entry_is_dismissed_with_a_reason_on_another_station(
    stations: tuple[BrowserContext, BrowserContext], server: Server, api: ApiClient
) -> None:
    pid = enrolled(api, "natural")
    station_a = stations[0]
    a, b = opened_on_both(stations, server, pid, "familiarisation")
    station_a.set_offline(True)
    throw(a, "0.9")
    expect(a.locator("#pending-notice")).to_contain_text("1 entry not yet sent")
    throw(b, "1.0")
    expect(b.locator("#entries-table tbody tr")).to_have_count(1)
    station_a.set_offline(False)
    expect(a.locator("#not-stored")).to_contain_text("0.900 m")
    b.reload()
    expect(b.locator("#not-stored")).to_contain_text("0.900 m")
    b.locator("#not-stored button", has_text="Dismiss").click()
    b.locator("#dismiss-confirm").click()
    expect(b.locator("#dismiss-error")).to_have_text("Give a reason for dismissing it")
    b.locator("#dismiss-reason").fill("the participant threw again; B's entry is that throw")
    b.locator("#dismiss-confirm").click()
    expect(b.locator("#not-stored")).to_be_hidden()
    a.reload()
    expect(a.locator("#session-state")).to_have_text("familiarisation")
    expect(a.locator("#not-stored")).to_be_hidden()
    assert [d["landing_distance_m"] for d in stored(api, pid)] == [1.0]
    (exported,) = api.export(api.participant(pid)["study_id"])["participants"]
    (entry,) = exported["refused_entries"]
    assert (entry["landing_distance_m"], entry["resolution"]) == (0.9, "dismissed")
    assert entry["dismiss_reason"] == "the participant threw again; B's entry is that throw"


def test_offline_throws_queue_up_to_the_end_of_the_step_where_the_robot_stays(
    context: BrowserContext, page: Page, server: Server, api: ApiClient
) -> None:
    pid = enrolled(api, "natural")
    open_session(page, server, pid, "familiarisation")
    wait = page.locator("#entry-wait")
    context.set_offline(True)
    throw(page, "0.9")
    throw(page, "2.5")  # outside the valid area: the run of valid throws starts again
    throw(page, "1.0")
    throw(page, "1.1")
    expect(page.locator("#pending-notice")).to_contain_text("4 entries not yet sent")
    expect(wait).to_be_hidden()
    throw(page, "1.2")  # the third valid throw in a row ends the familiarisation
    expect(page.locator("#pending-notice")).to_contain_text("5 entries not yet sent")
    expect(wait).to_have_text("waiting for the server: the throws typed end this step")
    expect(page.locator("#invalid-throw")).to_be_disabled()
    context.set_offline(False)
    expect(page.locator("#session-state")).to_have_text("block")
    expect(wait).to_be_hidden()
    assert [d["landing_distance_m"] for d in stored(api, pid)] == [0.9, 2.5, 1.0, 1.1, 1.2]

    # A natural block: the robot stays, so throws queue until the block's count is reached.
    for k in range(10):
        api.submit_demonstration(pid, {"landing_distance_m": 0.5 + 0.1 * (k % 10)})
    page.reload()
    expect(page.locator("#k-of-n")).to_have_text("Demonstration 11 of 12")
    context.set_offline(True)
    throw(page, "0.75")
    expect(wait).to_be_hidden()
    throw(page, "0.85")
    expect(wait).to_have_text("waiting for the server: the throws typed end this step")
    context.set_offline(False)
    expect(page.locator("#pending-notice")).to_be_hidden()
    expect(page.locator("#session-state")).to_have_text("familiarisation")
    block = [d for d in stored(api, pid) if d["phase"] == "block"]
    assert len(block) == 12 and all(d["valid"] for d in block)
    assert len({d["robot_base_position_m"] for d in block}) == 1


def test_retried_answers_keep_the_entry_and_a_refusal_of_the_entry_itself_is_kept(
    page: Page, server: Server, api: ApiClient
) -> None:
    """503 and 429 keep the entry queued; 401 keeps it and asks for sign-in; 422 is a refusal."""
    pid = enrolled(api, "natural")
    open_session(page, server, pid, "familiarisation")
    answers = [
        (503, "the database is away"),
        (429, "slow down"),
        (401, "unknown token"),
        (422, "the throw cannot be stored"),
    ]
    seen: list[int] = []

    def answer(route: Route) -> None:
        if route.request.method != "POST" or not answers:
            route.continue_()
            return
        status, detail = answers.pop(0)
        seen.append(status)
        body = json.dumps({"title": "x", "status": status, "detail": detail})
        route.fulfill(status=status, content_type="application/problem+json", body=body)

    page.route("**/api/participants/*/demonstrations", answer)
    throw(page, "0.95")
    expect(page.locator("#pending-notice")).to_contain_text("1 entry not yet sent")
    expect(page.locator("#login-title")).to_be_visible()  # the 401: sign in again
    assert seen == [503, 429, 401]
    assert len(json.loads(page.evaluate("() => localStorage.getItem('demoshape.pending')"))) == 1
    page.locator("#password").fill("correct horse battery")
    page.locator("#password").press("Enter")
    expect(page.get_by_role("button", name="Sign out")).to_be_visible()
    page.goto(f"{server.url}/#/participants/{pid}")
    not_stored = page.locator("#not-stored")
    expect(not_stored).to_contain_text("0.950 m")
    expect(not_stored).to_contain_text("the throw cannot be stored")
    (refusal,) = open_refusals(api, pid)
    assert (refusal["status"], refusal["instruction"]["state"]) == (422, "familiarisation")
    assert stored(api, pid) == []
