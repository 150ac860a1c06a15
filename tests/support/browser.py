"""The browser tests' Chromium and pages.

Its arguments, fresh contexts, screenshots and the first steps every page test takes.

Needs Debian's ``chromium`` (``make browser``) and the built frontend (``make frontend``).
Screenshots go to ``docs/screenshots/`` when ``DEMOSHAPE_SCREENSHOTS=1`` (else to a temp dir).
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

from PIL import Image
from playwright.sync_api import Browser, BrowserContext, Page, ViewportSize, expect

from demoshape.client import ApiClient
from support.api import TOKEN

CHROMIUM = Path("/usr/bin/chromium")
REPO = Path(__file__).resolve().parents[2]
DIST = REPO / "frontend" / "dist"
ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]
DESKTOP: ViewportSize = {"width": 1280, "height": 800}
PHONE: ViewportSize = {"width": 390, "height": 844}
TIMEOUT_MS = 20_000
expect.set_options(timeout=TIMEOUT_MS)


def new_context(browser: Browser, *, signed_in: bool, **options: Any) -> BrowserContext:
    """A fresh context (empty localStorage); ``signed_in`` stores the API token first."""
    context = browser.new_context(**({"viewport": DESKTOP} | options))
    context.set_default_timeout(TIMEOUT_MS)
    if signed_in:
        context.add_init_script(
            f"if (!localStorage.getItem('demoshape.token')) "
            f"localStorage.setItem('demoshape.token', '{TOKEN}');"
        )
    return context


def screenshot_directory(fallback: Path) -> Path:
    """``docs/screenshots`` when ``DEMOSHAPE_SCREENSHOTS=1``, else ``fallback``."""
    if os.environ.get("DEMOSHAPE_SCREENSHOTS") == "1":
        target = REPO / "docs" / "screenshots"
        target.mkdir(parents=True, exist_ok=True)
        return target
    return fallback


def screenshot(page: Page, directory: Path, name: str, selector: str | None = None) -> None:
    """``name-desktop.png`` and ``name-phone.png`` of the page (or of ``selector``) as it is now."""
    viewport = page.viewport_size or DESKTOP
    for label, size in (("desktop", DESKTOP), ("phone", PHONE)):
        page.set_viewport_size(size)
        page.evaluate("() => { window.scrollTo(0, 0); return new Promise(requestAnimationFrame); }")
        path = directory / f"{name}-{label}.png"
        if selector is None:
            page.screenshot(path=str(path), animations="disabled")
        else:
            page.locator(selector).screenshot(path=str(path), animations="disabled")
        _shrink(path)
    page.set_viewport_size(viewport)


def _shrink(path: Path) -> None:
    """A 128-colour palette PNG: a third of the size, and still sharp for flat UI colours."""
    with Image.open(path) as image:
        small = image.convert("RGB").quantize(colors=128, method=Image.Quantize.MEDIANCUT)
    small.save(path, optimize=True)


def study_with_participant(api: ApiClient) -> tuple[int, dict[str, Any]]:
    """A paper-preset study and one enrolled participant, over the API."""
    study = api.raw.create_study("paper-ballthrow")
    assert study.status_code == 201, study.text
    study_id = int(study.json()["id"])
    participant = api.raw.enrol(study_id)
    assert participant.status_code == 201, participant.text
    return study_id, participant.json()


def acknowledge_step(page: Page) -> str | None:
    """Dismiss the announcement of a change of step with Enter, if one shows: its title."""
    announcement = page.locator("#step-announcement")
    if not announcement.is_visible():
        return None
    title = page.locator("#announce-title").inner_text()
    page.keyboard.press("Enter")
    expect(announcement).to_be_hidden()
    return title
