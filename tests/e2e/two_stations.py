"""Two stations on one participant's session, as the refused-entry and queue-order tests open it.

A participant of a new study, a page of each station on its session, and what the server stored
and refused.
"""

from __future__ import annotations

from typing import Any

from playwright.sync_api import BrowserContext, Page, expect

from demoshape.client import ApiClient
from support.server import Server


def enrolled(api: ApiClient, condition: str) -> int:
    """A participant whose first block is ``condition`` (forward first), in familiarisation."""
    study = api.create_study("paper-ballthrow")
    other = "natural" if condition == "active" else "active"
    participant = api.enrol(
        study["id"],
        condition_order=[condition, other],
        task_order=["forward", "backward"],
        override_reason="test order",
    )
    return int(participant["id"])


def open_session(page: Page, server: Server, pid: int, state: str) -> None:
    """``pid``'s session page, once it shows ``state`` and the distance field has focus."""
    page.goto(f"{server.url}/#/participants/{pid}")
    expect(page.locator("#session-state")).to_have_text(state)
    expect(page.locator("#distance")).to_be_focused()


def in_first_block(api: ApiClient) -> int:
    """A participant at its first block, active, its briefing given already (so no station
    shows it on opening)."""
    pid = enrolled(api, "active")
    api.end_familiarisation(pid)
    api.record_briefing(pid, api.session(pid)["current_step"]["index"])
    return pid


def opened_on_both(
    stations: tuple[BrowserContext, BrowserContext], server: Server, pid: int, state: str
) -> tuple[Page, Page]:
    """A page of station A and one of station B, each on ``pid``'s session in ``state``."""
    a, b = stations[0].new_page(), stations[1].new_page()
    open_session(a, server, pid, state)
    open_session(b, server, pid, state)
    return a, b


def stored(api: ApiClient, pid: int) -> list[dict[str, Any]]:
    """``pid``'s stored throws, those voided left out."""
    return [d for d in api.demonstrations(pid) if d["voided_at"] is None]


def open_refusals(api: ApiClient, pid: int) -> list[dict[str, Any]]:
    """``pid``'s refused entries still open."""
    return list(api.refused_entries(pid))
