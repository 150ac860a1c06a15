"""The pages checked by axe-core (WCAG 2.1 A and AA rules) in a real browser, in the states a
session passes through: sign-in, studies, a study, a session with throws, the questionnaire, the
briefing before an active block, a study's questionnaire answers and the exclusion dialog."""

from __future__ import annotations

from typing import Any

from playwright.sync_api import Browser, Page, expect

from demoshape.client import ApiClient
from e2e.test_briefings import active_first
from e2e.test_exclusions import answered
from support.browser import PHONE, REPO, new_context, study_with_participant
from support.server import Server

AXE = REPO / "frontend" / "node_modules" / "axe-core" / "axe.min.js"
RULES = ["wcag2a", "wcag2aa", "wcag21a", "wcag21aa", "best-practice"]


def axe_violations(page: Page) -> list[dict[str, Any]]:
    """axe-core's violations on the page as it is now: rule, impact and the offending nodes."""
    assert AXE.is_file(), "axe-core is missing: run `make frontend` (npm ci)"
    if not page.evaluate("() => typeof window.axe !== 'undefined'"):
        page.add_script_tag(path=str(AXE))
    found = page.evaluate(
        """async (tags) => {
          const result = await window.axe.run(document, {
            runOnly: { type: 'tag', values: tags }, resultTypes: ['violations'],
          });
          return result.violations.map((v) => ({
            rule: v.id, impact: v.impact, help: v.help,
            nodes: v.nodes.map((n) => n.target.join(' ')).slice(0, 5),
          }));
        }""",
        RULES,
    )
    return list(found)


def assert_accessible(page: Page, where: str) -> None:
    """No axe-core violation on the page; the message lists each rule and its nodes."""
    found = axe_violations(page)
    assert found == [], f"{where}: " + "; ".join(
        f"{v['rule']} ({v['impact']}): {v['help']} at {', '.join(v['nodes'])}" for v in found
    )


def test_the_dashboard_passes_axe(browser: Browser, server: Server, api: ApiClient) -> None:
    study_id, participant = study_with_participant(api)
    pid = participant["id"]
    context = new_context(browser, signed_in=False, bypass_csp=True)  # to inject axe
    page = context.new_page()
    try:
        page.goto(server.url + "/")
        expect(page.locator("#password")).to_be_visible()
        assert_accessible(page, "sign-in")
        page.locator("#password").fill("correct horse battery")
        page.locator("#password").press("Enter")
        expect(page.get_by_role("heading", name="Studies", exact=True)).to_be_visible()
        assert_accessible(page, "studies")
        page.goto(f"{server.url}/#/studies/{study_id}")
        expect(page.locator(f'a[href="#/participants/{pid}"]')).to_be_visible()
        assert_accessible(page, "study")
        for _ in range(3):
            api.submit_demonstration(pid, {"landing_distance_m": 0.8})
        page.goto(f"{server.url}/#/participants/{pid}")
        expect(page.locator(".crumbs")).to_be_visible()
        expect(page.locator("#distance")).to_be_focused()
        assert_accessible(page, "session")
        page.get_by_role("button", name="Void / re-enter entry").first.click()
        expect(page.locator("#void-dialog")).to_be_visible()
        assert_accessible(page, "the void dialog")
        page.keyboard.press("Escape")
        expect(page.locator("#void-dialog")).to_be_hidden()
        page.set_viewport_size(PHONE)
        assert_accessible(page, "session on a phone")
    finally:
        context.close()


def test_the_questionnaire_passes_axe(browser: Browser, server: Server, api: ApiClient) -> None:
    _, participant = study_with_participant(api)
    context = new_context(browser, signed_in=False, viewport=PHONE, bypass_csp=True)
    page = context.new_page()
    try:
        page.goto(server.url + participant["questionnaire_url"])
        expect(page.locator("#app .loading")).to_have_count(0)
        assert_accessible(page, "questionnaire")
    finally:
        context.close()


def test_the_briefing_and_the_exclusions_pass_axe(
    browser: Browser, server: Server, api: ApiClient
) -> None:
    briefed = active_first(api)
    api.end_familiarisation(briefed["id"])
    study_id, participant = study_with_participant(api)
    answered(api, study_id, participant["id"], 1)
    context = new_context(browser, signed_in=True, bypass_csp=True)
    page = context.new_page()
    try:
        page.goto(f"{server.url}/#/participants/{briefed['id']}")
        expect(page.locator("#briefing-text")).to_be_visible()
        assert_accessible(page, "the briefing before an active block")
        page.goto(f"{server.url}/#/studies/{study_id}")
        expect(page.locator("#answers-table")).to_be_visible()
        assert_accessible(page, "the questionnaire answers")
        page.locator(f"#exclusion-{participant['id']}").click()
        expect(page.locator("#exclusion-dialog")).to_be_visible()
        assert_accessible(page, "the exclusion dialog")
        page.keyboard.press("Escape")
        page.set_viewport_size(PHONE)
        assert_accessible(page, "the questionnaire answers on a phone")
    finally:
        context.close()


def test_the_studies_list_and_its_dialogs_pass_axe(
    browser: Browser, server: Server, api: ApiClient
) -> None:
    kept, _ = study_with_participant(api)
    gone, _ = study_with_participant(api)
    api.update_study(gone, archived=True)
    context = new_context(browser, signed_in=True, bypass_csp=True)  # to inject axe
    page = context.new_page()
    try:
        page.goto(f"{server.url}/#/studies")
        expect(page.locator(f'#archived-studies tr[data-study="{gone}"]')).to_be_visible()
        assert_accessible(page, "studies with an archived one")
        page.locator(f"#rename-{kept}").focus()
        page.keyboard.press("Enter")
        expect(page.locator("#rename-name")).to_be_focused()
        page.keyboard.type("12")
        page.keyboard.press("Enter")
        expect(page.locator("#rename-error")).to_contain_text("digits")
        assert_accessible(page, "the rename dialog with an error")
        page.keyboard.press("Escape")
        page.locator(f"#archive-{kept}").click()
        expect(page.locator("#confirm-yes")).to_be_visible()
        assert_accessible(page, "the archive confirmation")
        page.keyboard.press("Escape")
        page.set_viewport_size(PHONE)
        assert_accessible(page, "studies on a phone")
    finally:
        context.close()
