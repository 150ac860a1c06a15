"""The 3D page through the server: signed in on the dashboard, "3D view" shows the next throw."""

from __future__ import annotations

import re
from pathlib import Path

from playwright.sync_api import Browser, expect

from demoshape.client import connect
from e2e.viz_pages import VIEWER_MS, signed_in_beside_a_participant, signed_in_page, status
from support.api import TOKEN
from support.browser import new_context, screenshot, study_with_participant
from support.server import Server


def test_the_3d_view_opens_from_the_dashboard_and_shows_the_next_throw(
    browser: Browser, viz_server: Server
) -> None:
    with signed_in_beside_a_participant(browser, viz_server) as signed_in:
        participant, page = signed_in.participant, signed_in.dashboard
        page.goto(viz_server.url + f"/#/participants/{participant['id']}")
        top = page.get_by_role("navigation", name="Main")
        with signed_in.context.expect_page() as opened:
            top.get_by_role("link", name="3D view", exact=True).click()
        viewer = opened.value
        viewer.wait_for_load_state()
        assert viewer.url == viz_server.url + f"/viz/?participant={participant['id']}"
        # The page shows the participant of the session page: its code is in the status.
        expect(status(viewer, participant)).to_be_visible(timeout=VIEWER_MS)
        # The theme has arrived (it sets the status's text too): no share button.
        expect(viewer.locator("svg.tabler-icon-share")).to_have_count(0)
        thrown = signed_in.api.raw.submit_demonstration(
            participant["id"], {"landing_distance_m": 1.234}
        )
        assert thrown.status_code == 201, thrown.text
        expect(viewer.get_by_text("last landing: 1.234 m")).to_be_visible(timeout=VIEWER_MS)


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


def test_the_3d_view_opens_on_the_session_pages_participant_and_follows_the_dashboard(
    browser: Browser, viz_server: Server, shots: Path
) -> None:
    with connect(viz_server.url, TOKEN, timeout_s=30.0) as api:
        study_id, _ = study_with_participant(api)
        active = {"override_reason": "the 3D page's test"}
        first = api.raw.enrol(
            study_id,
            condition_order=("active", "natural"),
            task_order=("forward", "backward"),
            **active,
        ).json()
        second, newest = (api.raw.enrol(study_id).json() for _ in range(2))
        for _ in range(3):  # the first participant's practice ends: a block asks an interval
            thrown = api.raw.submit_demonstration(first["id"], {"landing_distance_m": 1.0})
            assert thrown.status_code == 201, thrown.text
        context = new_context(browser, signed_in=False)
        try:
            page = signed_in_page(context, viz_server)
            page.goto(viz_server.url + f"/#/participants/{second['id']}")
            link = page.locator("#controls").get_by_role("link", name="3D view", exact=True)
            expect(link).to_have_attribute("href", f"/viz/?participant={second['id']}")
            top = page.get_by_role("navigation", name="Main").get_by_role("link", name="3D view")
            expect(top).to_have_attribute("href", f"/viz/?participant={second['id']}")
            with context.expect_page() as opened:
                link.click()
            viewer = opened.value
            assert viewer.url == viz_server.url + f"/viz/?participant={second['id']}"
            # The second participant's session, not the newest's.
            expect(status(viewer, second)).to_be_visible(timeout=VIEWER_MS)
            expect(status(viewer, newest)).to_have_count(0)
            # The experimenter moves to the first participant's session page: the page follows.
            page.goto(viz_server.url + f"/#/participants/{first['id']}")
            expect(status(viewer, first)).to_be_visible(timeout=VIEWER_MS)
            expect(status(viewer, second)).to_have_count(0)
            thrown = api.raw.submit_demonstration(first["id"], {"landing_distance_m": 0.84})
            assert thrown.status_code == 201, thrown.text
            expect(viewer.get_by_text("last landing: 0.840 m")).to_be_visible(timeout=VIEWER_MS)
            # The asked interval is named by its range in metres, never by a number (the
            # scene's labels are drawn on the canvas: the screenshot shows them).
            expect(viewer.get_by_text(re.compile(r"asked: \d\.\d\d–\d\.\d\d m"))).to_be_visible()
            expect(viewer.get_by_text(re.compile(r"interval \d"))).to_have_count(0)
            viewer.wait_for_function(
                "() => document.querySelector('canvas') !== null", timeout=VIEWER_MS
            )
            screenshot(viewer, shots, "viz")
        finally:
            context.close()
