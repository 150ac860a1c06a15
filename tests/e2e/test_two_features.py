"""The station over two features: one form, two fields, Enter; the heat map with its targets."""

from __future__ import annotations

from playwright.sync_api import Page, expect

from demoshape.client import ApiClient
from two_features import small_grid_body
from web.server import Server


def test_both_measurements_in_one_form_and_the_cells_against_target(
    page: Page, server: Server, api: ApiClient
) -> None:
    study = api.raw.create_study(protocol=small_grid_body(name="Two features in the browser"))
    assert study.status_code == 201, study.text
    pid = int(
        api.enrol(
            int(study.json()["id"]),
            condition_order=["active", "natural"],
            task_order=["forward", "backward"],
            override_reason="browser test",
        )["id"]
    )
    api.end_familiarisation(pid)
    instruction = api.session(pid)["next"]
    page.goto(f"{server.url}/#/participants/{pid}")
    expect(page.locator("#session-state")).to_have_text("block")
    # The active block's briefing shows first; Enter acknowledges it.
    expect(page.locator("#step-announcement")).to_be_visible()
    page.keyboard.press("Enter")
    expect(page.locator("#sideways")).to_contain_text("Cell asked for")
    expect(page.locator("#distance")).to_be_focused()
    # Enter in the distance moves on to the lateral offset; Enter there records both.
    page.keyboard.type(str(instruction["robot_to_target_m"]))
    page.keyboard.press("Enter")
    expect(page.locator("#lateral")).to_be_focused()
    page.keyboard.type("12")
    expect(page.locator("#lateral-help")).to_contain_text("not a plausible throw")
    expect(page.locator("#record")).to_be_disabled()
    page.locator("#lateral").fill("")
    page.keyboard.type(str(instruction["robot_to_target_y_m"]))
    page.keyboard.press("Enter")
    expect(page.locator("#feedback")).to_contain_text("lateral")
    (stored,) = [d for d in api.demonstrations(pid) if d["voided_at"] is None]
    assert stored["lateral_offset_m"] == instruction["robot_to_target_y_m"]
    assert stored["interval"] == instruction["target_interval"] and stored["valid"]
    heat = page.locator("svg.heatmap")
    expect(heat.locator(f"[data-cell='{stored['interval']}'] + text")).to_have_text("1/1")
    expect(heat.locator("text.count")).to_have_count(4)
    expect(page.locator("#distance")).to_be_focused()
