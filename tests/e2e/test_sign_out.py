"""The dashboard's sign-out revokes its token on the server before forgetting it."""

from __future__ import annotations

from playwright.sync_api import Browser, Page, expect

from demoshape.client import ApiClient, bearer
from support.browser import new_context
from support.server import Server


def test_sign_out_revokes_the_token(browser: Browser, server: Server, api: ApiClient) -> None:
    context = new_context(browser, signed_in=False)
    page: Page = context.new_page()
    page.goto(f"{server.url}/#/login")
    page.locator("#password").fill("correct horse battery")
    page.locator("#password").press("Enter")
    sign_out = page.get_by_role("button", name="Sign out")
    expect(sign_out).to_be_visible()
    token = page.evaluate("() => localStorage.getItem('demoshape.token')")
    signed_in = api.with_headers(bearer(token))
    assert signed_in.raw.studies().status_code == 200
    with page.expect_response("**/api/auth/logout") as logout:
        sign_out.click()
    assert logout.value.status == 204
    expect(page.locator("#login-title")).to_be_visible()
    assert page.evaluate("() => localStorage.getItem('demoshape.token')") is None
    assert signed_in.raw.studies().status_code == 401
    context.close()
