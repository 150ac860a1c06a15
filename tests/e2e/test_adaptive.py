"""The dashboard shows what the adaptive planner believes about the teacher."""

from __future__ import annotations

from pathlib import Path

from playwright.sync_api import Page, expect

from demoshape.client import ApiClient
from support.browser import acknowledge_step, screenshot
from support.server import Server


def test_planner_belief_is_shown(page: Page, server: Server, api: ApiClient, shots: Path) -> None:
    study = api.raw.create_study("paper-ballthrow-adaptive")
    assert study.status_code == 201, study.text
    enrolled = api.raw.enrol(
        study.json()["id"],
        condition_order=["active", "natural"],
        task_order=["forward", "backward"],
        override_reason="show the adaptive planner first",
    )
    assert enrolled.status_code == 201, enrolled.text
    pid = enrolled.json()["id"]
    page.goto(f"{server.url}/#/participants/{pid}")
    for value in ("0.9", "1.0", "1.1"):
        page.locator("#distance").fill(value)
        page.locator("#distance").press("Enter")
    expect(page.locator("#session-state")).to_have_text("block")
    assert acknowledge_step(page) == "Finished: Familiarisation · forward throwing"
    expect(page.locator("#belief-observations")).to_have_text("0 observed throws")
    for k in range(1, 4):
        expect(page.locator("#k-of-n")).to_have_text(f"Demonstration {k} of 12")
        bounds = api.session(pid)["next"]["target_interval_m"]
        # This teacher lands 0.1 m short of every interval's centre.
        page.locator("#distance").fill(f"{(bounds[0] + bounds[1]) / 2 - 0.1:.3f}")
        page.locator("#distance").press("Enter")
    expect(page.locator("#belief-observations")).to_have_text("3 observed throws")
    belief = api.session(pid)["next"]["planner_belief"]
    assert belief is not None
    expect(page.locator("#belief-bias")).to_contain_text(f"{abs(belief['bias_mean']):.2f} ±")
    expect(page.locator("#belief-spread")).to_contain_text(f"{belief['spread_mean']:.2f} ±")
    screenshot(page, shots, "session-adaptive")
