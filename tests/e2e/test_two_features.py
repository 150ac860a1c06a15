"""The station over two features: one form, two fields, Enter; the heat map with its targets;
axe-core on the form, its errors, the heat map and the re-entry of a refused throw, which keeps
the lateral offset typed and the robot's y."""

from __future__ import annotations

import re
from collections.abc import Iterator

import pytest
from playwright.sync_api import Browser, BrowserContext, Page, expect

from demoshape.client import ApiClient
from e2e.test_accessibility import assert_accessible
from support.browser import new_context
from support.server import Server
from support.two_features import in_active_block


@pytest.fixture
def axe_context(browser: Browser) -> Iterator[BrowserContext]:
    """A signed-in context whose pages axe-core can be injected into."""
    context = new_context(browser, signed_in=True, bypass_csp=True)
    yield context
    context.close()


def _open(page: Page, server: Server, pid: int) -> None:
    page.goto(f"{server.url}/#/participants/{pid}")
    expect(page.locator("#session-state")).to_have_text("block")
    # The active block's briefing shows first; Enter acknowledges it.
    expect(page.locator("#step-announcement")).to_be_visible()
    page.keyboard.press("Enter")
    expect(page.locator("#sideways")).to_contain_text("Cell asked for")
    expect(page.locator("#distance")).to_be_focused()


def test_both_measurements_in_one_form_and_the_cells_against_target(
    axe_context: BrowserContext, server: Server, api: ApiClient
) -> None:
    pid = in_active_block(api, name="Two features in the browser")[1]
    instruction = api.session(pid)["next"]
    page = axe_context.new_page()
    _open(page, server, pid)
    assert_accessible(page, "the two-feature form")
    # Enter in the distance moves on to the lateral offset; Enter there records both.
    page.keyboard.type(str(instruction["robot_to_target_m"]))
    page.keyboard.press("Enter")
    expect(page.locator("#lateral")).to_be_focused()
    page.keyboard.type("12")
    expect(page.locator("#lateral-help")).to_contain_text("not a plausible throw")
    expect(page.locator("#record")).to_be_disabled()
    assert_accessible(page, "the two-feature form with an implausible lateral offset")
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
    # The heat map's text alternative names each cell by its ranges in metres.
    expect(heat).to_have_attribute("aria-label", re.compile("distance 0.30–0.70 m, lateral"))
    expect(page.locator("#distance")).to_be_focused()
    assert_accessible(page, "the heat map after a throw over two features")
    # Another throw into the same cell puts it over its target (the darkest shade, red text).
    api.submit_demonstration(
        pid,
        {
            "landing_distance_m": instruction["robot_to_target_m"],
            "lateral_offset_m": instruction["robot_to_target_y_m"],
        },
    )
    page.reload()
    expect(heat.locator("text.count.over")).to_have_text("2/1")
    _assert_counts_legible(page)


def _luminance(rgb: tuple[float, ...]) -> float:
    linear = [c / 12.92 if c <= 0.03928 else ((c + 0.055) / 1.055) ** 2.4 for c in rgb]
    return 0.2126 * linear[0] + 0.7152 * linear[1] + 0.0722 * linear[2]


def _assert_counts_legible(page: Page) -> None:
    """Every count on the heat map has 4.5:1 against its cell's shade over the white card
    (axe-core cannot tell: the text lies over an SVG shape, so it leaves it to review)."""
    cells = page.evaluate(
        """() => [...document.querySelectorAll('svg.heatmap text.count')].map((text) => {
          const cell = text.previousElementSibling;
          const rgb = (c) => c.match(/[0-9.]+/g).slice(0, 3).map(Number);
          return { text: rgb(getComputedStyle(text).fill), cell: rgb(getComputedStyle(cell).fill),
                   opacity: Number(cell.getAttribute('fill-opacity')), label: text.textContent };
        })"""
    )
    assert cells, "no counts on the heat map"
    for cell in cells:
        alpha = cell["opacity"]
        shade = tuple((255 * (1 - alpha) + c * alpha) / 255 for c in cell["cell"])
        ink = tuple(c / 255 for c in cell["text"])
        light, dark = sorted((_luminance(shade), _luminance(ink)), reverse=True)
        ratio = (light + 0.05) / (dark + 0.05)
        assert ratio >= 4.5, f"count {cell['label']}: contrast {ratio:.2f} on its cell"


def test_a_refused_throw_keeps_its_lateral_offset_and_is_re_entered_with_it(
    axe_context: BrowserContext, server: Server, api: ApiClient
) -> None:
    pid = in_active_block(api, name="Two features refused")[1]
    shown = api.session(pid)["next"]
    page = axe_context.new_page()
    _open(page, server, pid)
    axe_context.set_offline(True)
    page.keyboard.type("0.5")
    page.keyboard.press("Enter")
    page.keyboard.type("-0.04")
    page.keyboard.press("Enter")
    expect(page.locator("#pending-notice")).to_contain_text("1 entry not yet sent")
    # Another station records a throw meanwhile: the queued one is refused (412) on sending.
    api.submit_demonstration(
        pid,
        {"landing_distance_m": shown["robot_to_target_m"], "lateral_offset_m": 0.1},
    )
    axe_context.set_offline(False)
    not_stored = page.locator("#not-stored")
    expect(not_stored).to_contain_text("Not stored (1)")
    expect(not_stored).to_contain_text("0.500 m, -0.040 m lateral")
    (refusal,) = list(api.refused_entries(pid))
    assert (refusal["lateral_offset_m"], refusal["robot_base_position_y_m"]) == (
        -0.04,
        shown["base_position_y_m"],
    )
    assert refusal["instruction"]["target_cell"] == shown["target_cell"]
    assert_accessible(page, "the not-stored list over two features")
    not_stored.locator("button", has_text="Re-enter").click()
    expect(page.locator("#reenter-lateral")).to_have_value("-0.04")
    expect(page.locator("#reenter-position-y")).to_have_value(str(shown["base_position_y_m"]))
    expect(page.locator("#reenter-typed-under")).to_contain_text("cell")
    assert_accessible(page, "the re-entry dialog over two features")
    page.locator("#reenter-confirm").click()
    expect(not_stored).to_be_hidden()
    expect(page.locator("#feedback")).to_contain_text("Re-entered 0.500 m, -0.040 m lateral")
    demos = [d for d in api.demonstrations(pid) if d["voided_at"] is None]
    assert (demos[-1]["landing_distance_m"], demos[-1]["lateral_offset_m"]) == (0.5, -0.04)
    assert demos[-1]["robot_base_position_y_m"] == shown["base_position_y_m"]
    assert list(api.refused_entries(pid)) == []


def test_a_voided_throw_is_re_entered_with_both_measurements(
    axe_context: BrowserContext, server: Server, api: ApiClient
) -> None:
    pid = in_active_block(api, name="Two features voided in the browser")[1]
    instruction = api.session(pid)["next"]
    page = axe_context.new_page()
    _open(page, server, pid)
    page.keyboard.type("1.4")
    page.keyboard.press("Enter")
    page.keyboard.type("0")
    page.keyboard.press("Enter")
    expect(page.locator("#feedback")).to_contain_text("lateral")
    row = page.locator("#entries-table tbody tr").first
    demo_id = int(row.get_attribute("data-id") or "0")
    row.get_by_role("button").click()
    page.locator("#void-reason").fill("typed the wrong cell")
    page.locator("#void-reenter").fill(str(instruction["robot_to_target_m"]))
    page.locator("#void-confirm").click()
    # A distance alone is no re-entry over two features: the dialog asks for the offset.
    expect(page.locator("#void-error")).to_have_text("Re-enter the lateral offset too")
    expect(page.locator("#void-reenter-lateral")).to_be_focused()
    assert_accessible(page, "the void dialog over two features")
    page.locator("#void-reenter-lateral").fill(str(instruction["robot_to_target_y_m"]))
    page.locator("#void-confirm").click()
    expect(page.locator(f'#entries-table tr[data-id="{demo_id}"]')).to_have_class("voided")
    expect(page.locator("#feedback")).to_contain_text("lateral")
    (live,) = [d for d in api.demonstrations(pid) if d["voided_at"] is None]
    assert live["lateral_offset_m"] == instruction["robot_to_target_y_m"]
    assert live["landing_distance_m"] == instruction["robot_to_target_m"]
    assert live["robot_base_position_y_m"] == instruction["base_position_y_m"]
