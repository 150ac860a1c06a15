"""The 3D page through the server: signed in on the dashboard, "3D view" shows the next throw."""

from __future__ import annotations

from playwright.sync_api import Browser, expect

from demoshape.client import connect
from e2e.conftest import new_context, study_with_participant
from web.conftest import TOKEN
from web.server import Server

PASSWORD = "correct horse battery"
VIEWER_MS = 60_000
"""viser's client unpacks itself and draws in software here: room for a loaded machine."""


def test_the_3d_view_opens_from_the_dashboard_and_shows_the_next_throw(
    browser: Browser, viz_server: Server
) -> None:
    with connect(viz_server.url, TOKEN, timeout_s=30.0) as api:
        _, participant = study_with_participant(api)
        context = new_context(browser, signed_in=False)
        try:
            page = context.new_page()
            page.goto(viz_server.url + "/")
            page.locator("#password").fill(PASSWORD)
            page.locator("#password").press("Enter")
            expect(page.get_by_role("heading", name="Studies", exact=True)).to_be_visible()
            with context.expect_page() as opened:
                page.get_by_role("link", name="3D view", exact=True).first.click()
            viewer = opened.value
            viewer.wait_for_load_state()
            assert viewer.url == viz_server.url + "/viz/"
            # The page follows the newest participant: its code is in the status text.
            status = viewer.get_by_text(participant["code"]).first
            expect(status).to_be_visible(timeout=VIEWER_MS)
            # The theme has arrived (it sets the status's text too): no share button.
            expect(viewer.locator("svg.tabler-icon-share")).to_have_count(0)
            thrown = api.raw.submit_demonstration(participant["id"], {"landing_distance_m": 1.234})
            assert thrown.status_code == 201, thrown.text
            expect(viewer.get_by_text("last landing: 1.234 m")).to_be_visible(timeout=VIEWER_MS)
        finally:
            context.close()


def test_without_signing_in_the_3d_view_sends_the_browser_to_sign_in(
    browser: Browser, viz_server: Server
) -> None:
    context = new_context(browser, signed_in=False)
    try:
        page = context.new_page()
        page.goto(viz_server.url + "/viz/")
        assert page.url == viz_server.url + "/"
        expect(page.locator("#password")).to_be_visible()
    finally:
        context.close()
