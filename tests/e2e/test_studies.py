"""Creating a study from the protocol form, with the server's errors shown at the form."""

from __future__ import annotations

import re

import httpx
from playwright.sync_api import Page, expect

from web.server import Server


def test_create_from_the_protocol_form(page: Page, server: Server, api: httpx.Client) -> None:
    page.goto(f"{server.url}/#/studies")
    page.get_by_text("…or create from a protocol form").click()
    page.locator("#pf-name").fill("Forward only, adaptive")
    page.locator("#pf-backward").uncheck()
    page.locator("#pf-demonstrations_per_block").fill("6")
    page.locator("#pf-planner").select_option("adaptive")
    page.locator("#pf-interval").fill("-1")
    page.get_by_role("button", name="Create study from this protocol").click()
    expect(page.locator(".protocol-form .error")).to_contain_text("interval")
    page.locator("#pf-interval").fill("0.2")
    page.get_by_role("button", name="Create study from this protocol").click()
    expect(page).to_have_url(re.compile(r"#/studies/\d+$"))
    study_id = int(page.url.rsplit("/", 1)[1])
    expect(page.get_by_role("heading", name="Forward only, adaptive")).to_be_visible()
    protocol = api.get(f"/api/studies/{study_id}").json()["protocol"]
    assert [t["id"] for t in protocol["tasks"]] == ["forward"]
    assert protocol["demonstrations_per_block"] == 6
    assert protocol["planner"]["kind"] == "adaptive"
    assert protocol["conditions"] == ["natural", "active"]
    assert protocol["questionnaire"]["items"]
