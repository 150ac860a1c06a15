"""A study whose exact policy is solved off the request path, in the browser: the studies list and
the study page say it is being solved (and why a solve failed), the session page's active block
says it waits, takes nothing typed, asks again after the server's Retry-After and starts, keyboard
first, once the policy is ready; axe-core finds nothing in either state.

The test holds the policy file's lock (as a command solving the same file would) so the policy
cannot be ready before the pages are looked at, then releases it.
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from playwright.sync_api import Browser, BrowserContext, expect

from demoshape.client import ApiClient
from demoshape.planning.files import file_lock
from demoshape.services import planners
from demoshape.study.protocol import Protocol
from e2e.test_accessibility import assert_accessible
from support.browser import new_context
from support.server import Server
from support.two_features import solved_in_background_body

RETRIED_MS = 30_000
"""Bounds the page's next ask after the server's Retry-After (5 s) and the solve (0.3 s)."""


@pytest.fixture
def axe_context(browser: Browser) -> Iterator[BrowserContext]:
    """A signed-in context whose pages axe-core can be injected into."""
    context = new_context(browser, signed_in=True, bypass_csp=True)
    yield context
    context.close()


def _policy(server: Server, body: dict[str, Any]) -> Path:
    return planners.policy_path(server.root / "data", Protocol.model_validate(body))


def _active_first(api: ApiClient, study_id: int) -> int:
    pid = int(
        api.enrol(
            study_id,
            condition_order=["active", "natural"],
            task_order=["forward", "backward"],
            override_reason="the active block waits for its planner",
        )["id"]
    )
    api.end_familiarisation(pid)
    return pid


def test_an_active_block_waits_for_its_planner_then_starts(
    axe_context: BrowserContext, server: Server, api: ApiClient
) -> None:
    body = solved_in_background_body(name="Waits for its planner")
    page = axe_context.new_page()
    with file_lock(_policy(server, body)):
        study = api.create_study(protocol=body)
        assert study["planner"]["state"] == "solving"
        page.goto(f"{server.url}/#/studies")
        row = page.locator(f"#studies tr[data-study='{study['id']}']")
        expect(row.locator("td.planner")).to_have_text("exact (being solved)")
        page.goto(f"{server.url}/#/studies/{study['id']}")
        expect(page.locator("#planner-state")).to_contain_text("Planner being solved.")
        assert_accessible(page, "a study whose planner is being solved")
        pid = _active_first(api, int(study["id"]))
        page.goto(f"{server.url}/#/participants/{pid}")
        # The active block's briefing shows first; Enter acknowledges it.
        expect(page.locator("#step-announcement")).to_be_visible()
        page.keyboard.press("Enter")
        expect(page.locator("#headline")).to_have_text("Waiting for the planner")
        expect(page.locator("#planner-wait")).to_contain_text("checked again every 5 s")
        expect(page.locator("#entry-wait")).to_contain_text("waiting for the planner")
        expect(page.locator("#distance")).to_be_disabled()
        expect(page.locator("#record")).to_be_disabled()
        assert_accessible(page, "an active block waiting for its planner")
        page.keyboard.type("0.9")
        page.keyboard.press("Enter")
        expect(page.locator("#distance")).to_have_value("")
    # The page asks again after Retry-After: the block starts with the cell asked for.
    expect(page.locator("#sideways")).to_contain_text("Cell asked for", timeout=RETRIED_MS)
    expect(page.locator("#distance")).to_be_focused()
    instruction = api.session(pid)["next"]
    page.keyboard.type(str(instruction["robot_to_target_m"]))
    page.keyboard.press("Enter")
    expect(page.locator("#lateral")).to_be_focused()
    page.keyboard.type(str(instruction["robot_to_target_y_m"]))
    page.keyboard.press("Enter")
    expect(page.locator("#feedback")).to_contain_text("Recorded")
    (stored,) = api.demonstrations(pid)
    assert stored["decision"]["target_cell"] == instruction["target_cell"]
    assert_accessible(page, "the active block once its planner is ready")


def test_a_failed_solve_is_named_on_the_study_and_session_pages(
    axe_context: BrowserContext, server: Server, api: ApiClient
) -> None:
    body = solved_in_background_body(name="Fails to solve", demonstrations_per_block=64)
    _policy(server, body).mkdir(parents=True)  # the policy cannot be written where it belongs
    study = api.create_study(protocol=body)
    page = axe_context.new_page()
    page.goto(f"{server.url}/#/studies/{study['id']}")
    notice = page.locator("#planner-state")
    # The study page asks again after Retry-After until the solve has ended.
    expect(notice).to_contain_text("Planner failed.", timeout=RETRIED_MS)
    expect(notice).to_contain_text("IsADirectoryError")
    assert_accessible(page, "a study whose planner failed")
    pid = _active_first(api, int(study["id"]))
    page.goto(f"{server.url}/#/participants/{pid}")
    expect(page.locator("#step-announcement")).to_be_visible()
    page.keyboard.press("Enter")
    expect(page.locator("#headline")).to_have_text("The planner failed")
    expect(page.locator("#planner-wait")).to_contain_text("IsADirectoryError")
    expect(page.locator("#record")).to_be_disabled()
    assert_accessible(page, "an active block whose planner failed")
