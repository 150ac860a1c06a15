"""The 3D page's browser tests' steps: a signed-in dashboard beside a new study's participant.

The dashboard is signed in with the password, as an experimenter does (it sets the page's
cookie).
"""

from __future__ import annotations

import re
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any

from playwright.sync_api import Browser, BrowserContext, Locator, Page, expect

from demoshape.client import ApiClient, connect
from support.api import TOKEN
from support.browser import new_context, study_with_participant
from support.server import Server

PASSWORD = "correct horse battery"
VIEWER_MS = 60_000
"""viser's client unpacks itself and draws in software here: room for a loaded machine."""


@dataclass(frozen=True)
class SignedIn:
    """An API client of the server, a new study's participant, and a browser context whose
    ``dashboard`` page is signed in with the password."""

    api: ApiClient
    participant: dict[str, Any]
    context: BrowserContext
    dashboard: Page


@contextmanager
def signed_in_beside_a_participant(browser: Browser, server: Server) -> Iterator[SignedIn]:
    """A participant of a new study and a signed-in dashboard; the context closed after."""
    with connect(server.url, TOKEN, timeout_s=30.0) as api:
        _, participant = study_with_participant(api)
        context = new_context(browser, signed_in=False)
        try:
            yield SignedIn(api, participant, context, signed_in_page(context, server))
        finally:
            context.close()


def signed_in_page(context: BrowserContext, server: Server) -> Page:
    """The dashboard signed in with the password, as an experimenter does (it sets the cookie)."""
    page = context.new_page()
    page.goto(server.url + "/")
    page.locator("#password").fill(PASSWORD)
    page.locator("#password").press("Enter")
    expect(page.get_by_role("heading", name="Studies", exact=True)).to_be_visible()
    return page


def status(viewer: Page, participant: dict[str, Any]) -> Locator:
    """The 3D page's status line when it shows ``participant``'s session (its code first)."""
    return viewer.get_by_text(re.compile(f"^{re.escape(participant['code'])} · "))
