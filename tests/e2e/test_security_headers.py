"""The pages under their Content-Security-Policy: nothing refused, no other host asked."""

from __future__ import annotations

from typing import Any
from urllib.parse import urlsplit

from playwright.sync_api import Browser, Page, Request, expect

from demoshape.client import connect
from support.api import TOKEN
from support.browser import new_context, study_with_participant
from support.server import Server

# Records every violation of the page's policy, from before the page's own scripts run.
RECORD_VIOLATIONS = """
window.__violations = [];
document.addEventListener('securitypolicyviolation', (event) => {
  window.__violations.push({
    directive: event.violatedDirective,
    blocked: event.blockedURI,
    source: event.sourceFile,
    line: event.lineNumber,
  });
});
"""


def violations(page: Page) -> list[dict[str, Any]]:
    """The policy violations the page has seen so far."""
    return list(page.evaluate("() => window.__violations"))


def test_pages_run_under_their_policy(browser: Browser, viz_server: Server) -> None:
    server = viz_server
    with connect(server.url, TOKEN, timeout_s=30.0) as api:
        study_id, participant = study_with_participant(api)
    context = new_context(browser, signed_in=False)
    context.add_init_script(RECORD_VIOLATIONS)
    requested: list[str] = []

    def record(request: Request) -> None:
        requested.append(request.url)

    context.on("request", record)
    page = context.new_page()
    try:
        # The dashboard, signed in through its form, then a study and a session.
        page.goto(server.url + "/")
        page.locator("#password").fill("correct horse battery")
        page.locator("#password").press("Enter")
        expect(page.get_by_role("heading", name="Studies", exact=True)).to_be_visible()
        page.goto(f"{server.url}/#/studies/{study_id}")
        expect(page.locator(f'a[href="#/participants/{participant["id"]}"]')).to_be_visible()
        with page.expect_download() as download:  # through a blob: URL
            page.get_by_role("button", name="CSV", exact=True).click()
        assert download.value.suggested_filename.endswith(".csv")
        page.goto(f"{server.url}/#/participants/{participant['id']}")
        expect(page.locator(".crumbs")).to_be_visible()
        assert violations(page) == []

        page.goto(server.url + participant["questionnaire_url"])
        expect(page.locator("#app .loading")).to_have_count(0)
        assert violations(page) == []

        page.goto(server.url + "/docs")
        expect(page.locator(".swagger-ui .opblock").first).to_be_visible()
        page.locator(".swagger-ui .opblock-summary").first.click()
        expect(page.locator(".swagger-ui .opblock-body").first).to_be_visible()
        assert violations(page) == []

        # The 3D page (viser's client unpacks itself, draws, and opens its WebSocket), on the
        # participant, as the session page's "3D view" opens it.
        page.goto(f"{server.url}/viz/?participant={participant['id']}")
        expect(page.get_by_text(participant["code"]).first).to_be_visible(timeout=60_000)
        page.wait_for_selector("canvas")
        assert violations(page) == []
    finally:
        context.close()
    ours = urlsplit(server.url).netloc
    assert any(url.endswith("/docs/assets/swagger-ui-bundle.js") for url in requested)
    # data: and blob: URLs name no host; every other request must go to the server.
    hosted = [urlsplit(url) for url in requested if urlsplit(url).scheme not in ("data", "blob")]
    elsewhere = [url.geturl() for url in hosted if url.netloc != ours]
    assert elsewhere == [], elsewhere


def test_a_violation_is_seen(browser: Browser, server: Server) -> None:
    """The listener works: an inline script on a page of the server is refused and recorded."""
    context = new_context(browser, signed_in=False)
    context.add_init_script(RECORD_VIOLATIONS)
    page = context.new_page()
    try:
        page.goto(server.url + "/no/such/page")
        page.evaluate(
            "() => { const s = document.createElement('script');"
            " s.textContent = 'window.ran = true'; document.body.append(s); }"
        )
        page.wait_for_function("() => window.__violations.length > 0")
        assert page.evaluate("() => window.ran") is None
        assert violations(page)[0]["directive"].startswith("script-src")
    finally:
        context.close()
