"""Creating a study from the protocol form, with the server's errors shown at the form."""

from __future__ import annotations

import re

from playwright.sync_api import Page, expect

from demoshape.client import ApiClient
from support.server import Server


def test_create_from_the_protocol_form(page: Page, server: Server, api: ApiClient) -> None:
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
    protocol = api.study(study_id)["protocol"]
    assert [t["id"] for t in protocol["tasks"]] == ["forward"]
    assert protocol["demonstrations_per_block"] == 6
    assert protocol["planner"]["kind"] == "adaptive"
    assert protocol["conditions"] == ["natural", "active"]
    assert protocol["questionnaire"]["items"]


def test_enrol_with_an_overridden_order(page: Page, server: Server, api: ApiClient) -> None:
    study = api.raw.create_study("paper-ballthrow")
    assert study.status_code == 201, study.text
    study_id = study.json()["id"]
    page.goto(f"{server.url}/#/studies/{study_id}")
    page.get_by_text("Override the counterbalanced orders (needs a reason)").click()
    error = page.locator(".enrol-form .error")

    page.locator("#override-conditions-1").select_option("active")
    page.locator("#override-conditions-2").select_option("active")
    page.locator("#enrol").click()
    expect(error).to_contain_text("Condition order: each of natural → active exactly once")
    page.locator("#override-conditions-2").select_option("natural")
    page.locator("#enrol").click()
    expect(error).to_contain_text("Task order: choose every position")
    page.locator("#override-tasks-1").select_option("backward")
    page.locator("#override-tasks-2").select_option("forward")
    page.locator("#enrol").click()
    expect(error).to_contain_text("Give the reason for the override")
    assert api.participants(study_id) == []

    page.locator("#override-reason").fill("the robot's battery favours active first")
    page.locator("#enrol").click()
    expect(page.locator("#enrolled")).to_contain_text("Conditions: active → natural")
    (participant,) = api.participants(study_id)
    assert participant["condition_order"] == ["active", "natural"]
    assert participant["task_order"] == ["backward", "forward"]
